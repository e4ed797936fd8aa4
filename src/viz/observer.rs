//! The bridge from a headless run to the logger: an [`Observer`] that turns
//! control steps and records into [`Event`]s, thinning the arm's motion.
//!
//! It does as little as it can on the learning thread: in a trial whose
//! motion is not kept it only counts steps; in a kept one it copies the
//! chain's frame origins every `every_step` steps (and at the last step), and
//! sends the trial's frames as one event when the trial ends.

use super::event::{Clock, Event, Frame, RunInfo, TrialDone};
use super::logger::{Logger, LoggerStats};
use crate::agent::selector::SelectorKind;
use crate::experiment::Observer;
use crate::experiment::config::Experiment;
use crate::experiment::records::{EvalRecord, TrialRecord};
use crate::experiment::runner::Runner;
use crate::experiment::summary::Summary;
use crate::world::robot::{Arm, Joints};
use crate::world::{World, WorldState};

/// Which arm motion is kept (records and evaluations always are).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Thinning {
    /// Keep every Nth control step of a kept trial (the last step always).
    pub every_step: usize,
    /// Keep the motion of every Nth training trial (trial 1, N+1, …); 0 keeps none.
    pub every_trial: usize,
}

impl Thinning {
    /// Every step and every trial: all the motion (see `docs/rerun.md` for
    /// what it costs on a long run).
    pub const FULL: Thinning = Thinning {
        every_step: 1,
        every_trial: 1,
    };
    /// For watching (`--rerun` given): every step of every 10th trial.
    pub const WATCH: Thinning = Thinning {
        every_step: 1,
        every_trial: 10,
    };
    /// For the `.rrd` every run saves by default: every step of every 100th
    /// trial, the curves in full (experiment 2, measured: about 2.5 % more
    /// wall time, 8 % more process CPU, a 3 MB file).
    pub const RECORD: Thinning = Thinning {
        every_step: 1,
        every_trial: 100,
    };

    /// Is the motion of `trial` (1-based) kept?
    pub fn keeps_trial(&self, trial: usize) -> bool {
        self.every_trial > 0 && (trial - 1).is_multiple_of(self.every_trial)
    }
}

/// Trials in the moving window of the wasted-trial rate.
pub const WASTED_WINDOW: usize = 100;

/// An [`Observer`] that forwards a run to the Rerun logger.
pub struct RerunObserver {
    logger: Logger,
    thinning: Thinning,
    trials_per_epoch: usize,
    contexts: usize,
    /// Training control steps so far.
    steps: u64,
    /// Control steps in the trial in progress.
    in_trial: usize,
    /// Trials finished so far.
    trials: usize,
    /// Is the trial in progress kept?
    keep: bool,
    frames: Vec<Frame>,
    /// Step of the last frame taken in this trial.
    last_taken: u64,
}

/// Origins of the chain's frames at joint angles `q`, base first, hand last.
pub fn chain(arm: &Arm, q: &Joints) -> Vec<[f32; 3]> {
    arm.frames(q)
        .iter()
        .map(|v| [v.x as f32, v.y as f32, v.z as f32])
        .collect()
}

fn frame(world: &World, step: u64) -> Frame {
    let chain = chain(&world.scenario.arm, &world.joints());
    let on = (0..world.spheres().min(64))
        .filter(|&i| world.is_on(i))
        .fold(0u64, |b, i| b | (1 << i));
    Frame { step, chain, on }
}

/// The world state a trial record was written from (its `state` column).
fn parse_state(label: &str, contexts: usize) -> Option<WorldState> {
    let bits = |s: &str| -> Option<Vec<bool>> {
        s.chars()
            .map(|c| match c {
                '0' => Some(false),
                '1' => Some(true),
                _ => None,
            })
            .collect()
    };
    let (context, on) = match label.split_once('|') {
        Some((c, o)) => (bits(c)?, bits(o)?),
        None => (Vec::new(), bits(label)?),
    };
    (context.len() == contexts).then_some(WorldState { context, on })
}

/// The static facts of the run of `x`, as the logger's first event.
pub fn run_info(x: &Experiment) -> RunInfo {
    let s = &x.scenario;
    RunInfo {
        title: format!(
            "{} · {} · seed {} · {} trials",
            x.file.name, x.selector, x.seed, x.file.protocol.trials
        ),
        goals: x.goals(),
        centres: s
            .spheres
            .iter()
            .map(|sp| sp.position.map(|v| v as f32))
            .collect(),
        radii: s.spheres.iter().map(|sp| sp.radius as f32).collect(),
        hand_radius: s.params.hand_radius as f32,
        learned: x.file.evaluation.learned,
        trials_per_epoch: x.file.protocol.trials_per_epoch as u64,
        wasted_window: WASTED_WINDOW,
        competence_by_state: matches!(x.selector, SelectorKind::CGrail | SelectorKind::MGrail),
        home: chain(&s.arm, &s.arm.home),
    }
}

impl RerunObserver {
    /// Start observing the run of `x`; sends the run's static facts at once.
    pub fn new(logger: Logger, x: &Experiment, thinning: Thinning) -> Self {
        let s = &x.scenario;
        logger.send(Event::Start(run_info(x)));
        RerunObserver {
            logger,
            thinning,
            trials_per_epoch: x.file.protocol.trials_per_epoch.max(1),
            contexts: s.contexts.len(),
            steps: 0,
            in_trial: 0,
            trials: 0,
            keep: thinning.keeps_trial(1),
            frames: Vec::new(),
            last_taken: 0,
        }
    }

    fn clock(&self, trial: usize) -> Clock {
        Clock {
            step: self.steps,
            trial: trial as u64,
            epoch: trial.div_ceil(self.trials_per_epoch).max(1) as u64,
        }
    }

    /// A line for the viewer's text log, at the current time.
    pub fn note(&self, text: impl Into<String>) {
        self.logger.send(Event::Note {
            clock: self.clock(self.trials),
            text: text.into(),
        });
    }

    /// Log that the run stopped early (a checkpoint saved), drain the channel
    /// and close the recording.
    pub fn stop(self) -> LoggerStats {
        self.note("run stopped; it can be resumed from its checkpoint");
        self.logger.finish()
    }

    /// Log the end of the run, drain the channel and close the recording.
    pub fn finish(self, summary: &Summary) -> LoggerStats {
        let dropped = self.logger.dropped();
        self.note(format!(
            "run finished: final overall performance {:.2}, wasted trials {:.1} %, {:.1} s{}",
            summary.final_overall,
            100.0 * summary.wasted_fraction,
            summary.wall_time_s,
            if dropped > 0 {
                format!(" ({dropped} trials of arm motion dropped: the logger fell behind)")
            } else {
                String::new()
            }
        ));
        self.logger.finish()
    }
}

impl Observer for RerunObserver {
    fn step(&mut self, world: &World) {
        self.steps += 1;
        self.in_trial += 1;
        if self.keep && (self.in_trial - 1).is_multiple_of(self.thinning.every_step.max(1)) {
            self.frames.push(frame(world, self.steps));
            self.last_taken = self.steps;
        }
    }

    fn trial(&mut self, r: &TrialRecord, runner: &Runner) {
        let goal = runner
            .goals()
            .iter()
            .position(|g| *g == r.goal)
            .unwrap_or(0);
        let clock = self.clock(r.trial);
        if self.keep {
            if self.last_taken != self.steps && self.in_trial > 0 {
                self.frames.push(frame(&runner.world, self.steps));
            }
            self.logger.send(Event::Motion {
                clock,
                goal,
                frames: std::mem::take(&mut self.frames),
            });
        }
        let values = parse_state(&r.state, self.contexts)
            .map(|s| runner.selector.values(&s))
            .unwrap_or_default();
        self.logger.send(Event::Trial(TrialDone {
            clock,
            goal,
            success: r.success,
            competence: r.competence,
            intrinsic_reward: r.intrinsic_reward,
            wasted: r.wasted,
            values,
        }));
        self.trials = r.trial;
        self.in_trial = 0;
        self.keep = self.thinning.keeps_trial(r.trial + 1);
        self.frames.clear();
    }

    fn evaluation(&mut self, rows: &[EvalRecord], runner: &Runner) {
        let performance = runner
            .goals()
            .iter()
            .map(|g| {
                rows.iter()
                    .find(|r| r.goal == *g)
                    .map_or(f64::NAN, |r| r.performance)
            })
            .collect();
        let trial = rows.first().map_or(self.trials, |r| r.trial);
        self.logger.send(Event::Evaluation {
            clock: self.clock(trial),
            performance,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_every_nth_trial() {
        let t = Thinning {
            every_step: 1,
            every_trial: 5,
        };
        let kept: Vec<_> = (1..=12).filter(|&i| t.keeps_trial(i)).collect();
        assert_eq!(kept, vec![1, 6, 11]);
        let none = Thinning {
            every_step: 1,
            every_trial: 0,
        };
        assert!(!(1..100).any(|i| none.keeps_trial(i)));
    }

    #[test]
    fn states_parse_back_from_their_labels() {
        let s = WorldState {
            context: vec![true, false],
            on: vec![false, true, true],
        };
        assert_eq!(parse_state(&s.label(), 2), Some(s));
        let s = WorldState {
            context: vec![],
            on: vec![true, false],
        };
        assert_eq!(parse_state(&s.label(), 0), Some(s));
        assert_eq!(parse_state("1|0x", 1), None);
        assert_eq!(parse_state("01", 1), None);
    }
}
