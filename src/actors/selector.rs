//! The selector role: competence, intrinsic motivation and goal choice,
//! answering the sim's calls; it keeps the run's records and writes the run
//! folder exactly as `grail run` does.

use super::expert::until_end;
use super::presence::Presence;
use super::server::{self, Responder};
use super::shutdown;
use super::state::Store;
use super::zenoh_context::ZenohContext;
use crate::agent::selector::{GoalSelector, SelectorState};
use crate::experiment::config::Experiment;
use crate::experiment::lockstep;
use crate::experiment::outputs::RunFolder;
use crate::experiment::records::{EvalRecord, TrialRecord};
use crate::experiment::runner::streams;
use crate::experiment::schedule::Schedule;
use crate::experiment::summary::Summary;
use crate::rng::stream;
use crate::wire::inbox::Counts;
use crate::wire::keys::role;
use crate::wire::messages::{
    Answer, Call, SelectorCall, SelectorReply, StateCall, StateOp, StateReply,
};
use crate::wire::{Inbox, Keys, Message, encode};
use crate::world::WorldState;
use anyhow::{Context, Result};
use std::sync::Arc;
use std::time::{Duration, Instant};
use zenoh::Session;
use zenoh::Wait;

/// The selector's state: the core selector and the records so far.
pub struct SelectorRole {
    x: Experiment,
    schedule: Schedule,
    goals: Vec<String>,
    selector: GoalSelector,
    pub trials: Vec<TrialRecord>,
    pub evals: Vec<EvalRecord>,
    started: Option<Instant>,
    /// Set by `Finish`: (train steps, eval steps).
    pub finished: Option<(u64, u64)>,
}

/// What one call did: the answer, and events to publish.
pub struct Handled {
    pub answer: Answer,
    pub events: Vec<(String, Message)>,
}

/// What the selector role saves at a trial boundary (written as [`SavedRef`]).
#[derive(serde::Deserialize)]
struct Saved {
    selector: SelectorState,
    trials: Vec<TrialRecord>,
    evals: Vec<EvalRecord>,
}

/// [`Saved`] as written: the same fields, the records borrowed (serde writes
/// a slice as it writes a `Vec`, so [`Saved`] reads it back).
#[derive(serde::Serialize)]
struct SavedRef<'a> {
    selector: SelectorState,
    trials: &'a [TrialRecord],
    evals: &'a [EvalRecord],
}

impl SelectorRole {
    /// Save the state after `done` trials into `store`.
    fn save(&self, store: &Store, done: u64, keep: u64) -> Result<u64, String> {
        if self.trials.len() as u64 != done {
            return Err(format!(
                "asked to save at trial {done}, the selector has {} trials",
                self.trials.len()
            ));
        }
        // The records so far are borrowed, not copied: a save runs inside
        // Zenoh's delivery callback, possibly after every trial.
        let saved = SavedRef {
            selector: self.selector.state(),
            trials: &self.trials,
            evals: &self.evals,
        };
        store.save(done, keep, &saved).map_err(|e| e.to_string())?;
        Ok(done)
    }

    /// The selector as it was after `done` trials (0: as a run starts).
    fn restored(x: &Experiment, store: &Store, done: u64) -> Result<Self, String> {
        let mut role = SelectorRole::new(x);
        if done > 0 {
            let saved: Saved = store.load(done)?;
            role.selector.restore(saved.selector)?;
            role.trials = saved.trials;
            role.evals = saved.evals;
        }
        Ok(role)
    }

    pub fn new(x: &Experiment) -> Self {
        let goals = x.goals();
        SelectorRole {
            schedule: Schedule::of(x),
            selector: GoalSelector::new(
                x.selector,
                &x.file.selector,
                &x.file.competence,
                goals.len(),
                stream(x.seed, streams::SELECTOR),
            ),
            goals,
            trials: Vec::new(),
            evals: Vec::new(),
            started: None,
            finished: None,
            x: x.clone(),
        }
    }

    fn fits(&self, s: &WorldState) -> bool {
        s.context.len() == self.x.scenario.contexts.len()
            && s.on.len() == self.x.scenario.spheres.len()
    }

    /// Handle one call, or say why it makes no sense here.
    pub fn handle(&mut self, keys: &Keys, call: Call) -> Result<Handled, &'static str> {
        self.started.get_or_insert_with(Instant::now);
        let mut events = Vec::new();
        let answer = match call {
            Call::Choose { trial, state } => {
                if trial != self.trials.len() as u64 || !self.fits(&state) {
                    return Err("a choice out of sequence or for another scenario");
                }
                let choice = self.selector.choose(&state);
                events.push((
                    keys.values(),
                    Message::Values {
                        trial,
                        goal: choice.goal as u16,
                        values: choice.values,
                    },
                ));
                Answer::Goal(choice.goal as u16)
            }
            Call::Feedback(o) => {
                let next_fits = o.next.as_ref().is_none_or(|n| self.fits(n));
                if o.trial != self.trials.len()
                    || o.goal >= self.goals.len()
                    || !self.fits(&o.state)
                    || !next_fits
                {
                    return Err("an outcome out of sequence or for another scenario");
                }
                let p = self
                    .selector
                    .feedback(&o.state, o.goal, o.success, o.next.as_ref());
                let record = lockstep::record(&self.schedule, &self.goals, &o, &p);
                events.push((keys.trials(), Message::Trial(record.clone())));
                self.trials.push(record);
                Answer::Progress(p)
            }
            Call::Evaluated(rows) => {
                events.push((keys.evaluations(), Message::Evaluation(rows.clone())));
                self.evals.extend(rows);
                Answer::Done
            }
            Call::Finish {
                train_steps,
                eval_steps,
            } => {
                self.finished = Some((train_steps, eval_steps));
                Answer::Done
            }
        };
        Ok(Handled { answer, events })
    }

    pub fn summary(&self) -> Summary {
        let (train, eval) = self.finished.unwrap_or((0, 0));
        let wall = self.started.map_or(0.0, |s| s.elapsed().as_secs_f64());
        Summary::new(&self.x, &self.trials, &self.evals, train, eval, wall)
    }
}

/// The selector behind its call key: handles a call, publishes its events,
/// then answers. It serves calls only once the sim has restored it (to the
/// run's start or to a checkpoint).
struct CallServer {
    role: SelectorRole,
    synced: bool,
    store: Store,
    session: Session,
    keys: Keys,
}

/// What the sim asks of the selector.
enum SelectorRequest {
    Call(SelectorCall),
    State(StateCall),
}

impl Responder for CallServer {
    type Request = SelectorRequest;

    fn accept(&self, message: Message) -> Result<(u64, SelectorRequest), &'static str> {
        match message {
            Message::Call(call) => Ok((call.seq, SelectorRequest::Call(call))),
            Message::State(c) if c.goal.is_none() => Ok((c.seq, SelectorRequest::State(c))),
            _ => Err("not a selector call or state request"),
        }
    }

    fn respond(&mut self, request: SelectorRequest) -> Result<Message, &'static str> {
        let call = match request {
            SelectorRequest::Call(c) if !self.synced => {
                return Ok(Message::Unsynced { seq: c.seq });
            }
            SelectorRequest::Call(c) => c,
            // A new process has nothing of the run to save: the sim must
            // take every role back to the last checkpoint (a rollback).
            SelectorRequest::State(c) if !self.synced && matches!(c.op, StateOp::Save { .. }) => {
                return Ok(Message::Unsynced { seq: c.seq });
            }
            SelectorRequest::State(c) => {
                let outcome = match c.op {
                    StateOp::Save { done, keep } => self.role.save(&self.store, done, keep),
                    StateOp::Restore { done } => {
                        SelectorRole::restored(&self.role.x, &self.store, done).map(|role| {
                            self.role = role;
                            self.synced = true;
                            done
                        })
                    }
                };
                return Ok(Message::StateDone(StateReply {
                    seq: c.seq,
                    goal: None,
                    outcome,
                }));
            }
        };
        let handled = self.role.handle(&self.keys, call.call)?;
        for (k, e) in &handled.events {
            if let Ok(b) = encode(e) {
                let _ = self.session.put(k, b).wait();
            }
        }
        Ok(Message::Reply(SelectorReply {
            seq: call.seq,
            reply: handled.answer,
        }))
    }

    fn finished(&self) -> bool {
        self.role.finished.is_some()
    }
}

/// Serve the sim's calls until the run is finished; write the run folder.
pub async fn run(
    session: Session,
    keys: Keys,
    x: Experiment,
    out: std::path::PathBuf,
    id: String,
    wait_timeout: Duration,
    state: std::path::PathBuf,
) -> Result<(Summary, Counts)> {
    let store = Store::open(&state, "selector", &x)?;
    let folder =
        RunFolder::create(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let key = keys.selector_call();
    let inbox = Arc::new(Inbox::default());
    let responder = CallServer {
        role: SelectorRole::new(&x),
        synced: false,
        store,
        session: session.clone(),
        keys: keys.clone(),
    };
    let server = server::declare(&session, &key, inbox.clone(), responder).await?;
    let mut presence = Presence::watch(&session, &keys).await?;
    let _token = session
        .liveliness()
        .declare_token(keys.alive(role::SELECTOR, &id))
        .await
        .zenoh("liveliness token")?;
    // Serve while watching for the sim (and giving up if it never comes).
    let finished = server.finished();
    tokio::pin!(finished);
    let server = tokio::select! {
        biased;
        r = &mut finished => r?,
        r = until_end(&session, &keys, &inbox, wait_timeout) => {
            r?;
            // The sim's end can overtake the news that `Finish` was served
            // (answered in Zenoh's callback): wait for it briefly.
            match tokio::time::timeout(shutdown::FINISH_SERVED, &mut finished).await {
                Ok(r) => r?,
                Err(_) => anyhow::bail!("the sim ended the run before it was finished"),
            }
        }
    };
    let role = server.role;
    let summary = role.summary();
    folder
        .write_all(&x, &role.trials, &role.evals, &summary)
        .with_context(|| format!("cannot write the run to {}", out.display()))?;
    // Written: nothing to go back to.
    server.store.clear();
    // The figures `grail run` draws beside the records.
    let figures = crate::report::data::SweepData::single(&out, x.file.evaluation.learned)
        .and_then(|d| crate::report::figures::write_all(&d, &out));
    if let Err(e) = figures {
        eprintln!("warning: figures not written: {e}");
    }
    // The sim leaves once it has the answer to `Finish`: that is the answer's
    // acknowledgement (waited for briefly; the run is written either way).
    presence
        .until(|p| !p.has_role(role::SIM), shutdown::SIM_LEAVES)
        .await;
    Ok((summary, inbox.counts()))
}
