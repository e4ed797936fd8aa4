//! What Rerun logging costs a run, as a table: `cargo bench --bench rerun`.
//!
//! One full experiment-2 run (interdependent, M-GRAIL, seed 1) without the
//! logger and with it saving an `.rrd` under each thinning setting, rows
//! interleaved (in a rotating order) over `--reps N` repetitions (default
//! 3), medians reported: wall time, CPU time of the learning thread, and CPU
//! time of the whole process (learner, logger and Rerun's own threads). On
//! an idle machine with a spare core the wall time follows the learner's CPU;
//! on a machine short of cores it follows the process's. Every logged run must produce the same trial records as the
//! run without the logger. `--trials N` shortens the runs (a smoke test).
//! Figures on a shared machine are noisy: compare rows of one run.

use grail::experiment::config::{Experiment, RunChoice};
use grail::experiment::{self, RunResult};
use grail::viz::logger::DEFAULT_CAPACITY;
use grail::viz::{Logger, RerunObserver, Target, Thinning};
use std::path::Path;
use std::time::Instant;

#[derive(Clone, Copy)]
enum Setup {
    /// No logger at all.
    Bare,
    /// No logger, but a second (idle) thread in the process.
    IdleThread,
    /// The logger, with this thinning.
    Logger(Thinning),
}

impl Setup {
    fn label(&self) -> String {
        match self {
            Setup::Bare => "no logger".into(),
            Setup::IdleThread => "no logger, one idle extra thread".into(),
            Setup::Logger(t) if t.every_trial == 0 => {
                "logger: curves only (--rerun-every-trial 0)".into()
            }
            Setup::Logger(t) => format!(
                "logger: --rerun-every-trial {} --rerun-every-step {}",
                t.every_trial, t.every_step
            ),
        }
    }
}

struct Sample {
    /// Learning wall time (what the summary reports).
    run_s: f64,
    /// CPU time of the learning thread.
    learner_cpu_s: f64,
    /// CPU time of the whole process (learner, logger and Rerun's threads).
    process_cpu_s: f64,
    /// Including opening the recording and the final flush.
    total_s: f64,
    bytes: u64,
    dropped: u64,
}

fn arg(name: &str) -> Option<usize> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
}

/// CPU time of the calling thread, from `/proc/thread-self/schedstat` (ns).
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns / 1e9)
}

/// CPU time of the whole process, from `/proc/self/stat` (clock ticks of 10 ms).
fn process_cpu_s() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the command name (which ends with ')'): utime is the 12th, stime the 13th.
    let rest = s.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok());
    tick(11)
        .zip(tick(12))
        .map_or(f64::NAN, |(u, s)| (u + s) / 100.0)
}

fn once(x: &Experiment, setup: Setup, rrd: &Path) -> (Sample, RunResult) {
    let (c0, p0) = (thread_cpu_s(), process_cpu_s());
    let (mut s, r) = timed(x, setup, rrd);
    s.learner_cpu_s = thread_cpu_s() - c0;
    s.process_cpu_s = process_cpu_s() - p0;
    (s, r)
}

fn timed(x: &Experiment, setup: Setup, rrd: &Path) -> (Sample, RunResult) {
    let t = Instant::now();
    match setup {
        Setup::Bare => {
            let r = experiment::run(x, &mut ());
            let s = t.elapsed().as_secs_f64();
            (sample(s, s, 0, 0), r)
        }
        Setup::IdleThread => {
            let (tx, rx) = std::sync::mpsc::channel::<()>();
            let idle = std::thread::spawn(move || rx.recv().ok());
            let r = experiment::run(x, &mut ());
            let s = t.elapsed().as_secs_f64();
            drop(tx);
            idle.join().ok();
            (sample(s, s, 0, 0), r)
        }
        Setup::Logger(thinning) => {
            let _ = std::fs::remove_file(rrd);
            let logger = Logger::start(&Target::Save(rrd.to_path_buf()), "bench", DEFAULT_CAPACITY)
                .expect("open the recording");
            let mut obs = RerunObserver::new(logger, x, thinning);
            let r = experiment::run(x, &mut obs);
            let stats = obs.finish(&r.summary);
            let total = t.elapsed().as_secs_f64();
            let bytes = std::fs::metadata(rrd).map_or(0, |m| m.len());
            (
                sample(r.summary.wall_time_s, total, bytes, stats.dropped),
                r,
            )
        }
    }
}

fn sample(run_s: f64, total_s: f64, bytes: u64, dropped: u64) -> Sample {
    Sample {
        run_s,
        learner_cpu_s: 0.0,
        process_cpu_s: 0.0,
        total_s,
        bytes,
        dropped,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let reps = arg("--reps").unwrap_or(3).max(1);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/interdependent.toml");
    let x = Experiment::load(
        &path,
        &RunChoice {
            seed: Some(1),
            trials: arg("--trials"),
            ..Default::default()
        },
    )
    .expect("shipped scenario loads");
    let thin = |every_trial, every_step| {
        Setup::Logger(Thinning {
            every_step,
            every_trial,
        })
    };
    let setups = [
        Setup::Bare,
        Setup::IdleThread,
        thin(0, 1),
        thin(100, 1),
        thin(10, 1),
        thin(10, 5),
        thin(1, 5),
        thin(1, 1),
    ];
    let dir = std::env::temp_dir().join(format!("grail-bench-rerun-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let rrd = dir.join("bench.rrd");

    println!(
        "{} · {} · seed {} · {} trials · {reps} repetition(s), median",
        x.file.name, x.selector, x.seed, x.file.protocol.trials
    );
    let mut samples: Vec<Vec<Sample>> = setups.iter().map(|_| Vec::new()).collect();
    let mut reference = None;
    for rep in 0..reps {
        // Rotate the order so no setup always runs first (or after the heaviest).
        for k in 0..setups.len() {
            let i = (k + rep) % setups.len();
            let setup = setups[i];
            let (s, r) = once(&x, setup, &rrd);
            match &reference {
                None => reference = Some(r.trials),
                Some(t) => assert_eq!(
                    t,
                    &r.trials,
                    "{}: the trial records differ from the run without the logger",
                    setup.label()
                ),
            }
            samples[i].push(s);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);

    println!(
        "{:<52} {:>7} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8}",
        "setup", "wall s", "overhead", "learner", "process", "+flush s", "rrd MB", "dropped"
    );
    println!(
        "{:<52} {:>7} {:>9} {:>9} {:>9}",
        "", "", "", "CPU s", "CPU s"
    );
    let base = median(samples[0].iter().map(|s| s.run_s).collect());
    for (setup, s) in setups.iter().zip(&samples) {
        let run = median(s.iter().map(|s| s.run_s).collect());
        let total = median(s.iter().map(|s| s.total_s).collect());
        let learner = median(s.iter().map(|s| s.learner_cpu_s).collect());
        let process = median(s.iter().map(|s| s.process_cpu_s).collect());
        let mb = median(s.iter().map(|s| s.bytes as f64 / 1e6).collect());
        let dropped = median(s.iter().map(|s| s.dropped as f64).collect());
        println!(
            "{:<52} {:>7.2} {:>8.1}% {:>9.2} {:>9.2} {:>9.2} {:>8.1} {:>8.0}",
            setup.label(),
            run,
            100.0 * (run / base - 1.0),
            learner,
            process,
            total,
            mb,
            dropped
        );
    }
    println!("every logged run gave the same trial records as the run without the logger");
}
