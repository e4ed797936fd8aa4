//! The sim role: the world and the evaluator's world, driven through the
//! same lockstep sequence as the headless runner, with the selector and the
//! experts reached over Zenoh. It sets the pace: one query per control step.

use super::presence::Presence;
use super::remote::{Caller, RemoteAgent};
use super::zenoh_context::ZenohContext;
use crate::experiment::config::Experiment;
use crate::experiment::evaluation::Evaluator;
use crate::experiment::lockstep;
use crate::experiment::runner::streams;
use crate::experiment::schedule::Schedule;
use crate::experiment::trial::Limits;
use crate::rng::stream;
use crate::wire::inbox::Counts;
use crate::wire::keys::role;
use crate::wire::messages::{Control, Motion, Pose};
use crate::wire::{Inbox, Keys, Message, encode};
use crate::world::World;
use anyhow::{Context, Result};
use std::sync::Arc;
use std::time::Duration;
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

pub async fn run(
    session: Session,
    keys: Keys,
    x: Experiment,
    id: String,
    wait_timeout: Duration,
) -> Result<SimReport> {
    run_with(session, keys, x, id, wait_timeout, MOTION_EVERY).await
}

/// [`run`], publishing the motion of every `motion_every`th training trial
/// on [`Keys::motion`] (0: none). Publishing is a `put`: it never waits for a
/// subscriber and changes nothing in the run.
pub async fn run_with(
    session: Session,
    keys: Keys,
    x: Experiment,
    id: String,
    wait_timeout: Duration,
    motion_every: usize,
) -> Result<SimReport> {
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
    let report = tokio::task::spawn_blocking(move || conduct(&x, &goals, c, motion_every))
        .await
        .context("the sim stopped")??;
    let end = Message::Control(Control::End {
        trials: report.0 as u64,
    });
    if let Ok(bytes) = encode(&end) {
        let _ = session.put(keys.control(), bytes).await;
    }
    // Let the end message leave before the session goes.
    tokio::time::sleep(Duration::from_millis(200)).await;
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

/// The run, in the headless runner's order (see [`crate::experiment::run`]).
fn conduct(
    x: &Experiment,
    goals: &[String],
    caller: Arc<Caller>,
    motion_every: usize,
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
    let mut agent = RemoteAgent::new(caller.clone(), goals);
    let mut poses: Vec<Pose> = Vec::new();
    let (mut done, mut train_steps, mut eval_steps) = (0, 0, 0);
    loop {
        if schedule.eval_due(done) {
            let (rows, steps) = lockstep::evaluate(&mut evaluator, goals, done, &mut agent)?;
            eval_steps += steps;
            agent.evaluated(rows)?;
        }
        if done >= schedule.trials {
            break;
        }
        let keep = motion_every > 0 && done.is_multiple_of(motion_every);
        poses.clear();
        let (outcome, _) = lockstep::train(
            &mut world,
            &schedule,
            limits,
            done,
            &mut agent,
            &mut |w| {
                if keep {
                    poses.push(pose(w));
                }
            },
        )?;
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
    }
    agent.finish(train_steps, eval_steps)?;
    Ok((done, train_steps, eval_steps))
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
