//! What the wire costs: `cargo bench --bench actors [-- --trials N]`.
//!
//! One experiment-2 run (interdependent, M-GRAIL, seed 1; 6000 trials unless
//! `--trials` says otherwise) three ways, side by side: headless, every actor
//! in one process over Zenoh, and `grail-sim`, `grail-expert` and
//! `grail-selector` as three processes over TCP loopback. Each row gives the
//! control steps per second (training and evaluation), the run's wall time
//! and the ratio to headless; the three runs' records must be identical.
//! Figures on a shared machine are noisy: compare rows of one run.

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

fn main() {
    let trials: usize = arg("--trials").map_or(6000, |t| t.parse().unwrap());
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = root.join("assets/scenarios/interdependent.toml");
    let x = Experiment::load(
        &scenario,
        &RunChoice {
            selector: Some(SelectorKind::MGrail),
            seed: Some(1),
            trials: Some(trials),
            set: vec![],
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
        "{:<40} {:>14} {:>10} {:>12}",
        "how", "steps/s", "wall s", "× headless"
    );
    let head = summary(&dirs[0]);
    for (what, d) in [
        ("headless", &dirs[0]),
        ("every actor in one process, Zenoh", &dirs[1]),
        ("three processes, Zenoh over TCP", &dirs[2]),
    ] {
        let s = summary(d);
        println!(
            "{what:<40} {:>14.0} {:>10.2} {:>12.3}",
            s.steps_per_second,
            s.wall_time_s,
            s.steps_per_second / head.steps_per_second
        );
    }
    println!(
        "control steps: {} training + {} evaluation",
        head.train_steps, head.eval_steps
    );
    let _ = std::fs::remove_dir_all(&base);
}
