//! The actors: sim, expert and selector as tokio tasks that each own their
//! part of the core and talk to the others only over Zenoh (docs/design.md, "The wire").
//!
//! They are thin shells: the sim drives the same
//! [`lockstep`](crate::experiment::lockstep) sequence as the headless runner,
//! with an agent whose every call is a query to the expert or selector role;
//! the expert and selector roles answer those queries with the core's
//! `Expert` and `GoalSelector`. Queries carry sequence numbers and answers are
//! remembered, so a retried query is answered, not acted on twice.

pub(crate) mod certs;
pub mod cli;
pub mod expert;
pub(crate) mod launch;
pub mod local;
#[cfg(feature = "viz")]
pub mod logger;
pub(crate) mod presence;
pub(crate) mod remote;
pub(crate) mod secure;
pub mod selector;
mod server;
pub(crate) mod session;
pub mod shutdown;
pub mod sim;
pub(crate) mod state;
mod zenoh_context;
