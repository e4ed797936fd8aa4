//! Competence and the intrinsic motivation it gives.
//!
//! The competence of goal g under key k is an exponential moving average of
//! trial outcomes: C[k][g] ← C[k][g] + β (outcome − C[k][g]). The intrinsic
//! reward of a trial is the improvement it made, im = C_after − C_before =
//! β (outcome − C_before): large while a goal is being learned, fading once
//! it is mastered, zero where it keeps failing from zero. GRAIL uses a single
//! key; C-GRAIL and M-GRAIL key competence by the state at trial start.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `[competence]` in a scenario file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CompetenceParams {
    /// Rate of the competence moving average.
    pub beta: f64,
    /// Use |im| instead of the signed improvement.
    pub absolute: bool,
}

impl Default for CompetenceParams {
    fn default() -> Self {
        CompetenceParams {
            beta: 0.1,
            absolute: false,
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

/// C[key][goal], zero until first measured.
#[derive(Debug, Clone)]
pub struct Competence {
    params: CompetenceParams,
    goals: usize,
    table: BTreeMap<u64, Vec<f64>>,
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
        self.table.get(&key).map_or(0.0, |row| row[goal])
    }

    /// Fold one outcome in and return the intrinsic reward it earned.
    pub fn update(&mut self, key: u64, goal: usize, success: bool) -> Progress {
        let row = self
            .table
            .entry(key)
            .or_insert_with(|| vec![0.0; self.goals]);
        let before = row[goal];
        let outcome = if success { 1.0 } else { 0.0 };
        let after = before + self.params.beta * (outcome - before);
        row[goal] = after;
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
            },
            1,
        );
        c.update(0, 0, true);
        let p = c.update(0, 0, false);
        assert_eq!(p.im, 0.25);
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
