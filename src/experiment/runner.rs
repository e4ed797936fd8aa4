//! The headless runner: world, experts and selector driven directly, in one
//! thread, with no I/O of its own. Sweeps use it for speed; the actors over
//! Zenoh are held to the records it produces.
//!
//! One trial, in order:
//! 1. at an epoch's start every sphere goes off and contexts are redrawn;
//! 2. the arm is placed at home (plus jitter) and the state s observed;
//! 3. the selector chooses goal g from s; the trial is wasted if g's
//!    precondition is false in s;
//! 4. expert g drives the arm, learning from its own reward;
//! 5. the selector folds the outcome into competence, takes the intrinsic
//!    reward and learns, bootstrapping from the next trial's state unless the
//!    epoch has ended.

use super::config::Experiment;
use super::evaluation::Evaluator;
use super::lockstep::{self, Agent, Outcome};
use super::records::{EvalRecord, TrialRecord};
use super::schedule::Schedule;
use super::trial::{Limits, Policy};
use crate::agent::competence::Progress;
use crate::agent::expert::{Expert, ExpertState};
use crate::agent::selector::{GoalSelector, SelectorState};
use crate::rng::stream;
use crate::world::{World, WorldSnapshot, WorldState};
use serde::{Deserialize, Serialize};
use std::convert::Infallible;

/// Random stream names, shared with the actors so both draw alike.
pub mod streams {
    pub const WORLD: &str = "world";
    pub const SELECTOR: &str = "selector";
    pub const EVALUATION: &str = "evaluation";
    pub fn expert(goal: &str) -> String {
        format!("expert/{goal}")
    }
}

/// Everything a headless run has that changes, at a trial boundary: with the
/// experiment it came from, enough to go on to the same records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunnerState {
    done: usize,
    train_steps: u64,
    eval_steps: u64,
    world: WorldSnapshot,
    experts: Vec<ExpertState>,
    selector: SelectorState,
    evaluation: WorldSnapshot,
}

impl RunnerState {
    /// Trials completed when it was taken.
    pub fn done(&self) -> usize {
        self.done
    }
}

pub struct Runner {
    pub experiment: Experiment,
    pub schedule: Schedule,
    pub world: World,
    pub experts: Vec<Expert>,
    pub selector: GoalSelector,
    evaluator: Evaluator,
    goals: Vec<String>,
    done: usize,
    /// Control steps of training trials so far.
    pub train_steps: u64,
    /// Control steps of evaluation trials so far.
    pub eval_steps: u64,
}

impl Runner {
    pub fn new(x: &Experiment) -> Self {
        let f = &x.file;
        let goals = x.goals();
        let experts = goals
            .iter()
            .map(|g| Expert::new(&f.expert, stream(x.seed, &streams::expert(g))))
            .collect();
        Runner {
            schedule: Schedule::of(x),
            world: World::new(x.scenario.clone(), stream(x.seed, streams::WORLD)),
            experts,
            selector: GoalSelector::new(
                x.selector,
                &f.selector,
                &f.competence,
                goals.len(),
                stream(x.seed, streams::SELECTOR),
            ),
            evaluator: Evaluator::new(
                x.scenario.clone(),
                f.evaluation.attempts,
                Limits::of(&f.protocol),
                stream(x.seed, streams::EVALUATION),
            ),
            goals,
            done: 0,
            train_steps: 0,
            eval_steps: 0,
            experiment: x.clone(),
        }
    }

    /// Where the run stands, between trials.
    pub fn state(&self) -> RunnerState {
        RunnerState {
            done: self.done,
            train_steps: self.train_steps,
            eval_steps: self.eval_steps,
            world: self.world.snapshot(),
            experts: self.experts.iter().map(Expert::state).collect(),
            selector: self.selector.state(),
            evaluation: self.evaluator.snapshot(),
        }
    }

    /// Go on from `state`, taken from a run of this same experiment.
    pub fn restore(&mut self, state: RunnerState) -> Result<(), String> {
        if state.experts.len() != self.experts.len() {
            return Err(format!(
                "the saved run has {} experts, this one {}",
                state.experts.len(),
                self.experts.len()
            ));
        }
        if state.done > self.schedule.trials {
            return Err(format!(
                "the saved run is at trial {} of a run of {}",
                state.done, self.schedule.trials
            ));
        }
        self.world.restore(state.world)?;
        for (e, s) in self.experts.iter_mut().zip(state.experts) {
            e.restore(s)?;
        }
        self.selector.restore(state.selector)?;
        self.evaluator.restore(state.evaluation)?;
        self.done = state.done;
        self.train_steps = state.train_steps;
        self.eval_steps = state.eval_steps;
        Ok(())
    }

    /// Trials completed so far.
    pub fn done(&self) -> usize {
        self.done
    }

    pub fn finished(&self) -> bool {
        self.done >= self.schedule.trials
    }

    pub fn goals(&self) -> &[String] {
        &self.goals
    }

    /// Run the next trial; `on_step` sees the world after each control step.
    pub fn trial(&mut self, on_step: &mut dyn FnMut(&World)) -> TrialRecord {
        let t = self.done;
        let mut agent = InMemory {
            experts: &mut self.experts,
            selector: &mut self.selector,
        };
        let limits = Limits::of(&self.experiment.file.protocol);
        let Ok((outcome, progress)) = lockstep::train(
            &mut self.world,
            &self.schedule,
            limits,
            t,
            &mut agent,
            on_step,
        );
        self.train_steps += outcome.steps as u64;
        self.done += 1;
        lockstep::record(&self.schedule, &self.goals, &outcome, &progress)
    }

    /// Evaluate every expert greedily now.
    pub fn evaluate(&mut self) -> Vec<EvalRecord> {
        let mut agent = InMemory {
            experts: &mut self.experts,
            selector: &mut self.selector,
        };
        let Ok((rows, steps)) =
            lockstep::evaluate(&mut self.evaluator, &self.goals, self.done, &mut agent);
        self.eval_steps += steps;
        rows
    }

    /// Is an evaluation due now?
    pub fn eval_due(&self) -> bool {
        self.schedule.eval_due(self.done)
    }
}

/// The agent of a headless run: experts and selector in this process.
struct InMemory<'a> {
    experts: &'a mut [Expert],
    selector: &'a mut GoalSelector,
}

impl Agent for InMemory<'_> {
    type Error = Infallible;
    fn choose(&mut self, _trial: usize, state: &WorldState) -> Result<usize, Infallible> {
        Ok(self.selector.choose(state).goal)
    }
    fn expert(&mut self, goal: usize) -> &mut dyn Policy<Error = Infallible> {
        &mut self.experts[goal]
    }
    fn feedback(&mut self, o: &Outcome) -> Result<Progress, Infallible> {
        Ok(self
            .selector
            .feedback(&o.state, o.goal, o.success, o.next.as_ref()))
    }
}
