//! What the integration tests that start real processes share: the short
//! run they all compare against (its headless records), scratch folders,
//! and a child process whose stderr goes to a file, waited for with a
//! deadline and killed if the test ends early (a failed assertion, a panic).
// Each test binary uses part of this module.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

/// The short run every role test makes: 200 trials, evaluated twice.
pub const TRIALS: &str = "200";
pub const EVERY: &str = "evaluation.every=100";

/// Run `command` from the crate root to its end; it must succeed (else its
/// stderr is the failure message).
pub fn succeeds(command: &mut Command) -> Output {
    let out = command
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A fresh folder for this test binary and process.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "grail-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `sim.<trials>.ckpt`: the sim has saved the run (the folder also holds
/// each role's `.lock`).
pub fn is_sim_checkpoint(file: &str) -> bool {
    file.starts_with("sim.") && file.ends_with(".ckpt")
}

/// Wait until the sim keeping its state in `state` has saved a checkpoint
/// (every role has then saved too: the run is under way); panic with
/// `p`'s stderr so far if it has not within two minutes.
pub fn under_way(state: &Path, p: &Proc) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while !std::fs::read_dir(state)
        .into_iter()
        .flatten()
        .flatten()
        .any(|e| is_sim_checkpoint(&e.file_name().to_string_lossy()))
    {
        assert!(Instant::now() < deadline, "not under way: {}", p.stderr());
        std::thread::sleep(Duration::from_millis(20));
    }
}

pub fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}/{file}: {e}", dir.display()))
}

/// The headless run of seed `seed` (`grail run`), computed once per seed.
pub fn headless(seed: u64) -> PathBuf {
    static RUNS: OnceLock<Mutex<Vec<(u64, PathBuf)>>> = OnceLock::new();
    let mut runs = RUNS.get_or_init(Default::default).lock().unwrap();
    if let Some((_, p)) = runs.iter().find(|(s, _)| *s == seed) {
        return p.clone();
    }
    let dir = scratch(&format!("headless-{seed}"));
    succeeds(
        Command::new(env!("CARGO_BIN_EXE_grail"))
            .args(["run", "--seed", &seed.to_string()])
            .args(["--trials", TRIALS, "--set", EVERY])
            .args(["--scenario", "interdependent", "--quiet", "--out"])
            .arg(&dir),
    );
    runs.push((seed, dir.clone()));
    dir
}

/// `run`'s trials.csv and eval.csv are the headless run's, byte for byte.
pub fn same_records(run: &Path, seed: u64) {
    let h = headless(seed);
    for f in ["trials.csv", "eval.csv"] {
        assert!(
            read(run, f) == read(&h, f),
            "{f} of {} differs from the headless run",
            run.display()
        );
    }
    assert!(run.join("summary.json").is_file());
}

/// A Zenoh session of the test itself, on the run's network.
pub fn probe_session(rt: &tokio::runtime::Runtime, port: u16) -> zenoh::Session {
    rt.block_on(async {
        let mut c = zenoh::Config::default();
        c.insert_json5("mode", "\"peer\"").unwrap();
        c.insert_json5("scouting/multicast/enabled", "false")
            .unwrap();
        c.insert_json5("listen/endpoints", "[\"tcp/127.0.0.1:0\"]")
            .unwrap();
        c.insert_json5("connect/endpoints", &format!("[\"tcp/127.0.0.1:{port}\"]"))
            .unwrap();
        zenoh::open(c).await.unwrap()
    })
}

pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

/// How long a process may take to finish before the test calls it hung.
const DEADLINE: Duration = Duration::from_secs(180);

pub struct Proc {
    child: Child,
    log: PathBuf,
    name: String,
}

impl Proc {
    /// Start `command` from the crate root, its stderr into `log`.
    pub fn start(mut command: Command, log: PathBuf, name: &str) -> Proc {
        let child = command
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).unwrap())
            .spawn()
            .unwrap();
        Proc {
            child,
            log,
            name: name.into(),
        }
    }

    /// What the process has written to stderr so far.
    pub fn stderr(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// Wait until the process has written `needle` to stderr; panic with
    /// its stderr so far if it has not within `within`.
    pub fn wait_for(&self, needle: &str, within: Duration) {
        let deadline = Instant::now() + within;
        while !self.stderr().contains(needle) {
            assert!(
                Instant::now() < deadline,
                "{} did not say {needle:?} within {within:?}:\n{}",
                self.name,
                self.stderr()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Send `signal` ("TERM", "INT") to the process, as `kill -s` does.
    pub fn signal(&self, signal: &str) {
        let pid = self.child.id().to_string();
        let sent = Command::new("kill")
            .args(["-s", signal, &pid])
            .status()
            .unwrap();
        assert!(sent.success(), "kill -s {signal} {pid}");
    }

    /// Wait for the process to exit; its exit code (none if killed by a
    /// signal it did not handle) and its stderr.
    pub fn exit(mut self) -> (Option<i32>, String) {
        let deadline = Instant::now() + DEADLINE;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return (status.code(), self.stderr());
            }
            assert!(
                Instant::now() < deadline,
                "{} hangs:\n{}",
                self.name,
                self.stderr()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Wait for a clean exit; its stderr.
    pub fn finish(mut self) -> String {
        let deadline = Instant::now() + DEADLINE;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                let err = self.stderr();
                assert!(status.success(), "{} failed:\n{err}", self.name);
                return err;
            }
            assert!(
                Instant::now() < deadline,
                "{} hangs:\n{}",
                self.name,
                self.stderr()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Every scenario file the repository ships (assets/scenarios/ and the
/// second layout's copies), as paths from the crate root, sorted.
pub fn shipped_scenarios() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in ["assets/scenarios", "assets/layout/second"] {
        walk(&root.join(dir), &mut out);
    }
    out.sort();
    out.into_iter()
        .map(|p| p.strip_prefix(root).unwrap().to_path_buf())
        .collect()
}
