//! `[selector]` in a scenario file: every selector's hyperparameters, their
//! defaults and their checks, and the names of the selectors.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// `[selector]` in a scenario file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SelectorParams {
    /// Learning rate of values.
    pub alpha: f64,
    /// Softmax temperature, read as `temperature` says.
    pub tau: f64,
    /// Probability of a uniform choice instead of the softmax.
    pub epsilon: f64,
    /// M-GRAIL: discount from one trial to the next within an epoch.
    pub gamma: f64,
    /// How `tau` is read: as a fixed temperature, or relative to the typical
    /// size of intrinsic rewards so far.
    pub temperature: Temperature,
    /// M-GRAIL: what a trial that left the world as it was (the goal failed
    /// and nothing lit) bootstraps from.
    pub standstill: Standstill,
    /// κ of the count bonus κ / √n added to the intrinsic reward the values
    /// learn from, while a goal has never lit (see [`novelty`](super::novelty)).
    /// 0 (the paper): a goal not yet tried and an impossible one both start
    /// at 0, so the end of a chain stays unvalued until its first success.
    pub novelty: f64,
    /// GRAIL, C-GRAIL and M-GRAIL: sweeps of the values through a model of
    /// what each (state, goal) tried paid and where it led, after every
    /// trial (Dyna; see [`plan`](super::plan)); the bandits sweep with
    /// nothing ahead (γ 0). 0 (the paper): values move only along the
    /// trials actually made.
    pub planning: usize,
}

/// The most sweeps [`SelectorParams::planning`] takes per trial.
pub const MAX_PLANNING: usize = 100;

/// M-GRAIL's bootstrap after a trial that changed nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Standstill {
    /// γ · max Q[s′] with s′ = s, as in plain Q-learning (the paper): a
    /// futile trial is worth γ times the best goal of the state it wasted,
    /// and a goal that leaves the state as it was (one already lit, or one
    /// that fails) is worth up to im / (1 − γ) through its own state.
    Bootstrap,
    /// No bootstrap: a trial that changed nothing is valued by its own
    /// intrinsic reward only, as if it had closed the epoch. Epochs are a
    /// few trials long, so a trial spent without progress is a trial lost.
    Terminal,
}

/// How the softmax temperature is set (see [`temperature`](super::temperature)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Temperature {
    /// τ itself, as in the paper: the same τ is greedy while intrinsic
    /// rewards are large and uniform once they are small.
    Fixed,
    /// τ · S, S an exponential moving average (rate α) of |im| over every
    /// trial so far: the choice keeps the same sharpness as intrinsic
    /// rewards shrink by orders of magnitude.
    Relative,
}

impl Default for SelectorParams {
    fn default() -> Self {
        SelectorParams {
            alpha: 0.3,
            tau: 0.5,
            epsilon: 0.1,
            gamma: 0.9,
            temperature: Temperature::Relative,
            standstill: Standstill::Terminal,
            novelty: 0.1,
            planning: 10,
        }
    }
}

impl SelectorParams {
    /// The first parameter out of its range, by key, with why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err((
                "selector.alpha",
                format!("{} must be in (0, 1]", self.alpha),
            ));
        }
        if !(self.tau > 0.0 && self.tau.is_finite()) {
            return Err((
                "selector.tau",
                format!("{} must be a positive number", self.tau),
            ));
        }
        if !(0.0..=1.0).contains(&self.epsilon) {
            return Err((
                "selector.epsilon",
                format!("{} must be in [0, 1]", self.epsilon),
            ));
        }
        if !(self.novelty >= 0.0 && self.novelty.is_finite()) {
            return Err((
                "selector.novelty",
                format!("{} must be zero or positive", self.novelty),
            ));
        }
        if !(0.0..1.0).contains(&self.gamma) {
            return Err((
                "selector.gamma",
                format!("{} must be in [0, 1)", self.gamma),
            ));
        }
        if self.planning > MAX_PLANNING {
            return Err((
                "selector.planning",
                format!("{} sweeps per trial: at most {MAX_PLANNING}", self.planning),
            ));
        }
        Ok(())
    }
}

/// The selectors grail knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SelectorKind {
    #[serde(rename = "random")]
    Random,
    #[serde(rename = "grail")]
    Grail,
    #[serde(rename = "c-grail")]
    CGrail,
    #[serde(rename = "m-grail")]
    MGrail,
}

impl SelectorKind {
    pub const ALL: [SelectorKind; 4] = [
        SelectorKind::Random,
        SelectorKind::Grail,
        SelectorKind::CGrail,
        SelectorKind::MGrail,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SelectorKind::Random => "random",
            SelectorKind::Grail => "grail",
            SelectorKind::CGrail => "c-grail",
            SelectorKind::MGrail => "m-grail",
        }
    }
}

impl fmt::Display for SelectorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SelectorKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SelectorKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = SelectorKind::ALL.iter().map(|k| k.name()).collect();
                format!(
                    "unknown selector `{s}` (expected one of {})",
                    names.join(", ")
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_round_trip_through_their_names() {
        for k in SelectorKind::ALL {
            assert_eq!(k.name().parse::<SelectorKind>(), Ok(k));
        }
        assert!(
            "q-grail"
                .parse::<SelectorKind>()
                .unwrap_err()
                .contains("m-grail")
        );
    }

    #[test]
    fn bad_params_name_their_key() {
        let bad = [
            SelectorParams {
                alpha: 0.0,
                ..Default::default()
            },
            SelectorParams {
                tau: f64::INFINITY,
                ..Default::default()
            },
            SelectorParams {
                epsilon: 1.5,
                ..Default::default()
            },
            SelectorParams {
                novelty: -1.0,
                ..Default::default()
            },
            SelectorParams {
                gamma: 1.0,
                ..Default::default()
            },
            SelectorParams {
                planning: MAX_PLANNING + 1,
                ..Default::default()
            },
        ];
        let keys: Vec<_> = bad.iter().map(|p| p.check().unwrap_err().0).collect();
        assert_eq!(
            keys,
            [
                "selector.alpha",
                "selector.tau",
                "selector.epsilon",
                "selector.novelty",
                "selector.gamma",
                "selector.planning"
            ]
        );
        assert_eq!(SelectorParams::default().check(), Ok(()));
    }
}
