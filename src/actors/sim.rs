//! The sim role: the world and the evaluator's world, driven through the
//! same lockstep sequence as the headless runner, with the selector and the
//! experts reached over Zenoh. It sets the pace: one query per control step.

use super::cli::NetFlags;
use super::presence::Presence;
use super::remote::{Caller, RemoteAgent, Rollback};
use super::shutdown;
use super::state::Store;
use super::zenoh_context::ZenohContext;
use crate::experiment::checkpoint::CheckpointError;
use crate::experiment::config::Experiment;
use crate::experiment::evaluation::Evaluator;
use crate::experiment::lockstep;
use crate::experiment::runner::streams;
use crate::experiment::schedule::Schedule;
use crate::experiment::trial::Limits;
use crate::rng::stream;
use crate::wire::inbox::Counts;
use crate::wire::keys::role;
use crate::wire::messages::{Control, Motion, Pose, StateOp};
use crate::wire::{Inbox, Keys, Message, encode};
use crate::world::{World, WorldSnapshot};
use anyhow::{Context, Result};
use std::sync::Arc;
use std::time::{Duration, Instant};
use zenoh::Session;

/// What the sim reports at the end.
#[derive(Debug, Clone)]
pub struct SimReport {
    pub trials: usize,
    pub train_steps: u64,
    pub eval_steps: u64,
    pub resent: u64,
    pub wire: Counts,
}

/// Publish the arm's motion of every Nth training trial by default (trial 1,
/// N+1, …): about 2 KB a kept trial on experiment 2.
pub const MOTION_EVERY: usize = 10;

/// How the sim runs, besides the experiment.
#[derive(Debug, Clone)]
pub struct SimOptions {
    /// How long to wait for a needed role (at the start or mid-run).
    pub wait_timeout: Duration,
    /// Publish the arm's motion of every `motion_every`th training trial on
    /// [`Keys::motion`] (0: none). Publishing is a `put`: it never waits for
    /// a subscriber and changes nothing in the run.
    pub motion_every: usize,
    /// Where the sim keeps its checkpoints.
    pub state: std::path::PathBuf,
    /// Wall time between the run's checkpoints (zero: after every trial).
    pub checkpoint_every: Duration,
}

impl SimOptions {
    pub fn of(net: &NetFlags) -> Self {
        SimOptions {
            wait_timeout: net.wait_timeout(),
            motion_every: MOTION_EVERY,
            state: net.state_dir(),
            checkpoint_every: net.checkpoint_every(),
        }
    }
}

/// The sim of run `keys`: wait for every role, then drive the run to its
/// end, from the last checkpoint in `o.state` if there is one.
pub async fn run(
    session: Session,
    keys: Keys,
    x: Experiment,
    id: String,
    o: SimOptions,
) -> Result<SimReport> {
    let wait_timeout = o.wait_timeout;
    let _token = session
        .liveliness()
        .declare_token(keys.alive(role::SIM, &id))
        .await
        .zenoh("liveliness token")?;
    let mut presence = Presence::watch(&session, &keys).await?;
    let goals = x.goals();
    let all = goals.clone();
    presence
        .wait(
            move |p| {
                let mut m: Vec<String> = all
                    .iter()
                    .filter(|g| !p.has(role::EXPERT, g))
                    .cloned()
                    .collect();
                if !p.has_role(role::SELECTOR) {
                    m.push("the selector".into());
                }
                m
            },
            describe_missing,
            wait_timeout,
        )
        .await?;
    let inbox = Arc::new(Inbox::default());
    let caller = Arc::new(Caller::new(
        session.clone(),
        keys.clone(),
        presence,
        inbox.clone(),
        tokio::runtime::Handle::current(),
        wait_timeout,
    ));
    let c = caller.clone();
    let store = Store::open(&o.state, "sim", &x)?;
    let s = store.clone();
    let report = tokio::task::spawn_blocking(move || conduct(&x, &goals, c, &o, &s))
        .await
        .context("the sim stopped")??;
    let end = Message::Control(Control::End {
        trials: report.0 as u64,
    });
    if let Ok(bytes) = encode(&end) {
        let _ = session.put(keys.control(), bytes).await;
    }
    // The experts leave when the end reaches them: that is its acknowledgement
    // (waited for briefly; the run is complete either way).
    let mut presence = caller.presence();
    presence
        .until(|p| !p.has_role(role::EXPERT), shutdown::EXPERTS_LEAVE)
        .await;
    store.clear();
    Ok(SimReport {
        trials: report.0,
        train_steps: report.1,
        eval_steps: report.2,
        resent: caller.resent(),
        wire: inbox.counts(),
    })
}

/// "expert(s) for goals a, b and the selector"
fn describe_missing(m: &[String]) -> String {
    let experts: Vec<&str> = m
        .iter()
        .filter(|s| *s != "the selector")
        .map(String::as_str)
        .collect();
    let mut parts = Vec::new();
    if !experts.is_empty() {
        parts.push(format!("expert(s) for goals {}", experts.join(", ")));
    }
    if m.iter().any(|s| s == "the selector") {
        parts.push("the selector".to_string());
    }
    parts.join(" and ")
}

/// What the sim saves: the world, the evaluation's world and the counts.
/// Its newest file is the trial boundary every role has saved.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Saved {
    done: usize,
    train_steps: u64,
    eval_steps: u64,
    world: WorldSnapshot,
    evaluation: WorldSnapshot,
}

/// The run, in the headless runner's order (see [`crate::experiment::run`]),
/// from the last checkpoint every role saved.
///
/// Every `o.checkpoint_every` the sim asks each role to save its state at
/// the trial boundary reached, then saves its own: that boundary is then the
/// one to go back to. When a role was away or answers that it is a new
/// process ([`Rollback`]), the trial under way is void: every role goes back
/// to that boundary, the sim too, and the run goes on from there, to the
/// records an uninterrupted run gives.
fn conduct(
    x: &Experiment,
    goals: &[String],
    caller: Arc<Caller>,
    o: &SimOptions,
    store: &Store,
) -> Result<(usize, u64, u64)> {
    let schedule = Schedule::of(x);
    let limits = Limits::of(&x.file.protocol);
    let mut world = World::new(x.scenario.clone(), stream(x.seed, streams::WORLD));
    let mut evaluator = Evaluator::new(
        x.scenario.clone(),
        x.file.evaluation.attempts,
        limits,
        stream(x.seed, streams::EVALUATION),
    );
    let latest = store.latest::<Saved>().map_err(|e| match e {
        CheckpointError::OtherRun { path } => anyhow::anyhow!(
            "{} holds the checkpoints of another run under this run id: give this run \
             another --run or --state, or remove that folder",
            path.parent().unwrap_or(&path).display()
        ),
        e => e.into(),
    })?;
    let mut committed = match latest {
        Some((_, saved)) => {
            eprintln!("sim: going on from the checkpoint of trial {}", saved.done);
            saved
        }
        None => Saved {
            done: 0,
            train_steps: 0,
            eval_steps: 0,
            world: world.snapshot(),
            evaluation: evaluator.snapshot(),
        },
    };
    let mut agent = RemoteAgent::new(caller.clone(), goals);
    let mut poses: Vec<Pose> = Vec::new();
    'from_checkpoint: loop {
        // Every role back to the committed boundary (a fresh run: to the start).
        let back = StateOp::Restore {
            done: committed.done as u64,
        };
        match agent.state_all(back) {
            Err(e) if e.is::<Rollback>() => {
                eprintln!("sim: {e}");
                continue 'from_checkpoint;
            }
            r => r?,
        }
        world
            .restore(committed.world.clone())
            .map_err(anyhow::Error::msg)?;
        evaluator
            .restore(committed.evaluation.clone())
            .map_err(anyhow::Error::msg)?;
        let (mut done, mut train_steps, mut eval_steps) =
            (committed.done, committed.train_steps, committed.eval_steps);
        let mut saved_at = Instant::now();
        let interrupted = loop {
            if schedule.eval_due(done) {
                let evaluated = lockstep::evaluate(&mut evaluator, goals, done, &mut agent)
                    .and_then(|(rows, steps)| {
                        agent.evaluated(rows)?;
                        Ok(steps)
                    });
                match evaluated {
                    Ok(steps) => eval_steps += steps,
                    Err(e) => break e,
                }
            }
            if done >= schedule.trials {
                match agent.finish(train_steps, eval_steps) {
                    Ok(()) => return Ok((done, train_steps, eval_steps)),
                    Err(e) => break e,
                }
            }
            let keep = o.motion_every > 0 && done.is_multiple_of(o.motion_every);
            poses.clear();
            let trained =
                lockstep::train(&mut world, &schedule, limits, done, &mut agent, &mut |w| {
                    if keep {
                        poses.push(pose(w));
                    }
                });
            let outcome = match trained {
                Ok((outcome, _)) => outcome,
                Err(e) => break e,
            };
            if keep {
                let motion = Message::Motion(Motion {
                    trial: done as u64 + 1,
                    goal: outcome.goal as u16,
                    step: train_steps,
                    poses: std::mem::take(&mut poses),
                });
                caller.publish(caller.keys.motion(), &motion);
            }
            train_steps += outcome.steps as u64;
            done += 1;
            // Asked to stop (SIGINT, SIGTERM): every role saves here first.
            let stop = super::cli::stop_requested();
            let due = stop.is_some() || saved_at.elapsed() >= o.checkpoint_every;
            if due && done < schedule.trials {
                if let Err(e) = agent.state_all(StateOp::Save {
                    done: done as u64,
                    keep: committed.done as u64,
                }) {
                    break e;
                }
                let saved = Saved {
                    done,
                    train_steps,
                    eval_steps,
                    world: world.snapshot(),
                    evaluation: evaluator.snapshot(),
                };
                store.save(done as u64, committed.done as u64, &saved)?;
                committed = saved;
                saved_at = Instant::now();
            }
            if let Some(signal) = stop {
                eprintln!("sim: every role saved the run at trial {done}; stopping");
                return Err(super::cli::Stopped(signal).into());
            }
        };
        if !interrupted.is::<Rollback>() {
            return Err(interrupted);
        }
        eprintln!("sim: {interrupted} (trial {})", committed.done);
    }
}

fn pose(w: &World) -> Pose {
    let on = (0..w.spheres().min(64))
        .filter(|&i| w.is_on(i))
        .fold(0u64, |b, i| b | (1 << i));
    Pose {
        joints: w.joints(),
        on,
    }
}
