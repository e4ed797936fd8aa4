//! Entity paths and timeline names: the names the recording, the blueprint
//! and the tests agree on.
//!
//! Everything 3D lives under `world/` (the robot's root frame, z up), every
//! curve under a folder named for what it measures, one entity per goal so
//! each line keeps its own name and colour.

/// Timeline of training control steps.
pub const STEP: &str = "step";
/// Timeline of trials.
pub const TRIAL: &str = "trial";
/// Timeline of epochs.
pub const EPOCH: &str = "epoch";

/// The 3D scene root: the robot's root frame.
pub const WORLD: &str = "world";
/// The arm's links, as one line strip through every frame origin.
pub const LINKS: &str = "world/arm/links";
/// The arm's joints (frame origins).
pub const JOINTS: &str = "world/arm/joints";
/// The hand.
pub const HAND: &str = "world/arm/hand";
/// The hand's recent path in the current trial.
pub const TRAIL: &str = "world/arm/trail";
/// A wire shell around the current goal's sphere.
pub const GOAL_MARK: &str = "world/goal";

/// Every sphere's name and state, as labels above the spheres.
pub const LABELS: &str = "world/labels";

/// The sphere of goal `name`.
pub fn sphere(name: &str) -> String {
    format!("world/spheres/{name}")
}

/// Every competence curve.
pub const COMPETENCE: &str = "competence";

/// The selector's competence estimate for goal `name`.
pub fn competence(name: &str) -> String {
    format!("competence/{name}")
}

/// The mean of goal `name`'s competence over its last trials, drawn over
/// the estimates when they jump between states.
pub fn competence_mean(name: &str) -> String {
    format!("competence/{name}/mean")
}

/// Every performance curve.
pub const PERFORMANCE: &str = "performance";

/// Greedy evaluation performance of goal `name`.
pub fn performance(name: &str) -> String {
    format!("performance/{name}")
}

/// Mean greedy performance over goals.
pub const OVERALL: &str = "performance/overall";

/// Every goal's value curve.
pub const VALUE: &str = "selector/value";

/// The selector's value of goal `name` in the state of the last trial.
pub fn value(name: &str) -> String {
    format!("selector/value/{name}")
}

/// Every goal's value in the state of the last trial, as bars.
pub const VALUES: &str = "selector/values";
/// Intrinsic reward of each trial.
pub const INTRINSIC: &str = "selector/intrinsic_reward";
/// Fraction of wasted trials over a moving window.
pub const WASTED: &str = "selector/wasted_rate";
/// Milestones and run events.
pub const LOG: &str = "log";
