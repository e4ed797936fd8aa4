//! `grail launch`: start the roles of one run as separate OS processes from
//! a launch file, prefix their output by role, and stop them all together.
//!
//! A launch file (`deploy/launch/*.toml`) lists the processes: which role,
//! which goals an expert process hosts, where each listens or connects. The
//! run flags (scenario, selector, seed, trials, overrides) are given once on
//! the command line and passed to every process, so they cannot disagree.
//! When one process fails, or on Ctrl-C, the others are stopped.

use super::cli::RunFlags;
use anyhow::{Context, Result, anyhow, bail};
use serde::Deserialize;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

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
}

impl LaunchFile {
    pub fn parse(text: &str, name: &str) -> Result<LaunchFile> {
        let f: LaunchFile =
            toml::from_str(text).map_err(|e| anyhow!("{name}: {}", e.message().trim()))?;
        if !f.processes.iter().any(|p| p.role == Role::Selector)
            || !f.processes.iter().any(|p| p.role == Role::Sim)
        {
            bail!("{name}: a launch file needs one `sim` and one `selector` process");
        }
        Ok(f)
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

fn kill_all(children: &mut [(String, Child)]) {
    for (_, c) in children.iter_mut() {
        let _ = c.kill();
    }
    for (_, c) in children.iter_mut() {
        let _ = c.wait();
    }
}

/// Start every process, forward their output prefixed by role, and wait.
/// Fails (after stopping the rest) as soon as one process fails, or when
/// `stop` is raised (Ctrl-C).
pub fn launch(commands: Vec<(String, PathBuf, Vec<String>)>, stop: Arc<AtomicBool>) -> Result<()> {
    let width = commands.iter().map(|c| c.0.len()).max().unwrap_or(0);
    let mut children: Vec<(String, Child)> = Vec::new();
    for (label, bin, args) in commands {
        let spawned = Command::new(&bin)
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn();
        let mut child = match spawned {
            Ok(c) => c,
            Err(e) => {
                kill_all(&mut children);
                bail!("cannot start {} ({label}): {e}", bin.display());
            }
        };
        let prefix = format!("[{label:>width$}]");
        if let Some(out) = child.stdout.take() {
            let p = prefix.clone();
            std::thread::spawn(move || {
                BufReader::new(out)
                    .lines()
                    .map_while(Result::ok)
                    .for_each(|l| println!("{p} {l}"))
            });
        }
        if let Some(err) = child.stderr.take() {
            let p = prefix.clone();
            std::thread::spawn(move || {
                BufReader::new(err)
                    .lines()
                    .map_while(Result::ok)
                    .for_each(|l| eprintln!("{p} {l}"))
            });
        }
        children.push((label, child));
    }
    loop {
        if stop.load(Ordering::SeqCst) {
            kill_all(&mut children);
            bail!("interrupted: stopped every process");
        }
        let mut running = 0;
        for i in 0..children.len() {
            match children[i].1.try_wait()? {
                None => running += 1,
                Some(status) if status.success() => {}
                Some(status) => {
                    let label = children[i].0.clone();
                    kill_all(&mut children);
                    bail!("{label} exited with {status}: stopped the others");
                }
            }
        }
        if running == 0 {
            return Ok(());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            "secure = \"certs\"\n[[process]]\nrole = \"selector\"\n[[process]]\nrole = \"sim\"\n",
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
    }
}
