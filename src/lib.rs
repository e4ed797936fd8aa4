//! # grail
//!
//! A simulated iCub arm that teaches itself, with no one assigning tasks, to
//! reach and light up spheres whose activation depends on context and on one
//! another. grail reimplements the GRAIL family of intrinsically motivated
//! goal selectors (GRAIL, C-GRAIL, M-GRAIL; Santucci et al., RLDM 2019).
//!
//! ## The architecture in one page
//!
//! Data flows one way: scenario → [`world`] ← commands from the experts;
//! world state → experts and selector; outcomes → competence → selector →
//! next goal.
//!
//! - [`world`]: the arm (forward kinematics from a DH table under `assets/`),
//!   spheres and their activation rules, touch by rapier3d, scenarios.
//! - [`agent`]: the experts (one actor-critic per goal), competence and
//!   intrinsic motivation, and the goal selectors.
//! - [`experiment`]: trials, epochs, evaluation, metrics, run outputs, and
//!   the headless runner.
//! - [`viz`]: the Rerun logger (the arm, the spheres and the learning curves,
//!   live or saved); a shell over the core, which never imports it.
//!
//! These core modules do no I/O beyond reading a scenario and writing a run
//! folder, and import nothing of Zenoh or tokio: they can be read, tested and
//! run on their own.
//!
//! Around the core, the shell:
//!
//! - [`wire`]: the protocol every role shares: messages, key expressions
//!   under `grail/<run-id>/`, and one codec (serde + bincode 2 in a versioned
//!   envelope).
//! - [`actors`]: sim, expert and selector as tokio tasks over Zenoh, thin
//!   shells that drive the core through the same lockstep sequence
//!   ([`experiment::lockstep`]) as the headless runner, so a run's records do
//!   not depend on where its roles live.
//! - [`commands`]: the subcommands of the `grail` binary, their flags and
//!   the rules each applies (what a run may resume, where its recording
//!   goes, what a sweep skips), so that the binary only parses and
//!   dispatches.

// Joint-indexed arithmetic (q[j], lower[j], upper[j]) reads as the maths does.
#![allow(clippy::needless_range_loop)]

// The core builds alone (`cargo check --lib --no-default-features`); the
// shell around it needs the features of Cargo.toml.
#[cfg(feature = "net")]
pub mod actors;
pub mod agent;
#[cfg(feature = "net")]
pub mod commands;
pub mod experiment;
pub mod report;
pub mod rng;
#[cfg(feature = "viz")]
pub mod viz;
pub mod wire;
pub mod world;
