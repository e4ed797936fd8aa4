//! The expert role: the expert-learners of the goals this process hosts
//! (all, or a subset so that experts can be spread over machines). Each
//! goal's expert answers the sim's step queries on its own key.

use super::presence::Presence;
use super::server::{self, Responder};
use super::state::Store;
use super::zenoh_context::ZenohContext;
use crate::agent::expert::{Expert, ExpertState};
use crate::experiment::config::Experiment;
use crate::experiment::runner::streams;
use crate::rng::stream;
use crate::wire::inbox::Counts;
use crate::wire::keys::role;
use crate::wire::messages::{Command, Control, StateCall, StateOp, StateReply, StepRequest};
use crate::wire::{Inbox, Keys, Message};
use anyhow::Result;
use std::sync::Arc;
use std::time::Duration;
use zenoh::Session;

/// Apply one step request to `expert`: learn from the last step (which may
/// be the previous trial's last), begin a trial, act.
pub fn apply(expert: &mut Expert, req: &StepRequest) -> Command {
    if let Some(l) = &req.learn {
        expert.learn(l.reward, &l.next, l.success);
    }
    if req.begin {
        expert.begin_trial();
    }
    Command {
        seq: req.seq,
        goal: req.goal,
        action: req.act.map(|a| expert.act(&a.obs, a.explore)),
    }
}

/// How long an expert process, as it starts, asks the run who hosts which
/// goal (a start-up bound, not one of stopping: see [`super::shutdown`]).
const HOST_QUERY: Duration = Duration::from_secs(1);

/// How often a role waiting for the run's end checks that the sim is still
/// there.
const SIM_CHECK: Duration = Duration::from_millis(500);

/// Host the experts of `hosted` (goal indices) until the sim ends the run,
/// each keeping its checkpoints in `state` (as `expert-<goal>`).
pub async fn run(
    session: Session,
    keys: Keys,
    x: Experiment,
    hosted: Vec<usize>,
    wait_timeout: Duration,
    state: std::path::PathBuf,
) -> Result<Counts> {
    let goals = x.goals();
    // Two hosts of one goal would split its steps between two learners.
    let taken = session
        .liveliness()
        .get(keys.alive(role::EXPERT, "*"))
        .timeout(HOST_QUERY)
        .await
        .zenoh("liveliness query")?;
    while let Ok(reply) = taken.recv_async().await {
        if let Ok(s) = reply.result()
            && let Some(g) = s.key_expr().as_str().rsplit('/').next()
            && hosted.iter().any(|&h| goals[h] == g)
        {
            anyhow::bail!("goal {g} is already hosted by another expert process of this run");
        }
    }
    let inbox = Arc::new(Inbox::default());
    let mut tokens = Vec::new();
    let mut servers = Vec::new();
    let mut stores = Vec::new();
    for &g in &hosted {
        let name = &goals[g];
        let key = keys.expert_step(name);
        let store = Store::open(&state, &format!("expert-{name}"), &x)?;
        stores.push(store.clone());
        let server = StepServer {
            goal: g as u16,
            expert: fresh(&x, name),
            synced: false,
            store,
            x: x.clone(),
            name: name.clone(),
        };
        servers.push(server::declare(&session, &key, inbox.clone(), server).await?);
        tokens.push(
            session
                .liveliness()
                .declare_token(keys.alive(role::EXPERT, name))
                .await
                .zenoh("liveliness token")?,
        );
    }
    let names: Vec<&str> = hosted.iter().map(|&g| goals[g].as_str()).collect();
    super::presence::told(format_args!("expert: hosting goals {}", names.join(", ")));
    let result = until_end(&session, &keys, &inbox, wait_timeout).await;
    drop(servers);
    drop(tokens);
    if result.is_ok() {
        // The run is over: nothing to go back to.
        for s in &stores {
            s.clear();
        }
    }
    result.map(|()| inbox.counts())
}

/// Goal `name`'s expert as a run starts it.
fn fresh(x: &Experiment, name: &str) -> Expert {
    Expert::new(&x.file.expert, stream(x.seed, &streams::expert(name)))
}

/// Wait for the sim, then until it ends the run (or leaves for good).
pub(super) async fn until_end(
    session: &Session,
    keys: &Keys,
    inbox: &Inbox,
    wait_timeout: Duration,
) -> Result<()> {
    let control = session
        .declare_subscriber(keys.control())
        .await
        .zenoh("subscriber")?;
    let mut presence = Presence::watch(session, keys).await?;
    let sim_missing = |p: &Presence| {
        if p.has_role(role::SIM) {
            vec![]
        } else {
            vec!["the sim".to_string()]
        }
    };
    presence
        .wait(sim_missing, |m| m.join(", "), wait_timeout)
        .await?;
    let key = keys.control();
    let mut check = tokio::time::interval(SIM_CHECK);
    loop {
        tokio::select! {
            s = control.recv_async() => {
                let Ok(s) = s else { return Ok(()) };
                match inbox.open(&key, &s.payload().to_bytes()) {
                    Some(Message::Control(Control::End { .. })) => return Ok(()),
                    Some(_) => inbox.unexpected(&key, "not a control message"),
                    None => {}
                }
            }
            _ = check.tick() => {
                if !presence.has_role(role::SIM) {
                    super::presence::told(format_args!(
                        "the sim went away; waiting for it to return"
                    ));
                    presence.wait(sim_missing, |m| m.join(", "), wait_timeout).await?;
                }
            }
        }
    }
}

/// One goal's expert behind its step key. It serves steps only once the sim
/// has restored it (to the run's start or to a checkpoint): an expert process
/// started in the middle of a run does not know where the run is.
struct StepServer {
    goal: u16,
    expert: Expert,
    synced: bool,
    store: Store,
    x: Experiment,
    name: String,
}

/// What the sim asks of an expert.
enum ExpertRequest {
    Step(StepRequest),
    State(StateCall),
}

impl Responder for StepServer {
    type Request = ExpertRequest;

    fn accept(&self, message: Message) -> Result<(u64, ExpertRequest), &'static str> {
        match message {
            Message::Step(r) if r.goal == self.goal => Ok((r.seq, ExpertRequest::Step(r))),
            Message::State(c) if c.goal == Some(self.goal) => Ok((c.seq, ExpertRequest::State(c))),
            _ => Err("not a step or state request for this goal"),
        }
    }

    fn respond(&mut self, request: ExpertRequest) -> Result<Message, &'static str> {
        Ok(match request {
            ExpertRequest::Step(r) if !self.synced => Message::Unsynced { seq: r.seq },
            // A new process has nothing of the run to save: the sim must
            // take every role back to the last checkpoint (a rollback).
            ExpertRequest::State(c) if !self.synced && matches!(c.op, StateOp::Save { .. }) => {
                Message::Unsynced { seq: c.seq }
            }
            ExpertRequest::Step(r) => Message::Command(apply(&mut self.expert, &r)),
            ExpertRequest::State(c) => Message::StateDone(StateReply {
                seq: c.seq,
                goal: c.goal,
                outcome: self.state(c.op),
            }),
        })
    }
}

impl StepServer {
    fn state(&mut self, op: StateOp) -> Result<u64, String> {
        match op {
            StateOp::Save { done, keep } => {
                let saved = self.store.save(done, keep, &self.expert.state());
                saved.map_err(|e| e.to_string())?;
                Ok(done)
            }
            StateOp::Restore { done } => {
                let mut expert = fresh(&self.x, &self.name);
                if done > 0 {
                    let state: ExpertState = self.store.load(done)?;
                    expert.restore(state)?;
                }
                self.expert = expert;
                self.synced = true;
                Ok(done)
            }
        }
    }
}
