//! Planning for M-GRAIL: a model of what each goal has done, and sweeps of
//! its values through that model (Dyna, Sutton 1990).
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

use super::ValueTable;
use crate::agent::estimate::View;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What practising one goal from one state has done, recently.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Seen {
    /// Recent mean of the intrinsic reward the values learned from.
    reward: f64,
    /// Recent weights of where the trial led: `Some(key)` a next state,
    /// `None` nothing to bootstrap from. The weights sum to 1.
    next: Vec<(Option<u64>, f64)>,
}

/// Every (state, goal) M-GRAIL has tried, with what it did.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WorldModel {
    seen: BTreeMap<(u64, usize), Seen>,
    /// Every state seen, from or to, by key: a sweep reads them in place.
    views: BTreeMap<u64, View>,
}

impl WorldModel {
    /// Record a trial: `goal` from `view` paid `im` and led to `next`
    /// (`None`: nothing to bootstrap from). `rate` is how fast the model
    /// forgets.
    pub fn record(&mut self, view: &View, goal: usize, im: f64, next: Option<&View>, rate: f64) {
        for s in std::iter::once(view).chain(next) {
            self.views.entry(s.key).or_insert_with(|| s.clone());
        }
        let to = next.map(|s| s.key);
        let seen = self.seen.entry((view.key, goal)).or_insert_with(|| Seen {
            reward: im,
            next: Vec::new(),
        });
        seen.reward += rate * (im - seen.reward);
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

    /// One sweep: every (state, goal) seen, in key order, moves its value a
    /// step `alpha` towards the model's prediction.
    pub fn sweep(&self, q: &mut ValueTable, alpha: f64, gamma: f64) {
        for (&(key, goal), seen) in &self.seen {
            let ahead: f64 = seen
                .next
                .iter()
                .map(|&(to, w)| match to {
                    Some(k) => w * q.max(&self.views[&k]),
                    None => 0.0,
                })
                .sum();
            q.nudge(&self.views[&key], goal, alpha, seen.reward + gamma * ahead);
        }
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
    use crate::agent::estimate::Model;

    fn st(on: &[bool]) -> View {
        View::of_spheres(on)
    }

    #[test]
    fn the_model_keeps_recent_means_of_reward_and_outcome() {
        let (s0, s1) = (st(&[false, false]), st(&[true, false]));
        let mut m = WorldModel::default();
        m.record(&s0, 0, 1.0, Some(&s1), 0.5);
        let seen = &m.seen[&(s0.key, 0)];
        assert_eq!(seen.reward, 1.0);
        assert_eq!(seen.next, vec![(Some(s1.key), 1.0)]);
        // A second trial pays 0 and closes the epoch: each mean moves half way.
        m.record(&s0, 0, 0.0, None, 0.5);
        let seen = &m.seen[&(s0.key, 0)];
        assert_eq!(seen.reward, 0.5);
        assert_eq!(seen.next, vec![(Some(s1.key), 0.5), (None, 0.5)]);
        m.record(&s0, 0, 0.0, None, 0.5);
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
        m.record(&s0, 0, 0.0, Some(&s1), 0.5);
        m.record(&s1, 1, 1.0, None, 0.5);
        let mut q = ValueTable::new(Model::Table, 2);
        // Key order: s0 (key 0) before s1 (key 1). First sweep: Q[s0][0]
        // reads Q[s1] before it moved (0), Q[s1][1] = 0.5 · 1.
        m.sweep(&mut q, 0.5, 0.9);
        assert_eq!(q.row(&s0), vec![0.0, 0.0]);
        assert_eq!(q.row(&s1), vec![0.0, 0.5]);
        // Second: Q[s0][0] = 0.5 · 0.9 · 0.5 = 0.225; Q[s1][1] = 0.75.
        m.sweep(&mut q, 0.5, 0.9);
        assert!((q.row(&s0)[0] - 0.225).abs() < 1e-12);
        assert!((q.row(&s1)[1] - 0.75).abs() < 1e-12);
        // Many sweeps: the fixed point, Q[s1][1] = 1, Q[s0][0] = 0.9.
        for _ in 0..200 {
            m.sweep(&mut q, 0.5, 0.9);
        }
        assert!((q.row(&s0)[0] - 0.9).abs() < 1e-9);
        assert!((q.row(&s1)[1] - 1.0).abs() < 1e-9);
    }

    #[test]
    fn an_outcome_seen_half_the_time_is_worth_half_its_value() {
        let (s0, s1) = (st(&[false, false]), st(&[true, false]));
        let mut m = WorldModel::default();
        m.record(&s1, 1, 1.0, None, 0.5);
        m.record(&s0, 0, 0.0, Some(&s1), 0.5);
        m.record(&s0, 0, 0.0, None, 0.5); // weights 0.5 / 0.5
        let mut q = ValueTable::new(Model::Table, 2);
        for _ in 0..200 {
            m.sweep(&mut q, 0.5, 0.9);
        }
        assert!((q.row(&s0)[0] - 0.45).abs() < 1e-9);
    }
}
