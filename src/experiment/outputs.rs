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

    /// Undo [`create`](Self::create) and [`write_config`](Self::write_config)
    /// for a folder that this run made and then could not start in: its
    /// `config.toml` goes, and the folder too if nothing else is in it.
    pub fn discard_unstarted(dir: &Path) {
        let _ = fs::remove_file(dir.join(CONFIG));
        let _ = fs::remove_dir(dir);
    }

    /// Has the run in `dir` finished?
    pub fn is_complete(dir: &Path) -> bool {
        dir.join(SUMMARY).is_file()
    }

    /// The first of a run's records (`summary.json`, `trials.csv`,
    /// `eval.csv`) that `dir` already holds, if any.
    pub fn records_in(dir: &Path) -> Option<&'static str> {
        [SUMMARY, TRIALS, EVAL]
            .into_iter()
            .find(|f| dir.join(f).exists())
    }

    /// Write `config.toml` (at the start, so that a killed run can be resumed).
    pub fn write_config(&self, x: &Experiment) -> io::Result<()> {
        fs::write(self.dir.join(CONFIG), x.to_toml())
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

/// Read a CSV file written by [`RunFolder`]: skip the header, split each row
/// into `fields` fields and parse it; a row that does not parse names its line.
fn read_csv<T>(
    path: &Path,
    fields: usize,
    parse: impl Fn(&[&str]) -> Option<T>,
) -> io::Result<Vec<T>> {
    let text = fs::read_to_string(path)
        .map_err(|e| io::Error::new(e.kind(), format!("cannot read {}: {e}", path.display())))?;
    text.lines()
        .enumerate()
        .skip(1)
        .map(|(i, l)| {
            let f: Vec<&str> = l.split(',').collect();
            (f.len() == fields)
                .then(|| parse(&f))
                .flatten()
                .ok_or_else(|| {
                    io::Error::new(
                        io::ErrorKind::InvalidData,
                        format!("{}: line {} is malformed", path.display(), i + 1),
                    )
                })
        })
        .collect()
}

/// Read `trials.csv` back (for reports and tests).
pub fn read_trials(path: &Path) -> io::Result<Vec<TrialRecord>> {
    read_csv(path, 10, |f| {
        Some(TrialRecord {
            trial: f[0].parse().ok()?,
            epoch: f[1].parse().ok()?,
            goal: f[2].to_string(),
            state: f[3].to_string(),
            success: f[4] == "1",
            steps: f[5].parse().ok()?,
            competence: f[6].parse().ok()?,
            intrinsic_reward: f[7].parse().ok()?,
            wasted: f[8] == "1",
            shortcut: f[9] == "1",
        })
    })
}

/// Read `eval.csv` back.
pub fn read_evals(path: &Path) -> io::Result<Vec<EvalRecord>> {
    read_csv(path, 3, |f| {
        Some(EvalRecord {
            trial: f[0].parse().ok()?,
            goal: f[1].to_string(),
            performance: f[2].parse().ok()?,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_rows_round_trip_and_bad_rows_name_their_line() {
        let dir = std::env::temp_dir().join(format!("grail-outputs-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let rows = vec![EvalRecord {
            trial: 40,
            goal: "a".into(),
            performance: 0.7,
        }];
        let p = dir.join(EVAL);
        write_csv(&p, EvalRecord::HEADER, rows.iter().map(EvalRecord::csv)).unwrap();
        assert_eq!(read_evals(&p).unwrap(), rows);
        fs::write(&p, "trial,goal,performance\n40,a,0.7\n41,b,x\n").unwrap();
        let e = read_evals(&p).unwrap_err().to_string();
        assert!(e.contains("line 3"), "{e}");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_unstarted_folder_is_discarded_but_a_folder_holding_more_is_kept() {
        let base = std::env::temp_dir().join(format!("grail-unstarted-{}", std::process::id()));
        let (empty, kept) = (base.join("empty"), base.join("kept"));
        for d in [&empty, &kept] {
            fs::create_dir_all(d).unwrap();
            fs::write(d.join(CONFIG), "x").unwrap();
        }
        fs::write(kept.join("notes.txt"), "mine").unwrap();
        RunFolder::discard_unstarted(&empty);
        RunFolder::discard_unstarted(&kept);
        assert!(!empty.exists());
        assert!(kept.join("notes.txt").is_file() && !kept.join(CONFIG).exists());
        let _ = fs::remove_dir_all(&base);
    }
}
