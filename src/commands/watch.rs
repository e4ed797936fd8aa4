//! What watches a headless `grail run` as it goes: the progress bar, and
//! the Rerun observer when a recording was asked for.

use crate::experiment::Observer;
use crate::experiment::config::Experiment;
use crate::experiment::records::{EvalRecord, TrialRecord};
use crate::experiment::runner::Runner;
use crate::viz::{RerunObserver, Target};
use indicatif::{ProgressBar, ProgressStyle};
use std::time::Instant;

/// What watches a run: the progress bar, and Rerun when asked for.
pub(super) struct Watch<'a> {
    pub bar: Bar,
    pub rerun: Option<(RerunObserver, &'a Target)>,
}

impl Observer for Watch<'_> {
    fn step(&mut self, w: &crate::world::World) {
        if let Some((r, _)) = &mut self.rerun {
            r.step(w);
        }
    }
    fn trial(&mut self, r: &TrialRecord, runner: &Runner) {
        self.bar.trial(r, runner);
        if let Some((o, _)) = &mut self.rerun {
            o.trial(r, runner);
        }
    }
    fn evaluation(&mut self, rows: &[EvalRecord], runner: &Runner) {
        self.bar.evaluation(rows, runner);
        if let Some((o, _)) = &mut self.rerun {
            o.evaluation(rows, runner);
        }
    }
}

/// The progress bar: trial, epoch, overall performance, trials per second.
pub(super) struct Bar {
    bar: ProgressBar,
    /// The trial the run started (or resumed) from.
    from: usize,
    overall: f64,
    start: Instant,
}

impl Bar {
    pub fn new(x: &Experiment, quiet: bool, from: usize) -> Self {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(x.file.protocol.trials as u64)
        };
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:30}] trial {pos}/{len} {msg} ({elapsed})")
                .expect("template")
                .progress_chars("=> "),
        );
        bar.set_prefix(format!("{} {} seed {}", x.file.name, x.selector, x.seed));
        bar.set_position(from as u64);
        Bar {
            bar,
            from,
            overall: 0.0,
            start: Instant::now(),
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Bar {
    fn trial(&mut self, r: &TrialRecord, runner: &Runner) {
        if r.trial.is_multiple_of(20) || runner.finished() {
            let rate = (r.trial - self.from) as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
            self.bar.set_position(r.trial as u64);
            self.bar.set_message(format!(
                "epoch {} overall {:.2} {:.0} trials/s",
                r.epoch, self.overall, rate
            ));
        }
    }
    fn evaluation(&mut self, rows: &[EvalRecord], _: &Runner) {
        self.overall = rows.iter().map(|r| r.performance).sum::<f64>() / rows.len() as f64;
    }
}
