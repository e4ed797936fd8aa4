//! GRAIL and C-GRAIL: goal selection as a bandit over intrinsic reward.
//!
//! GRAIL (Santucci et al., 2016) keeps one exponential moving average of the
//! intrinsic reward per goal, blind to the world. C-GRAIL keeps one per
//! (state, goal), state being the context features and sphere bits observed
//! at trial start: a contextual bandit. Both update V += α (im − V).
//!
//! With `planning` > 0 the values also sweep, after every trial, towards
//! what the selector's model says each (state, goal) would pay now
//! ([`plan`](super::plan)), as M-GRAIL's do, with nothing ahead: a bandit
//! looks one trial ahead only. The values of a planning C-GRAIL are then
//! exactly those of M-GRAIL at γ = 0, so M-GRAIL against this C-GRAIL
//! measures look-ahead and nothing else.

use super::mgrail::MGrail;
use super::{SelectorParams, Standstill};

/// GRAIL (`contextual` false) or C-GRAIL: M-GRAIL's learner at γ 0, so the
/// update is V += α (im − V) and planning sweeps read the reward now with
/// nothing ahead. With nothing to bootstrap, every trial's next state is
/// kept (`bootstrap`), for the states a sweep offers.
pub fn new(params: &SelectorParams, goals: usize, contextual: bool) -> MGrail {
    MGrail::with(params, goals, contextual, 0.0, Standstill::Bootstrap)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::estimate::View;
    use crate::agent::selector::ValueLearner;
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
            planning: 0,
            ..Default::default()
        };
        let mut g = new(&p, 2, false);
        let mut c = new(&p, 2, true);
        g.learn(&st(&[true], false), 1, (0.2, 0.0), None, &NOTHING);
        c.learn(&st(&[true], true), 1, (0.2, 0.0), None, &NOTHING);
        assert_eq!(g.values(&st(&[false], false)), vec![0.0, 0.1]);
        assert_eq!(c.values(&st(&[false], true)), vec![0.0, 0.0]);
        assert_eq!(c.values(&st(&[true], true)), vec![0.0, 0.1]);
        c.learn(&st(&[true], true), 1, (0.0, 0.0), None, &NOTHING);
        assert_eq!(c.values(&st(&[true], true)), vec![0.0, 0.05]);
    }

    #[test]
    fn a_planning_bandit_sweeps_towards_the_reward_now_and_nothing_ahead() {
        let p = SelectorParams {
            alpha: 0.5,
            planning: 1,
            ..Default::default()
        };
        let mut c = new(&p, 2, true);
        let (s0, s1) = (st(&[false], true), st(&[true], true));
        // Goal 1 pays 1 from s1: the trial's own update gives 0.5, the
        // sweep 0.5 + 0.5 · (1 − 0.5) = 0.75.
        c.learn(&s1, 1, (1.0, 0.0), None, &NOTHING);
        assert_eq!(c.values(&s1), vec![0.0, 0.75]);
        // Goal 0 leads from s0 to s1 and pays nothing: however much s1 is
        // worth, nothing of it flows back (M-GRAIL's γ would carry 0.9 × it).
        c.learn(&s0, 0, (0.0, 0.0), Some(&s1), &NOTHING);
        assert_eq!(c.values(&s0), vec![0.0, 0.0]);
        assert_eq!(c.plan().map(|m| m.len()), Some(2));
        // Without planning no model is kept.
        let plain = SelectorParams { planning: 0, ..p };
        assert!(new(&plain, 2, true).plan().is_none());
    }
}
