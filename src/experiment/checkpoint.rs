//! Checkpoints: a headless run saved between trials, to go on after it was
//! killed or interrupted, to the same bytes; and the file format every
//! checkpoint of grail uses (the roles' too, `actors::state`).
//!
//! A checkpoint holds the [`RunnerState`] (world, experts, selector,
//! evaluation world, every random stream) and the records so far. It is
//! written to `checkpoint.bin` in the run folder, beside `config.toml`, which
//! says which run it belongs to. The file is written whole to a temporary
//! name, flushed to disk and renamed over the old one, so a crash leaves the
//! previous checkpoint or the new one, never half of one.
//!
//! Layout: `GRAILCKP`, the format version (u32), an FNV-1a hash of the run's
//! resolved configuration (u64), the payload's length (u64), the payload
//! (bincode, standard configuration) and an FNV-1a checksum of everything
//! before it (u64), all little-endian. A file from another format version,
//! of another configuration, shorter than it says or failing its checksum is
//! refused with an error naming the file and what is wrong.

use super::records::{EvalRecord, TrialRecord};
use super::runner::RunnerState;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The checkpoint's name in a run folder.
pub const FILE: &str = "checkpoint.bin";
const MAGIC: &[u8; 8] = b"GRAILCKP";
/// The format version. Bump it whenever anything saved changes shape.
/// 2: the selector saves what `competence.progress = "skill"` measures.
/// 3: an expert saves its trial's steps (`expert.replay`).
/// 4: competence saves the successes its unlit states should have given
/// (`competence.unlit_after`).
/// 5: M-GRAIL saves the model it plans through (`selector.planning`).
/// 6: that model keeps one view per state seen.
/// 7: and each pair's recent reward without the novelty bonus
/// (`selector.plan_reward`).
pub const VERSION: u32 = 8;
/// Header: magic, version, configuration hash, payload length.
const HEADER: usize = 8 + 4 + 8 + 8;
/// Larger payloads are refused rather than allocated.
const LIMIT: usize = 1 << 30;

/// A run between two trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub runner: RunnerState,
    pub trials: Vec<TrialRecord>,
    pub evals: Vec<EvalRecord>,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// (`cause`, not `source`: the message already says it, and a source
    /// would print it twice in an error chain.)
    #[error("{}: {cause}", path.display())]
    Io { path: PathBuf, cause: io::Error },
    #[error("{}: not a grail checkpoint", path.display())]
    NotACheckpoint { path: PathBuf },
    #[error(
        "{}: checkpoint format version {found}; this grail reads version {VERSION} (finish the run with the grail that started it, or start it again)",
        path.display()
    )]
    Version { path: PathBuf, found: u32 },
    #[error("{}: the checkpoint of another configuration than this run's config.toml", path.display())]
    OtherRun { path: PathBuf },
    #[error("{}: does not fit this run: {what}", path.display())]
    Misfit { path: PathBuf, what: String },
    #[error("{}: truncated or damaged ({what}); not loaded", path.display())]
    Damaged { path: PathBuf, what: String },
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn codec() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<LIMIT>()
}

/// `value` as the bytes of a checkpoint file of the run whose resolved
/// configuration is `config` (the layout above). Every grail checkpoint, a
/// headless run's or a role's, is framed this way.
pub fn encode<T: Serialize>(value: &T, config: &str) -> Vec<u8> {
    let payload = bincode::serde::encode_to_vec(value, codec()).expect("a checkpoint encodes");
    let mut out = Vec::with_capacity(HEADER + payload.len() + 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&fnv1a(config.as_bytes()).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Read back what [`encode`] wrote for `config`; `path` names the file in
/// errors.
pub fn decode<T: DeserializeOwned>(
    bytes: &[u8],
    config: &str,
    path: &Path,
) -> Result<T, CheckpointError> {
    let path = path.to_path_buf();
    let damaged = |what: &str| CheckpointError::Damaged {
        path: path.clone(),
        what: what.into(),
    };
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { path });
    }
    let found = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if found != VERSION {
        return Err(CheckpointError::Version { path, found });
    }
    if bytes.len() < HEADER + 8 {
        return Err(damaged("shorter than its header"));
    }
    let len = usize::try_from(u64_at(20)).unwrap_or(usize::MAX);
    if len > LIMIT || bytes.len() != HEADER + len + 8 {
        return Err(damaged(&format!(
            "{} bytes where the header promises {}",
            bytes.len(),
            HEADER.saturating_add(len).saturating_add(8)
        )));
    }
    if fnv1a(&bytes[..HEADER + len]) != u64_at(HEADER + len) {
        return Err(damaged("checksum mismatch"));
    }
    if u64_at(12) != fnv1a(config.as_bytes()) {
        return Err(CheckpointError::OtherRun { path });
    }
    let (c, used) = bincode::serde::decode_from_slice(&bytes[HEADER..HEADER + len], codec())
        .map_err(|e| damaged(&e.to_string()))?;
    if used != len {
        return Err(damaged("trailing bytes in the payload"));
    }
    Ok(c)
}

/// Write `bytes` to `path` whole or not at all: to a temporary file beside
/// it, flushed to disk, renamed over `path`, the folder flushed too.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let io = |cause| CheckpointError::Io {
        path: path.to_path_buf(),
        cause,
    };
    let mut f = fs::File::create(&tmp).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.sync_all().map_err(io)?;
    drop(f);
    fs::rename(&tmp, path).map_err(io)?;
    if let Some(dir) = path.parent()
        && let Ok(d) = fs::File::open(dir)
    {
        let _ = d.sync_all();
    }
    Ok(())
}

/// The checkpoint at `path` for `config`, if the file exists.
pub fn read<T: DeserializeOwned>(path: &Path, config: &str) -> Result<Option<T>, CheckpointError> {
    match fs::read(path) {
        Ok(bytes) => decode(&bytes, config, path).map(Some),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(cause) => Err(CheckpointError::Io {
            path: path.to_path_buf(),
            cause,
        }),
    }
}

impl Checkpoint {
    /// Save into run folder `dir`, atomically.
    pub fn save(&self, dir: &Path, config: &str) -> Result<(), CheckpointError> {
        write_atomically(&dir.join(FILE), &encode(self, config))
    }

    /// The checkpoint in run folder `dir`, if there is one.
    pub fn load(dir: &Path, config: &str) -> Result<Option<Self>, CheckpointError> {
        read(&dir.join(FILE), config)
    }

    /// Where a run into folder `dir` starts: from its checkpoint when
    /// `resume` and there is one, else from the first trial (any old
    /// checkpoint removed). `config.toml` is written first, so that a run
    /// killed from here on can be resumed.
    pub fn begin(
        dir: &Path,
        x: &super::config::Experiment,
        resume: bool,
    ) -> Result<Option<Self>, CheckpointError> {
        let io = |cause| CheckpointError::Io {
            path: dir.to_path_buf(),
            cause,
        };
        let folder = super::outputs::RunFolder::create(dir).map_err(io)?;
        folder.write_config(x).map_err(io)?;
        if resume {
            return Self::load(dir, &x.to_toml());
        }
        Self::remove(dir);
        Ok(None)
    }

    /// Remove the checkpoint of a finished run.
    pub fn remove(dir: &Path) {
        let _ = fs::remove_file(dir.join(FILE));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::selector::SelectorKind;
    use crate::experiment::config::{Experiment, RunChoice};
    use crate::experiment::runner::Runner;
    use crate::experiment::{Ended, Saving, run, run_saving};
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn experiment(selector: SelectorKind) -> Experiment {
        let choice = RunChoice {
            selector: Some(selector),
            seed: Some(5),
            trials: Some(120),
            set: vec!["evaluation.every=40".into()],
            ..Default::default()
        };
        Experiment::load(Path::new("interdependent"), &choice).unwrap()
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("grail-ckp-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Stopped after `at` trials, then resumed from the checkpoint saved there.
    fn stopped_and_resumed(x: &Experiment, dir: &Path, at: usize) -> crate::experiment::RunResult {
        let asked = AtomicUsize::new(0);
        let stop = || asked.fetch_add(1, Ordering::SeqCst) + 1 == at;
        let saving = Saving {
            dir,
            config: x.to_toml(),
            every: std::time::Duration::from_secs(3600),
            stop: &stop,
        };
        let Ok(Ended::Stopped { done }) = run_saving(x, &mut (), &saving, None) else {
            panic!("not stopped")
        };
        assert_eq!(done, at);
        let from = Checkpoint::load(dir, &x.to_toml()).unwrap().unwrap();
        assert_eq!(from.runner.done(), at);
        let never = || false;
        let saving = Saving {
            stop: &never,
            ..saving
        };
        match run_saving(x, &mut (), &saving, Some(from)) {
            Ok(Ended::Finished(r)) => *r,
            _ => panic!("the resumed run did not finish"),
        }
    }

    #[test]
    fn a_run_resumed_from_a_checkpoint_gives_the_records_of_one_never_stopped() {
        for kind in SelectorKind::ALL {
            let x = experiment(kind);
            let whole = run(&x, &mut ());
            // Mid-epoch, at an epoch's end, and at an evaluation's trial.
            for at in [37, 40, 81] {
                let dir = scratch(&format!("{kind}-{at}"));
                let resumed = stopped_and_resumed(&x, &dir, at);
                assert_eq!(resumed.trials, whole.trials, "{kind} stopped at {at}");
                assert_eq!(resumed.evals, whole.evals, "{kind} stopped at {at}");
                let _ = fs::remove_dir_all(&dir);
            }
        }
    }

    /// Trials and evaluations of `runner` until it is done or has done `until`.
    fn drive(runner: &mut Runner, until: usize) {
        while !runner.finished() && runner.done() < until {
            if runner.eval_due() {
                runner.evaluate();
            }
            runner.trial(&mut |_| {});
        }
    }

    #[test]
    fn a_restored_runner_ends_in_the_state_of_one_never_stopped() {
        // Novelty on, so that every part of the selector's state is in use.
        let mut x = experiment(SelectorKind::MGrail);
        x.file.selector.novelty = 0.1;
        x.file.selector.planning = 1;
        let mut whole = Runner::new(&x);
        drive(&mut whole, usize::MAX);
        let mut first = Runner::new(&x);
        drive(&mut first, 53);
        let saved = first.state();
        let mut second = Runner::new(&x);
        assert_ne!(second.state(), saved);
        second.restore(saved.clone()).unwrap();
        assert_eq!(second.state(), saved);
        drive(&mut second, usize::MAX);
        assert_eq!(second.state(), whole.state());
    }

    #[test]
    fn a_torn_damaged_foreign_or_other_version_checkpoint_is_refused_by_name() {
        let x = experiment(SelectorKind::MGrail);
        let dir = scratch("refused");
        let _ = stopped_and_resumed(&x, &dir, 10);
        let config = x.to_toml();
        let path = dir.join(FILE);
        let good = fs::read(&path).unwrap();
        assert!(decode::<Checkpoint>(&good, &config, &path).is_ok());
        let refused = |bytes: &[u8], config: &str| {
            decode::<Checkpoint>(bytes, config, &path)
                .unwrap_err()
                .to_string()
        };
        for cut in [good.len() - 1, good.len() / 2, HEADER + 3, 10] {
            let e = refused(&good[..cut], &config);
            assert!(e.contains("checkpoint.bin"), "{e}");
            assert!(e.contains("truncated or damaged") || cut == 10, "{e}");
        }
        let mut flipped = good.clone();
        flipped[HEADER + 100] ^= 1;
        assert!(refused(&flipped, &config).contains("checksum mismatch"));
        let mut newer = good.clone();
        newer[8..12].copy_from_slice(&(VERSION + 1).to_le_bytes());
        let e = refused(&newer, &config);
        assert!(
            e.contains(&format!("format version {}", VERSION + 1)),
            "{e}"
        );
        let e = refused(&good, &config.replace("seed = 5", "seed = 6"));
        assert!(e.contains("another configuration"), "{e}");
        assert!(refused(b"trial,epoch\n1,1\n", &config).contains("not a grail checkpoint"));
        // On disk, a torn file is never loaded either.
        fs::write(&path, &good[..good.len() - 9]).unwrap();
        assert!(Checkpoint::load(&dir, &config).is_err());
        let _ = fs::remove_dir_all(&dir);
    }
}
