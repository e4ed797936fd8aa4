//! What the wire costs: `cargo bench --bench actors [-- --trials N]`.
//!
//! First the floor: a raw Zenoh ping-pong between this process and a copy of
//! it (`--pong`), 128-byte queries over TCP loopback with the blocking API,
//! mean and median round trip. Then one experiment-2 run (interdependent, M-GRAIL,
//! seed 1; 6000 trials unless `--trials` says otherwise) three ways, side by
//! side: headless, every actor in one process over Zenoh, and `grail-sim`,
//! `grail-expert` and `grail-selector` as three processes over TCP loopback.
//! Each row gives the control steps per second (training and evaluation),
//! the run's wall time, the ratio to headless and the time each control step
//! adds over headless, also as a multiple of the ping-pong round trip; the
//! three runs' records must be identical. Figures on a shared machine are
//! noisy: compare rows of one run.

use grail::actors::cli::NetFlags;
use grail::actors::local;
use grail::agent::selector::SelectorKind;
use grail::experiment::config::{Experiment, RunChoice};
use grail::experiment::outputs::RunFolder;
use grail::experiment::summary::Summary;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

fn summary(dir: &Path) -> Summary {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

const PING_KEY: &str = "grail-bench/ping";

fn peer(listen: Option<&str>, connect: Option<&str>) -> zenoh::Config {
    let mut c = zenoh::Config::default();
    c.insert_json5("scouting/multicast/enabled", "false")
        .unwrap();
    let list = |e: Option<&str>| serde_json::to_string(&e.into_iter().collect::<Vec<_>>()).unwrap();
    c.insert_json5("listen/endpoints", &list(listen)).unwrap();
    if connect.is_some() {
        c.insert_json5("connect/endpoints", &list(connect)).unwrap();
    }
    c
}

/// The other end of the ping-pong: answer every query with its payload.
fn pong(endpoint: &str) {
    use zenoh::Wait;
    let session = zenoh::open(peer(Some(endpoint), None)).wait().unwrap();
    let queryable = session.declare_queryable(PING_KEY).wait().unwrap();
    while let Ok(q) = queryable.recv() {
        let payload = q
            .payload()
            .map(|p| p.to_bytes().to_vec())
            .unwrap_or_default();
        let _ = q.reply(PING_KEY, payload).wait();
    }
}

/// Median and mean round trip of 128-byte queries to a `--pong` copy of
/// this bench.
fn ping_pong(endpoint: &str, rounds: usize) -> (f64, f64) {
    use zenoh::Wait;
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--pong", endpoint])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let session = zenoh::open(peer(None, Some(endpoint))).wait().unwrap();
    let querier = session.declare_querier(PING_KEY).wait().unwrap();
    let payload = vec![7u8; 128];
    let mut times = Vec::with_capacity(rounds);
    let mut answered = 0;
    while times.len() < rounds {
        let t = std::time::Instant::now();
        let replies = querier.get().payload(payload.clone()).wait().unwrap();
        let ok = replies.recv().is_ok_and(|r| r.result().is_ok());
        // Until the pong is up, queries go unanswered: only answered ones count,
        // after 200 of them to warm up.
        if ok {
            answered += 1;
            if answered > 200 {
                times.push(t.elapsed().as_secs_f64());
            }
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    (times[times.len() / 2], mean)
}

fn main() {
    if let Some(endpoint) = arg("--pong") {
        pong(&endpoint);
        return;
    }
    let (median, mean) = ping_pong("tcp/127.0.0.1:27493", 5000);
    let trials: usize = arg("--trials").map_or(6000, |t| t.parse().unwrap());
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = root.join("assets/scenarios/interdependent.toml");
    let x = Experiment::load(
        &scenario,
        &RunChoice {
            selector: Some(SelectorKind::MGrail),
            seed: Some(1),
            trials: Some(trials),
            ..Default::default()
        },
    )
    .unwrap();
    let base = std::env::temp_dir().join(format!("grail-bench-actors-{}", std::process::id()));
    let dirs: Vec<PathBuf> = ["headless", "local", "three"]
        .iter()
        .map(|d| base.join(d))
        .collect();

    // Headless.
    let r = grail::experiment::run(&x, &mut ());
    RunFolder::create(&dirs[0])
        .unwrap()
        .write_all(&x, &r.trials, &r.evals, &r.summary)
        .unwrap();

    // Every actor in one process.
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    let net = NetFlags {
        run: "bench-local".into(),
        ..Default::default()
    };
    runtime
        .block_on(local::run(&x, &net, &dirs[1]))
        .expect("in-process run");

    // Three processes over TCP loopback.
    let common = |bin: &str| {
        let mut c = Command::new(bin);
        c.args([
            "--scenario",
            scenario.to_str().unwrap(),
            "--selector",
            "m-grail",
        ])
        .args(["--seed", "1", "--trials", &trials.to_string()])
        .args(["--run", "bench-three", "--no-multicast"])
        .stderr(Stdio::null());
        c
    };
    let mut selector = common(env!("CARGO_BIN_EXE_grail-selector"))
        .args(["--listen", "tcp/127.0.0.1:27491", "--out"])
        .arg(&dirs[2])
        .spawn()
        .unwrap();
    let mut expert = common(env!("CARGO_BIN_EXE_grail-expert"))
        .args(["--connect", "tcp/127.0.0.1:27491"])
        .spawn()
        .unwrap();
    let sim = common(env!("CARGO_BIN_EXE_grail-sim"))
        .args(["--connect", "tcp/127.0.0.1:27491"])
        .status()
        .unwrap();
    assert!(sim.success());
    assert!(selector.wait().unwrap().success());
    assert!(expert.wait().unwrap().success());

    for d in &dirs[1..] {
        for f in ["trials.csv", "eval.csv"] {
            assert!(
                std::fs::read(d.join(f)).unwrap() == std::fs::read(dirs[0].join(f)).unwrap(),
                "{f} of {} differs from headless",
                d.display()
            );
        }
    }

    println!(
        "experiment 2 (interdependent, m-grail, seed 1), {trials} trials; records identical in all three"
    );
    println!(
        "raw Zenoh ping-pong, two processes over TCP loopback: round trip mean {:.1} µs, median {:.1} µs",
        mean * 1e6,
        median * 1e6
    );
    // The time a step adds is a mean over the run: it is set against the
    // mean round trip (and, for reference, the median).
    println!(
        "{:<40} {:>10} {:>8} {:>12} {:>14} {:>12} {:>12}",
        "how", "steps/s", "wall s", "wall × headl", "µs/step added", "× RT mean", "× RT median"
    );
    let head = summary(&dirs[0]);
    let steps = (head.train_steps + head.eval_steps) as f64;
    for (what, d) in [
        ("headless", &dirs[0]),
        ("every actor in one process, Zenoh", &dirs[1]),
        ("three processes, Zenoh over TCP", &dirs[2]),
    ] {
        let s = summary(d);
        let added = (s.wall_time_s - head.wall_time_s) / steps;
        println!(
            "{what:<40} {:>10.0} {:>8.2} {:>12.2} {:>14.1} {:>12.2} {:>12.2}",
            s.steps_per_second,
            s.wall_time_s,
            s.wall_time_s / head.wall_time_s,
            added * 1e6,
            added / mean,
            added / median
        );
    }
    println!(
        "control steps: {} training + {} evaluation",
        head.train_steps, head.eval_steps
    );
    let _ = std::fs::remove_dir_all(&base);
}
