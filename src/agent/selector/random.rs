//! The floor: every goal equally likely, nothing learned.

use super::ValueLearner;
use crate::world::WorldState;

pub struct Random {
    goals: usize,
}

impl Random {
    pub fn new(goals: usize) -> Self {
        Random { goals }
    }
}

impl ValueLearner for Random {
    fn key(&self, _: &WorldState) -> u64 {
        0
    }
    fn values(&self, _: &WorldState) -> Vec<f64> {
        vec![0.0; self.goals]
    }
    fn learn(&mut self, _: &WorldState, _: usize, _: f64, _: Option<&WorldState>) {}
}
