//! GRAIL and C-GRAIL: goal selection as a bandit over intrinsic reward.
//!
//! GRAIL (Santucci et al., 2016) keeps one exponential moving average of the
//! intrinsic reward per goal, blind to the world. C-GRAIL keeps one per
//! (state, goal), state being the context features and sphere bits observed
//! at trial start: a contextual bandit. Both update V += α (im − V).

use super::plan::RewardNow;
use super::{SelectorParams, ValueLearner, ValueTable};
use crate::agent::estimate::View;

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
    fn contextual(&self) -> bool {
        self.contextual
    }
    fn values(&self, view: &View) -> Vec<f64> {
        self.values.row(view)
    }
    fn learn(
        &mut self,
        view: &View,
        goal: usize,
        (im, _bonus): (f64, f64),
        _next: Option<&View>,
        _now: &dyn RewardNow,
    ) {
        self.values.nudge(view, goal, self.alpha, im);
    }
    fn table(&self) -> Option<&ValueTable> {
        Some(&self.values)
    }
    fn table_mut(&mut self) -> Option<&mut ValueTable> {
        Some(&mut self.values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::selector::plan::NOTHING;
    use crate::world::WorldState;

    fn st(on: &[bool], contextual: bool) -> View {
        View::of(
            &WorldState {
                context: vec![],
                on: on.to_vec(),
            },
            contextual,
        )
    }

    #[test]
    fn grail_ignores_state_and_c_grail_separates_it() {
        let p = SelectorParams {
            alpha: 0.5,
            ..Default::default()
        };
        let mut g = Bandit::new(&p, 2, false);
        let mut c = Bandit::new(&p, 2, true);
        g.learn(&st(&[true], false), 1, (0.2, 0.0), None, &NOTHING);
        c.learn(&st(&[true], true), 1, (0.2, 0.0), None, &NOTHING);
        assert_eq!(g.values(&st(&[false], false)), vec![0.0, 0.1]);
        assert_eq!(c.values(&st(&[false], true)), vec![0.0, 0.0]);
        assert_eq!(c.values(&st(&[true], true)), vec![0.0, 0.1]);
        c.learn(&st(&[true], true), 1, (0.0, 0.0), None, &NOTHING);
        assert_eq!(c.values(&st(&[true], true)), vec![0.0, 0.05]);
    }
}
