//! What a role keeps on disk so that a run survives the death of any of its
//! processes (docs/design.md, "Checkpoints and rollback").
//!
//! Each role saves what it owns when the sim asks (`StateOp::Save` at a trial
//! boundary) into `<state dir>/<name>.<done>.ckpt`, framed, checksummed and
//! written atomically as every grail checkpoint is
//! ([`crate::experiment::checkpoint`]), and keeps two: the one being made and
//! the last one every role had made (the sim says which). The sim saves its
//! own last, once every other role has answered: the sim's newest file is
//! the trial boundary the whole run can go back to.

use crate::experiment::checkpoint::{self, CheckpointError};
use crate::experiment::config::Experiment;
use anyhow::{Context, Result};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where roles keep their state when `--state` is not given: a folder per
/// run id under the system's temporary folder.
pub fn default_dir(run: &str) -> PathBuf {
    std::env::temp_dir().join("grail-state").join(run)
}

/// One role's (or one goal's expert's) checkpoints.
#[derive(Debug, Clone)]
pub struct Store {
    dir: PathBuf,
    name: String,
    /// The run's resolved configuration: a file of another run is refused.
    config: String,
    /// `<name>.lock`, locked while this process holds the role: two
    /// processes playing one role of one run id would overwrite each
    /// other's checkpoints. The system releases it when the process dies.
    _lock: Arc<std::fs::File>,
}

impl Store {
    /// The checkpoints of `name` (`sim`, `selector`, `expert-<goal>`) in
    /// `dir`, refused while another process holds them.
    pub fn open(dir: &Path, name: &str, x: &Experiment) -> Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the state folder {}", dir.display()))?;
        let path = dir.join(format!("{name}.lock"));
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => anyhow::bail!(
                "{}: another process is playing `{name}` in this run's state folder; \
                 a second run at the same time needs its own `--run` id (or `--state` folder)",
                dir.display()
            ),
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("cannot lock {}", path.display()));
            }
        }
        Ok(Store {
            dir: dir.to_path_buf(),
            name: name.to_string(),
            config: x.to_toml(),
            _lock: Arc::new(lock),
        })
    }

    fn path(&self, done: u64) -> PathBuf {
        self.dir.join(format!("{}.{done}.ckpt", self.name))
    }

    /// The trial boundaries saved, newest first.
    fn saved(&self) -> Vec<u64> {
        let prefix = format!("{}.", self.name);
        let mut done: Vec<u64> = std::fs::read_dir(&self.dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| {
                let n = e.file_name().into_string().ok()?;
                n.strip_prefix(&prefix)?.strip_suffix(".ckpt")?.parse().ok()
            })
            .collect();
        done.sort_unstable_by(|a, b| b.cmp(a));
        done
    }

    /// Save `value` as the state after `done` trials; every other file but
    /// that of `keep` is removed (among them those of a run's future that a
    /// rollback abandoned).
    pub fn save<T: Serialize>(
        &self,
        done: u64,
        keep: u64,
        value: &T,
    ) -> Result<(), CheckpointError> {
        checkpoint::write_atomically(&self.path(done), &checkpoint::encode(value, &self.config))?;
        for old in self.saved().into_iter().filter(|&d| d != done && d != keep) {
            let _ = std::fs::remove_file(self.path(old));
        }
        Ok(())
    }

    /// The state saved after `done` trials.
    pub fn load<T: DeserializeOwned>(&self, done: u64) -> Result<T, String> {
        let path = self.path(done);
        match checkpoint::read(&path, &self.config) {
            Ok(Some(v)) => Ok(v),
            Ok(None) => Err(format!("{}: no checkpoint of trial {done}", path.display())),
            Err(e) => Err(e.to_string()),
        }
    }

    /// The newest state saved, with its trial boundary.
    pub fn latest<T: DeserializeOwned>(&self) -> Result<Option<(u64, T)>, CheckpointError> {
        match self.saved().first() {
            Some(&done) => Ok(checkpoint::read(&self.path(done), &self.config)?.map(|v| (done, v))),
            None => Ok(None),
        }
    }

    /// Remove every checkpoint of this name, and any a killed process left
    /// half-written (`.ckpt.tmp`, never read), and the lock's file: the run
    /// is over.
    pub fn clear(&self) {
        let _ = std::fs::remove_file(self.dir.join(format!("{}.lock", self.name)));
        let prefix = format!("{}.", self.name);
        for e in std::fs::read_dir(&self.dir).into_iter().flatten().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(rest) = name.strip_prefix(&prefix) else {
                continue;
            };
            let done = rest
                .strip_suffix(".ckpt.tmp")
                .or_else(|| rest.strip_suffix(".ckpt"));
            if done.is_some_and(|d| d.parse::<u64>().is_ok()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::config::RunChoice;

    fn store(name: &str, seed: u64) -> (Store, PathBuf) {
        let dir = std::env::temp_dir().join(format!("grail-store-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let choice = RunChoice {
            seed: Some(seed),
            ..Default::default()
        };
        let x = Experiment::load(Path::new("interdependent"), &choice).unwrap();
        (Store::open(&dir, name, &x).unwrap(), dir)
    }

    #[test]
    fn a_store_keeps_the_newest_two_and_refuses_another_runs_files() {
        let (s, dir) = store("keep", 1);
        assert!(s.latest::<Vec<u32>>().unwrap().is_none());
        for (done, keep) in [(10, 0), (20, 10), (30, 20)] {
            s.save(done, keep, &vec![done as u32]).unwrap();
        }
        assert_eq!(s.saved(), vec![30, 20]);
        // A future abandoned by a rollback to 20 goes at the next save.
        s.save(25, 20, &vec![25u32]).unwrap();
        assert_eq!(s.saved(), vec![25, 20]);
        s.save(30, 25, &vec![30u32]).unwrap();
        s.save(20, 30, &vec![20u32]).unwrap();
        assert_eq!(s.saved(), vec![30, 20]);
        assert_eq!(s.load::<Vec<u32>>(20).unwrap(), vec![20]);
        assert!(
            s.load::<Vec<u32>>(10)
                .unwrap_err()
                .contains("no checkpoint of trial 10")
        );
        assert_eq!(s.latest::<Vec<u32>>().unwrap(), Some((30, vec![30])));
        // Another name in the same folder is another role's.
        let other = Store {
            name: "expert-a".into(),
            ..s.clone()
        };
        assert!(other.latest::<Vec<u32>>().unwrap().is_none());
        // The same name for a run of another configuration refuses the files.
        let foreign = Store {
            dir: dir.clone(),
            name: "keep".into(),
            ..store("keep-2", 2).0
        };
        assert!(
            foreign
                .load::<Vec<u32>>(30)
                .unwrap_err()
                .contains("another configuration")
        );
        // A torn file is never loaded.
        let path = s.path(30);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        assert!(
            s.load::<Vec<u32>>(30)
                .unwrap_err()
                .contains("truncated or damaged")
        );
        std::fs::write(dir.join("keep.40.ckpt.tmp"), b"half").unwrap();
        s.clear();
        assert!(s.saved().is_empty());
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "a torn temporary file is left"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_role_held_by_one_store_is_refused_to_a_second_until_the_first_goes() {
        let (first, dir) = store("held", 1);
        let x = Experiment::load(Path::new("interdependent"), &RunChoice::default()).unwrap();
        let e = Store::open(&dir, "held", &x).unwrap_err().to_string();
        assert!(e.contains("another process is playing `held`"), "{e}");
        assert!(e.contains("`--run`"), "{e}");
        // Another role of the same run is free.
        assert!(Store::open(&dir, "selector", &x).is_ok());
        drop(first);
        assert!(Store::open(&dir, "held", &x).is_ok());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
