//! The order of operations of one training trial and of one evaluation,
//! written once and shared by the headless [`Runner`](super::runner::Runner)
//! and the sim actor.
//!
//! The world side (the world, the evaluator's world, the schedule) is driven
//! here; the agent side (goal choice, the experts, competence and values) is
//! reached only through [`Agent`]. The headless runner's agent is the experts
//! and selector in memory; the sim actor's agent forwards every call over the
//! wire. Because both go through these functions, both make the same calls in
//! the same order, and a run's records do not depend on where the agent lives.

use super::evaluation::Evaluator;
use super::records::{EvalRecord, TrialRecord};
use super::schedule::Schedule;
use super::trial::{Limits, Mode, Policy, run_trial};
use crate::agent::competence::Progress;
use crate::world::{World, WorldState};
use serde::{Deserialize, Serialize};

/// How one training trial went, as the selector learns it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// 0-based trial number.
    pub trial: usize,
    /// State at the trial's start.
    pub state: WorldState,
    pub goal: usize,
    pub success: bool,
    pub steps: usize,
    /// The goal's precondition held at no control step of the trial, so it
    /// could not succeed.
    pub wasted: bool,
    /// A success that began with the goal's precondition false: the expert
    /// set the precondition itself on its way (a side effect).
    pub shortcut: bool,
    /// State the next trial of the same epoch starts from; `None` when the
    /// trial closed its epoch (terminal for M-GRAIL).
    pub next: Option<WorldState>,
}

/// The agent side of a trial. An agent elsewhere can fail (a role out of
/// reach): the trial stops at that call with its error, and nothing is made
/// up in its place. The agent in memory cannot fail (`Error = Infallible`).
pub trait Agent {
    type Error;
    /// The selector chooses the goal of trial `trial` (0-based) from `state`.
    fn choose(&mut self, trial: usize, state: &WorldState) -> Result<usize, Self::Error>;
    /// The expert of `goal`.
    fn expert(&mut self, goal: usize) -> &mut dyn Policy<Error = Self::Error>;
    /// The selector folds the outcome into competence and learns.
    fn feedback(&mut self, outcome: &Outcome) -> Result<Progress, Self::Error>;
}

/// The record of a trial, from its outcome and the selector's progress.
pub fn record(
    schedule: &Schedule,
    goals: &[String],
    outcome: &Outcome,
    progress: &Progress,
) -> TrialRecord {
    TrialRecord {
        trial: outcome.trial + 1,
        epoch: schedule.epoch_of(outcome.trial),
        goal: goals[outcome.goal].clone(),
        state: outcome.state.label(),
        success: outcome.success,
        steps: outcome.steps,
        competence: progress.after,
        intrinsic_reward: progress.im,
        wasted: outcome.wasted,
        shortcut: outcome.shortcut,
    }
}

/// Training trial `t` (0-based): epoch start, arm at home, choice, the
/// expert's trial with learning, feedback. `on_step` sees the world after
/// every control step.
pub fn train<A: Agent + ?Sized>(
    world: &mut World,
    schedule: &Schedule,
    limits: Limits,
    t: usize,
    agent: &mut A,
    on_step: &mut dyn FnMut(&World),
) -> Result<(Outcome, Progress), A::Error> {
    if schedule.opens_epoch(t) {
        world.begin_epoch();
    }
    world.begin_trial();
    let state = world.state();
    let goal = agent.choose(t, &state)?;
    let ready = world.precondition_holds(goal);
    let trial = run_trial(
        world,
        agent.expert(goal),
        goal,
        limits,
        Mode::Learn,
        on_step,
    )?;
    let next = (!schedule.closes_epoch(t)).then(|| world.state());
    let outcome = Outcome {
        trial: t,
        state,
        goal,
        success: trial.success,
        steps: trial.steps,
        wasted: !trial.achievable,
        shortcut: trial.success && !ready,
        next,
    };
    let progress = agent.feedback(&outcome)?;
    Ok((outcome, progress))
}

/// Evaluate every goal's expert greedily once `done` trials are complete;
/// returns the rows and the control steps taken.
pub fn evaluate<A: Agent + ?Sized>(
    evaluator: &mut Evaluator,
    goals: &[String],
    done: usize,
    agent: &mut A,
) -> Result<(Vec<EvalRecord>, u64), A::Error> {
    let mut rows = Vec::with_capacity(goals.len());
    let mut steps = 0;
    for (g, name) in goals.iter().enumerate() {
        let (performance, s) = evaluator.evaluate_goal(g, agent.expert(g))?;
        steps += s;
        rows.push(EvalRecord {
            trial: done,
            goal: name.clone(),
            performance,
        });
    }
    Ok((rows, steps))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::config::{Experiment, RunChoice};
    use crate::rng::stream;
    use crate::world::robot::{ACTIVE_JOINTS, Joints};

    /// An agent whose expert goes out of reach at its third command.
    struct Flaky {
        acted: usize,
        feedbacks: usize,
    }

    impl Policy for Flaky {
        type Error = String;
        fn begin_trial(&mut self) {}
        fn act(&mut self, _: &Joints, _: bool) -> Result<[f64; ACTIVE_JOINTS], String> {
            self.acted += 1;
            if self.acted == 3 {
                Err("expert a is gone".into())
            } else {
                Ok([0.0; ACTIVE_JOINTS])
            }
        }
        fn learn(&mut self, _: f64, _: &Joints, _: bool) {}
    }

    impl Agent for Flaky {
        type Error = String;
        fn choose(&mut self, _: usize, _: &WorldState) -> Result<usize, String> {
            Ok(0)
        }
        fn expert(&mut self, _: usize) -> &mut dyn Policy<Error = String> {
            self
        }
        fn feedback(&mut self, _: &Outcome) -> Result<Progress, String> {
            self.feedbacks += 1;
            Ok(Progress {
                before: 0.0,
                after: 0.0,
                im: 0.0,
            })
        }
    }

    #[test]
    fn a_failing_agent_stops_the_trial_and_nothing_is_made_up() {
        let x = Experiment::load("interdependent".as_ref(), &RunChoice::default()).unwrap();
        let schedule = Schedule::of(&x);
        let mut world = World::new(x.scenario.clone(), stream(1, "world"));
        let mut agent = Flaky {
            acted: 0,
            feedbacks: 0,
        };
        let mut steps = 0;
        let limits = Limits {
            max_steps: 60,
            end_at_unlit_touch: false,
        };
        let r = train(&mut world, &schedule, limits, 0, &mut agent, &mut |_| {
            steps += 1
        });
        assert_eq!(r.unwrap_err(), "expert a is gone");
        // Two steps ran; the third command never came, and no outcome was
        // reported to the selector.
        assert_eq!((steps, agent.acted, agent.feedbacks), (2, 3, 0));
    }
}
