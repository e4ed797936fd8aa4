//! Presets: named sets of learner settings that a run starts from.
//!
//! `default` is what runs with no flag: the settings in code. `paper` is
//! the plain algorithm as the paper describes it: the signed competence
//! step per (state, goal) from a zero prior, a fixed-temperature softmax,
//! the online expert (no replay), no novelty bonus and no planning, and
//! plain Q-learning's bootstrap after a trial that changed nothing. The
//! paper gives the form of each part but no numbers for them: β, τ and α
//! here are ours (see docs/choosing-the-default.md).
//!
//! A preset sits under the scenario file: keys the file sets itself, and
//! `--set` overrides, win over it. A run's `config.toml` names its preset in
//! `[run]` beside every resolved key, so reading it back gives the same run.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A named starting point for the learner settings.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The settings in code.
    #[default]
    Default,
    /// The plain published algorithm.
    Paper,
}

impl Preset {
    pub const ALL: [Preset; 2] = [Preset::Default, Preset::Paper];

    pub fn name(self) -> &'static str {
        match self {
            Preset::Default => "default",
            Preset::Paper => "paper",
        }
    }

    /// The settings this preset changes from the defaults in code, as
    /// `key.path=value`, the way `--set` writes them.
    pub fn overrides(self) -> &'static [&'static str] {
        match self {
            Preset::Default => &[],
            Preset::Paper => &[
                // The paper's measure: im = C_after − C_before per (state,
                // goal), signed, a new pair starting at 0.
                "competence.absolute=false",
                "competence.prior=\"zero\"",
                "competence.progress=\"step\"",
                "competence.beta=0.1",
                // A softmax of fixed temperature over the values (τ ours).
                "selector.temperature=\"fixed\"",
                "selector.tau=0.01",
                "selector.alpha=0.1",
                // Nothing beyond the paper's learners.
                "selector.novelty=0",
                "selector.standstill=\"bootstrap\"",
                "selector.planning=0",
                "expert.replay=0",
            ],
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("unknown preset `{s}` (expected default or paper)"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_round_trip_through_their_names() {
        for p in Preset::ALL {
            assert_eq!(p.name().parse::<Preset>(), Ok(p));
        }
        assert!("fast".parse::<Preset>().unwrap_err().contains("paper"));
    }
}
