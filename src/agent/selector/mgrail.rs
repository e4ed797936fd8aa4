//! M-GRAIL: goal selection as a Markov decision process over world states.
//!
//! Practising a goal changes the world (a sphere lit stays lit for the rest
//! of the epoch), so the value of a goal includes the intrinsic reward of the
//! goals it makes possible: Q[s][g] += α (im + γ max_g' Q[s'][g'] − Q[s][g]),
//! s' the state the next trial of the same epoch starts from. The last trial
//! of an epoch is terminal: nothing bootstraps across the reset.
//!
//! With `horizon = "epoch"` the values are a finite-horizon MDP's: one
//! Q_h per number of trials h left in the epoch, Q_1[s][g] += α (im −
//! Q_1[s][g]) and Q_h[s][g] += α (im + γ max Q_(h−1)[s′] − Q_h[s][g]),
//! every horizon learned from every trial (fixed-horizon TD: De Asis et
//! al., 2020), and the choice reads the horizon the epoch has left.

use super::plan::{PlanReward, RewardNow, WorldModel};
use super::{Horizon, SelectorParams, Standstill, ValueLearner, ValueTable};
use crate::agent::estimate::View;

pub struct MGrail {
    alpha: f64,
    gamma: f64,
    standstill: Standstill,
    /// Under `horizon = "epoch"`, the trials per epoch (the longest
    /// horizon); `None`: one discounted Q.
    horizon: Option<usize>,
    q: ValueTable,
    /// Sweeps of the values through `model` after each trial
    /// (`selector.planning`; 0: none, the paper, and no model kept).
    planning: usize,
    model: Option<WorldModel>,
    /// Where the sweeps take rewards from (`selector.plan_reward`).
    plan_reward: PlanReward,
    goals: usize,
}

/// How M-GRAIL's epoch horizon keys Q_h, h the trials left (this one
/// included) of an epoch of `n`: under clock phase h − 1.
pub fn horizon_view(view: &View, left: usize, n: usize) -> View {
    view.clocked(left - 1, n)
}

impl MGrail {
    pub fn new(params: &SelectorParams, goals: usize) -> Self {
        MGrail {
            alpha: params.alpha,
            gamma: params.gamma,
            standstill: params.standstill,
            horizon: (params.horizon == Horizon::Epoch).then_some(1),
            q: ValueTable::new(params.model, goals),
            planning: params.planning,
            model: (params.planning > 0).then(WorldModel::default),
            plan_reward: params.plan_reward,
            goals,
        }
    }

    /// Learn from one trial (`bonus` the novelty part of `im`), then plan.
    fn update(
        &mut self,
        view: &View,
        goal: usize,
        (im, bonus): (f64, f64),
        next: Option<&View>,
        now: Option<&dyn RewardNow>,
    ) {
        let next = match self.standstill {
            Standstill::Terminal => next.filter(|s| s.state_key() != view.state_key()),
            Standstill::Bootstrap => next,
        };
        let Some(n) = self.horizon else {
            let bootstrap = next.map_or(0.0, |s| self.gamma * self.q.max(s));
            self.q.nudge(view, goal, self.alpha, im + bootstrap);
            if let Some(model) = &mut self.model {
                model.record(view, goal, (im, bonus), next, self.alpha);
                let now = now.filter(|_| self.plan_reward == PlanReward::Now);
                let rates = (self.alpha, self.gamma);
                model.sweep(&mut self.q, rates, self.planning, self.goals, now);
            }
            return;
        };
        // Every target is read before any value moves, so a trial that
        // bootstraps from its own state sees the values as they were.
        let targets: Vec<f64> = (1..=n)
            .map(|h| match next {
                Some(s) if h > 1 => im + self.gamma * self.q.max(&horizon_view(s, h - 1, n)),
                _ => im,
            })
            .collect();
        for (h, target) in (1..=n).zip(targets) {
            self.q
                .nudge(&horizon_view(view, h, n), goal, self.alpha, target);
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
        self.update(view, goal, (im, 0.0), next, None);
    }
    fn learn_with(
        &mut self,
        view: &View,
        goal: usize,
        im: (f64, f64),
        next: Option<&View>,
        now: &dyn RewardNow,
    ) {
        self.update(view, goal, im, next, Some(now));
    }
    fn epochs_of(&mut self, trials: usize) {
        if self.horizon.is_some() {
            self.horizon = Some(trials.max(1));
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
        m.learn(&s1, 1, 1.0, None); // terminal: Q[s1][1] = 0.5
        assert_eq!(m.values(&s1), vec![0.0, 0.5]);
        m.learn(&s0, 0, 0.0, Some(&s1)); // 0.5 · (0 + 0.9 · 0.5 − 0) = 0.225
        assert!((m.values(&s0)[0] - 0.225).abs() < 1e-12);
        // The same transition as terminal takes no bootstrap.
        m.learn(&s0, 1, 0.0, None);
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
        m.learn(&s1, 1, 1.0, None);
        assert_eq!(m.values(&s1), vec![0.0, 0.75]);
        // Goal 0 leads from s0 to s1: 0.5 · (0 + 0.9 · 0.75) = 0.3375, then
        // the sweep (s0 first, then s1): 0.3375 + 0.5 · (0.675 − 0.3375) =
        // 0.50625, and Q[s1][1] = 0.75 + 0.5 · (1 − 0.75) = 0.875. Without
        // planning Q[s0][0] would be 0.225 (the test above).
        m.learn(&s0, 0, 0.0, Some(&s1));
        assert!((m.values(&s0)[0] - 0.50625).abs() < 1e-12);
        assert!((m.values(&s1)[1] - 0.875).abs() < 1e-12);
        assert_eq!(m.plan().map(|w| w.len()), Some(2));
        // Without planning no model is kept (nor saved).
        assert!(MGrail::new(&plain(), 2).plan().is_none());
    }

    #[test]
    fn under_fallback_values_planning_moves_the_table_and_trials_the_weights() {
        let p = SelectorParams {
            planning: 1,
            model: crate::agent::estimate::Model::Fallback,
            ..plain()
        };
        let mut m = MGrail::new(&p, 2);
        let s1 = st(&[true, false]); // x = (1, 1, 0)
        // The trial: Q[s1][1] from the weights' 0 to 0.5, and the weights
        // the same step, w_1 = 0.5 · (1, 1, 0) / 2. The sweep (as without
        // fallback, above) takes the entry to 0.75 and leaves the weights.
        m.learn(&s1, 1, 1.0, None);
        assert_eq!(m.values(&s1), vec![0.0, 0.75]);
        // States never seen read the weights: 0.25 + 0.25, and 0.25.
        let unseen = m.values(&st(&[true, true]));
        assert!((unseen[1] - 0.5).abs() < 1e-12, "{unseen:?}");
        let unseen = m.values(&st(&[false, true]));
        assert!((unseen[1] - 0.25).abs() < 1e-12, "{unseen:?}");
        // Under linear values the sweep moves the weights too: s1 reads
        // 0.75 there as well, and so does every state sharing its bits.
        let mut l = MGrail::new(
            &SelectorParams {
                model: crate::agent::estimate::Model::Linear,
                ..p
            },
            2,
        );
        l.learn(&s1, 1, 1.0, None);
        assert!((l.values(&st(&[true, true]))[1] - 0.75).abs() < 1e-12);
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
    fn the_epoch_horizon_learns_every_horizon_from_every_trial() {
        let p = SelectorParams {
            horizon: Horizon::Epoch,
            ..plain()
        };
        let mut m = MGrail::new(&p, 2);
        m.epochs_of(3);
        let s0 = st(&[false, false]);
        let s1 = st(&[true, false]);
        let q = |m: &MGrail, s: &View, h: usize| m.values(&s.clocked(h - 1, 3));
        // Goal 1 pays only once sphere 0 is on; a trial that closes the
        // epoch takes no bootstrap at any horizon.
        m.learn(&s1, 1, 1.0, None);
        for h in 1..=3 {
            assert_eq!(q(&m, &s1, h), vec![0.0, 0.5], "h {h}");
        }
        // Lighting sphere 0 pays nothing itself: worth nothing with one
        // trial left, 0.5 · (0 + 0.9 · 0.5) = 0.225 with two or three.
        m.learn(&s0, 0, 0.0, Some(&s1));
        assert_eq!(q(&m, &s0, 1), vec![0.0, 0.0]);
        assert!((q(&m, &s0, 2)[0] - 0.225).abs() < 1e-12);
        assert!((q(&m, &s0, 3)[0] - 0.225).abs() < 1e-12);
        // A second look at s1 with the epoch going on: h 1 has no
        // bootstrap (0.5 + 0.5 · (1 − 0.5) = 0.75); h 2 bootstraps from
        // h 1 of s0 (0.5 + 0.5 · (1 + 0.9 · 0 − 0.5) = 0.75); h 3 from h 2
        // of s0, 0.5 + 0.5 · (1 + 0.9 · 0.225 − 0.5).
        m.learn(&s1, 1, 1.0, Some(&s0));
        assert!((q(&m, &s1, 1)[1] - 0.75).abs() < 1e-12);
        assert!((q(&m, &s1, 2)[1] - 0.75).abs() < 1e-12);
        assert!((q(&m, &s1, 3)[1] - (0.75 + 0.5 * 0.9 * 0.225)).abs() < 1e-12);
        // The terminal standstill: a trial that left its state as it was
        // takes no bootstrap at any horizon.
        m.learn(&s0, 1, 0.0, Some(&s0));
        for h in 1..=3 {
            assert_eq!(q(&m, &s0, h)[1], 0.0, "h {h}");
        }
    }

    #[test]
    fn every_horizon_bootstraps_from_the_values_before_the_trial() {
        // Under the plain standstill a trial that leaves its state as it
        // was bootstraps from its own state: Q_2 must read Q_1 as it was
        // before this trial moved it.
        let p = SelectorParams {
            horizon: Horizon::Epoch,
            standstill: Standstill::Bootstrap,
            ..plain()
        };
        let mut m = MGrail::new(&p, 1);
        m.epochs_of(2);
        let s = st(&[false]);
        m.learn(&s, 0, 1.0, None); // Q_1 = Q_2 = 0.5
        m.learn(&s, 0, 1.0, Some(&s));
        // Q_1: 0.5 + 0.5 · (1 − 0.5) = 0.75; Q_2 from the old Q_1 (0.5):
        // 0.5 + 0.5 · (1 + 0.9 · 0.5 − 0.5) = 0.975 (0.99 had it read 0.75).
        assert!((m.values(&s.clocked(0, 2))[0] - 0.75).abs() < 1e-12);
        assert!((m.values(&s.clocked(1, 2))[0] - 0.975).abs() < 1e-12);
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
