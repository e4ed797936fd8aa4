//! Experiments: trials, epochs, evaluation, metrics and run outputs, and the
//! headless runner that drives the core without any I/O of its own.

pub mod calibration;
pub mod config;
pub mod evaluation;
pub mod lockstep;
pub mod metrics;
pub mod outputs;
pub mod records;
pub mod runner;
pub mod schedule;
pub mod summary;
pub mod trial;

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

/// Run an experiment headless from start to end.
pub fn run(x: &Experiment, observer: &mut dyn Observer) -> RunResult {
    let start = std::time::Instant::now();
    let mut runner = Runner::new(x);
    let mut trials = Vec::with_capacity(runner.schedule.trials);
    let mut evals = Vec::new();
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
    }
    let summary = Summary::new(
        x,
        &trials,
        &evals,
        runner.train_steps,
        runner.eval_steps,
        start.elapsed().as_secs_f64(),
    );
    RunResult {
        trials,
        evals,
        summary,
    }
}
