//! `grail launch`: start the roles of one run as separate OS processes from
//! a launch file, prefix their output by role, and stop them all together.
//!
//! A launch file (`deploy/launch/*.toml`) lists the processes: which role,
//! which goals an expert process hosts, where each listens or connects. The
//! run flags (scenario, selector, seed, trials, overrides) are given once on
//! the command line and passed to every process, so they cannot disagree.
//! A process that dies is started again (`--restarts N`, with backoff); on
//! SIGINT or SIGTERM every process gets SIGTERM and a grace period.

use super::cli::RunFlags;
use crate::experiment::config::Experiment;
use anyhow::{Context, Result, anyhow, bail};
use serde::Deserialize;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::{Duration, Instant};

/// The launch file shipped in `deploy/launch/local.toml`.
pub const DEFAULT: &str = include_str!("../../deploy/launch/local.toml");

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Sim,
    Expert,
    Selector,
}

/// One process of a launch file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessSpec {
    pub role: Role,
    /// Expert processes: the goals hosted, `a,b,c` (default all).
    #[serde(default)]
    pub goals: Option<String>,
    #[serde(default)]
    pub listen: Vec<String>,
    #[serde(default)]
    pub connect: Vec<String>,
    /// `peer` (default) or `client`.
    #[serde(default)]
    pub mode: Option<String>,
    /// Further flags for this process.
    #[serde(default)]
    pub args: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    /// Run id (default: `launch-<pid>`).
    #[serde(default)]
    pub run: Option<String>,
    /// Pass `--no-multicast` to every process.
    #[serde(default)]
    pub no_multicast: bool,
    /// Pass `--secure DIR` to every process (the certificates of `grail
    /// certs`; the roles then meet at a `grail router --secure`).
    #[serde(default)]
    pub secure: Option<PathBuf>,
    #[serde(rename = "process")]
    pub processes: Vec<ProcessSpec>,
    /// The file's name, for messages.
    #[serde(skip)]
    pub name: String,
}

impl LaunchFile {
    pub fn parse(text: &str, name: &str) -> Result<LaunchFile> {
        let mut f: LaunchFile =
            toml::from_str(text).map_err(|e| anyhow!("{name}: {}", e.message().trim()))?;
        let count = |role| f.processes.iter().filter(|p| p.role == role).count();
        if count(Role::Sim) != 1 || count(Role::Selector) != 1 || count(Role::Expert) == 0 {
            bail!(
                "{name}: a launch file needs exactly one `sim`, exactly one `selector` and at \
                 least one `expert` process (it has {}, {} and {})",
                count(Role::Sim),
                count(Role::Selector),
                count(Role::Expert)
            );
        }
        f.name = name.to_string();
        Ok(f)
    }

    /// Check that the expert processes host every goal of `x` once: a goal
    /// nobody hosts would leave the sim waiting for it, and one hosted twice
    /// would have two processes answer for it.
    pub fn check(&self, x: &Experiment) -> Result<()> {
        let name = &self.name;
        for p in &self.processes {
            super::session::endpoints("listen", &p.listen)
                .and_then(|()| super::session::endpoints("connect", &p.connect))
                .map_err(|e| anyhow!("{name}: {e:#}"))?;
        }
        let goals = x.goals();
        let mut host: Vec<Option<usize>> = vec![None; goals.len()];
        let experts = self.processes.iter().filter(|p| p.role == Role::Expert);
        for (i, p) in experts.enumerate() {
            // Split as the expert's `--goals` is (clap's `,` delimiter).
            let list: Vec<String> = match &p.goals {
                Some(g) => g.split(',').map(str::to_string).collect(),
                None => Vec::new(),
            };
            let hosted = super::cli::hosted_goals(x, &list)
                .map_err(|e| anyhow!("{name}: expert process {}: {e:#}", i + 1))?;
            for g in hosted {
                if let Some(j) = host[g].replace(i) {
                    bail!(
                        "{name}: goal `{}` is hosted by expert processes {} and {}",
                        goals[g],
                        j + 1,
                        i + 1
                    );
                }
            }
        }
        let missing: Vec<&str> = (0..host.len())
            .filter(|&g| host[g].is_none())
            .map(|g| goals[g].as_str())
            .collect();
        if !missing.is_empty() {
            bail!(
                "{name}: no expert process hosts goal(s) {} of {}",
                missing.join(", "),
                x.file.name
            );
        }
        Ok(())
    }

    pub fn load(path: Option<&Path>) -> Result<LaunchFile> {
        match path {
            None => LaunchFile::parse(DEFAULT, "deploy/launch/local.toml (shipped)"),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("cannot read {}", p.display()))?;
                LaunchFile::parse(&text, &p.display().to_string())
            }
        }
    }

    /// Program name and arguments of every process.
    pub fn commands(
        &self,
        run: &RunFlags,
        out: &Path,
        bin_dir: &Path,
    ) -> Vec<(String, PathBuf, Vec<String>)> {
        let id = self
            .run
            .clone()
            .unwrap_or_else(|| format!("launch-{}", std::process::id()));
        let mut common = run.to_args();
        common.extend(["--run".into(), id]);
        if self.no_multicast {
            common.push("--no-multicast".into());
        }
        if let Some(dir) = &self.secure {
            common.extend(["--secure".into(), dir.display().to_string()]);
        }
        self.processes
            .iter()
            .map(|p| {
                let (bin, mut label) = match p.role {
                    Role::Sim => ("grail-sim", "sim".to_string()),
                    Role::Expert => ("grail-expert", "expert".to_string()),
                    Role::Selector => ("grail-selector", "selector".to_string()),
                };
                let mut args = common.clone();
                for l in &p.listen {
                    args.extend(["--listen".into(), l.clone()]);
                }
                for c in &p.connect {
                    args.extend(["--connect".into(), c.clone()]);
                }
                if let Some(m) = &p.mode {
                    args.extend(["--mode".into(), m.clone()]);
                }
                if let Some(g) = &p.goals {
                    args.extend(["--goals".into(), g.clone()]);
                    label = format!("expert {g}");
                }
                if p.role == Role::Selector {
                    args.extend(["--out".into(), out.display().to_string()]);
                }
                args.extend(p.args.iter().cloned());
                (label, bin_dir.join(bin), args)
            })
            .collect()
    }
}

/// How `grail launch` looks after its processes.
#[derive(Debug, Clone, Copy)]
pub struct Supervision {
    /// Restarts allowed per process before the run is stopped.
    pub restarts: u32,
    /// How long processes have to exit after SIGTERM before SIGKILL.
    pub grace: Duration,
}

/// The wait before restart `n` (1-based): 0.5 s, 1 s, 2 s, … at most 8 s.
fn backoff(n: u32) -> Duration {
    Duration::from_millis(500 << n.saturating_sub(1).min(4))
}

/// One process of the run and how it stands.
struct Supervised {
    label: String,
    bin: PathBuf,
    args: Vec<String>,
    child: Option<Child>,
    restarts: u32,
    /// Restart it at this time (it died and has restarts left).
    due: Option<Instant>,
    finished: bool,
    /// The threads forwarding its output; they end when it exits.
    readers: Vec<std::thread::JoinHandle<()>>,
}

/// Copy a role's output line by line to ours, each line after `prefix`.
/// Once ours is closed (`grail launch | head`) the lines are still read,
/// and dropped: a role must never find its own output blocked or broken.
fn forward<W: Write>(from: impl std::io::Read, prefix: &str, to: impl Fn() -> W) {
    let mut open = true;
    for line in BufReader::new(from).lines().map_while(Result::ok) {
        open = open && writeln!(to(), "{prefix} {line}").is_ok();
    }
}

impl Supervised {
    /// Start the process, its output forwarded with `prefix`.
    fn start(&mut self, prefix: &str) -> Result<()> {
        let mut child = Command::new(&self.bin)
            .args(&self.args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("cannot start {} ({})", self.bin.display(), self.label))?;
        if let Some(out) = child.stdout.take() {
            let p = prefix.to_string();
            self.readers.push(std::thread::spawn(move || {
                forward(out, &p, std::io::stdout)
            }));
        }
        if let Some(err) = child.stderr.take() {
            let p = prefix.to_string();
            self.readers.push(std::thread::spawn(move || {
                forward(err, &p, std::io::stderr)
            }));
        }
        self.child = Some(child);
        Ok(())
    }
}

/// SIGTERM every running process, wait up to `grace` for them to exit,
/// then SIGKILL the rest.
fn stop_all(procs: &mut [Supervised], grace: Duration) {
    for c in procs.iter_mut().filter_map(|p| p.child.as_mut()) {
        if let Ok(pid) = i32::try_from(c.id()) {
            // SAFETY: kill(2) with a pid of a child this process started
            // and has not reaped yet; it touches no memory.
            unsafe {
                libc::kill(pid, libc::SIGTERM);
            }
        }
    }
    let deadline = Instant::now() + grace;
    for c in procs.iter_mut().filter_map(|p| p.child.as_mut()) {
        while Instant::now() < deadline && matches!(c.try_wait(), Ok(None)) {
            std::thread::sleep(Duration::from_millis(20));
        }
        if matches!(c.try_wait(), Ok(None)) {
            let _ = c.kill();
        }
        let _ = c.wait();
    }
    flush(procs);
}

/// Once every process has exited: wait for their last output lines to be
/// forwarded (each reader ends at its pipe's end).
fn flush(procs: &mut [Supervised]) {
    for p in procs.iter_mut() {
        for r in p.readers.drain(..) {
            let _ = r.join();
        }
    }
}

/// Start every process, forward their output prefixed by role, and wait for
/// all to finish. A process that dies is started again with the same command
/// line, after a backoff, up to `s.restarts` times (its state and the run's
/// rollback make the records those of an uninterrupted run); past that the
/// run is stopped. `stop` (a SIGINT or SIGTERM, by number) is forwarded as
/// SIGTERM, with `s.grace` before SIGKILL.
pub fn launch(
    commands: Vec<(String, PathBuf, Vec<String>)>,
    stop: Arc<AtomicI32>,
    s: Supervision,
) -> Result<()> {
    let width = commands.iter().map(|c| c.0.len()).max().unwrap_or(0);
    let prefix = |label: &str| format!("[{label:>width$}]");
    let mut procs: Vec<Supervised> = commands
        .into_iter()
        .map(|(label, bin, args)| Supervised {
            label,
            bin,
            args,
            child: None,
            restarts: 0,
            due: None,
            finished: false,
            readers: Vec::new(),
        })
        .collect();
    for i in 0..procs.len() {
        let p = prefix(&procs[i].label);
        if let Err(e) = procs[i].start(&p) {
            stop_all(&mut procs, s.grace);
            return Err(e);
        }
    }
    loop {
        let signal = stop.load(Ordering::SeqCst);
        if signal != 0 {
            eprintln!(
                "grail launch: stopping every process (SIGTERM, {:?} grace)",
                s.grace
            );
            stop_all(&mut procs, s.grace);
            return Err(super::cli::Stopped(signal).into());
        }
        for i in 0..procs.len() {
            let p = &mut procs[i];
            if let Some(c) = p.child.as_mut()
                && let Some(status) = c.try_wait()?
            {
                p.child = None;
                if status.success() {
                    p.finished = true;
                    continue;
                }
                if p.restarts >= s.restarts {
                    let label = p.label.clone();
                    stop_all(&mut procs, s.grace);
                    bail!(
                        "{label} exited with {status} and has had its {} restarts: stopped the run",
                        s.restarts
                    );
                }
                p.restarts += 1;
                let wait = backoff(p.restarts);
                eprintln!(
                    "grail launch: {} exited with {status}; starting it again in {wait:?} (restart {} of {})",
                    p.label, p.restarts, s.restarts
                );
                p.due = Some(Instant::now() + wait);
            }
            if p.due.is_some_and(|t| Instant::now() >= t) {
                p.due = None;
                let pre = prefix(&p.label);
                if let Err(e) = procs[i].start(&pre) {
                    stop_all(&mut procs, s.grace);
                    return Err(e);
                }
            }
        }
        if procs.iter().all(|p| p.finished) {
            flush(&mut procs);
            return Ok(());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A writer that keeps what it is given, or refuses everything (a
    /// closed pipe).
    #[derive(Clone)]
    struct Sink(std::rc::Rc<std::cell::RefCell<Vec<u8>>>, bool);

    impl Write for Sink {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.1 {
                return Err(std::io::ErrorKind::BrokenPipe.into());
            }
            self.0.borrow_mut().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn output_is_forwarded_by_line_and_read_to_the_end_once_ours_is_closed() {
        let kept = Sink(Default::default(), false);
        forward(&b"one\ntwo\n"[..], "sim", || kept.clone());
        assert_eq!(kept.0.borrow().as_slice(), b"sim one\nsim two\n");
        // Ours closed: no panic, and the role's output is read to its end
        // (a reader that stopped would leave the role blocked on a full pipe).
        let mut role = std::io::Cursor::new("line\n".repeat(100_000).into_bytes());
        let tries = std::cell::Cell::new(0);
        forward(&mut role, "sim", || {
            tries.set(tries.get() + 1);
            Sink(Default::default(), true)
        });
        assert_eq!(role.position() as usize, role.get_ref().len());
        assert_eq!(tries.get(), 1, "went on writing to a closed output");
    }

    #[test]
    fn the_shipped_file_starts_four_processes_with_the_same_run_flags() {
        let f = LaunchFile::load(None).unwrap();
        let run = RunFlags {
            seed: Some(3),
            trials: Some(10),
            ..Default::default()
        };
        let cmds = f.commands(&run, Path::new("runs/x"), Path::new("/bin"));
        assert_eq!(cmds.len(), 4);
        let labels: Vec<&str> = cmds.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(labels, ["selector", "expert a,b,c", "expert d,e,f", "sim"]);
        for (_, bin, args) in &cmds {
            assert!(
                bin.to_string_lossy().starts_with("/bin/grail-"),
                "{}",
                bin.display()
            );
            let at = args.iter().position(|a| a == "--seed").unwrap();
            assert_eq!(args[at + 1], "3");
            assert!(args.contains(&"--no-multicast".to_string()));
        }
        assert!(
            cmds[0]
                .2
                .windows(2)
                .any(|w| w[0] == "--out" && w[1] == "runs/x")
        );
    }

    #[test]
    fn a_secure_launch_file_passes_its_certificates_to_every_process() {
        let f = LaunchFile::parse(
            "secure = \"certs\"\n[[process]]\nrole = \"selector\"\n[[process]]\nrole = \"sim\"\n\
             [[process]]\nrole = \"expert\"\n",
            "s.toml",
        )
        .unwrap();
        let cmds = f.commands(&RunFlags::default(), Path::new("o"), Path::new("/bin"));
        for (_, _, args) in &cmds {
            assert!(
                args.windows(2)
                    .any(|w| w[0] == "--secure" && w[1] == "certs")
            );
        }
    }

    #[test]
    fn bad_launch_files_are_refused_by_name() {
        let e = LaunchFile::parse("[[process]]\nrole = \"sim\"\n", "l.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("l.toml") && e.contains("selector"), "{e}");
        let e = LaunchFile::parse("[[process]]\nrole = \"robot\"\n", "l.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("l.toml"), "{e}");
        let two = "[[process]]\nrole = \"sim\"\n[[process]]\nrole = \"sim\"\n\
                   [[process]]\nrole = \"selector\"\n[[process]]\nrole = \"expert\"\n";
        let e = LaunchFile::parse(two, "l.toml").unwrap_err().to_string();
        assert!(
            e.contains("exactly one `sim`") && e.contains("has 2, 1 and 1"),
            "{e}"
        );
    }

    #[test]
    fn the_experts_of_a_launch_file_host_every_goal_once() {
        let x = RunFlags::default().experiment().unwrap(); // goals a to f
        let file = |experts: &[&str]| {
            let mut t =
                "[[process]]\nrole = \"sim\"\n[[process]]\nrole = \"selector\"\n".to_string();
            for g in experts {
                t += &format!("[[process]]\nrole = \"expert\"\ngoals = \"{g}\"\n");
            }
            LaunchFile::parse(&t, "l.toml").unwrap()
        };
        LaunchFile::load(None).unwrap().check(&x).unwrap();
        file(&["a, b,c", "d,e,f"]).check(&x).unwrap();
        // ... and the expert reads that list as clap splits it, " b" too.
        let split: Vec<String> = "a, b,c".split(',').map(str::to_string).collect();
        assert_eq!(
            super::super::cli::hosted_goals(&x, &split).unwrap(),
            vec![0, 1, 2]
        );
        for (experts, says) in [
            (&["a,b"][..], "no expert process hosts goal(s) c, d, e, f"),
            (
                &["a,b,c", "c,d,e,f"][..],
                "goal `c` is hosted by expert processes 1 and 2",
            ),
            (
                &["a,b,c,d,e,zz"][..],
                "expert process 1: --goals: no goal `zz`",
            ),
        ] {
            let e = file(experts).check(&x).unwrap_err().to_string();
            assert!(e.starts_with("l.toml: ") && e.contains(says), "{e}");
        }
        let mut bad = file(&["a,b,c,d,e,f"]);
        bad.processes[0].connect = vec!["bogus".into()];
        let e = bad.check(&x).unwrap_err().to_string();
        assert!(
            e.contains("l.toml: connect bogus: not a Zenoh endpoint"),
            "{e}"
        );
    }
}
