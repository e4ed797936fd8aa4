//! The novelty bonus: a count bonus κ / √n on the reward values learn from,
//! for goals that have never lit.
//!
//! n counts the earlier trials of the goal made with some bit of the state
//! as it is now: the fewest over the state's bits (each context feature
//! and sphere, on or off, and the constant). A goal not yet achieved is
//! worth trying where some feature has rarely been seen with it, such as a
//! with f lit, however the other spheres happen to be; a selector that
//! looks ahead walks to those states. The bonus ends with the goal's first
//! success, leaving achieved goals to the intrinsic reward alone. A blind
//! selector (GRAIL) sees only the constant bit and counts the goal's trials.

use crate::agent::competence::Competence;
use crate::agent::estimate::View;
use std::collections::BTreeMap;

/// κ / √(n + 1): the bonus of a trial after `n` counted ones.
fn bonus(kappa: f64, n: u32) -> f64 {
    kappa / f64::from(n + 1).sqrt()
}

/// Trials per (goal, feature, value), counted while the goal has never lit
/// (feature 0 is the constant, always on).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Novelty {
    tried_with: BTreeMap<(usize, usize, bool), u32>,
}

impl Novelty {
    /// The earlier trials the bonus counts for `goal` from `view`, or `None`
    /// once the goal has lit (no bonus).
    pub fn counted(&self, competence: &Competence, view: &View, goal: usize) -> Option<u32> {
        (!competence.ever_lit(goal)).then(|| {
            view.features
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    self.tried_with
                        .get(&(goal, i, x > 0.5))
                        .copied()
                        .unwrap_or(0)
                })
                .min()
                .unwrap_or(0)
        })
    }

    /// The bonus the next trial of `goal` from `view` would earn if it
    /// failed (a first success ends the bonus, so near it this is an upper
    /// bound): κ / √(n + 1).
    pub fn next_bonus(&self, kappa: f64, competence: &Competence, view: &View, goal: usize) -> f64 {
        if kappa == 0.0 {
            return 0.0;
        }
        self.counted(competence, view, goal)
            .map_or(0.0, |n| bonus(kappa, n))
    }

    /// The bonus this trial of `goal` from `view` earns, κ / √n with the
    /// trial counted in n, and the trial counted; 0 once the goal has lit
    /// (`competence` has already seen the trial's outcome).
    pub fn trial_bonus(
        &mut self,
        kappa: f64,
        competence: &Competence,
        view: &View,
        goal: usize,
    ) -> f64 {
        if kappa == 0.0 {
            return 0.0;
        }
        let Some(n) = self.counted(competence, view, goal) else {
            return 0.0;
        };
        for (i, &x) in view.features.iter().enumerate() {
            *self.tried_with.entry((goal, i, x > 0.5)).or_insert(0) += 1;
        }
        bonus(kappa, n)
    }

    /// The counts, for checkpoints.
    pub fn counts(&self) -> Vec<((usize, usize, bool), u32)> {
        self.tried_with.iter().map(|(k, n)| (*k, *n)).collect()
    }

    pub fn from_counts(counts: Vec<((usize, usize, bool), u32)>) -> Self {
        Novelty {
            tried_with: counts.into_iter().collect(),
        }
    }
}
