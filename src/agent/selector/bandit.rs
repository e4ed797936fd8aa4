//! GRAIL and C-GRAIL: goal selection as a bandit over intrinsic reward.
//!
//! GRAIL (Santucci et al., 2016) keeps one exponential moving average of the
//! intrinsic reward per goal, blind to the world. C-GRAIL keeps one per
//! (state, goal), state being the context features and sphere bits observed
//! at trial start: a contextual bandit. Both update V += α (im − V).

use super::{SelectorParams, ValueLearner, ValueTable};
use crate::world::WorldState;

pub struct Bandit {
    alpha: f64,
    contextual: bool,
    values: ValueTable,
}

impl Bandit {
    pub fn new(params: &SelectorParams, goals: usize, contextual: bool) -> Self {
        Bandit {
            alpha: params.alpha,
            contextual,
            values: ValueTable::new(goals),
        }
    }
}

impl ValueLearner for Bandit {
    fn key(&self, state: &WorldState) -> u64 {
        if self.contextual { state.key() } else { 0 }
    }
    fn values(&self, state: &WorldState) -> Vec<f64> {
        self.values.row(self.key(state))
    }
    fn learn(&mut self, state: &WorldState, goal: usize, im: f64, _next: Option<&WorldState>) {
        let v = self.values.get_mut(self.key(state), goal);
        *v += self.alpha * (im - *v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(on: &[bool]) -> WorldState {
        WorldState {
            context: vec![],
            on: on.to_vec(),
        }
    }

    #[test]
    fn grail_ignores_state_and_c_grail_separates_it() {
        let p = SelectorParams {
            alpha: 0.5,
            ..Default::default()
        };
        let mut g = Bandit::new(&p, 2, false);
        let mut c = Bandit::new(&p, 2, true);
        for b in [&mut g, &mut c] {
            b.learn(&st(&[true]), 1, 0.2, None);
        }
        assert_eq!(g.values(&st(&[false])), vec![0.0, 0.1]);
        assert_eq!(c.values(&st(&[false])), vec![0.0, 0.0]);
        assert_eq!(c.values(&st(&[true])), vec![0.0, 0.1]);
        c.learn(&st(&[true]), 1, 0.0, None);
        assert_eq!(c.values(&st(&[true])), vec![0.0, 0.05]);
    }
}
