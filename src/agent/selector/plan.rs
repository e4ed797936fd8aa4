//! Planning: a model of what each goal has done, and sweeps of the
//! selector's values through that model (Dyna, Sutton 1990). M-GRAIL sweeps
//! with its γ; GRAIL and C-GRAIL with γ 0, so they read the model's "what
//! would this pay now" and nothing ahead ([`bandit`](super::bandit)).
//!
//! M-GRAIL's Q-learning moves one value per trial, so the value of a goal
//! just found at the end of a chain reaches the states that lead to it only
//! as fast as the selector happens to walk the chain again, one link per
//! walk. An agent that remembers where its own choices led can do better
//! without any knowledge of the world's rules: for every (state, goal) it
//! has tried it keeps a recent mean of the intrinsic reward the trial paid
//! and a recent distribution of where it led (the next trial's state, or
//! the end: the epoch closed, or, under the terminal standstill, the state
//! stood still), and after each trial it moves every value it has seen
//! towards what that model predicts:
//!
//! Q[s][g] += α (r̂[s][g] + γ Σ_s′ p̂(s′ | s, g) max_g′ Q[s′][g′] − Q[s][g]).
//!
//! Both r̂ and p̂ are exponential moving averages at the values' own rate α,
//! so the model forgets as fast as a value does: intrinsic reward fades as a
//! goal is mastered and a sphere lights more often as its expert improves.
//! The model only ever holds what the selector itself has seen.
//!
//! A sweep takes r̂ from the selector's own measures where they can say
//! what a trial would pay today ([`RewardNow`]): from a pair where the goal
//! lights, the expected gain of the goal's pooled skill (one number per
//! goal, as true of a state visited long ago as of the last); elsewhere the
//! pair's recent mean without the novelty bonus, plus the bonus its next
//! trial would earn. And every state the model has seen is offered every
//! goal: a pair never tried is worth, with nothing to bootstrap from, what
//! the selector's measures say its first trial would pay (for a goal never
//! lit, its novelty bonus), instead of 0.

use super::ValueTable;
use crate::agent::estimate::View;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The selector's reading of what a trial would pay now.
pub trait RewardNow {
    /// What practising `goal` from `view` would pay now; `recent` is the
    /// pair's recent mean reward without the novelty bonus (`None`: the
    /// pair was never tried).
    fn reward_now(&self, view: &View, goal: usize, recent: Option<f64>) -> f64;
}

/// A reading that knows nothing beyond the model: a pair's recent mean,
/// 0 for a pair never tried (unit tests of the learners).
#[cfg(test)]
pub struct Nothing;

#[cfg(test)]
pub const NOTHING: Nothing = Nothing;

#[cfg(test)]
impl RewardNow for Nothing {
    fn reward_now(&self, _: &View, _: usize, recent: Option<f64>) -> f64 {
        recent.unwrap_or(0.0)
    }
}

/// What practising one goal from one state has done, recently.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Seen {
    /// Recent mean of the intrinsic reward the values learned from,
    /// without the novelty bonus.
    plain: f64,
    /// Recent weights of where the trial led: `Some(key)` a next state,
    /// `None` nothing to bootstrap from. The weights sum to 1.
    next: Vec<(Option<u64>, f64)>,
}

/// Every (state, goal) the selector has tried, with what it did.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WorldModel {
    seen: BTreeMap<(u64, usize), Seen>,
    /// Every state seen, from or to, by key: a sweep reads them in place.
    views: BTreeMap<u64, View>,
}

impl WorldModel {
    /// Record a trial: `goal` from `view` paid `im`, of which `bonus` was
    /// the novelty bonus, and led to `next` (`None`: nothing to bootstrap
    /// from). `rate` is how fast the model forgets.
    pub fn record(
        &mut self,
        view: &View,
        goal: usize,
        (im, bonus): (f64, f64),
        next: Option<&View>,
        rate: f64,
    ) {
        for s in std::iter::once(view).chain(next) {
            self.views.entry(s.key).or_insert_with(|| s.clone());
        }
        let to = next.map(|s| s.key);
        let plain = im - bonus;
        let seen = self.seen.entry((view.key, goal)).or_insert_with(|| Seen {
            plain,
            next: Vec::new(),
        });
        seen.plain += rate * (plain - seen.plain);
        for (_, w) in &mut seen.next {
            *w *= 1.0 - rate;
        }
        let first = seen.next.is_empty();
        match seen.next.iter_mut().find(|(k, _)| *k == to) {
            Some((_, w)) => *w += rate,
            // The first outcome holds all the weight.
            None => seen.next.push((to, if first { 1.0 } else { rate })),
        }
    }

    /// `sweeps` sweeps: every (state, goal) seen, in key order, moves its
    /// value a step `alpha` towards the model's prediction, its reward what
    /// `now` reads. Every state seen is also offered each of the `goals` it
    /// was never tried with, valued at what `now` says its first trial
    /// would pay, with nothing to bootstrap from (a pair read as 0 and
    /// valued 0 is left alone).
    pub fn sweep(
        &self,
        q: &mut ValueTable,
        (alpha, gamma): (f64, f64),
        sweeps: usize,
        goals: usize,
        now: &dyn RewardNow,
    ) {
        // What each pair would pay, read once: nothing the selector's
        // measures see moves during the sweeps.
        let pairs: Vec<(&View, usize, Option<&Seen>, f64)> = self
            .views
            .iter()
            .flat_map(|(&key, view)| (0..goals).map(move |goal| (key, view, goal)))
            .map(|(key, view, goal)| {
                let seen = self.seen.get(&(key, goal));
                let reward = now.reward_now(view, goal, seen.map(|s| s.plain));
                (view, goal, seen, reward)
            })
            .collect();
        for _ in 0..sweeps {
            for &(view, goal, seen, reward) in &pairs {
                match seen {
                    Some(seen) => {
                        let target = reward + gamma * self.ahead(q, seen);
                        q.nudge(view, goal, alpha, target);
                    }
                    None if reward != 0.0 || q.get(view, goal) != 0.0 => {
                        q.nudge(view, goal, alpha, reward);
                    }
                    None => {}
                }
            }
        }
    }

    /// Σ p̂(s′) max Q[s′] over where a pair's trials led.
    fn ahead(&self, q: &ValueTable, seen: &Seen) -> f64 {
        seen.next
            .iter()
            .map(|&(to, w)| match to {
                Some(k) => w * q.max(&self.views[&k]),
                None => 0.0,
            })
            .sum()
    }

    /// The (state, goal) pairs seen so far.
    pub fn len(&self) -> usize {
        self.seen.len()
    }

    pub fn is_empty(&self) -> bool {
        self.seen.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(on: &[bool]) -> View {
        View::of_spheres(on)
    }

    #[test]
    fn the_model_keeps_recent_means_of_reward_and_outcome() {
        let (s0, s1) = (st(&[false, false]), st(&[true, false]));
        let mut m = WorldModel::default();
        m.record(&s0, 0, (1.0, 0.0), Some(&s1), 0.5);
        let seen = &m.seen[&(s0.key, 0)];
        assert_eq!(seen.plain, 1.0);
        assert_eq!(seen.next, vec![(Some(s1.key), 1.0)]);
        // A second trial pays 0 and closes the epoch: each mean moves half way.
        m.record(&s0, 0, (0.0, 0.0), None, 0.5);
        let seen = &m.seen[&(s0.key, 0)];
        assert_eq!(seen.plain, 0.5);
        assert_eq!(seen.next, vec![(Some(s1.key), 0.5), (None, 0.5)]);
        m.record(&s0, 0, (0.0, 0.0), None, 0.5);
        assert_eq!(
            m.seen[&(s0.key, 0)].next,
            vec![(Some(s1.key), 0.25), (None, 0.75)]
        );
        assert_eq!(m.len(), 1);
    }

    #[test]
    fn a_sweep_carries_the_end_of_a_chain_back_to_its_start() {
        // Goal 0 lights sphere 0; goal 1 pays 1 only from there.
        let (s0, s1) = (st(&[false, false]), st(&[true, false]));
        let mut m = WorldModel::default();
        m.record(&s0, 0, (0.0, 0.0), Some(&s1), 0.5);
        m.record(&s1, 1, (1.0, 0.0), None, 0.5);
        let mut q = ValueTable::new(2);
        // Key order: s0 (key 0) before s1 (key 1). First sweep: Q[s0][0]
        // reads Q[s1] before it moved (0), Q[s1][1] = 0.5 · 1.
        m.sweep(&mut q, (0.5, 0.9), 1, 2, &NOTHING);
        assert_eq!(q.row(&s0), vec![0.0, 0.0]);
        assert_eq!(q.row(&s1), vec![0.0, 0.5]);
        // Second: Q[s0][0] = 0.5 · 0.9 · 0.5 = 0.225; Q[s1][1] = 0.75.
        m.sweep(&mut q, (0.5, 0.9), 1, 2, &NOTHING);
        assert!((q.row(&s0)[0] - 0.225).abs() < 1e-12);
        assert!((q.row(&s1)[1] - 0.75).abs() < 1e-12);
        // Many sweeps: the fixed point, Q[s1][1] = 1, Q[s0][0] = 0.9.
        for _ in 0..200 {
            m.sweep(&mut q, (0.5, 0.9), 1, 2, &NOTHING);
        }
        assert!((q.row(&s0)[0] - 0.9).abs() < 1e-9);
        assert!((q.row(&s1)[1] - 1.0).abs() < 1e-9);
    }

    /// Reads back a pair's recent plain reward, and offers goal `g` at
    /// `untried[g]` where it was never tried.
    struct Stub {
        untried: Vec<f64>,
    }

    impl RewardNow for Stub {
        fn reward_now(&self, _: &View, goal: usize, recent: Option<f64>) -> f64 {
            recent.unwrap_or(self.untried[goal])
        }
    }

    #[test]
    fn a_sweep_now_offers_untried_goals_and_reads_rewards_without_the_bonus() {
        let (s0, s1) = (st(&[false, false]), st(&[true, false]));
        let mut m = WorldModel::default();
        // Goal 0 leads from s0 to s1 and pays 0.3, 0.2 of it a bonus.
        m.record(&s0, 0, (0.3, 0.2), Some(&s1), 0.5);
        let now = Stub {
            untried: vec![0.0, 1.0],
        };
        let mut q = ValueTable::new(2);
        // Key order, s0 then s1. Q[s0][0] towards 0.1 (the reward without
        // its bonus) + 0.9 · 0 = 0.05; Q[s0][1] towards 1 = 0.5; Q[s1][0]
        // is offered 0 and left alone; Q[s1][1] = 0.5.
        m.sweep(&mut q, (0.5, 0.9), 1, 2, &now);
        let row = q.row(&s0);
        assert!((row[0] - 0.05).abs() < 1e-12 && row[1] == 0.5, "{row:?}");
        assert_eq!(q.row(&s1), vec![0.0, 0.5]);
        // Again: Q[s0][0] towards 0.1 + 0.9 · 0.5 = 0.55: 0.3.
        m.sweep(&mut q, (0.5, 0.9), 1, 2, &now);
        assert!((q.row(&s0)[0] - 0.3).abs() < 1e-12);
    }

    #[test]
    fn an_outcome_seen_half_the_time_is_worth_half_its_value() {
        let (s0, s1) = (st(&[false, false]), st(&[true, false]));
        let mut m = WorldModel::default();
        m.record(&s1, 1, (1.0, 0.0), None, 0.5);
        m.record(&s0, 0, (0.0, 0.0), Some(&s1), 0.5);
        m.record(&s0, 0, (0.0, 0.0), None, 0.5); // weights 0.5 / 0.5
        let mut q = ValueTable::new(2);
        for _ in 0..200 {
            m.sweep(&mut q, (0.5, 0.9), 1, 2, &NOTHING);
        }
        assert!((q.row(&s0)[0] - 0.45).abs() < 1e-9);
    }
}
