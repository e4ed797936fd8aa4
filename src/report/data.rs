//! Reading a sweep folder back: every complete run, grouped by selector.

use crate::experiment::metrics::{self, Evaluation};
use crate::experiment::outputs::{self, RunFolder};
use crate::experiment::records::TrialRecord;
use crate::experiment::summary::Summary;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One finished run, as read from its folder.
#[derive(Debug, Clone)]
pub struct RunData {
    pub dir: PathBuf,
    pub summary: Summary,
    pub evals: Vec<Evaluation>,
    /// Per trial: was it wasted?
    pub wasted: Vec<bool>,
    /// The successful training trials, in order (what [`metrics::found`] reads).
    pub wins: Vec<TrialRecord>,
}

/// The runs of one sweep, by selector name (sorted), seeds sorted.
#[derive(Debug, Clone)]
pub struct SweepData {
    pub scenario: String,
    pub goals: Vec<String>,
    pub trials_per_epoch: usize,
    pub learned: f64,
    pub runs: BTreeMap<String, Vec<RunData>>,
    /// Run folders without a `summary.json` (not finished), left out.
    pub unfinished: Vec<PathBuf>,
    /// Two runs whose `config.toml` differ other than in `[run]` (selector
    /// and seed), and the first difference: runs of several settings read
    /// as one sweep, on purpose or not.
    pub mixed: Option<String>,
}

impl RunData {
    pub fn load(dir: &Path) -> Result<RunData, String> {
        let text = std::fs::read_to_string(dir.join(outputs::SUMMARY))
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        let summary: Summary = serde_json::from_str(&text)
            .map_err(|e| format!("{}/{}: {e}", dir.display(), outputs::SUMMARY))?;
        let rows = outputs::read_evals(&dir.join(outputs::EVAL)).map_err(|e| e.to_string())?;
        let trials = outputs::read_trials(&dir.join(outputs::TRIALS)).map_err(|e| e.to_string())?;
        consistent(&summary, &rows, trials.len())
            .map_err(|why| format!("{}: {why}; not a run grail wrote", dir.display()))?;
        Ok(RunData {
            dir: dir.to_path_buf(),
            evals: metrics::evaluations(&rows, &summary.goals),
            wasted: trials.iter().map(|t| t.wasted).collect(),
            wins: trials.into_iter().filter(|t| t.success).collect(),
            summary,
        })
    }
}

/// What a run folder's three files must agree on before a report reads
/// them: a summary whose sizes are its `trials.csv`'s, and evaluations of
/// its own goals, within the run, with performances in [0, 1], each
/// (trial, goal) evaluated once.
fn consistent(
    summary: &Summary,
    evals: &[crate::experiment::records::EvalRecord],
    trials: usize,
) -> Result<(), String> {
    if summary.trials != trials {
        return Err(format!(
            "summary.json says {} trials, trials.csv holds {trials}",
            summary.trials
        ));
    }
    if summary.trials_per_epoch == 0
        || summary.epochs != summary.trials.div_ceil(summary.trials_per_epoch)
    {
        return Err(format!(
            "summary.json's {} epochs of {} trials do not make its {} trials",
            summary.epochs, summary.trials_per_epoch, summary.trials
        ));
    }
    if let Some(e) = evals.iter().find(|e| {
        !summary.goals.contains(&e.goal)
            || !(0.0..=1.0).contains(&e.performance)
            || e.trial > summary.trials
    }) {
        return Err(format!(
            "eval.csv has goal `{}` at trial {} with performance {}",
            e.goal, e.trial, e.performance
        ));
    }
    let mut seen = std::collections::HashSet::new();
    if let Some(e) = evals
        .iter()
        .find(|e| !seen.insert((e.trial, e.goal.as_str())))
    {
        return Err(format!(
            "eval.csv evaluates goal `{}` at trial {} twice",
            e.goal, e.trial
        ));
    }
    Ok(())
}

impl SweepData {
    /// A single run folder as a sweep of one.
    pub fn single(dir: &Path, learned: f64) -> Result<SweepData, String> {
        let run = RunData::load(dir)?;
        Ok(SweepData {
            scenario: run.summary.scenario.clone(),
            goals: run.summary.goals.clone(),
            trials_per_epoch: run.summary.trials_per_epoch,
            learned,
            runs: BTreeMap::from([(run.summary.selector.clone(), vec![run])]),
            unfinished: Vec::new(),
            mixed: None,
        })
    }

    /// Every complete run under `<dir>/<selector>/seed-<n>/`.
    pub fn load(dir: &Path, learned: f64) -> Result<SweepData, String> {
        SweepData::load_all(&[dir.to_path_buf()], learned)
    }

    /// Every complete run under several sweep folders (the shards of one
    /// sweep run on several machines, say), merged: a (selector, seed) pair
    /// found in more than one folder counts once, and must be the same run.
    pub fn load_all(dirs: &[PathBuf], learned: f64) -> Result<SweepData, String> {
        let mut runs: BTreeMap<String, Vec<RunData>> = BTreeMap::new();
        let mut unfinished = Vec::new();
        for dir in dirs {
            let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            for sel in entries.flatten().filter(|e| e.path().is_dir()) {
                let seeds = std::fs::read_dir(sel.path())
                    .map_err(|e| format!("{}: {e}", sel.path().display()))?;
                for run in seeds.flatten().filter(|e| e.path().is_dir()) {
                    if !RunFolder::is_complete(&run.path()) {
                        unfinished.push(run.path());
                        continue;
                    }
                    let data = RunData::load(&run.path())?;
                    let (selector, seed) = (sel.file_name(), run.file_name());
                    if *selector != *data.summary.selector
                        || *seed != *format!("seed-{}", data.summary.seed)
                    {
                        return Err(format!(
                            "{}: its summary.json is of {} seed {}, not of the folder's {}/{}",
                            run.path().display(),
                            data.summary.selector,
                            data.summary.seed,
                            selector.to_string_lossy(),
                            seed.to_string_lossy()
                        ));
                    }
                    let same = runs.entry(data.summary.selector.clone()).or_default();
                    if let Some(twin) = same.iter().find(|r| r.summary.seed == data.summary.seed) {
                        if twin.evals != data.evals {
                            return Err(format!(
                                "{} and {}: the same selector and seed with different results",
                                twin.dir.display(),
                                data.dir.display()
                            ));
                        }
                        continue;
                    }
                    same.push(data);
                }
            }
        }
        let names: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        let first = runs.values().flatten().next().ok_or_else(|| {
            format!(
                "{}: no complete runs (a sweep folder holds <selector>/seed-<n>/summary.json)",
                names.join(", ")
            )
        })?;
        let (scenario, goals, tpe) = (
            first.summary.scenario.clone(),
            first.summary.goals.clone(),
            first.summary.trials_per_epoch,
        );
        for r in runs.values().flatten() {
            if r.summary.scenario != scenario || r.summary.goals != goals {
                return Err(format!(
                    "{}: a run of another scenario ({})",
                    r.dir.display(),
                    r.summary.scenario
                ));
            }
        }
        for v in runs.values_mut() {
            v.sort_by_key(|r| r.summary.seed);
        }
        // A run's setting: its config.toml but for `[run]`, read once.
        let setting = |dir: &Path| {
            let text = std::fs::read_to_string(dir.join(outputs::CONFIG)).unwrap_or_default();
            let mut t = text.parse::<toml::Table>().unwrap_or_default();
            t.remove("run");
            toml::Value::Table(t)
        };
        let all: Vec<&RunData> = runs.values().flatten().collect();
        let reference = setting(&all[0].dir);
        let mixed = all[1..].iter().find_map(|r| {
            let key = super::sweep::difference(&reference, &setting(&r.dir))?;
            Some(format!(
                "{} and {} were made under different settings ({key})",
                all[0].dir.display(),
                r.dir.display()
            ))
        });
        Ok(SweepData {
            scenario,
            goals,
            trials_per_epoch: tpe,
            learned,
            runs,
            unfinished,
            mixed,
        })
    }

    /// What a reader of the tables should know about the folders read: runs
    /// left out as unfinished, and runs of more than one setting.
    pub fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if let Some(first) = self.unfinished.first() {
            let n = self.unfinished.len();
            let more = if n > 1 {
                format!(" and {} more", n - 1)
            } else {
                String::new()
            };
            notes.push(format!(
                "note: left out {n} unfinished run(s) (no summary.json): {}{more}",
                first.display()
            ));
        }
        if let Some(mixed) = &self.mixed {
            notes.push(format!("note: {mixed}"));
        }
        notes
    }
}
