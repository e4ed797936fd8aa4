//! The messages of the lockstep trial protocol (docs/design.md, "The wire") and the events a
//! logger can follow.
//!
//! Requests carry a sequence number `seq` from the sim; a reply repeats it.
//! The sim resends a request it got no reply to (a role went away, a reply
//! was lost) with the same `seq`, and a role that already answered that
//! `seq` answers again from memory instead of acting twice: this is what
//! keeps every trial counted exactly once over any transport.

use crate::agent::competence::Progress;
use crate::experiment::lockstep::Outcome;
use crate::experiment::records::{EvalRecord, TrialRecord};
use crate::world::WorldState;
use crate::world::robot::{ACTIVE_JOINTS, Joints};
use serde::{Deserialize, Serialize};

/// Everything that travels between roles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Message {
    /// sim → expert: one call into a goal's expert (a query).
    Step(StepRequest),
    /// expert → sim: the arm command for that step.
    Command(Command),
    /// sim → selector: one call into the selector (a query).
    Call(SelectorCall),
    /// selector → sim.
    Reply(SelectorReply),
    /// sim → anyone: the world state a training trial starts from.
    WorldState { trial: u64, state: WorldState },
    /// selector → anyone: a trial's outcome with the competence it produced.
    Trial(TrialRecord),
    /// selector → anyone: one evaluation of every goal.
    Evaluation(Vec<EvalRecord>),
    /// selector → anyone: the values a goal was chosen from.
    Values {
        trial: u64,
        goal: u16,
        values: Vec<f64>,
    },
    /// sim → everyone: run control.
    Control(Control),
    /// sim → anyone: the arm's joint angles through one (thinned) training
    /// trial, for a logger to redraw; never waited on.
    Motion(Motion),
    /// sim → a role, on the role's query key: checkpoint what it owns, or go
    /// back to a checkpoint (docs/design.md, "Checkpoints and rollback").
    State(StateCall),
    /// a role → sim: the answer to a [`StateCall`].
    StateDone(StateReply),
    /// a role → sim: a step, call or save this role will not serve before
    /// the sim has restored it, because it started after the run did.
    Unsynced { seq: u64 },
}

/// Save or restore one role's state at a trial boundary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StateCall {
    pub seq: u64,
    /// The goal, for an expert's key; `None` for the selector.
    pub goal: Option<u16>,
    pub op: StateOp,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StateOp {
    /// Save the state after `done` trials, and keep the one saved after
    /// `keep` trials (the last boundary every role saved); others may go.
    Save { done: u64, keep: u64 },
    /// Go back to the state saved after `done` trials; 0 is the state a run
    /// starts from, which needs no file.
    Restore { done: u64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateReply {
    pub seq: u64,
    pub goal: Option<u16>,
    /// The trial boundary saved or restored, or why it could not be.
    pub outcome: Result<u64, String>,
}

/// The arm through one training trial: every control step's joint angles
/// and sphere bits. A logger recomputes the chain from the scenario's arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// 1-based trial number, as in `trials.csv`.
    pub trial: u64,
    pub goal: u16,
    /// Training control steps before this trial's first step.
    pub step: u64,
    /// One pose per control step, in order.
    pub poses: Vec<Pose>,
}

/// The arm after one control step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub joints: Joints,
    /// Sphere on/off bits (bit i = sphere i).
    pub on: u64,
}

/// Learning from the last command: its reward, the next proprioception and
/// whether the goal lit up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Learn {
    pub reward: f64,
    pub next: Joints,
    pub success: bool,
}

/// Choosing a command for proprioception `obs`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Act {
    pub obs: Joints,
    pub explore: bool,
}

/// One round trip to an expert, applied as: learn from the last step, begin
/// a trial, act. A step carries the previous step's learning with it, the
/// first step of a trial the previous trial's last, so a control step costs
/// one round trip and a trial's end none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepRequest {
    pub seq: u64,
    pub goal: u16,
    pub begin: bool,
    pub learn: Option<Learn>,
    pub act: Option<Act>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Command {
    pub seq: u64,
    pub goal: u16,
    /// `None` when the request asked for no action (the end of a trial).
    pub action: Option<[f64; ACTIVE_JOINTS]>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelectorCall {
    pub seq: u64,
    pub call: Call,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Call {
    /// Choose the goal of trial `trial` (0-based) from `state`.
    Choose { trial: u64, state: WorldState },
    /// A training trial ended.
    Feedback(Outcome),
    /// An evaluation of every goal.
    Evaluated(Vec<EvalRecord>),
    /// The run is over: write the run folder.
    Finish { train_steps: u64, eval_steps: u64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelectorReply {
    pub seq: u64,
    pub reply: Answer,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Answer {
    Goal(u16),
    Progress(Progress),
    Done,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Control {
    /// Every trial and evaluation is done; roles may leave.
    End { trials: u64 },
}
