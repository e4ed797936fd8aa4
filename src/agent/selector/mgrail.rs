//! M-GRAIL: goal selection as a Markov decision process over world states.
//!
//! Practising a goal changes the world (a sphere lit stays lit for the rest
//! of the epoch), so the value of a goal includes the intrinsic reward of the
//! goals it makes possible: Q[s][g] += α (im + γ max_g' Q[s'][g'] − Q[s][g]),
//! s' the state the next trial of the same epoch starts from. The last trial
//! of an epoch is terminal: nothing bootstraps across the reset.
//!
//! With `planning` > 0 the values also sweep, after every trial, through a
//! model of what the selector's own trials did ([`plan`](super::plan)).
//!
//! GRAIL and C-GRAIL are this learner at γ 0 ([`bandit`](super::bandit)).

use super::plan::{RewardNow, WorldModel};
use super::{SelectorParams, Standstill, ValueLearner, ValueTable};
use crate::agent::estimate::View;

pub struct MGrail {
    /// Whether values see the world state (GRAIL's do not).
    contextual: bool,
    alpha: f64,
    gamma: f64,
    standstill: Standstill,
    q: ValueTable,
    /// Sweeps of the values through `model` after each trial
    /// (`selector.planning`; 0: none, the paper, and no model kept).
    planning: usize,
    model: Option<WorldModel>,
    goals: usize,
}

impl MGrail {
    pub fn new(params: &SelectorParams, goals: usize) -> Self {
        Self::with(params, goals, true, params.gamma, params.standstill)
    }

    /// The same learner with its own view, γ and standstill: the bandits
    /// are this at γ 0 ([`bandit`](super::bandit)).
    pub(super) fn with(
        params: &SelectorParams,
        goals: usize,
        contextual: bool,
        gamma: f64,
        standstill: Standstill,
    ) -> Self {
        MGrail {
            contextual,
            alpha: params.alpha,
            gamma,
            standstill,
            q: ValueTable::new(goals),
            planning: params.planning,
            model: (params.planning > 0).then(WorldModel::default),
            goals,
        }
    }
}

impl ValueLearner for MGrail {
    fn contextual(&self) -> bool {
        self.contextual
    }
    fn values(&self, view: &View) -> Vec<f64> {
        self.q.row(view)
    }
    fn learn(
        &mut self,
        view: &View,
        goal: usize,
        (im, bonus): (f64, f64),
        next: Option<&View>,
        now: &dyn RewardNow,
    ) {
        // Under the terminal standstill a trial that left the state as it
        // was bootstraps from nothing.
        let next = match self.standstill {
            Standstill::Terminal => next.filter(|s| s.key != view.key),
            Standstill::Bootstrap => next,
        };
        let bootstrap = next.map_or(0.0, |s| self.gamma * self.q.max(s));
        self.q.nudge(view, goal, self.alpha, im + bootstrap);
        if let Some(model) = &mut self.model {
            model.record(view, goal, (im, bonus), next, self.alpha);
            let rates = (self.alpha, self.gamma);
            model.sweep(&mut self.q, rates, self.planning, self.goals, now);
        }
    }
    fn table(&self) -> Option<&ValueTable> {
        Some(&self.q)
    }
    fn table_mut(&mut self) -> Option<&mut ValueTable> {
        Some(&mut self.q)
    }
    fn plan(&self) -> Option<&WorldModel> {
        self.model.as_ref()
    }
    fn plan_mut(&mut self) -> Option<&mut WorldModel> {
        self.model.as_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::selector::plan::NOTHING;

    fn st(on: &[bool]) -> View {
        View::of_spheres(on)
    }

    /// α 0.5, γ 0.9, and no planning: plain Q-learning.
    fn plain() -> SelectorParams {
        SelectorParams {
            alpha: 0.5,
            gamma: 0.9,
            planning: 0,
            ..Default::default()
        }
    }

    #[test]
    fn q_update_bootstraps_within_an_epoch_and_not_across_it() {
        let mut m = MGrail::new(&plain(), 2);
        // A two-goal chain: goal 1 pays only once sphere 0 is on.
        let s0 = st(&[false, false]);
        let s1 = st(&[true, false]);
        m.learn(&s1, 1, (1.0, 0.0), None, &NOTHING); // terminal: Q[s1][1] = 0.5
        assert_eq!(m.values(&s1), vec![0.0, 0.5]);
        m.learn(&s0, 0, (0.0, 0.0), Some(&s1), &NOTHING); // 0.5 · (0 + 0.9 · 0.5 − 0) = 0.225
        assert!((m.values(&s0)[0] - 0.225).abs() < 1e-12);
        // The same transition as terminal takes no bootstrap.
        m.learn(&s0, 1, (0.0, 0.0), None, &NOTHING);
        assert_eq!(m.values(&s0)[1], 0.0);
    }

    #[test]
    fn planning_sweeps_the_values_through_what_the_trials_did() {
        let s0 = st(&[false, false]);
        let s1 = st(&[true, false]);
        let p = SelectorParams {
            planning: 1,
            ..plain()
        };
        let mut m = MGrail::new(&p, 2);
        // Goal 1 pays 1 from s1 and closes the epoch: the trial's own
        // update gives 0.5, the sweep 0.5 + 0.5 · (1 − 0.5) = 0.75.
        m.learn(&s1, 1, (1.0, 0.0), None, &NOTHING);
        assert_eq!(m.values(&s1), vec![0.0, 0.75]);
        // Goal 0 leads from s0 to s1: 0.5 · (0 + 0.9 · 0.75) = 0.3375, then
        // the sweep (s0 first, then s1): 0.3375 + 0.5 · (0.675 − 0.3375) =
        // 0.50625, and Q[s1][1] = 0.75 + 0.5 · (1 − 0.75) = 0.875. Without
        // planning Q[s0][0] would be 0.225 (the test above).
        m.learn(&s0, 0, (0.0, 0.0), Some(&s1), &NOTHING);
        assert!((m.values(&s0)[0] - 0.50625).abs() < 1e-12);
        assert!((m.values(&s1)[1] - 0.875).abs() < 1e-12);
        assert_eq!(m.plan().map(|w| w.len()), Some(2));
        // Without planning no model is kept (nor saved).
        assert!(MGrail::new(&plain(), 2).plan().is_none());
    }

    #[test]
    fn a_standstill_can_be_terminal() {
        let s0 = st(&[false, false]);
        let s1 = st(&[true, false]);
        for (standstill, expect) in [
            // 0.5 · (0 + 0.9 · 0.5 − 0) = 0.225
            (Standstill::Bootstrap, 0.225),
            (Standstill::Terminal, 0.0),
        ] {
            let p = SelectorParams {
                standstill,
                ..plain()
            };
            let mut m = MGrail::new(&p, 2);
            m.learn(&s0, 0, (1.0, 0.0), None, &NOTHING); // Q[s0][0] = 0.5
            // Goal 1 fails in s0 and leaves s0 as it was.
            m.learn(&s0, 1, (0.0, 0.0), Some(&s0), &NOTHING);
            assert!((m.values(&s0)[1] - expect).abs() < 1e-12, "{standstill:?}");
            // A trial that changed the state bootstraps either way.
            m.learn(&s1, 0, (0.0, 0.0), None, &NOTHING);
            m.learn(&s0, 0, (0.0, 0.0), Some(&s1), &NOTHING);
            assert!((m.values(&s0)[0] - 0.25).abs() < 1e-12);
        }
    }

    #[test]
    fn value_flows_back_along_a_chain_on_a_small_goal_mdp() {
        // Three goals in a chain 0 → 1 → 2; only goal 2 keeps paying intrinsic
        // reward. Repeated epochs of (0, 1, 2) make Q[start][0] approach γ² · Q[...][2].
        let p = SelectorParams {
            alpha: 0.2,
            ..plain()
        };
        let mut m = MGrail::new(&p, 3);
        let s = [
            st(&[false, false, false]),
            st(&[true, false, false]),
            st(&[true, true, false]),
        ];
        for _ in 0..500 {
            m.learn(&s[0], 0, (0.0, 0.0), Some(&s[1]), &NOTHING);
            m.learn(&s[1], 1, (0.0, 0.0), Some(&s[2]), &NOTHING);
            m.learn(&s[2], 2, (0.1, 0.0), None, &NOTHING);
        }
        assert!((m.values(&s[2])[2] - 0.1).abs() < 1e-6);
        assert!((m.values(&s[1])[1] - 0.09).abs() < 1e-6);
        assert!((m.values(&s[0])[0] - 0.081).abs() < 1e-6);
        // A bandit sees no reason to practise goal 0.
        let mut c = super::super::bandit::new(&p, 3, true);
        for _ in 0..500 {
            c.learn(&s[0], 0, (0.0, 0.0), Some(&s[1]), &NOTHING);
        }
        assert_eq!(c.values(&s[0])[0], 0.0);
    }
}
