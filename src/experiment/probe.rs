//! Probing a goal selector: what it would choose from chosen world states,
//! as a run goes on (`grail probe`).
//!
//! A run's records show the goals a selector chose, not why: its values and
//! the choice probabilities it makes of them stay inside it. A probe runs
//! the experiment exactly as `grail run` does (it only reads the selector,
//! so the run's records are the same) and every so many trials reads, for
//! each of a few world states named by the user ("c and f lit"), the value
//! of every goal and the probability that the selector would choose it
//! there. That is how a question such as "does M-GRAIL want to try a once f
//! is lit?" is answered with a number instead of a guess.

use super::config::Experiment;
use super::records::TrialRecord;
use super::runner::Runner;
use super::{Observer, run};
use crate::world::WorldState;

/// A world state to probe, with the name it was given.
#[derive(Debug, Clone, PartialEq)]
pub struct Probed {
    pub name: String,
    pub state: WorldState,
}

/// One reading: at `trial`, the values and choice probabilities of every
/// goal in the state named `state`.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    pub trial: usize,
    pub state: String,
    pub values: Vec<f64>,
    pub choice: Vec<f64>,
}

/// The state `spec` names in `x`'s world: the spheres lit and the context
/// features on, by name, joined by `+` (`c+f`); `none` (or `-`) names the
/// state with nothing on. An unknown name is refused, naming it and what
/// is known.
pub fn state(x: &Experiment, spec: &str) -> Result<Probed, String> {
    let spheres = x.goals();
    let contexts: Vec<&str> = x
        .scenario
        .contexts
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let mut state = WorldState {
        context: vec![false; contexts.len()],
        on: vec![false; spheres.len()],
    };
    let spec = spec.trim();
    let named = |n: &str| spheres.iter().any(|s| s == n) || contexts.contains(&n);
    if !((spec == "-" || spec == "none") && !named(spec)) {
        for name in spec.split('+').map(str::trim) {
            if name.is_empty() {
                return Err(format!(
                    "state `{spec}`: an empty name (names are joined by `+`; `none` for nothing on)"
                ));
            }
            if let Some(i) = spheres.iter().position(|s| s == name) {
                state.on[i] = true;
            } else if let Some(i) = contexts.iter().position(|c| *c == name) {
                state.context[i] = true;
            } else {
                let mut known: Vec<&str> = spheres.iter().map(String::as_str).collect();
                known.extend(&contexts);
                return Err(format!(
                    "state `{spec}`: no sphere or context feature `{name}` in this scenario (known: {}; `none` for nothing on)",
                    known.join(", ")
                ));
            }
        }
    }
    Ok(Probed {
        name: spec.to_string(),
        state,
    })
}

/// Run `x` headless and read every probed state after trials `every`,
/// 2 · `every`, … (and after the last trial). Under the epoch clock or the
/// epoch horizon the values read are those of the next trial's place in
/// its epoch.
pub fn probe(x: &Experiment, states: &[Probed], every: usize, on: &mut dyn FnMut(Reading)) {
    struct Reader<'a> {
        states: &'a [Probed],
        every: usize,
        last: usize,
        on: &'a mut dyn FnMut(Reading),
    }
    impl Observer for Reader<'_> {
        fn trial(&mut self, record: &TrialRecord, runner: &Runner) {
            if !record.trial.is_multiple_of(self.every) && record.trial != self.last {
                return;
            }
            for p in self.states {
                (self.on)(Reading {
                    trial: record.trial,
                    state: p.name.clone(),
                    values: runner.selector.values(&p.state),
                    choice: runner.selector.choice_probabilities(&p.state),
                });
            }
        }
    }
    let mut reader = Reader {
        states,
        every: every.max(1),
        last: x.file.protocol.trials,
        on,
    };
    run(x, &mut reader);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::config::RunChoice;
    use std::path::Path;

    fn experiment(trials: usize) -> Experiment {
        let choice = RunChoice {
            trials: Some(trials),
            ..Default::default()
        };
        Experiment::load(Path::new("interdependent"), &choice).unwrap()
    }

    #[test]
    fn states_are_named_by_what_is_on() {
        let x = experiment(8);
        let cf = state(&x, "c+f").unwrap();
        assert_eq!(cf.state.on, vec![false, false, true, false, false, true]);
        assert!(cf.state.context.is_empty());
        assert_eq!(state(&x, "none").unwrap().state.on, vec![false; 6]);
        assert_eq!(state(&x, "-").unwrap().state.on, vec![false; 6]);
        let e = state(&x, "c+q").unwrap_err();
        assert!(e.contains("`q`") && e.contains("known: a, b, c"), "{e}");
        for bad in ["c+", "", "+f"] {
            let e = state(&x, bad).unwrap_err();
            assert!(e.contains("empty name"), "{bad}: {e}");
        }
        // Context features by name too (experiment 1's `cf`).
        let context = RunChoice {
            trials: Some(8),
            ..Default::default()
        };
        let x = Experiment::load(Path::new("contextual"), &context).unwrap();
        let s = state(&x, "cf+a").unwrap().state;
        assert_eq!(s.context, vec![true]);
        assert_eq!(s.on, vec![true, false, false, false, false, false]);
    }

    #[test]
    fn a_probe_reads_every_state_on_schedule_and_leaves_the_run_as_it_was() {
        let x = experiment(40);
        let states = [state(&x, "-").unwrap(), state(&x, "c+f").unwrap()];
        let mut readings = Vec::new();
        probe(&x, &states, 16, &mut |r| readings.push(r));
        let trials: Vec<usize> = readings.iter().map(|r| r.trial).collect();
        assert_eq!(trials, vec![16, 16, 32, 32, 40, 40]);
        for r in &readings {
            assert_eq!(r.values.len(), 6);
            let sum: f64 = r.choice.iter().sum();
            assert!((sum - 1.0).abs() < 1e-9, "{r:?}");
        }
        // The probed run is the run: the same values as an unprobed one.
        let mut runner = Runner::new(&x);
        while !runner.finished() {
            if runner.eval_due() {
                runner.evaluate();
            }
            runner.trial(&mut |_| {});
        }
        assert_eq!(readings[4].values, runner.selector.values(&states[0].state));
    }
}
