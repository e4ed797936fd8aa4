//! Experiments: trials, epochs, evaluation, metrics and run outputs, and the
//! headless runner that drives the core without any I/O of its own.

pub mod calibration;
pub mod checkpoint;
pub mod config;
pub mod evaluation;
pub mod layout;
pub mod lockstep;
pub mod metrics;
pub mod outputs;
pub mod parameters;
pub mod preset;
pub mod probe;
pub mod records;
pub mod runner;
pub mod schedule;
pub mod summary;
pub mod trial;

use checkpoint::{Checkpoint, CheckpointError};
use config::Experiment;
use records::{EvalRecord, TrialRecord};
use runner::Runner;
use summary::Summary;

/// What a headless run reports as it goes (a progress bar, a logger).
pub trait Observer {
    /// After every control step of a training trial.
    fn step(&mut self, _world: &crate::world::World) {}
    fn trial(&mut self, _record: &TrialRecord, _runner: &Runner) {}
    fn evaluation(&mut self, _rows: &[EvalRecord], _runner: &Runner) {}
}

impl Observer for () {}

/// The records of a finished run.
pub struct RunResult {
    pub trials: Vec<TrialRecord>,
    pub evals: Vec<EvalRecord>,
    pub summary: Summary,
}

/// How a headless run saves itself as it goes (see [`checkpoint`]).
pub struct Saving<'a> {
    /// The run folder the checkpoint goes to.
    pub dir: &'a std::path::Path,
    /// The run's resolved configuration, as in its `config.toml`.
    pub config: String,
    /// Wall time between checkpoints (zero: after every trial).
    pub every: std::time::Duration,
    /// Asked after every trial: when true, save and stop there.
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

/// How a saving run ended.
pub enum Ended {
    Finished(Box<RunResult>),
    /// Stopped when asked, after `done` trials, with a checkpoint saved.
    Stopped {
        done: usize,
    },
}

/// Run an experiment headless from start to end.
pub fn run(x: &Experiment, observer: &mut dyn Observer) -> RunResult {
    match drive(x, observer, None, None) {
        Ok(Ended::Finished(r)) => *r,
        _ => unreachable!("a run that does not save neither stops nor fails"),
    }
}

/// Run an experiment headless, from checkpoint `from` if given, saving as
/// `saving` says.
pub fn run_saving(
    x: &Experiment,
    observer: &mut dyn Observer,
    saving: &Saving,
    from: Option<Checkpoint>,
) -> Result<Ended, CheckpointError> {
    drive(x, observer, Some(saving), from)
}

fn drive(
    x: &Experiment,
    observer: &mut dyn Observer,
    saving: Option<&Saving>,
    from: Option<Checkpoint>,
) -> Result<Ended, CheckpointError> {
    let start = std::time::Instant::now();
    let mut runner = Runner::new(x);
    let (mut trials, mut evals) = match (from, saving) {
        (Some(c), Some(s)) => {
            let done = c.runner.done();
            let misfit = |what: String| CheckpointError::Misfit {
                path: s.dir.join(checkpoint::FILE),
                what,
            };
            if c.trials.len() != done {
                return Err(misfit(format!(
                    "{} trial records for {done} trials done",
                    c.trials.len()
                )));
            }
            runner.restore(c.runner).map_err(misfit)?;
            (c.trials, c.evals)
        }
        _ => (Vec::with_capacity(runner.schedule.trials), Vec::new()),
    };
    let mut saved = std::time::Instant::now();
    loop {
        if runner.eval_due() {
            let rows = runner.evaluate();
            observer.evaluation(&rows, &runner);
            evals.extend(rows);
        }
        if runner.finished() {
            break;
        }
        let record = runner.trial(&mut |w| observer.step(w));
        observer.trial(&record, &runner);
        trials.push(record);
        if let Some(s) = saving {
            // Between trials, before the evaluation due here: a resumed run
            // starts by running it.
            let stop = (s.stop)();
            if stop || saved.elapsed() >= s.every {
                let c = Checkpoint {
                    runner: runner.state(),
                    trials: trials.clone(),
                    evals: evals.clone(),
                };
                c.save(s.dir, &s.config)?;
                saved = std::time::Instant::now();
            }
            if stop {
                return Ok(Ended::Stopped {
                    done: runner.done(),
                });
            }
        }
    }
    let summary = Summary::new(
        x,
        &trials,
        &evals,
        runner.train_steps,
        runner.eval_steps,
        start.elapsed().as_secs_f64(),
    );
    Ok(Ended::Finished(Box::new(RunResult {
        trials,
        evals,
        summary,
    })))
}
