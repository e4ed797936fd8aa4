//! Headless runs and sweeps that are killed or interrupted go on from their
//! checkpoints to the bytes of runs never stopped.

mod common;

use common::{Proc, read, scratch, succeeds};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const GRAIL: &str = env!("CARGO_BIN_EXE_grail");
/// Long enough to be stopped mid-way, a few seconds with a checkpoint after
/// every trial.
const ARGS: [&str; 10] = [
    "--scenario",
    "interdependent",
    "--selector",
    "m-grail",
    "--seed",
    "2",
    "--trials",
    "2000",
    "--rerun",
    "off",
];

fn never_stopped(dir: &Path) {
    succeeds(
        Command::new(GRAIL)
            .arg("run")
            .args(ARGS)
            .args(["--quiet", "--out"])
            .arg(dir),
    );
}

/// `grail run` into `dir`, saving after every trial.
fn start(dir: &Path, log: &Path) -> Proc {
    let mut c = Command::new(GRAIL);
    c.arg("run")
        .args(ARGS)
        .args(["--quiet", "--checkpoint-every", "0", "--out"])
        .arg(dir);
    Proc::start(c, log.into(), "grail run")
}

/// Wait until `dir` has a checkpoint: the run is under way.
fn under_way(dir: &Path, run: &Proc) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !dir.join("checkpoint.bin").is_file() {
        assert!(Instant::now() < deadline, "no checkpoint: {}", run.stderr());
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// `grail run --resume dir` to its end; what it said.
fn resume(dir: &Path) -> String {
    let out = succeeds(Command::new(GRAIL).args(["run", "--resume"]).arg(dir));
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

fn same(a: &Path, b: &Path) {
    for f in ["trials.csv", "eval.csv"] {
        assert!(read(a, f) == read(b, f), "{f} differs after resuming");
    }
    assert!(
        !b.join("checkpoint.bin").exists(),
        "a finished run keeps no checkpoint"
    );
}

#[test]
fn a_run_killed_twice_resumes_to_the_bytes_of_one_never_stopped() {
    let dir = scratch("killed");
    let whole = dir.join("whole");
    never_stopped(&whole);
    let run = dir.join("run");
    let p = start(&run, &dir.join("first.log"));
    under_way(&run, &p);
    std::thread::sleep(Duration::from_millis(300));
    p.signal("KILL");
    let (code, _) = p.exit();
    assert_eq!(code, None, "killed by the signal");
    assert!(
        !run.join("summary.json").exists(),
        "it finished before the kill"
    );
    // Killed again while resuming, then resumed to the end.
    let mut c = Command::new(GRAIL);
    c.args(["run", "--quiet", "--checkpoint-every", "0", "--resume"])
        .arg(&run);
    let p = Proc::start(c, dir.join("second.log"), "grail run --resume");
    p.wait_for("resuming", Duration::from_secs(60));
    std::thread::sleep(Duration::from_millis(300));
    p.signal("KILL");
    let _ = p.exit();
    let said = resume(&run);
    assert!(said.contains("resuming"), "{said}");
    same(&whole, &run);
}

#[test]
fn sigterm_stops_a_run_with_143_and_it_resumes() {
    let dir = scratch("term");
    let whole = dir.join("whole");
    never_stopped(&whole);
    let run = dir.join("run");
    let p = start(&run, &dir.join("run.log"));
    under_way(&run, &p);
    let t = Instant::now();
    p.signal("TERM");
    let (code, err) = p.exit();
    eprintln!("stopped {:?} after SIGTERM", t.elapsed());
    assert_eq!(code, Some(143), "{err}");
    assert!(err.contains("checkpoint saved"), "{err}");
    assert!(err.contains("--resume"), "{err}");
    resume(&run);
    same(&whole, &run);
    // A finished run is left as it is.
    assert!(resume(&run).contains("finished run"));
}

#[test]
fn a_torn_checkpoint_is_refused_naming_the_file() {
    let dir = scratch("torn");
    let run = dir.join("run");
    let p = start(&run, &dir.join("run.log"));
    under_way(&run, &p);
    p.signal("TERM");
    let _ = p.exit();
    let path = run.join("checkpoint.bin");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let out = Command::new(GRAIL)
        .args(["run", "--quiet", "--resume"])
        .arg(&run)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("checkpoint.bin") && err.contains("truncated or damaged"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !run.join("trials.csv").exists(),
        "nothing written from a torn checkpoint"
    );
}

#[test]
fn an_interrupted_sweep_goes_on_from_its_checkpoints() {
    let dir = scratch("sweep");
    let sweep = |out: &Path| {
        let mut c = Command::new(GRAIL);
        c.args(["sweep", "--scenario", "interdependent", "--selectors"])
            .args(["m-grail,c-grail", "--seeds", "3", "--trials", "4000"])
            .args(["--jobs", "2", "--out"])
            .arg(out);
        c
    };
    let whole = dir.join("whole");
    succeeds(&mut sweep(&whole));
    let out = dir.join("run");
    let p = Proc::start(sweep(&out), dir.join("sweep.log"), "grail sweep");
    let config = out.join("m-grail/seed-3/config.toml");
    let deadline = Instant::now() + Duration::from_secs(60);
    while !config.is_file() {
        assert!(Instant::now() < deadline, "{}", p.stderr());
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(200));
    p.signal("TERM");
    let (code, err) = p.exit();
    assert_eq!(code, Some(143), "{err}");
    let saved = ["m-grail", "c-grail"]
        .iter()
        .filter(|s| out.join(s).join("seed-3/checkpoint.bin").is_file())
        .count();
    assert!(saved > 0, "no run was checkpointed: {err}");
    succeeds(&mut sweep(&out));
    for s in ["m-grail", "c-grail"] {
        same(&whole.join(s).join("seed-3"), &out.join(s).join("seed-3"));
    }
}
