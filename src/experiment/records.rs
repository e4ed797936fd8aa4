//! What a run records: one row per trial, one row per evaluation of a goal.

use serde::{Deserialize, Serialize};

/// One trial, as written to `trials.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// 1-based trial number.
    pub trial: usize,
    /// 1-based epoch number.
    pub epoch: usize,
    pub goal: String,
    /// World state at trial start (see [`crate::world::WorldState::label`]).
    pub state: String,
    pub success: bool,
    pub steps: usize,
    /// The selector's competence for (state, goal) after this trial.
    pub competence: f64,
    pub intrinsic_reward: f64,
    /// The goal's precondition held at no control step of the trial.
    pub wasted: bool,
    /// A success that began with the goal's precondition false.
    pub shortcut: bool,
}

/// One goal's greedy performance at one evaluation, as written to `eval.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// Trials completed when the evaluation ran (0 = before learning).
    pub trial: usize,
    pub goal: String,
    pub performance: f64,
}

impl TrialRecord {
    pub const HEADER: &'static str =
        "trial,epoch,goal,state,success,steps,competence,intrinsic_reward,wasted,shortcut";

    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{:.6},{:.6},{},{}",
            self.trial,
            self.epoch,
            self.goal,
            self.state,
            u8::from(self.success),
            self.steps,
            self.competence,
            self.intrinsic_reward,
            u8::from(self.wasted),
            u8::from(self.shortcut)
        )
    }
}

impl EvalRecord {
    pub const HEADER: &'static str = "trial,goal,performance";

    pub fn csv(&self) -> String {
        format!("{},{},{:.4}", self.trial, self.goal, self.performance)
    }
}
