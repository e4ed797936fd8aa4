//! Sweeps: every (selector, seed) pair of one scenario, run headless in
//! parallel, each into its own run folder `<out>/<selector>/seed-<n>/`.
//!
//! A run whose folder already has a `summary.json` is complete and skipped;
//! an unfinished one goes on from its checkpoint (written every few seconds),
//! so an interrupted sweep resumes where it stopped. A complete run whose
//! `config.toml` is not what this sweep would run (another `--set`, another
//! `--trials`, a default changed since) is not taken for one of its runs:
//! the sweep is refused, naming the folder and the first key that differs
//! ([`foreign`]). Runs are independent
//! and each is reproducible alone, so the number of jobs changes nothing but
//! the wall time.

use crate::agent::selector::SelectorKind;
use crate::experiment::checkpoint::Checkpoint;
use crate::experiment::config::{Experiment, RunChoice};
use crate::experiment::outputs::RunFolder;
use crate::experiment::{Ended, Saving};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    pub selector: SelectorKind,
    pub seed: u64,
    pub dir: PathBuf,
}

impl SweepRun {
    /// What this run runs: the sweep's scenario with its selector and seed,
    /// the resolved file's `[run]` table in step (what its `config.toml`
    /// says).
    pub fn experiment(&self, base: &Experiment) -> Experiment {
        let mut x = Experiment {
            selector: self.selector,
            seed: self.seed,
            ..base.clone()
        };
        // A loaded experiment always has its [run] resolved: only the
        // selector and the seed change, the preset stays.
        if let Some(run) = &mut x.file.run {
            run.selector = x.selector;
            run.seed = x.seed;
        }
        x
    }
}

/// The folder of one run inside a sweep folder.
pub fn run_dir(out: &Path, selector: SelectorKind, seed: u64) -> PathBuf {
    out.join(selector.name()).join(format!("seed-{seed}"))
}

/// Every run of the sweep, in order, and whether it is already complete.
pub fn plan(out: &Path, selectors: &[SelectorKind], seeds: &[u64]) -> Vec<(SweepRun, bool)> {
    let mut runs = Vec::new();
    for &seed in seeds {
        for &selector in selectors {
            let dir = run_dir(out, selector, seed);
            let done = RunFolder::is_complete(&dir);
            runs.push((
                SweepRun {
                    selector,
                    seed,
                    dir,
                },
                done,
            ));
        }
    }
    runs
}

/// The first complete run of `plan` whose `config.toml` differs from what
/// this sweep would run there, or whose records do not read back, as an
/// error naming its folder (and the first differing key); None: every
/// complete run is one of this sweep's, whole. Such a run is never run
/// over: the user decides what to do with it.
pub fn foreign(base: &Experiment, plan: &[(SweepRun, bool)]) -> Option<String> {
    plan.iter().filter(|(_, done)| *done).find_map(|(run, _)| {
        let want = run.experiment(base).to_toml();
        let path = run.dir.join(crate::experiment::outputs::CONFIG);
        let have = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) => return Some(format!("{}: {e}", path.display())),
        };
        if let Some(key) = first_difference(&want, &have) {
            return Some(format!(
                "{} holds a complete run of another configuration (first difference: {key}); \
                 sweep into another --out, or remove that run to make it again",
                run.dir.display()
            ));
        }
        super::data::RunData::load(&run.dir)
            .err()
            .map(|e| format!("{e}; remove that run to make it again"))
    })
}

/// The first key (dotted path) at which two TOML documents differ, with
/// both values; None if they are equal as TOML. Text that is not TOML
/// differs at the top.
pub(crate) fn first_difference(want: &str, have: &str) -> Option<String> {
    let parse = |t: &str| t.parse::<toml::Table>().ok().map(toml::Value::Table);
    let (Some(want), Some(have)) = (parse(want), parse(have)) else {
        return Some("the file is not TOML".into());
    };
    difference(&want, &have)
}

/// [`first_difference`] of two documents already parsed.
pub(crate) fn difference(want: &toml::Value, have: &toml::Value) -> Option<String> {
    fn walk(path: &str, a: Option<&toml::Value>, b: Option<&toml::Value>) -> Option<String> {
        match (a, b) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                keys.into_iter().find_map(|k| {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(&p, x.get(k), y.get(k))
                })
            }
            (Some(toml::Value::Array(x)), Some(toml::Value::Array(y))) if x.len() == y.len() => x
                .iter()
                .zip(y)
                .enumerate()
                .find_map(|(i, (u, v))| walk(&format!("{path}[{i}]"), Some(u), Some(v))),
            (a, b) if a == b => None,
            (a, b) => {
                let show = |v: Option<&toml::Value>| v.map_or("absent".into(), |v| v.to_string());
                Some(format!("`{path}` is {} here, {} there", show(a), show(b)))
            }
        }
    }
    walk("", Some(want), Some(have))
}

/// A deterministic share of a sweep: shard `k` of `n` (1-based) takes every
/// `n`-th (selector, seed) pair of the plan's order, starting at the `k`-th.
/// The `n` shards of one plan are disjoint and cover it, whatever machine
/// runs each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("shard `{s}` is not K/N with 1 ≤ K ≤ N (e.g. 2/3)");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

/// `--shard`: a shard given as K/N, or `auto` (`auto/N`): taken from the
/// batch system's environment when the sweep starts ([`ShardArg::resolve`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardArg {
    Fixed(Shard),
    /// The shard count, when the command line gives it (Kubernetes
    /// Indexed Jobs pass only the index).
    Auto(Option<usize>),
}

impl std::str::FromStr for ShardArg {
    type Err = String;
    fn from_str(s: &str) -> Result<ShardArg, String> {
        match s.trim() {
            "auto" => Ok(ShardArg::Auto(None)),
            a if a.starts_with("auto/") => match a["auto/".len()..].trim().parse::<usize>() {
                Ok(n) if n > 0 => Ok(ShardArg::Auto(Some(n))),
                _ => Err(format!(
                    "shard `{s}`: auto/N needs a shard count N ≥ 1 (e.g. auto/4)"
                )),
            },
            _ => s.parse().map(ShardArg::Fixed).map_err(|e: String| {
                format!("{e}, or auto (a Slurm array task or a Kubernetes Indexed Job)")
            }),
        }
    }
}

impl ShardArg {
    /// The shard to run, and where it came from. `auto` reads a Slurm job
    /// array (`SLURM_ARRAY_TASK_ID`, less `SLURM_ARRAY_TASK_MIN` when set,
    /// out of `SLURM_ARRAY_TASK_COUNT`), else a Kubernetes Indexed Job
    /// (`JOB_COMPLETION_INDEX`, 0-based, out of the count in `auto/N`); a
    /// count on the command line must agree with Slurm's. `env` reads a
    /// variable (the process environment, or a test's).
    pub fn resolve(self, env: &dyn Fn(&str) -> Option<String>) -> Result<(Shard, String), String> {
        let count = match self {
            ShardArg::Fixed(s) => return Ok((s, format!("--shard {}/{}", s.k, s.n))),
            ShardArg::Auto(count) => count,
        };
        let number =
            |var: &str| -> Result<Option<usize>, String> {
                match env(var) {
                    None => Ok(None),
                    Some(v) => v.trim().parse().map(Some).map_err(|_| {
                        format!("--shard auto: {var}=`{v}` is not a whole number ≥ 0")
                    }),
                }
            };
        let (index, n, from) = if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let slurm = number("SLURM_ARRAY_TASK_COUNT")?;
            let n = match (slurm, count) {
                (Some(a), Some(b)) if a != b => {
                    return Err(format!(
                        "--shard auto/{b}: SLURM_ARRAY_TASK_COUNT is {a}, not {b}"
                    ));
                }
                (Some(a), _) => a,
                (None, Some(b)) => b,
                (None, None) => {
                    return Err(
                        "--shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not (or give the count: --shard auto/N)"
                            .into(),
                    );
                }
            };
            let index = id.checked_sub(min).ok_or_else(|| {
                format!(
                    "--shard auto: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"
                )
            })?;
            (
                index,
                n,
                format!("SLURM_ARRAY_TASK_ID={id}, SLURM_ARRAY_TASK_MIN={min}, {n} tasks"),
            )
        } else if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let n = count.ok_or_else(|| {
                "--shard auto: JOB_COMPLETION_INDEX is set but the Job's completions are not known: give them as --shard auto/N".to_string()
            })?;
            (
                index,
                n,
                format!("JOB_COMPLETION_INDEX={index}, {n} completions"),
            )
        } else {
            return Err(
                "--shard auto: neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) is set"
                    .into(),
            );
        };
        if n == 0 || index >= n {
            return Err(format!(
                "--shard auto: index {index} is out of range for {n} shards ({from})"
            ));
        }
        Ok((Shard { k: index + 1, n }, from))
    }
}

impl Shard {
    /// Keep this shard's entries of a plan.
    pub fn take<T>(self, plan: Vec<T>) -> Vec<T> {
        plan.into_iter()
            .enumerate()
            .filter(|(i, _)| i % self.n == self.k - 1)
            .map(|(_, r)| r)
            .collect()
    }
}

/// Wall time between the checkpoints of a sweep's runs.
const CHECKPOINT_EVERY: std::time::Duration = std::time::Duration::from_secs(5);

/// Run every incomplete run of the plan on `jobs` threads. `base` is the
/// loaded scenario (its selector and seed are replaced per run); `on_done` is
/// called after each run with the number finished so far. When `stop` turns
/// true, every run in progress saves a checkpoint and stops, and this returns
/// `Ok(false)`; `Ok(true)` means every run finished.
pub fn run_all(
    base: &Experiment,
    runs: Vec<SweepRun>,
    jobs: usize,
    on_done: &(dyn Fn(&SweepRun) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<bool, String> {
    let queue = Mutex::new(runs.into_iter());
    let failure: Mutex<Option<String>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| {
                loop {
                    let next = queue.lock().expect("queue").next();
                    let Some(run) = next else { break };
                    if failure.lock().expect("failure").is_some() || stop() {
                        break;
                    }
                    match run_one(&run.experiment(base), &run.dir, stop) {
                        Ok(true) => on_done(&run),
                        Ok(false) => break,
                        Err(e) => {
                            *failure.lock().expect("failure") =
                                Some(format!("{}: {e}", run.dir.display()));
                            break;
                        }
                    }
                }
            });
        }
    });
    match failure.into_inner().expect("failure") {
        Some(e) => Err(e),
        None => Ok(!stop()),
    }
}

/// One run into its folder, from its checkpoint if it has a usable one.
/// `Ok(false)`: stopped, with a checkpoint saved.
fn run_one(x: &Experiment, dir: &Path, stop: &(dyn Fn() -> bool + Sync)) -> Result<bool, String> {
    let from = match Checkpoint::begin(dir, x, true) {
        Ok(from) => from,
        // Not loaded; the run starts again from its first trial.
        Err(e) => {
            eprintln!("warning: {e}; running it from the start");
            Checkpoint::begin(dir, x, false).map_err(|e| e.to_string())?
        }
    };
    let saving = Saving {
        dir,
        config: x.to_toml(),
        every: CHECKPOINT_EVERY,
        stop,
    };
    match crate::experiment::run_saving(x, &mut (), &saving, from).map_err(|e| e.to_string())? {
        Ended::Stopped { .. } => Ok(false),
        Ended::Finished(result) => {
            RunFolder { dir: dir.into() }
                .write_all(x, &result.trials, &result.evals, &result.summary)
                .map_err(|e| e.to_string())?;
            Checkpoint::remove(dir);
            Ok(true)
        }
    }
}

/// Load the scenario of a sweep (selector and seed are set per run).
pub fn load(
    scenario: &Path,
    preset: Option<crate::experiment::preset::Preset>,
    trials: Option<usize>,
    set: Vec<String>,
) -> Result<Experiment, String> {
    Experiment::load(
        scenario,
        &RunChoice {
            preset,
            trials,
            set,
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_difference_names_the_key_and_both_values() {
        let a = "[run]\nseed = 1\n[competence]\nbeta = 0.1\nsettle_above = 0.8\n";
        assert_eq!(first_difference(a, a), None);
        // Formatting alone is no difference.
        assert_eq!(
            first_difference(a, "[competence]\nsettle_above=0.8\nbeta=0.1\n[run]\nseed=1"),
            None
        );
        let older = "[run]\nseed = 1\n[competence]\nbeta = 0.1\n";
        assert_eq!(
            first_difference(a, older).as_deref(),
            Some("`competence.settle_above` is 0.8 here, absent there")
        );
        let other = a.replace("seed = 1", "seed = 2");
        assert_eq!(
            first_difference(a, &other).as_deref(),
            Some("`run.seed` is 1 here, 2 there")
        );
        let spheres = |x: f64| format!("[[sphere]]\nname = \"a\"\nposition = [{x}, 0.0]\n");
        assert_eq!(
            first_difference(&spheres(0.1), &spheres(0.2)).as_deref(),
            Some("`sphere[0].position[0]` is 0.1 here, 0.2 there")
        );
        assert!(first_difference(a, "not = [toml").is_some());
    }

    #[test]
    fn auto_shards_come_from_slurm_or_kubernetes_and_refuse_what_is_off() {
        let with = |vars: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                vars.iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        let auto: ShardArg = "auto".parse().unwrap();
        let auto4: ShardArg = "auto/4".parse().unwrap();
        let slurm = with(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(auto.resolve(&slurm).unwrap().0, Shard { k: 3, n: 4 });
        assert_eq!(auto4.resolve(&slurm).unwrap().0, Shard { k: 3, n: 4 });
        // An array numbered from 1 (--array=1-4).
        let from1 = with(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(auto.resolve(&from1).unwrap().0, Shard { k: 4, n: 4 });
        let k8s = with(&[("JOB_COMPLETION_INDEX", "0")]);
        let (s, from) = auto4.resolve(&k8s).unwrap();
        assert_eq!(s, Shard { k: 1, n: 4 });
        assert!(from.contains("JOB_COMPLETION_INDEX=0"), "{from}");
        type Env<'a> = &'a dyn Fn(&str) -> Option<String>;
        let refused: [(ShardArg, Env, &str); 6] = [
            (auto, &with(&[]), "neither SLURM_ARRAY_TASK_ID"),
            (auto, &k8s, "auto/N"),
            (
                auto4,
                &with(&[("JOB_COMPLETION_INDEX", "4")]),
                "out of range",
            ),
            (
                auto4,
                &with(&[("JOB_COMPLETION_INDEX", "x")]),
                "`x` is not a whole number",
            ),
            (
                "auto/3".parse().unwrap(),
                &slurm,
                "SLURM_ARRAY_TASK_COUNT is 4, not 3",
            ),
            (
                auto,
                &with(&[("SLURM_ARRAY_TASK_ID", "1")]),
                "SLURM_ARRAY_TASK_COUNT is not",
            ),
        ];
        for (arg, env, says) in refused {
            let e = arg.resolve(env).unwrap_err();
            assert!(e.contains(says), "{e}");
        }
        for bad in ["auto/0", "auto/x", "autox"] {
            assert!(bad.parse::<ShardArg>().is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_are_disjoint_and_cover_the_plan() {
        let plan = plan(
            Path::new("/nonexistent"),
            &[
                SelectorKind::Grail,
                SelectorKind::CGrail,
                SelectorKind::MGrail,
            ],
            &[1, 2, 3, 4, 5],
        );
        let all: Vec<(SelectorKind, u64)> =
            plan.iter().map(|(r, _)| (r.selector, r.seed)).collect();
        let mut seen = Vec::new();
        for k in 1..=4 {
            let shard: Shard = format!("{k}/4").parse().unwrap();
            let mine: Vec<_> = shard.take(all.clone());
            assert!(mine.len() == 3 || mine.len() == 4, "{mine:?}");
            seen.extend(mine);
        }
        seen.sort_by_key(|(s, seed)| (*seed, s.name()));
        let mut expect = all.clone();
        expect.sort_by_key(|(s, seed)| (*seed, s.name()));
        assert_eq!(seen, expect);
        for bad in ["0/2", "3/2", "1", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
