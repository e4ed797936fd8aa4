//! M-GRAIL: goal selection as a Markov decision process over world states.
//!
//! Practising a goal changes the world (a sphere lit stays lit for the rest
//! of the epoch), so the value of a goal includes the intrinsic reward of the
//! goals it makes possible: Q[s][g] += α (im + γ max_g' Q[s'][g'] − Q[s][g]),
//! s' the state the next trial of the same epoch starts from. The last trial
//! of an epoch is terminal: nothing bootstraps across the reset.

use super::{SelectorParams, Standstill, ValueLearner, ValueTable};
use crate::agent::estimate::View;

pub struct MGrail {
    alpha: f64,
    gamma: f64,
    standstill: Standstill,
    q: ValueTable,
}

impl MGrail {
    pub fn new(params: &SelectorParams, goals: usize) -> Self {
        MGrail {
            alpha: params.alpha,
            gamma: params.gamma,
            standstill: params.standstill,
            q: ValueTable::new(params.model, goals),
        }
    }
}

impl ValueLearner for MGrail {
    fn contextual(&self) -> bool {
        true
    }
    fn values(&self, view: &View) -> Vec<f64> {
        self.q.row(view)
    }
    fn learn(&mut self, view: &View, goal: usize, im: f64, next: Option<&View>) {
        let next = match self.standstill {
            Standstill::Terminal => next.filter(|s| s.state_key() != view.state_key()),
            Standstill::Bootstrap => next,
        };
        let bootstrap = next.map_or(0.0, |s| self.gamma * self.q.max(s));
        self.q.nudge(view, goal, self.alpha, im + bootstrap);
    }
    fn table(&self) -> Option<&ValueTable> {
        Some(&self.q)
    }
    fn table_mut(&mut self) -> Option<&mut ValueTable> {
        Some(&mut self.q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(on: &[bool]) -> View {
        View::of_spheres(on)
    }

    #[test]
    fn q_update_bootstraps_within_an_epoch_and_not_across_it() {
        let p = SelectorParams {
            alpha: 0.5,
            gamma: 0.9,
            ..Default::default()
        };
        let mut m = MGrail::new(&p, 2);
        // A two-goal chain: goal 1 pays only once sphere 0 is on.
        let s0 = st(&[false, false]);
        let s1 = st(&[true, false]);
        m.learn(&s1, 1, 1.0, None); // terminal: Q[s1][1] = 0.5
        assert_eq!(m.values(&s1), vec![0.0, 0.5]);
        m.learn(&s0, 0, 0.0, Some(&s1)); // 0.5 · (0 + 0.9 · 0.5 − 0) = 0.225
        assert!((m.values(&s0)[0] - 0.225).abs() < 1e-12);
        // The same transition as terminal takes no bootstrap.
        m.learn(&s0, 1, 0.0, None);
        assert_eq!(m.values(&s0)[1], 0.0);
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
                alpha: 0.5,
                gamma: 0.9,
                standstill,
                ..Default::default()
            };
            let mut m = MGrail::new(&p, 2);
            m.learn(&s0, 0, 1.0, None); // Q[s0][0] = 0.5
            // Goal 1 fails in s0 and leaves s0 as it was.
            m.learn(&s0, 1, 0.0, Some(&s0));
            assert!((m.values(&s0)[1] - expect).abs() < 1e-12, "{standstill:?}");
            // A trial that changed the state bootstraps either way.
            m.learn(&s1, 0, 0.0, None);
            m.learn(&s0, 0, 0.0, Some(&s1));
            assert!((m.values(&s0)[0] - 0.25).abs() < 1e-12);
        }
    }

    #[test]
    fn value_flows_back_along_a_chain_on_a_small_goal_mdp() {
        // Three goals in a chain 0 → 1 → 2; only goal 2 keeps paying intrinsic
        // reward. Repeated epochs of (0, 1, 2) make Q[start][0] approach γ² · Q[...][2].
        let p = SelectorParams {
            alpha: 0.2,
            gamma: 0.9,
            ..Default::default()
        };
        let mut m = MGrail::new(&p, 3);
        let s = [
            st(&[false, false, false]),
            st(&[true, false, false]),
            st(&[true, true, false]),
        ];
        for _ in 0..500 {
            m.learn(&s[0], 0, 0.0, Some(&s[1]));
            m.learn(&s[1], 1, 0.0, Some(&s[2]));
            m.learn(&s[2], 2, 0.1, None);
        }
        assert!((m.values(&s[2])[2] - 0.1).abs() < 1e-6);
        assert!((m.values(&s[1])[1] - 0.09).abs() < 1e-6);
        assert!((m.values(&s[0])[0] - 0.081).abs() < 1e-6);
        // A bandit sees no reason to practise goal 0.
        let mut c = super::super::bandit::Bandit::new(&p, 3, true);
        for _ in 0..500 {
            c.learn(&s[0], 0, 0.0, Some(&s[1]));
        }
        assert_eq!(c.values(&s[0])[0], 0.0);
    }
}
