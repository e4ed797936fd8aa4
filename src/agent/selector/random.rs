//! The floor: every goal equally likely, nothing learned.

use super::plan::RewardNow;
use super::{ValueLearner, ValueTable};
use crate::agent::estimate::View;

pub struct Random {
    goals: usize,
}

impl Random {
    pub fn new(goals: usize) -> Self {
        Random { goals }
    }
}

impl ValueLearner for Random {
    fn contextual(&self) -> bool {
        false
    }
    fn values(&self, _: &View) -> Vec<f64> {
        vec![0.0; self.goals]
    }
    fn learn(&mut self, _: &View, _: usize, _: (f64, f64), _: Option<&View>, _: &dyn RewardNow) {}
    fn table(&self) -> Option<&ValueTable> {
        None
    }
    fn table_mut(&mut self) -> Option<&mut ValueTable> {
        None
    }
}
