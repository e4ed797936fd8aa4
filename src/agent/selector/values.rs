//! What the selectors learn: values per (state, goal), and the trait by
//! which each selector turns intrinsic reward into them.

use super::plan::{self, RewardNow};
use crate::agent::estimate::{Estimates, View};
use serde::{Deserialize, Serialize};

/// What distinguishes one selector from another: how it keys states and how
/// it learns values from intrinsic reward.
pub trait ValueLearner: Send {
    /// Whether competence and values see the world state (else one state).
    fn contextual(&self) -> bool;
    /// Value of every goal in the state seen as `view`.
    fn values(&self, view: &View) -> Vec<f64>;
    /// Learn from practising `goal` in `view`: `im` is the reward the values
    /// learn from, of which `bonus` was the novelty bonus; `next` is the
    /// state the next trial of the same epoch starts from, or `None` when
    /// the epoch ended (terminal); `now` is the selector's reading of what a
    /// trial would pay now (only planning and M-GRAIL's bootstrap use the last
    /// three).
    fn learn(
        &mut self,
        view: &View,
        goal: usize,
        im_bonus: (f64, f64),
        next: Option<&View>,
        now: &dyn RewardNow,
    );
    /// The values learned so far, if this learner keeps any (checkpoints).
    fn table(&self) -> Option<&ValueTable>;
    fn table_mut(&mut self) -> Option<&mut ValueTable>;
    /// The model planning sweeps through, if this learner keeps one (checkpoints).
    fn plan(&self) -> Option<&plan::WorldModel> {
        None
    }
    fn plan_mut(&mut self) -> Option<&mut plan::WorldModel> {
        None
    }
}

/// Values per (state, goal), 0 where not yet learned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValueTable {
    estimates: Estimates,
}

impl ValueTable {
    pub fn new(goals: usize) -> Self {
        ValueTable {
            estimates: Estimates::new(goals),
        }
    }

    pub fn row(&self, view: &View) -> Vec<f64> {
        self.estimates.row(view, 0.0)
    }

    pub fn max(&self, view: &View) -> f64 {
        self.estimates.max(view, 0.0)
    }

    pub fn get(&self, view: &View, goal: usize) -> f64 {
        self.estimates.get(view, goal, 0.0)
    }

    /// V[s][g] += rate (target − V[s][g]).
    pub fn nudge(&mut self, view: &View, goal: usize, rate: f64, target: f64) {
        self.estimates.nudge(view, goal, rate, target, 0.0);
    }
}
