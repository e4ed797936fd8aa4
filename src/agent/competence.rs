//! Competence and the intrinsic motivation it gives.
//!
//! The competence of goal g under key k is an exponential moving average of
//! trial outcomes: C[k][g] ← C[k][g] + β (outcome − C[k][g]). The intrinsic
//! reward of a trial is the improvement it made, im = C_after − C_before =
//! β (outcome − C_before): large while a goal is being learned, fading once
//! it is mastered, zero where it keeps failing from zero. GRAIL uses a single
//! key; C-GRAIL and M-GRAIL key competence by the state at trial start.
//!
//! Where a (state, goal) pair is met for the first time its competence must
//! start somewhere (`[competence] prior`):
//! - `zero` (the paper's plain version): at 0. A goal already mastered in
//!   other states then pays a burst of intrinsic reward, β (1 − 0) for its
//!   first success, in every new combination of the other spheres, and a
//!   goal that is impossible in the new state looks exactly like one not yet
//!   tried (both earn 0).
//! - `best`: at the goal's best competence in the states already seen. The
//!   expert's skill does not depend on which other spheres are lit, so a
//!   mastered goal earns nothing new in a new state, and failing where the
//!   goal is impossible shows as a negative improvement.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `[competence]` in a scenario file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CompetenceParams {
    /// Rate of the competence moving average.
    pub beta: f64,
    /// Use |im| instead of the signed improvement (the default; `false` is
    /// the paper's plain version). Signed, a goal impossible in a state
    /// (im exactly 0) beats a mastered goal whose noisy im drifts below 0.
    pub absolute: bool,
    /// Where the competence of a (state, goal) met for the first time starts.
    pub prior: Prior,
}

/// The starting competence of a (state, goal) pair met for the first time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Prior {
    /// 0, as in the paper.
    Zero,
    /// The goal's highest competence in any state already seen (0 if none).
    Best,
}

impl Default for CompetenceParams {
    fn default() -> Self {
        CompetenceParams {
            beta: 0.3,
            absolute: true,
            prior: Prior::Best,
        }
    }
}

/// What one trial did to competence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    pub before: f64,
    pub after: f64,
    /// The intrinsic reward of the trial.
    pub im: f64,
}

/// C[key][goal]; an entry not yet measured reads as its prior.
#[derive(Debug, Clone)]
pub struct Competence {
    params: CompetenceParams,
    goals: usize,
    table: BTreeMap<u64, Vec<Option<f64>>>,
}

impl Competence {
    pub fn new(params: &CompetenceParams, goals: usize) -> Self {
        Competence {
            params: params.clone(),
            goals,
            table: BTreeMap::new(),
        }
    }

    pub fn get(&self, key: u64, goal: usize) -> f64 {
        self.table
            .get(&key)
            .and_then(|row| row[goal])
            .unwrap_or_else(|| self.prior(goal))
    }

    /// The competence a (state, goal) pair not yet measured starts from.
    pub fn prior(&self, goal: usize) -> f64 {
        match self.params.prior {
            Prior::Zero => 0.0,
            Prior::Best => self
                .table
                .values()
                .filter_map(|row| row[goal])
                .fold(0.0, f64::max),
        }
    }

    /// Fold one outcome in and return the intrinsic reward it earned.
    pub fn update(&mut self, key: u64, goal: usize, success: bool) -> Progress {
        let before = self.get(key, goal);
        let outcome = if success { 1.0 } else { 0.0 };
        let after = before + self.params.beta * (outcome - before);
        self.table
            .entry(key)
            .or_insert_with(|| vec![None; self.goals])[goal] = Some(after);
        let gain = after - before;
        Progress {
            before,
            after,
            im: if self.params.absolute {
                gain.abs()
            } else {
                gain
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ema_and_improvement_arithmetic() {
        let mut c = Competence::new(
            &CompetenceParams {
                beta: 0.25,
                absolute: false,
                prior: Prior::Zero,
            },
            2,
        );
        let p = c.update(5, 1, true);
        assert_eq!((p.before, p.after, p.im), (0.0, 0.25, 0.25));
        let p = c.update(5, 1, true);
        assert_eq!((p.before, p.after, p.im), (0.25, 0.4375, 0.1875));
        let p = c.update(5, 1, false);
        assert!((p.after - 0.328125).abs() < 1e-15);
        assert!((p.im + 0.109375).abs() < 1e-15);
        // Other keys and goals untouched.
        assert_eq!(c.get(5, 0), 0.0);
        assert_eq!(c.get(6, 1), 0.0);
        // Failing from zero earns nothing.
        assert_eq!(c.update(9, 0, false).im, 0.0);
    }

    #[test]
    fn absolute_variant() {
        let mut c = Competence::new(
            &CompetenceParams {
                beta: 0.5,
                absolute: true,
                prior: Prior::Zero,
            },
            1,
        );
        c.update(0, 0, true);
        let p = c.update(0, 0, false);
        assert_eq!(p.im, 0.25);
    }

    #[test]
    fn best_prior_starts_a_new_state_from_the_goals_best_competence() {
        let mut c = Competence::new(
            &CompetenceParams {
                beta: 0.5,
                absolute: false,
                prior: Prior::Best,
            },
            2,
        );
        assert_eq!(c.prior(0), 0.0);
        c.update(1, 0, true); // C[1][0] = 0.5
        c.update(1, 0, true); // 0.75
        c.update(2, 0, true); // a new state starts at 0.75: 0.875
        assert_eq!(c.get(2, 0), 0.875);
        assert_eq!(c.prior(0), 0.875);
        // Goal 1 has no history: it starts at 0 everywhere.
        assert_eq!(c.get(2, 1), 0.0);
        // A failure where the goal is impossible is a loss: 0.5 · (0 − 0.875).
        let p = c.update(3, 0, false);
        assert_eq!((p.before, p.after, p.im), (0.875, 0.4375, -0.4375));
        // The mastered goal's first success in yet another state pays little:
        // 0.5 · (1 − 0.875), not the 0.5 a zero prior would pay.
        assert_eq!(c.update(4, 0, true).im, 0.0625);
    }

    #[test]
    fn mastered_goal_motivation_fades() {
        let mut c = Competence::new(&CompetenceParams::default(), 1);
        let first = c.update(0, 0, true).im;
        let mut last = first;
        for _ in 0..100 {
            last = c.update(0, 0, true).im;
        }
        assert!(last < first * 1e-3);
    }
}
