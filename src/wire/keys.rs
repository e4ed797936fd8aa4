//! Key expressions: every key of a run lives under `grail/<run-id>/`, so two
//! runs with different ids share one Zenoh network without seeing each
//! other's traffic.

use anyhow::{Result, bail};

/// The keys of one run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    root: String,
}

/// Roles, as they appear in liveliness tokens.
pub mod role {
    pub const SIM: &str = "sim";
    pub const EXPERT: &str = "expert";
    pub const SELECTOR: &str = "selector";
    pub const LOGGER: &str = "logger";
}

/// Can `s` be one chunk of a key expression? (Letters, digits, `-`, `_`, `.`.)
pub fn is_chunk(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

impl Keys {
    pub fn new(run: &str) -> Result<Self> {
        if !is_chunk(run) {
            bail!("run id `{run}` must be letters, digits, `-`, `_` or `.`");
        }
        Ok(Keys {
            root: format!("grail/{run}"),
        })
    }

    /// `grail/<run-id>`
    pub fn root(&self) -> &str {
        &self.root
    }

    /// Every key of the run.
    pub fn all(&self) -> String {
        format!("{}/**", self.root)
    }

    /// Queries into the expert of `goal`.
    pub fn expert_step(&self, goal: &str) -> String {
        format!("{}/expert/{goal}/step", self.root)
    }

    /// Queries into the selector.
    pub fn selector_call(&self) -> String {
        format!("{}/selector/call", self.root)
    }

    /// World state at the start of each training trial.
    pub fn world_state(&self) -> String {
        format!("{}/world/state", self.root)
    }

    /// Trial outcomes and the competence they produced.
    pub fn trials(&self) -> String {
        format!("{}/trial/outcome", self.root)
    }

    /// Evaluation results.
    pub fn evaluations(&self) -> String {
        format!("{}/evaluation", self.root)
    }

    /// The selector's values at each choice.
    pub fn values(&self) -> String {
        format!("{}/selector/values", self.root)
    }

    /// The arm's motion through thinned training trials, from the sim.
    pub fn motion(&self) -> String {
        format!("{}/world/motion", self.root)
    }

    /// Run control from the sim.
    pub fn control(&self) -> String {
        format!("{}/control", self.root)
    }

    /// The liveliness token of one role instance.
    pub fn alive(&self, role: &str, id: &str) -> String {
        format!("{}/alive/{role}/{id}", self.root)
    }

    /// Every liveliness token of the run.
    pub fn alive_all(&self) -> String {
        format!("{}/alive/**", self.root)
    }

    /// `role/id` of a liveliness key of this run, if it is one.
    pub fn alive_suffix<'k>(&self, key: &'k str) -> Option<&'k str> {
        key.strip_prefix(&self.root)?.strip_prefix("/alive/")
    }

    /// Every key a role listens on, for tests that probe them all.
    pub fn listened(&self, goals: &[String]) -> Vec<String> {
        let mut v: Vec<String> = goals.iter().map(|g| self.expert_step(g)).collect();
        v.extend([self.selector_call(), self.control()]);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_live_under_the_run() {
        let k = Keys::new("exp2-s1").unwrap();
        assert_eq!(k.expert_step("c"), "grail/exp2-s1/expert/c/step");
        assert_eq!(k.alive("expert", "c"), "grail/exp2-s1/alive/expert/c");
        assert_eq!(k.alive_suffix("grail/exp2-s1/alive/sim/7"), Some("sim/7"));
        assert_eq!(k.alive_suffix("grail/other/alive/sim/7"), None);
        assert!(Keys::new("a/b").is_err() && Keys::new("*").is_err() && Keys::new("").is_err());
    }
}
