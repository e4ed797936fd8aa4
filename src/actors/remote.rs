//! The sim's view of the other roles: an [`Agent`] whose every call is a
//! Zenoh query, answered by the selector or by the expert of a goal.
//!
//! The core drives this agent from a blocking thread, exactly as the
//! headless runner drives its in-memory one; each call blocks on one query.
//! A request that gets no answer is sent again (same `seq`), so a lost reply
//! loses or repeats nothing. A role that went away ("waiting for expert(s)
//! for goals …") may come back as a new process that knows nothing of the
//! run (it answers [`Message::Unsynced`]): the call then fails with
//! [`Rollback`], and the sim takes every role back to the last checkpoint
//! they all saved (docs/design.md, "Checkpoints and rollback").

use super::presence::Presence;
use super::zenoh_context::ZenohContext;
use crate::agent::competence::Progress;
use crate::experiment::lockstep::{Agent, Outcome};
use crate::experiment::records::EvalRecord;
use crate::experiment::trial::Policy;
use crate::wire::keys::role;
use crate::wire::messages::*;
use crate::wire::{Inbox, Keys, Message, encode};
use crate::world::WorldState;
use crate::world::robot::{ACTIVE_JOINTS, Joints};
use anyhow::{Result, anyhow};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;
use tokio::runtime::Handle;
use zenoh::bytes::ZBytes;
use zenoh::query::{ConsolidationMode, Querier};
use zenoh::{Session, Wait};

/// A role was away or answered that it is not in step with the run: the
/// trial under way is void, and every role must go back to a checkpoint.
#[derive(Debug, thiserror::Error)]
#[error("{0}: every role goes back to the last checkpoint")]
pub struct Rollback(pub String);

/// The role a call needs.
#[derive(Debug, Clone, Copy)]
enum Need<'a> {
    Selector,
    Expert(&'a str),
}

impl Need<'_> {
    fn name(self) -> String {
        match self {
            Need::Selector => "the selector".into(),
            Need::Expert(g) => format!("the expert for goal {g}"),
        }
    }

    /// The error of a state call this role refused.
    fn refused(self, op: StateOp, why: &str) -> anyhow::Error {
        anyhow!("{} cannot {}: {why}", self.name(), op_name(op))
    }

    /// Whether `presence` has the role (no allocation: asked every step).
    fn met(self, presence: &Presence) -> bool {
        match self {
            Need::Selector => presence.has_role(role::SELECTOR),
            Need::Expert(g) => presence.has(role::EXPERT, g),
        }
    }
}

/// Sends the sim's requests and waits for their answers.
pub struct Caller {
    session: Session,
    pub(super) keys: Keys,
    presence: Presence,
    pub inbox: Arc<Inbox>,
    handle: Handle,
    seq: AtomicU64,
    resent: AtomicU64,
    wait_timeout: Duration,
}

impl Caller {
    pub fn new(
        session: Session,
        keys: Keys,
        presence: Presence,
        inbox: Arc<Inbox>,
        handle: Handle,
        wait_timeout: Duration,
    ) -> Self {
        Caller {
            session,
            keys,
            presence,
            inbox,
            handle,
            // Above any seq an earlier sim of this run sent, so that a
            // restarted sim's requests are never taken for stale ones.
            seq: AtomicU64::new(
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_micros() as u64),
            ),
            resent: AtomicU64::new(0),
            wait_timeout,
        }
    }

    fn next_seq(&self) -> u64 {
        self.seq.fetch_add(1, Ordering::Relaxed) + 1
    }

    /// The run's presence, as this caller sees it.
    pub fn presence(&self) -> Presence {
        self.presence.clone()
    }

    /// Requests sent again for want of an answer.
    pub fn resent(&self) -> u64 {
        self.resent.load(Ordering::Relaxed)
    }

    /// Publish an event (best effort: a logger may or may not listen).
    pub fn publish(&self, key: String, message: &Message) {
        if let Ok(bytes) = encode(message) {
            let _ = self.session.put(key, bytes).wait();
        }
    }

    /// A querier for `key`, declared once and reused for every call.
    fn querier(&self, key: String) -> Result<Querier<'static>> {
        self.session
            .declare_querier(key)
            .consolidation(ConsolidationMode::None)
            .timeout(super::shutdown::REPLY_TIMEOUT)
            .wait()
            .zenoh("querier")
    }

    /// One request and its answer, blocking this (non-async) thread.
    ///
    /// The hot path stays on this thread: while the role needed is present,
    /// the query is sent and its replies received with Zenoh's blocking API
    /// (`Wait`, a blocking channel), with no hop through the async runtime.
    /// Only when the role is missing does the call wait, asynchronously, for
    /// it to come back (up to the wait timeout), then send again.
    fn call<T>(
        &self,
        querier: &Querier<'static>,
        need: Need<'_>,
        seq: u64,
        request: &Message,
        accept: impl Fn(&Message) -> Option<T>,
    ) -> Result<T> {
        let key = querier.key_expr().as_str();
        // Encoded once; a resend shares the same bytes.
        let payload = ZBytes::from(encode(request)?);
        let mut first = true;
        loop {
            if !first {
                self.resent.fetch_add(1, Ordering::Relaxed);
            }
            first = false;
            if !need.met(&self.presence) {
                self.handle.block_on(self.wait_for(need))?;
                // Back, but perhaps as a new process: the run goes back to
                // its last checkpoint rather than trust it.
                return Err(Rollback(format!("{} was away", need.name())).into());
            }
            let replies = querier
                .get()
                .payload(payload.clone())
                .wait()
                .zenoh_with(|| format!("query on {key}"))?;
            while let Ok(reply) = replies.recv() {
                let Ok(sample) = reply.result() else {
                    continue;
                };
                // A reply must come on the key queried, the one only the
                // role that serves it may answer (and, with --secure, the
                // router lets only that role answer on).
                if sample.key_expr().as_str() != key {
                    self.inbox.unexpected(key, "a reply on another key");
                    continue;
                }
                let Some(m) = self.inbox.open(key, &sample.payload().to_bytes()) else {
                    continue;
                };
                if let Message::Unsynced { seq: s } = m
                    && s == seq
                {
                    return Err(Rollback(format!("{} is a new process", need.name())).into());
                }
                match accept(&m) {
                    Some(t) => return Ok(t),
                    None => self.inbox.unexpected(key, "an answer to another request"),
                }
            }
        }
    }

    /// Wait for the role a call needs, up to the wait timeout.
    async fn wait_for(&self, need: Need<'_>) -> Result<()> {
        let mut presence = self.presence.clone();
        presence
            .wait(
                |p| match need {
                    _ if need.met(p) => vec![],
                    Need::Selector => vec!["selector".into()],
                    Need::Expert(g) => vec![g.to_string()],
                },
                |m| {
                    if m.iter().any(|s| s == "selector") {
                        "the selector".to_string()
                    } else {
                        format!("expert(s) for goals {}", m.join(", "))
                    }
                },
                self.wait_timeout,
            )
            .await
    }
}

/// The agent the sim drives: the selector and every expert, over the wire.
/// A call that gets no answer within the wait timeout (a role gone) fails
/// with that error, and the sim stops there.
pub struct RemoteAgent {
    caller: Arc<Caller>,
    querier: Option<Querier<'static>>,
    experts: Vec<RemoteExpert>,
    goals: usize,
}

impl RemoteAgent {
    pub fn new(caller: Arc<Caller>, goals: &[String]) -> Self {
        let experts = goals
            .iter()
            .enumerate()
            .map(|(i, g)| RemoteExpert {
                caller: caller.clone(),
                querier: None,
                goal: i as u16,
                name: g.clone(),
                begin: false,
                learn: None,
            })
            .collect();
        RemoteAgent {
            caller,
            querier: None,
            experts,
            goals: goals.len(),
        }
    }

    fn selector<T>(&mut self, call: Call, accept: impl Fn(&Answer) -> Option<T>) -> Result<T> {
        let seq = self.caller.next_seq();
        let request = Message::Call(SelectorCall { seq, call });
        self.declare()?;
        let querier = self.querier.as_ref().expect("declared");
        self.caller.call(
            querier,
            Need::Selector,
            seq,
            &request,
            selector_answer(seq, accept),
        )
    }

    /// Declare the querier of the selector's key, once.
    fn declare(&mut self) -> Result<()> {
        if self.querier.is_none() {
            self.querier = Some(self.caller.querier(self.caller.keys.selector_call())?);
        }
        Ok(())
    }

    /// Ask every role to save (or to go back to) its state at a trial
    /// boundary, the selector first. A role that cannot is an error that
    /// names it; a role away or new is a [`Rollback`].
    pub fn state_all(&mut self, op: StateOp) -> Result<()> {
        let seq = self.caller.next_seq();
        let request = Message::State(StateCall {
            seq,
            goal: None,
            op,
        });
        self.declare()?;
        let querier = self.querier.as_ref().expect("declared");
        let outcome = self.caller.call(
            querier,
            Need::Selector,
            seq,
            &request,
            state_answer(seq, None),
        )?;
        outcome.map_err(|why| Need::Selector.refused(op, &why))?;
        for e in &mut self.experts {
            let outcome = e.state(op)?;
            outcome.map_err(|why| Need::Expert(&e.name).refused(op, &why))?;
        }
        Ok(())
    }

    /// Hand an evaluation's rows to the selector, which records them.
    pub fn evaluated(&mut self, rows: Vec<EvalRecord>) -> Result<()> {
        self.selector(Call::Evaluated(rows), |a| {
            (*a == Answer::Done).then_some(())
        })
    }

    /// The run is over: the selector writes the run folder.
    pub fn finish(&mut self, train_steps: u64, eval_steps: u64) -> Result<()> {
        self.selector(
            Call::Finish {
                train_steps,
                eval_steps,
            },
            |a| (*a == Answer::Done).then_some(()),
        )
    }
}

impl Agent for RemoteAgent {
    type Error = anyhow::Error;

    fn choose(&mut self, trial: usize, state: &WorldState) -> Result<usize> {
        self.caller.publish(
            self.caller.keys.world_state(),
            &Message::WorldState {
                trial: trial as u64,
                state: state.clone(),
            },
        );
        let goals = self.goals;
        self.selector(
            Call::Choose {
                trial: trial as u64,
                state: state.clone(),
            },
            |a| match a {
                Answer::Goal(g) if usize::from(*g) < goals => Some(usize::from(*g)),
                _ => None,
            },
        )
    }

    fn expert(&mut self, goal: usize) -> &mut dyn Policy<Error = anyhow::Error> {
        &mut self.experts[goal]
    }

    fn feedback(&mut self, outcome: &Outcome) -> Result<Progress> {
        self.selector(Call::Feedback(outcome.clone()), |a| match a {
            Answer::Progress(p) => Some(*p),
            _ => None,
        })
    }
}

/// One goal's expert, elsewhere. `begin_trial` and `learn` are held back and
/// travel with this goal's next `act` (or save), so a control step is one
/// round trip and a trial's end costs none.
pub struct RemoteExpert {
    caller: Arc<Caller>,
    querier: Option<Querier<'static>>,
    goal: u16,
    name: String,
    begin: bool,
    learn: Option<Learn>,
}

impl RemoteExpert {
    /// Save or restore this goal's expert; held-back calls are dropped (a
    /// state call comes between trials, or voids the trial under way).
    fn state(&mut self, op: StateOp) -> Result<std::result::Result<u64, String>> {
        match op {
            // What the expert saves includes its last trial's last learning.
            StateOp::Save { .. } if self.learn.is_some() => {
                self.send(None)?;
            }
            _ => {}
        }
        self.begin = false;
        self.learn = None;
        let seq = self.caller.next_seq();
        let request = Message::State(StateCall {
            seq,
            goal: Some(self.goal),
            op,
        });
        self.declare()?;
        let querier = self.querier.as_ref().expect("declared");
        let check = state_answer(seq, Some(self.goal));
        self.caller
            .call(querier, Need::Expert(&self.name), seq, &request, check)
    }

    /// Declare the querier of this goal's key, once.
    fn declare(&mut self) -> Result<()> {
        if self.querier.is_none() {
            self.querier = Some(
                self.caller
                    .querier(self.caller.keys.expert_step(&self.name))?,
            );
        }
        Ok(())
    }

    /// One round trip: the held-back calls, then `act` if given. The answer
    /// must be for this `seq` and goal, with an action exactly when one was
    /// asked for.
    fn send(&mut self, act: Option<Act>) -> Result<Option<[f64; ACTIVE_JOINTS]>> {
        let seq = self.caller.next_seq();
        let request = Message::Step(StepRequest {
            seq,
            goal: self.goal,
            begin: std::mem::take(&mut self.begin),
            learn: self.learn.take(),
            act,
        });
        self.declare()?;
        let querier = self.querier.as_ref().expect("declared");
        let check = step_answer(seq, self.goal, act.is_some());
        self.caller
            .call(querier, Need::Expert(&self.name), seq, &request, check)
    }
}

fn op_name(op: StateOp) -> String {
    match op {
        StateOp::Save { done, .. } => format!("save its state at trial {done}"),
        StateOp::Restore { done } => format!("go back to trial {done}"),
    }
}

/// What the sim accepts as the answer to state call `seq` on `goal`'s key
/// (`None`: the selector's): its outcome.
fn state_answer(
    seq: u64,
    goal: Option<u16>,
) -> impl Fn(&Message) -> Option<std::result::Result<u64, String>> {
    move |m| match m {
        Message::StateDone(r) if r.seq == seq && r.goal == goal => Some(r.outcome.clone()),
        _ => None,
    }
}

/// What the sim accepts as the answer to step request `seq` for `goal`: a
/// command for that `seq` and goal, with an action exactly when one was
/// asked for. Anything else is dropped (and counted by the caller).
fn step_answer(
    seq: u64,
    goal: u16,
    want_action: bool,
) -> impl Fn(&Message) -> Option<Option<[f64; ACTIVE_JOINTS]>> {
    move |m| match m {
        Message::Command(c)
            if c.seq == seq && c.goal == goal && c.action.is_some() == want_action =>
        {
            Some(c.action)
        }
        _ => None,
    }
}

/// What the sim accepts as the answer to selector call `seq`: a reply for
/// that `seq` whose answer `accept` takes.
fn selector_answer<T>(
    seq: u64,
    accept: impl Fn(&Answer) -> Option<T>,
) -> impl Fn(&Message) -> Option<T> {
    move |m| match m {
        Message::Reply(r) if r.seq == seq => accept(&r.reply),
        _ => None,
    }
}

impl Policy for RemoteExpert {
    type Error = anyhow::Error;

    fn begin_trial(&mut self) {
        // The previous trial's last learning, if any, travels with this
        // trial's first step.
        self.begin = true;
    }

    fn act(&mut self, obs: &Joints, explore: bool) -> Result<[f64; ACTIVE_JOINTS]> {
        let action = self.send(Some(Act { obs: *obs, explore }))?;
        action.ok_or_else(|| anyhow!("expert {} answered a step without an action", self.name))
    }

    fn learn(&mut self, reward: f64, next_obs: &Joints, success: bool) {
        self.learn = Some(Learn {
            reward,
            next: *next_obs,
            success,
        });
    }

    /// Nothing to send: the last learning waits for this goal's next request
    /// (a step of its next trial or evaluation, or a save), and no other
    /// expert depends on it.
    fn end_trial(&mut self) -> Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn command(seq: u64, goal: u16, action: Option<[f64; ACTIVE_JOINTS]>) -> Message {
        Message::Command(Command { seq, goal, action })
    }

    #[test]
    fn a_step_answer_for_another_seq_goal_or_kind_is_refused() {
        let a = [0.5; ACTIVE_JOINTS];
        let check = step_answer(7, 2, true);
        assert_eq!(check(&command(7, 2, Some(a))), Some(Some(a)));
        assert_eq!(check(&command(8, 2, Some(a))), None, "another seq");
        assert_eq!(check(&command(6, 2, Some(a))), None, "an older seq");
        assert_eq!(check(&command(7, 3, Some(a))), None, "another goal");
        assert_eq!(
            check(&command(7, 2, None)),
            None,
            "no action when one was asked"
        );
        let reply = Message::Reply(SelectorReply {
            seq: 7,
            reply: Answer::Goal(2),
        });
        assert_eq!(check(&reply), None, "a selector's reply");
        assert_eq!(step_answer(7, 2, false)(&command(7, 2, Some(a))), None);
        assert_eq!(step_answer(7, 2, false)(&command(7, 2, None)), Some(None));
    }

    #[test]
    fn a_selector_answer_for_another_seq_or_kind_is_refused() {
        let check = selector_answer(4, |a| match a {
            Answer::Goal(g) => Some(*g),
            _ => None,
        });
        let reply = |seq, reply| Message::Reply(SelectorReply { seq, reply });
        assert_eq!(check(&reply(4, Answer::Goal(1))), Some(1));
        assert_eq!(check(&reply(5, Answer::Goal(1))), None, "another seq");
        assert_eq!(check(&reply(4, Answer::Done)), None, "another answer");
        assert_eq!(check(&command(4, 1, None)), None, "an expert's command");
    }
}
