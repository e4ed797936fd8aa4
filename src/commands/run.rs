//! `grail run`: one experiment, headless or over Zenoh in this process.
//! Owns the rules around a run: which folders a new run refuses, what
//! `--resume` goes on with, which flags each transport takes, where the
//! Rerun recording goes, and the order of writing at the end (records
//! before the recording, the checkpoint removed last).

use super::fresh_run_dir;
use super::watch::{Bar, Watch};
use crate::actors::cli::{NetFlags, RunFlags, Stopped};
use crate::experiment::checkpoint::Checkpoint;
use crate::experiment::config::{Experiment, RunChoice};
use crate::experiment::outputs::RunFolder;
use crate::experiment::summary::Summary;
use crate::experiment::{self, Ended, Saving};
use crate::viz::{Logger, RerunObserver, Target, Thinning};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

/// Where the roles of `grail run` live.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Transport {
    /// Experts and selector called directly in one loop (fastest).
    #[default]
    Headless,
    /// Sim, expert and selector actors in this process over Zenoh.
    Zenoh,
}

#[derive(clap::Args, Default)]
pub struct RunArgs {
    #[command(flatten)]
    run: RunFlags,
    /// Output folder (default: a fresh folder under runs/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar and no summary screen.
    #[arg(long)]
    quiet: bool,
    /// Log to Rerun: spawn (a viewer on PATH), connect[=URL] (a listening viewer),
    /// save=FILE, or off (default: save run.rrd in the output folder, thinned).
    #[arg(long, value_name = "TARGET")]
    rerun: Option<Target>,
    /// Rerun: keep every Nth control step of the arm's motion [default: 1].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    rerun_every_step: Option<u64>,
    /// Rerun: keep the arm's motion in every Nth trial; 0 keeps none, the curves are
    /// always complete [default: 10 with --rerun, 100 for the default run.rrd].
    #[arg(long, value_name = "N")]
    rerun_every_trial: Option<usize>,
    /// headless, or zenoh: every actor in this process over Zenoh (peer mode, no router).
    #[arg(long, value_enum, default_value_t = Transport::Headless)]
    transport: Transport,
    /// Go on with the killed or interrupted headless run in DIR, from its
    /// config.toml and checkpoint.bin, to the records of an uninterrupted run.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "scenario", "set", "selector", "seed", "trials"])]
    resume: Option<PathBuf>,

    #[command(flatten)]
    net: NetFlags,
}

/// `grail run` (and `grail` with no subcommand).
pub fn run(args: RunArgs) -> Result<()> {
    let (x, out) = experiment_and_folder(&args)?;
    if args.transport == Transport::Zenoh {
        return over_zenoh(&args, &x, &out);
    }
    if let Some(flag) = args.net.network_flag() {
        anyhow::bail!("{flag} is for `--transport zenoh`; a headless run opens no network");
    }
    if args.resume.is_some() && RunFolder::is_complete(&out) {
        say!("{} is a finished run; nothing to resume", out.display());
        return Ok(());
    }
    headless(&args, &x, &out)
}

/// The experiment and its folder: a resumed run's own, or the flags' and
/// `--out` (a fresh folder under runs/ by default). A new run refuses a
/// folder that holds an earlier run's records.
fn experiment_and_folder(args: &RunArgs) -> Result<(Experiment, PathBuf)> {
    let (x, out) = match &args.resume {
        Some(dir) => {
            if args.transport == Transport::Zenoh {
                anyhow::bail!("--resume continues headless runs only");
            }
            let config = dir.join(crate::experiment::outputs::CONFIG);
            if !config.is_file() {
                anyhow::bail!("{}: no run to resume here (no config.toml)", dir.display());
            }
            (
                Experiment::load(&config, &RunChoice::default())?,
                dir.clone(),
            )
        }
        None => {
            let x = args.run.experiment()?;
            let out = args.out.clone().unwrap_or_else(|| fresh_run_dir(&x));
            (x, out)
        }
    };
    if args.resume.is_none()
        && let Some(file) = RunFolder::records_in(&out)
    {
        anyhow::bail!(
            "{}: holds {file} from an earlier run; give another --out, or remove the \
             folder to run it again (`--resume {}` goes on with a run that stopped)",
            out.display(),
            out.display()
        );
    }
    Ok((x, out))
}

/// `--transport zenoh`: every role a task of this process, over Zenoh.
fn over_zenoh(args: &RunArgs, x: &Experiment, out: &Path) -> Result<()> {
    if args.rerun.as_ref().is_some_and(|t| *t != Target::Off) {
        anyhow::bail!(
            "--rerun is for headless runs; watch a `--transport zenoh` run by giving it \
             `--listen tcp/127.0.0.1:7447` and starting `grail-logger --run {} --connect \
             tcp/127.0.0.1:7447 --rerun spawn`",
            args.net.run
        );
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    let report = runtime.block_on(crate::actors::local::run(x, &args.net, out))?;
    if !args.quiet {
        print_summary(&report.summary, out);
    }
    Ok(())
}

/// Where the recording of a headless run goes and how thinned: `--rerun`
/// if given (thinned for watching), else `run.rrd` in the run folder, or
/// `run-from-<trial>.rrd` beside the first part for a resumed run (thinned
/// for keeping); `--rerun-every-*` override the thinning.
fn recording(args: &RunArgs, out: &Path, done: usize) -> (Target, Thinning) {
    let (target, thin) = match &args.rerun {
        Some(t) => (t.clone(), Thinning::WATCH),
        None if done > 0 => (
            Target::Save(out.join(format!("run-from-{done}.rrd"))),
            Thinning::RECORD,
        ),
        None => (Target::Save(out.join("run.rrd")), Thinning::RECORD),
    };
    let thinning = Thinning {
        every_step: args
            .rerun_every_step
            .map_or(thin.every_step, |n| n as usize),
        every_trial: args.rerun_every_trial.unwrap_or(thin.every_trial),
    };
    (target, thinning)
}

/// A headless run, new or resumed: checkpointed as it goes, stopped cleanly
/// by SIGINT or SIGTERM at a trial boundary.
fn headless(args: &RunArgs, x: &Experiment, out: &Path) -> Result<()> {
    let out = out.to_path_buf();
    let stop = crate::actors::cli::stop_watch();
    // A folder this command makes is taken away again if the run cannot start.
    let fresh = !out.exists();
    let from = Checkpoint::begin(&out, x, args.resume.is_some())?;
    let folder = RunFolder { dir: out.clone() };
    let done = from.as_ref().map_or(0, |c| c.runner.done());
    if args.resume.is_some() {
        eprintln!(
            "resuming {} at trial {done} of {}{}",
            out.display(),
            x.file.protocol.trials,
            if from.is_none() {
                " (no checkpoint yet)"
            } else {
                ""
            }
        );
    }
    let (target, thinning) = recording(args, &out, done);
    let rerun = match &target {
        Target::Off => None,
        target => {
            let name = out
                .file_name()
                .map_or_else(|| x.file.name.clone(), |n| n.to_string_lossy().into_owned());
            let logger = Logger::start(target, &name, crate::viz::logger::DEFAULT_CAPACITY)
                .inspect_err(|_| {
                    if fresh {
                        RunFolder::discard_unstarted(&out);
                    }
                })?;
            Some((RerunObserver::new(logger, x, thinning), target))
        }
    };
    let mut watch = Watch {
        bar: Bar::new(x, args.quiet, done),
        rerun,
    };
    let saving = Saving {
        dir: &out,
        config: x.to_toml(),
        every: args.net.checkpoint_every(),
        stop: &|| stop.load(Ordering::SeqCst) != 0,
    };
    let ended = experiment::run_saving(x, &mut watch, &saving, from)?;
    watch.bar.finish();
    let result = match ended {
        Ended::Finished(result) => *result,
        Ended::Stopped { done } => {
            if let Some((observer, target)) = watch.rerun
                && let Err(warning) = observer.stop().line(target)
            {
                eprintln!("{warning}");
            }
            let signal = stop.load(Ordering::SeqCst);
            eprintln!(
                "stopped at trial {done}, checkpoint saved; go on with: grail run --resume {}",
                out.display()
            );
            return Err(Stopped(signal).into());
        }
    };
    // The records first: a recording that is slow to finish cannot hold them up.
    folder
        .write_all(x, &result.trials, &result.evals, &result.summary)
        .with_context(|| format!("cannot write the run to {}", out.display()))?;
    if let Some((observer, target)) = watch.rerun {
        match observer.finish(&result.summary).line(target) {
            Ok(line) if !args.quiet => say!("{line}"),
            Ok(_) => {}
            Err(warning) => eprintln!("{warning}"),
        }
    }
    Checkpoint::remove(&out);
    let figures = crate::report::data::SweepData::single(&out, x.file.evaluation.learned)
        .and_then(|d| crate::report::figures::write_all(&d, &out));
    if let Err(e) = figures {
        eprintln!("warning: figures not written: {e}");
    }
    if !args.quiet {
        print_summary(&result.summary, &out);
    }
    Ok(())
}

/// The summary screen after a run: milestones per goal and overall, and
/// where the run was written.
fn print_summary(s: &Summary, out: &Path) {
    let ms = |m: &Option<crate::experiment::metrics::Milestone>| match m {
        Some(m) if s.trials_per_epoch > 1 => format!("trial {:>5} (epoch {})", m.trial, m.epoch),
        Some(m) => format!("trial {:>5}", m.trial),
        None => "not reached".to_string(),
    };
    say!(
        "{} · {} · seed {} · {} trials in {} epochs",
        s.scenario,
        s.selector,
        s.seed,
        s.trials,
        s.epochs
    );
    say!("  goal  {:<28} final", format!("learned (≥ {})", s.learned));
    for g in &s.goals {
        say!(
            "  {:<5} {:<28} {:.2}",
            g,
            ms(&s.milestones.goal_learned[g]),
            s.final_performance.get(g).copied().unwrap_or(0.0)
        );
    }
    say!("  overall ≥ 0.95: {}", ms(&s.milestones.overall_095));
    say!("  overall = 1.0:  {}", ms(&s.milestones.overall_100));
    say!("  all learned:    {}", ms(&s.milestones.all_learned));
    let learned: Vec<String> = s
        .goals_learned_at
        .iter()
        .map(|(t, n)| format!("{n}/{} at {t}", s.goals.len()))
        .collect();
    say!("  goals learned: {}", learned.join(", "));
    say!(
        "  final overall {:.2} · wasted trials {:.1}% · {:.1} s wall · {:.0} control steps/s",
        s.final_overall,
        100.0 * s.wasted_fraction,
        s.wall_time_s,
        s.steps_per_second
    );
    if let Some(share) = s.shortcut_share {
        say!(
            "  short-cuts: {:.1}% of the successes of goals with a precondition began with it false",
            100.0 * share
        );
    }
    if let Some(share) = s.on_learned_share {
        say!(
            "  on learned goals: {:.1}% of the trials until every goal was learned",
            100.0 * share
        );
    }
    say!("  written to {}", out.display());
}
