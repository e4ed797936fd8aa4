//! `grail`: the command line. Argument parsing and wiring only; the work is
//! in the library.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use grail::actors::cli::Stopped;
use grail::actors::cli::{NetFlags, RunFlags, ScenarioFlags, bounded, performance, seconds};
use grail::actors::local;
use grail::agent::selector::SelectorKind;
use grail::experiment::checkpoint::Checkpoint;
use grail::experiment::config::{Experiment, RunChoice};
use grail::experiment::outputs::RunFolder;
use grail::experiment::records::{EvalRecord, TrialRecord};
use grail::experiment::runner::Runner;
use grail::experiment::summary::Summary;
use grail::experiment::{self, Ended, Observer, Saving};
use grail::viz::{Logger, RerunObserver, Target, Thinning};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `println!` that tolerates a closed stdout (`grail report dir | head`).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

#[derive(Parser)]
#[command(
    name = "grail",
    version,
    about = "Intrinsically motivated goal selection for a simulated iCub arm"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run one experiment (default: experiment 2 with M-GRAIL into runs/).
    Run(RunArgs),
    /// Run every (selector, seed) pair of a scenario in parallel; resumes an interrupted sweep.
    Sweep(SweepArgs),
    /// Figures and a milestone table from a sweep folder.
    Report(ReportArgs),
    /// Two sweeps of one scenario under two settings, seed by seed (what an ablation reads).
    Compare(CompareArgs),
    /// Measure how many practice trials one expert needs per goal (the calibration figure).
    Calibrate(CalibrateArgs),
    /// Run one experiment headless and print, every so many trials, the selector's
    /// values and choice probabilities in chosen world states.
    Probe(ProbeArgs),
    /// A Zenoh router where the roles of runs on several machines meet.
    Router(RouterArgs),
    /// Start the roles of one run as separate processes from a launch file (default: deploy/launch/local.toml).
    Launch(LaunchArgs),
    /// Make a CA and one certificate per role (router, sim, expert, selector, logger) for --secure.
    Certs(CertsArgs),
}

#[derive(clap::Args)]
struct CertsArgs {
    /// Folder for ca.pem, <role>.pem and <role>-key.pem (keys mode 0600).
    #[arg(long)]
    out: PathBuf,
    /// Host names and addresses the router's certificate is valid for.
    #[arg(long, value_delimiter = ',', default_value = "localhost,127.0.0.1")]
    hosts: Vec<String>,
    /// Days the certificates are valid.
    #[arg(long, default_value_t = 365)]
    days: u32,
}

#[derive(clap::Args)]
struct LaunchArgs {
    /// Launch file: which processes, which goals each expert hosts, endpoints.
    #[arg(long)]
    file: Option<PathBuf>,
    #[command(flatten)]
    run: RunFlags,
    /// Output folder of the run (default: a fresh folder under runs/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Times a process that dies is started again (with backoff) before the run is stopped.
    #[arg(long, default_value_t = 3, value_name = "N")]
    restarts: u32,
    /// Seconds processes have to exit after SIGTERM before they are killed.
    #[arg(long, default_value_t = 5.0, value_name = "SECONDS", value_parser = seconds)]
    grace: f64,
}

#[derive(clap::Args)]
struct RouterArgs {
    /// Endpoint to listen on (repeatable; default tcp/0.0.0.0:7447 unless the config file says).
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// A Zenoh JSON5 configuration file; --listen overrides its endpoints.
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<PathBuf>,
    /// Mutual TLS with the certificates in DIR (from `grail certs`) and access
    /// control by role; QUIC endpoints only (default quic/0.0.0.0:7448).
    #[arg(long, value_name = "DIR", conflicts_with = "zenoh_config")]
    secure: Option<PathBuf>,
}

/// Where the roles of `grail run` live.
#[derive(clap::ValueEnum, Clone, Copy, Default, PartialEq, Eq)]
enum Transport {
    /// Experts and selector called directly in one loop (fastest).
    #[default]
    Headless,
    /// Sim, expert and selector actors in this process over Zenoh.
    Zenoh,
}

#[derive(clap::Args)]
struct SweepArgs {
    #[command(flatten)]
    scenario: ScenarioFlags,
    /// Comma-separated selectors.
    #[arg(long, default_value = "grail,c-grail,m-grail", value_delimiter = ',')]
    selectors: Vec<SelectorKind>,
    /// Seeds: a range `1..10` (inclusive) or a list `1,2,7`.
    #[arg(long, default_value = "1..10", value_parser = parse_seeds)]
    seeds: Seeds,
    /// Runs at a time.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..))]
    jobs: u64,
    /// Number of trials of every run, overriding protocol.trials.
    #[arg(long)]
    trials: Option<usize>,
    /// Sweep folder: one run folder per selector and seed.
    #[arg(long)]
    out: PathBuf,
    /// Run only shard K of N (1-based) of the (selector, seed) pairs, e.g.
    /// `--shard 2/3` on the second of three machines; `grail report A B C`
    /// merges the shards' folders.
    #[arg(long, value_name = "K/N")]
    shard: Option<grail::report::sweep::Shard>,
    /// Print one `grail run` command per (selector, seed) pair still to run
    /// (after --shard), for GNU parallel, a Slurm array or any batch system,
    /// and run nothing.
    #[arg(long)]
    print_commands: bool,
}

#[derive(clap::Args)]
struct ReportArgs {
    /// Sweep folder(s) as written by `grail sweep`: several (the shards of
    /// one sweep) are merged, each (selector, seed) counted once.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write figures and tables (default: the first sweep folder).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Performance at which a goal counts as learned.
    #[arg(long, default_value_t = 0.9, value_parser = performance)]
    learned: f64,
}

#[derive(clap::Args)]
struct CompareArgs {
    /// The base sweep folder (as written by `grail sweep`).
    base: PathBuf,
    /// The sweep of the same scenario and seeds under the other setting.
    other: PathBuf,
    /// Also each goal's "learned", beside overall = 1.0 and all learned.
    #[arg(long)]
    goals: bool,
    /// Performance at which a goal counts as learned.
    #[arg(long, default_value_t = 0.9, value_parser = performance)]
    learned: f64,
}

#[derive(clap::Args)]
struct ProbeArgs {
    #[command(flatten)]
    run: RunFlags,
    /// World states to read, comma-separated: each the spheres lit and the
    /// context features on, by name, joined by `+` (`c+f`); `none` (or `-`)
    /// for nothing on.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "none",
        allow_hyphen_values = true
    )]
    states: Vec<String>,
    /// Read every this many trials (and after the last). Under the epoch
    /// clock or horizon the values are those of the next trial's place in
    /// its epoch.
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(1..))]
    every: u32,
}

#[derive(clap::Args)]
struct CalibrateArgs {
    #[command(flatten)]
    scenario: ScenarioFlags,
    /// Seeds: a range `1..5` (inclusive) or a list `1,2,7`.
    #[arg(long, default_value = "1..5", value_parser = parse_seeds)]
    seeds: Seeds,
    /// Practice trials per (goal, seed).
    #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u64).range(1..))]
    budget: u64,
    /// Evaluate greedily every this many practice trials.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..))]
    check_every: u32,
    /// Goals calibrated at a time (each on its own thread; the figures do
    /// not depend on it).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    jobs: u64,
    /// Write the hand's paths of the successful trials among the last 100
    /// practice trials of every (goal, seed) to this CSV (goal,seed,trial,x,y,z):
    /// where the learned reaches go, to check a sphere layout for spheres in the way.
    #[arg(long, value_name = "FILE")]
    paths: Option<PathBuf>,
    /// Then list the sets of this many goals that make a fair layout (the
    /// scenario's spheres as candidates; docs/design.md, "The world"), best
    /// first: centres `--min-distance` apart, each learned on `--min-learned`
    /// of the seeds, each goal's learned reaches passing another member in
    /// under `--touch` of its successes, medians within `--spread` ×.
    #[arg(long, value_name = "N")]
    choose: Option<usize>,
    #[arg(long, default_value_t = 1.5, requires = "choose", value_parser = at_least_one)]
    spread: f64,
    #[arg(long, default_value_t = 0.10, requires = "choose", value_parser = non_negative)]
    touch: f64,
    #[arg(long, default_value_t = 0.08, requires = "choose", value_parser = non_negative)]
    min_distance: f64,
    #[arg(long, default_value_t = 0.9, requires = "choose", value_parser = share)]
    min_learned: f64,
}

/// A finite number at least `lo` (and at most `hi`), for the layout rule.
fn at_least_one(s: &str) -> Result<f64, String> {
    bounded(s, 1.0, f64::MAX)
}

fn non_negative(s: &str) -> Result<f64, String> {
    bounded(s, 0.0, f64::MAX)
}

fn share(s: &str) -> Result<f64, String> {
    bounded(s, 0.0, 1.0)
}

/// The first item of a list that an earlier one repeats.
fn first_repeat<T: PartialEq>(items: &[T]) -> Option<&T> {
    items
        .iter()
        .enumerate()
        .find_map(|(i, x)| items[..i].contains(x).then_some(x))
}

#[derive(Clone)]
struct Seeds(Vec<u64>);

/// The most seeds one `--seeds` takes (a sweep of more is a mistake, or
/// several sweeps).
const MAX_SEEDS: usize = 100_000;

fn parse_seeds(s: &str) -> Result<Seeds, String> {
    let bad = || format!("`{s}` is not a seed range like 1..10 or a list like 1,2,7");
    if let Some((a, b)) = s.split_once("..") {
        let a: u64 = a.trim().parse().map_err(|_| bad())?;
        let b: u64 = b
            .trim()
            .trim_start_matches('=')
            .parse()
            .map_err(|_| bad())?;
        if b < a {
            return Err(bad());
        }
        if b - a >= MAX_SEEDS as u64 {
            return Err(format!("`{s}` is more than {MAX_SEEDS} seeds"));
        }
        return Ok(Seeds((a..=b).collect()));
    }
    let seeds: Vec<u64> = s
        .split(',')
        .map(|v| v.trim().parse().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if seeds.len() > MAX_SEEDS {
        return Err(format!("`{s}` is more than {MAX_SEEDS} seeds"));
    }
    if let Some(twice) = first_repeat(&seeds) {
        return Err(format!("seed {twice} is listed twice in `{s}`"));
    }
    Ok(Seeds(seeds))
}

#[derive(clap::Args, Default)]
struct RunArgs {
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

fn main() {
    grail::actors::cli::init_tracing();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => run(args),
        Some(Command::Calibrate(args)) => calibrate(args),
        Some(Command::Probe(args)) => probe(args),
        Some(Command::Sweep(args)) => sweep(args),
        Some(Command::Report(args)) => report(args),
        Some(Command::Compare(args)) => compare(args),
        Some(Command::Router(args)) => router(args),
        Some(Command::Launch(args)) => launch(args),
        Some(Command::Certs(args)) => certs(args),
        None => run(RunArgs::default()),
    };
    grail::actors::cli::exit_on_error(result);
}

fn run(args: RunArgs) -> Result<()> {
    let (x, out) = match &args.resume {
        Some(dir) => {
            if args.transport == Transport::Zenoh {
                anyhow::bail!("--resume continues headless runs only");
            }
            let config = dir.join(grail::experiment::outputs::CONFIG);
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
    if args.transport == Transport::Headless
        && let Some(flag) = args.net.network_flag()
    {
        anyhow::bail!("{flag} is for `--transport zenoh`; a headless run opens no network");
    }
    if args.transport == Transport::Zenoh {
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
        let report = runtime.block_on(local::run(&x, &args.net, &out))?;
        if !args.quiet {
            print_summary(&report.summary, &out);
        }
        return Ok(());
    }
    if args.resume.is_some() && RunFolder::is_complete(&out) {
        say!("{} is a finished run; nothing to resume", out.display());
        return Ok(());
    }
    let stop = grail::actors::cli::stop_watch();
    // A folder this command makes is taken away again if the run cannot start.
    let fresh = !out.exists();
    let from = Checkpoint::begin(&out, &x, args.resume.is_some())?;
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
    let (target, thin) = match args.rerun {
        Some(t) => (t, Thinning::WATCH),
        // A resumed run records from where it resumed, beside the first part.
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
    let rerun = match &target {
        Target::Off => None,
        target => {
            let name = out
                .file_name()
                .map_or_else(|| x.file.name.clone(), |n| n.to_string_lossy().into_owned());
            let logger = Logger::start(target, &name, grail::viz::logger::DEFAULT_CAPACITY)
                .inspect_err(|_| {
                    if fresh {
                        RunFolder::discard_unstarted(&out);
                    }
                })?;
            Some((RerunObserver::new(logger, &x, thinning), target))
        }
    };
    let mut watch = Watch {
        bar: Bar::new(&x, args.quiet, done),
        rerun,
    };
    let saving = Saving {
        dir: &out,
        config: x.to_toml(),
        every: args.net.checkpoint_every(),
        stop: &|| stop.load(std::sync::atomic::Ordering::SeqCst) != 0,
    };
    let ended = experiment::run_saving(&x, &mut watch, &saving, from)?;
    watch.bar.finish();
    let result = match ended {
        Ended::Finished(result) => *result,
        Ended::Stopped { done } => {
            if let Some((observer, target)) = watch.rerun
                && let Err(warning) = observer.stop().line(target)
            {
                eprintln!("{warning}");
            }
            let signal = stop.load(std::sync::atomic::Ordering::SeqCst);
            eprintln!(
                "stopped at trial {done}, checkpoint saved; go on with: grail run --resume {}",
                out.display()
            );
            return Err(Stopped(signal).into());
        }
    };
    // The records first: a recording that is slow to finish cannot hold them up.
    folder
        .write_all(&x, &result.trials, &result.evals, &result.summary)
        .with_context(|| format!("cannot write the run to {}", out.display()))?;
    if let Some((observer, target)) = watch.rerun {
        match observer.finish(&result.summary).line(target) {
            Ok(line) if !args.quiet => say!("{line}"),
            Ok(_) => {}
            Err(warning) => eprintln!("{warning}"),
        }
    }
    Checkpoint::remove(&out);
    let figures = grail::report::data::SweepData::single(&out, x.file.evaluation.learned)
        .and_then(|d| grail::report::figures::write_all(&d, &out));
    if let Err(e) = figures {
        eprintln!("warning: figures not written: {e}");
    }
    if !args.quiet {
        print_summary(&result.summary, &out);
    }
    Ok(())
}

/// `word` as one shell word: quoted when it holds anything but plain characters.
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

fn sweep(args: SweepArgs) -> Result<()> {
    use grail::report::sweep;
    let base = sweep::load(
        &args.scenario.scenario,
        args.scenario.preset,
        args.trials,
        args.scenario.set.clone(),
    )
    .map_err(anyhow::Error::msg)?;
    if let Some(twice) = first_repeat(&args.selectors) {
        anyhow::bail!("selector {twice} is listed twice in --selectors");
    }
    if args.out.exists() && !args.out.is_dir() {
        anyhow::bail!("--out {}: a file, not a sweep folder", args.out.display());
    }
    let mut plan = sweep::plan(&args.out, &args.selectors, &args.seeds.0);
    if let Some(shard) = args.shard {
        plan = shard.take(plan);
    }
    if let Some(e) = sweep::foreign(&base, &plan) {
        anyhow::bail!(e);
    }
    if args.print_commands {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        for (r, done) in &plan {
            if *done {
                continue;
            }
            let run = RunFlags {
                scenario: args.scenario.clone(),
                selector: Some(r.selector),
                seed: Some(r.seed),
                trials: args.trials,
            };
            let mut words = vec!["grail".to_string(), "run".into()];
            words.extend(run.to_args());
            words.extend([
                "--rerun".into(),
                "off".into(),
                "--quiet".into(),
                "--out".into(),
            ]);
            words.push(r.dir.display().to_string());
            let line: Vec<String> = words.iter().map(|w| shell_word(w)).collect();
            // A reader that has had enough (`| head`) ends the listing quietly.
            match writeln!(out, "{}", line.join(" ")) {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
                written => written?,
            }
        }
        return Ok(());
    }
    let skipped = plan.iter().filter(|(_, done)| *done).count();
    let todo: Vec<_> = plan
        .into_iter()
        .filter(|(_, done)| !done)
        .map(|(r, _)| r)
        .collect();
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] run {pos}/{len} {msg} ({elapsed}, eta {eta})",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("sweep {}", base.file.name));
    if skipped > 0 {
        say!(
            "{skipped} run(s) already complete in {}: skipped",
            args.out.display()
        );
    }
    let start = Instant::now();
    let stop = grail::actors::cli::stop_watch();
    let stopped = || stop.load(std::sync::atomic::Ordering::SeqCst) != 0;
    let finished = sweep::run_all(
        &base,
        todo,
        args.jobs as usize,
        &|r| {
            bar.inc(1);
            bar.set_message(format!("done {} seed {}", r.selector, r.seed));
        },
        &stopped,
    )
    .map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    if !finished {
        eprintln!(
            "sweep stopped, unfinished runs checkpointed; the same command goes on from there"
        );
        return Err(Stopped(stop.load(std::sync::atomic::Ordering::SeqCst)).into());
    }
    say!(
        "sweep of {} complete in {}: {:.1} s",
        base.file.name,
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn report(args: ReportArgs) -> Result<()> {
    let out = args.out.unwrap_or_else(|| args.dirs[0].clone());
    let table =
        grail::report::report(&args.dirs, &out, args.learned).map_err(anyhow::Error::msg)?;
    say!("{}", table.markdown());
    say!("figures and tables written to {}", out.display());
    Ok(())
}

fn compare(args: CompareArgs) -> Result<()> {
    use grail::report::{compare, data::SweepData};
    let base = SweepData::load(&args.base, args.learned).map_err(anyhow::Error::msg)?;
    let other = SweepData::load(&args.other, args.learned).map_err(anyhow::Error::msg)?;
    for note in [&base, &other].iter().flat_map(|d| d.notes()) {
        eprintln!("{note}");
    }
    let changes = compare::compare(&base, &other, args.goals).map_err(anyhow::Error::msg)?;
    say!(
        "{}",
        compare::markdown(
            &changes,
            &args.base.display().to_string(),
            &args.other.display().to_string()
        )
    );
    Ok(())
}

fn launch(args: LaunchArgs) -> Result<()> {
    use grail::actors::launch;
    let x = args.run.experiment()?;
    let file = launch::LaunchFile::load(args.file.as_deref())?;
    file.check(&x)?;
    let out = args.out.unwrap_or_else(|| fresh_run_dir(&x));
    // A folder made for a launch that failed is taken away again if empty.
    let fresh = !out.exists();
    let bin_dir = std::env::current_exe()?
        .parent()
        .map(Path::to_path_buf)
        .context("cannot find the folder of the grail binaries")?;
    let stop = grail::actors::cli::stop_watch();
    let supervision = launch::Supervision {
        restarts: args.restarts,
        grace: std::time::Duration::from_secs_f64(args.grace),
    };
    launch::launch(file.commands(&args.run, &out, &bin_dir), stop, supervision).inspect_err(
        |_| {
            if fresh {
                let _ = std::fs::remove_dir(&out);
            }
        },
    )?;
    say!("run written to {}", out.display());
    Ok(())
}

fn router(args: RouterArgs) -> Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    let mut listen = args.listen;
    if listen.is_empty() && args.zenoh_config.is_none() {
        listen.push(if args.secure.is_some() {
            "quic/0.0.0.0:7448".into()
        } else {
            "tcp/0.0.0.0:7447".into()
        });
    }
    runtime.block_on(async {
        let config = match &args.secure {
            Some(dir) => grail::actors::secure::router_config(dir, &listen)?,
            None => {
                let net = NetFlags {
                    listen: listen.clone(),
                    zenoh_config: args.zenoh_config,
                    ..Default::default()
                };
                let mut config = grail::actors::session::config(&net, false)?;
                config
                    .insert_json5("mode", "\"router\"")
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                config
            }
        };
        let session = zenoh::open(config)
            .await
            .map_err(|e| anyhow::anyhow!("cannot start the router: {e}"))?;
        eprintln!(
            "grail router listening on {}{}; Ctrl-C to stop",
            if listen.is_empty() {
                "the config file's endpoints".to_string()
            } else {
                listen.join(", ")
            },
            if args.secure.is_some() {
                " (mutual TLS, access control by role)"
            } else {
                ""
            }
        );
        tokio::signal::ctrl_c().await?;
        grail::actors::session::close(session).await;
        Ok(())
    })
}

fn certs(args: CertsArgs) -> Result<()> {
    let files = grail::actors::certs::write(&args.out, &args.hosts, args.days)?;
    say!(
        "wrote {} files into {} (router valid for {}, {} days); copy ca.pem and a role's \
         <role>.pem and <role>-key.pem to each machine",
        files.len(),
        args.out.display(),
        args.hosts.join(", "),
        args.days
    );
    Ok(())
}

fn probe(args: ProbeArgs) -> Result<()> {
    use grail::experiment::probe;
    let x = args.run.experiment()?;
    let states = args
        .states
        .iter()
        .map(|spec| probe::state(&x, spec))
        .collect::<Result<Vec<_>, String>>()
        .map_err(|e| anyhow::anyhow!("--states: {e}"))?;
    let goals = x.goals();
    let width = states
        .iter()
        .map(|p| p.name.len())
        .max()
        .unwrap_or(1)
        .max(5);
    let columns = |prefix: &str| {
        goals
            .iter()
            .map(|g| format!("{:>8}", format!("{prefix}{g}")))
            .collect::<String>()
    };
    say!(
        "{} seed {}: values (V) and choice probabilities (P) per goal",
        x.selector,
        x.seed
    );
    say!(
        "{:>7}  {:<width$}{}  {}",
        "trial",
        "state",
        columns("V "),
        columns("P ")
    );
    probe::probe(&x, &states, args.every as usize, &mut |r| {
        let cells = |v: &[f64]| v.iter().map(|x| format!("{x:>8.3}")).collect::<String>();
        say!(
            "{:>7}  {:<width$}{}  {}",
            r.trial,
            r.state,
            cells(&r.values),
            cells(&r.choice)
        );
    });
    Ok(())
}

fn calibrate(args: CalibrateArgs) -> Result<()> {
    use grail::experiment::calibration::calibrate_goals;
    use grail::experiment::layout::Candidate;
    let x = Experiment::load(
        &args.scenario.scenario,
        &RunChoice {
            preset: args.scenario.preset,
            set: args.scenario.set,
            ..Default::default()
        },
    )?;
    let goals = x.goals();
    if let Some(n) = args.choose.filter(|&n| n == 0 || n > goals.len()) {
        anyhow::bail!(
            "--choose {n}: the scenario {} has {} spheres; choose 1 to {}",
            args.scenario.scenario.display(),
            goals.len(),
            goals.len()
        );
    }
    let seeds = &args.seeds.0;
    say!(
        "practice trials to greedy success ≥ {} (budget {}, checked every {})",
        x.file.evaluation.learned,
        args.budget,
        args.check_every
    );
    say!(
        "{:<6}{}",
        "goal",
        seeds
            .iter()
            .map(|s| format!("{:>8}", format!("s{s}")))
            .collect::<String>()
    );
    let mut learned_at = Vec::new();
    let mut early = 0;
    let mut medians = Vec::new();
    let mut paths_csv = String::from("goal,seed,trial,x,y,z\n");
    let mut candidates = Vec::new();
    let mut calibrated = Vec::new();
    let pool = args.choose.is_some();
    let on_goal = &mut |g: grail::experiment::calibration::GoalCalibration| {
        let name = &goals[g.goal];
        let mut line = format!("{name:<6}");
        for c in &g.runs {
            if args.paths.is_some() {
                for (k, path) in c.paths.iter().enumerate() {
                    for p in path {
                        paths_csv += &format!(
                            "{name},{},{k},{:.4},{:.4},{:.4}\n",
                            c.seed, p[0], p[1], p[2]
                        );
                    }
                }
            }
            early += c.early_successes;
            match c.trials_to_learn {
                Some(t) => {
                    learned_at.push(t);
                    line += &format!("{t:>8}");
                }
                None => line += &format!("{:>8}", "-"),
            }
            if c.final_performance < x.file.evaluation.learned {
                line += "*";
            }
        }
        let median = g.median();
        medians.push(median);
        // Among candidates every other one is a sphere in the way: what a
        // layout's reaches touch is judged within each set, listed below.
        let touched = if pool {
            String::new()
        } else {
            format!(
                "   touched another sphere on the way in {:.1}% of successes",
                100.0 * g.touched_share()
            )
        };
        say!("{line}   median {median:>4}{touched}");
        calibrated.push(g.trials());
        if pool {
            candidates.push(Candidate::of(&x.scenario.spheres[g.goal], g));
        }
    };
    calibrate_goals(
        &x,
        seeds,
        args.budget as usize,
        args.check_every as usize,
        args.jobs as usize,
        on_goal,
    );
    if let Some(file) = &args.paths {
        std::fs::write(file, paths_csv).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
    }
    if let (Some(lo), Some(hi)) = (medians.iter().min(), medians.iter().max()) {
        say!(
            "per-goal medians {lo}–{hi}: the hardest goal needs {:.2}× the easiest",
            grail::experiment::calibration::spread(&medians)
        );
    }
    if let Some(u) = grail::experiment::calibration::unevenness(&calibrated) {
        say!(
            "spread {:.2}× (seeds resampled: 95 % within {:.2}–{:.2}×); were every goal equally hard, seed noise alone would give a median {:.2}×, and {:.2}× or more in {:.0} % of draws",
            u.spread,
            u.low,
            u.high,
            u.chance,
            u.spread,
            100.0 * u.chance_share
        );
    }
    learned_at.sort_unstable();
    let runs = goals.len() * seeds.len();
    if let (Some(lo), Some(hi)) = (learned_at.first(), learned_at.last()) {
        say!(
            "median {} (range {lo}–{hi}), learned in {}/{runs} runs; {:.0}% success in the first 20 trials; * = below threshold at the end",
            learned_at[learned_at.len() / 2],
            learned_at.len(),
            100.0 * early as f64 / (20 * runs) as f64
        );
    }
    let failed = runs - learned_at.len();
    if failed > 0 {
        say!("{failed} run(s) did not learn within the budget");
    }
    if let Some(size) = args.choose {
        let rule = grail::experiment::layout::LayoutRule {
            size,
            max_spread: args.spread,
            max_touch: args.touch,
            min_distance: args.min_distance,
            min_learned: args.min_learned,
            hand_radius: x.scenario.params.hand_radius,
        };
        choose_layout(&candidates, &rule);
    }
    Ok(())
}

/// `grail calibrate --choose N`: the layouts the calibration allows.
fn choose_layout(
    candidates: &[grail::experiment::layout::Candidate],
    rule: &grail::experiment::layout::LayoutRule,
) {
    let found = grail::experiment::layout::search(candidates, rule);
    let size = rule.size;
    say!(
        "{} layout(s) of {size}: centres ≥ {} m apart, learned on ≥ {:.0}% of seeds, learned reaches passing another member in < {:.0}% of successes, medians within {}×",
        found.len(),
        rule.min_distance,
        100.0 * rule.min_learned,
        100.0 * rule.max_touch,
        rule.max_spread
    );
    for l in found.iter().take(10) {
        let members: Vec<String> = l
            .members
            .iter()
            .map(|&i| format!("{} ({})", candidates[i].name, candidates[i].median))
            .collect();
        say!(
            "  {:.2}×, worst touch {:.1}%: {}",
            l.spread,
            100.0 * l.worst_touch,
            members.join(", ")
        );
    }
    if let Some(best) = found.first() {
        say!("the first, as scenario spheres (rename them, add their preconditions):");
        for &i in &best.members {
            let c = &candidates[i].centre;
            say!(
                "\n[[sphere]]\nname = \"{}\"\nposition = [{:.3}, {:.3}, {:.3}]",
                candidates[i].name,
                c[0],
                c[1],
                c[2]
            );
        }
    }
}

fn fresh_run_dir(x: &Experiment) -> PathBuf {
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let base = format!("{}-{}-s{}-{stamp}", x.file.name, x.selector, x.seed);
    let mut dir = Path::new("runs").join(&base);
    let mut k = 1;
    while dir.exists() {
        dir = Path::new("runs").join(format!("{base}-{k}"));
        k += 1;
    }
    dir
}

/// What watches a run: the progress bar, and Rerun when asked for.
struct Watch<'a> {
    bar: Bar,
    rerun: Option<(RerunObserver, &'a Target)>,
}

impl Observer for Watch<'_> {
    fn step(&mut self, w: &grail::world::World) {
        if let Some((r, _)) = &mut self.rerun {
            r.step(w);
        }
    }
    fn trial(&mut self, r: &TrialRecord, runner: &Runner) {
        self.bar.trial(r, runner);
        if let Some((o, _)) = &mut self.rerun {
            o.trial(r, runner);
        }
    }
    fn evaluation(&mut self, rows: &[EvalRecord], runner: &Runner) {
        self.bar.evaluation(rows, runner);
        if let Some((o, _)) = &mut self.rerun {
            o.evaluation(rows, runner);
        }
    }
}

/// The progress bar: trial, epoch, overall performance, trials per second.
struct Bar {
    bar: ProgressBar,
    /// The trial the run started (or resumed) from.
    from: usize,
    overall: f64,
    start: Instant,
}

impl Bar {
    fn new(x: &Experiment, quiet: bool, from: usize) -> Self {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(x.file.protocol.trials as u64)
        };
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:30}] trial {pos}/{len} {msg} ({elapsed})")
                .expect("template")
                .progress_chars("=> "),
        );
        bar.set_prefix(format!("{} {} seed {}", x.file.name, x.selector, x.seed));
        bar.set_position(from as u64);
        Bar {
            bar,
            from,
            overall: 0.0,
            start: Instant::now(),
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Bar {
    fn trial(&mut self, r: &TrialRecord, runner: &Runner) {
        if r.trial.is_multiple_of(20) || runner.finished() {
            let rate = (r.trial - self.from) as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
            self.bar.set_position(r.trial as u64);
            self.bar.set_message(format!(
                "epoch {} overall {:.2} {:.0} trials/s",
                r.epoch, self.overall, rate
            ));
        }
    }
    fn evaluation(&mut self, rows: &[EvalRecord], _: &Runner) {
        self.overall = rows.iter().map(|r| r.performance).sum::<f64>() / rows.len() as f64;
    }
}

fn print_summary(s: &Summary, out: &Path) {
    let ms = |m: &Option<grail::experiment::metrics::Milestone>| match m {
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
