//! A run's output folder: `config.toml`, `trials.csv`, `eval.csv`, `summary.json`.
//!
//! `config.toml` is the resolved configuration and reruns the same run.
//! `summary.json` is written last: a folder without it is an unfinished run.
//! The CSV files hold no times, so the same inputs give identical bytes.

use super::config::Experiment;
use super::records::{EvalRecord, TrialRecord};
use super::summary::Summary;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

pub const CONFIG: &str = "config.toml";
pub const TRIALS: &str = "trials.csv";
pub const EVAL: &str = "eval.csv";
pub const SUMMARY: &str = "summary.json";

pub struct RunFolder {
    pub dir: PathBuf,
}

impl RunFolder {
    /// Create (or reuse) `dir` for a run.
    pub fn create(dir: &Path) -> io::Result<Self> {
        fs::create_dir_all(dir)?;
        let _ = fs::remove_file(dir.join(SUMMARY));
        Ok(RunFolder {
            dir: dir.to_path_buf(),
        })
    }

    /// Has the run in `dir` finished?
    pub fn is_complete(dir: &Path) -> bool {
        dir.join(SUMMARY).is_file()
    }

    pub fn write_all(
        &self,
        x: &Experiment,
        trials: &[TrialRecord],
        evals: &[EvalRecord],
        summary: &Summary,
    ) -> io::Result<()> {
        fs::write(self.dir.join(CONFIG), x.to_toml())?;
        write_csv(
            &self.dir.join(TRIALS),
            TrialRecord::HEADER,
            trials.iter().map(TrialRecord::csv),
        )?;
        write_csv(
            &self.dir.join(EVAL),
            EvalRecord::HEADER,
            evals.iter().map(EvalRecord::csv),
        )?;
        let json = serde_json::to_string_pretty(summary).map_err(io::Error::other)?;
        fs::write(self.dir.join(SUMMARY), json + "\n")
    }
}

fn write_csv(path: &Path, header: &str, rows: impl Iterator<Item = String>) -> io::Result<()> {
    let mut w = io::BufWriter::new(fs::File::create(path)?);
    writeln!(w, "{header}")?;
    for r in rows {
        writeln!(w, "{r}")?;
    }
    w.flush()
}

/// Read `trials.csv` back (for reports and tests).
pub fn read_trials(path: &Path) -> io::Result<Vec<TrialRecord>> {
    let text = fs::read_to_string(path)?;
    let bad = |line: usize| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: line {line} is malformed", path.display()),
        )
    };
    text.lines()
        .enumerate()
        .skip(1)
        .map(|(i, l)| {
            let f: Vec<&str> = l.split(',').collect();
            if f.len() != 9 {
                return Err(bad(i + 1));
            }
            let p = |s: &str| s.parse::<f64>().map_err(|_| bad(i + 1));
            let u = |s: &str| s.parse::<usize>().map_err(|_| bad(i + 1));
            Ok(TrialRecord {
                trial: u(f[0])?,
                epoch: u(f[1])?,
                goal: f[2].to_string(),
                state: f[3].to_string(),
                success: f[4] == "1",
                steps: u(f[5])?,
                competence: p(f[6])?,
                intrinsic_reward: p(f[7])?,
                wasted: f[8] == "1",
            })
        })
        .collect()
}

/// Read `eval.csv` back.
pub fn read_evals(path: &Path) -> io::Result<Vec<EvalRecord>> {
    let text = fs::read_to_string(path)?;
    let bad = |line: usize| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: line {line} is malformed", path.display()),
        )
    };
    text.lines()
        .enumerate()
        .skip(1)
        .map(|(i, l)| {
            let f: Vec<&str> = l.split(',').collect();
            if f.len() != 3 {
                return Err(bad(i + 1));
            }
            Ok(EvalRecord {
                trial: f[0].parse().map_err(|_| bad(i + 1))?,
                goal: f[1].to_string(),
                performance: f[2].parse().map_err(|_| bad(i + 1))?,
            })
        })
        .collect()
}
