//! The logger role: joins a running run over Zenoh, turns what the sim and
//! the selector publish (trial records, the selector's values, evaluations,
//! thinned arm motion) into the same [`viz`](crate::viz) events the headless
//! observer makes, and feeds the same [`Logger`] thread.
//!
//! It only listens: the other roles `put` their events whether or not anyone
//! subscribes, and never wait for it, so a logger can join late (it shows
//! from the point it joined), leave or crash without touching the run's
//! records. Everything it receives goes through one [`Inbox`], so garbage on
//! the run's keys is counted and dropped.

use super::expert::until_end;
use super::zenoh_context::ZenohContext;
use crate::experiment::config::Experiment;
use crate::experiment::records::{EvalRecord, TrialRecord};
use crate::viz::event::{Clock, Event, Frame, TrialDone};
use crate::viz::logger::{DEFAULT_CAPACITY, Logger, LoggerStats};
use crate::viz::observer::{chain, run_info};
use crate::viz::target::Target;
use crate::wire::inbox::Counts;
use crate::wire::keys::role;
use crate::wire::messages::Motion;
use crate::wire::{Inbox, Keys, Message};
use crate::world::robot::Arm;
use anyhow::{Result, anyhow};
use std::collections::BTreeMap;
use std::time::Duration;
use zenoh::Session;

/// What the logger saw, for its end-of-run line.
#[derive(Debug, Clone, Copy, Default)]
pub struct LoggerReport {
    /// The first trial record it received (0: none).
    pub first_trial: u64,
    pub trials: u64,
    pub evaluations: u64,
    pub motions: u64,
    pub logger: LoggerStats,
    pub wire: Counts,
}

/// Turns run messages into logger events; pure, so it is tested without a network.
pub struct Converter {
    goals: Vec<String>,
    arm: Arm,
    trials_per_epoch: u64,
    /// Training control steps so far, as far as this logger knows.
    steps: u64,
    /// The trial whose motion last set `steps`.
    synced: u64,
    /// The selector's values by 0-based trial, until its record arrives.
    values: BTreeMap<u64, Vec<f64>>,
    pub report: LoggerReport,
}

impl Converter {
    pub fn new(x: &Experiment) -> Self {
        Converter {
            goals: x.goals(),
            arm: x.scenario.arm.clone(),
            trials_per_epoch: x.file.protocol.trials_per_epoch.max(1) as u64,
            steps: 0,
            synced: 0,
            values: BTreeMap::new(),
            report: LoggerReport::default(),
        }
    }

    fn clock(&self, trial: u64) -> Clock {
        Clock {
            step: self.steps,
            trial,
            epoch: trial.div_ceil(self.trials_per_epoch).max(1),
        }
    }

    /// The events of one message; `Err` names why it makes no sense here.
    pub fn convert(&mut self, m: Message) -> Result<Vec<Event>, &'static str> {
        match m {
            Message::Trial(r) => self.trial(r).map(|e| vec![e]),
            Message::Values {
                trial,
                goal,
                values,
            } => {
                if usize::from(goal) >= self.goals.len() || values.len() != self.goals.len() {
                    return Err("values for another scenario");
                }
                self.values.insert(trial, values);
                // Keep only recent ones: a record older than this never comes.
                while self.values.len() > 64 {
                    self.values.pop_first();
                }
                Ok(vec![])
            }
            Message::Evaluation(rows) => self.evaluation(rows).map(|e| vec![e]),
            Message::Motion(m) => self.motion(m).map(|e| vec![e]),
            Message::WorldState { .. } | Message::Control(_) => Ok(vec![]),
            _ => Err("not an event of the run"),
        }
    }

    fn goal(&self, name: &str) -> Result<usize, &'static str> {
        self.goals
            .iter()
            .position(|g| g == name)
            .ok_or("a goal not in the scenario")
    }

    fn trial(&mut self, r: TrialRecord) -> Result<Event, &'static str> {
        let goal = self.goal(&r.goal)?;
        let trial = r.trial as u64;
        if self.synced != trial {
            self.steps += r.steps as u64;
        }
        if self.report.first_trial == 0 {
            self.report.first_trial = trial;
        }
        self.report.trials += 1;
        let values = self
            .values
            .remove(&trial.saturating_sub(1))
            .unwrap_or_default();
        Ok(Event::Trial(TrialDone {
            clock: Clock {
                epoch: r.epoch as u64,
                ..self.clock(trial)
            },
            goal,
            success: r.success,
            competence: r.competence,
            intrinsic_reward: r.intrinsic_reward,
            wasted: r.wasted,
            values,
        }))
    }

    fn evaluation(&mut self, rows: Vec<EvalRecord>) -> Result<Event, &'static str> {
        let first = rows.first().ok_or("an empty evaluation")?;
        let trial = first.trial as u64;
        let performance = self
            .goals
            .iter()
            .map(|g| {
                rows.iter()
                    .find(|r| r.goal == *g)
                    .map_or(f64::NAN, |r| r.performance)
            })
            .collect();
        self.report.evaluations += 1;
        Ok(Event::Evaluation {
            clock: self.clock(trial),
            performance,
        })
    }

    fn motion(&mut self, m: Motion) -> Result<Event, &'static str> {
        let goal = usize::from(m.goal);
        if goal >= self.goals.len() || m.trial == 0 {
            return Err("motion for another scenario");
        }
        let frames: Vec<Frame> = m
            .poses
            .iter()
            .enumerate()
            .map(|(i, p)| Frame {
                step: m.step + i as u64 + 1,
                chain: chain(&self.arm, &p.joints),
                on: p.on,
            })
            .collect();
        // The sim's step count is the truth: resynchronise on it.
        self.steps = m.step + m.poses.len() as u64;
        self.synced = m.trial;
        self.report.motions += 1;
        Ok(Event::Motion {
            clock: self.clock(m.trial),
            goal,
            frames,
        })
    }
}

/// Follow the run on `keys` into `target` until the sim ends it (or leaves
/// for longer than `wait_timeout`).
pub async fn run(
    session: Session,
    keys: Keys,
    x: Experiment,
    target: &Target,
    id: String,
    wait_timeout: Duration,
) -> Result<LoggerReport> {
    let name = format!("{} ({})", x.file.name, keys.root());
    let logger = Logger::start(target, &name, DEFAULT_CAPACITY)?;
    logger.send(Event::Start(run_info(&x)));
    let all = keys.all();
    let sub = session
        .declare_subscriber(&all)
        .await
        .zenoh(format!("subscriber {all}"))?;
    let _token = session
        .liveliness()
        .declare_token(keys.alive(role::LOGGER, &id))
        .await
        .zenoh("liveliness token")?;
    let inbox = Inbox::default();
    let mut conv = Converter::new(&x);
    let mut joined = false;
    let mut feed = |key: &str, bytes: &[u8]| {
        let Some(m) = inbox.open(key, bytes) else {
            return;
        };
        match conv.convert(m) {
            Ok(events) => {
                for e in events {
                    if !joined && let Event::Trial(t) = &e {
                        joined = true;
                        logger.send(Event::Note {
                            clock: t.clock,
                            text: format!("logger joined the run at trial {}", t.clock.trial),
                        });
                    }
                    logger.send(e);
                }
            }
            Err(why) => inbox.unexpected(key, why),
        }
    };
    let receive = async {
        while let Ok(s) = sub.recv_async().await {
            feed(s.key_expr().as_str(), &s.payload().to_bytes());
        }
    };
    let ended = tokio::select! {
        () = receive => Err(anyhow!("the subscriber closed")),
        r = until_end(&session, &keys, &inbox, wait_timeout) => r,
    };
    // The last records may still be on their way when the sim says the end.
    while let Ok(Ok(s)) =
        tokio::time::timeout(super::shutdown::LOGGER_DRAIN, sub.recv_async()).await
    {
        feed(s.key_expr().as_str(), &s.payload().to_bytes());
    }
    let clock = conv.clock(conv.report.trials.max(1));
    let mut report = conv.report;
    logger.send(Event::Note {
        clock,
        text: match &ended {
            Ok(()) => "run ended".to_string(),
            Err(e) => format!("logger stopped: {e}"),
        },
    });
    report.logger = logger.finish();
    report.wire = inbox.counts();
    ended.map(|()| report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::config::RunChoice;
    use crate::wire::codec::{decode, encode};
    use crate::wire::messages::Pose;

    fn x() -> Experiment {
        Experiment::load("interdependent".as_ref(), &RunChoice::default()).unwrap()
    }

    fn record(trial: usize, goal: &str) -> TrialRecord {
        TrialRecord {
            trial,
            epoch: 1,
            goal: goal.into(),
            state: "000000".into(),
            success: false,
            steps: 60,
            competence: 0.25,
            intrinsic_reward: 0.5,
            wasted: false,
            shortcut: false,
        }
    }

    #[test]
    fn messages_become_the_observers_events() {
        let x = x();
        let mut c = Converter::new(&x);
        let motion = Motion {
            trial: 41,
            goal: 2,
            step: 2400,
            poses: vec![
                Pose {
                    joints: [0.1, 0.2, 0.3, 0.4],
                    on: 0b101,
                };
                60
            ],
        };
        // One kept trial of experiment 2 costs about 2 KB on the wire.
        let bytes = encode(&Message::Motion(motion.clone())).unwrap();
        assert!(bytes.len() < 2200, "{} bytes", bytes.len());
        assert_eq!(decode(&bytes).unwrap(), Message::Motion(motion.clone()));
        let Event::Motion {
            clock,
            goal,
            frames,
        } = c.convert(Message::Motion(motion)).unwrap()[0].clone()
        else {
            panic!("not motion")
        };
        assert_eq!(
            (clock.trial, clock.step, goal, frames.len()),
            (41, 2460, 2, 60)
        );
        assert_eq!(
            frames[0].chain,
            chain(&x.scenario.arm, &[0.1, 0.2, 0.3, 0.4])
        );
        assert_eq!((frames[0].step, frames[0].on), (2401, 0b101));
        let values = Message::Values {
            trial: 40,
            goal: 2,
            values: vec![1.0; 6],
        };
        assert!(c.convert(values).unwrap().is_empty());
        let Event::Trial(t) = c.convert(Message::Trial(record(41, "c"))).unwrap()[0].clone() else {
            panic!("not a trial")
        };
        // The motion already counted trial 41's steps; the values are trial 41's.
        assert_eq!((t.clock.step, t.goal, t.values.len()), (2460, 2, 6));
        let Event::Trial(t) = c.convert(Message::Trial(record(42, "a"))).unwrap()[0].clone() else {
            panic!("not a trial")
        };
        assert_eq!((t.clock.step, t.values.len()), (2520, 0));
        assert_eq!(c.report.first_trial, 41);
    }

    #[test]
    fn nonsense_is_refused_not_a_panic() {
        let mut c = Converter::new(&x());
        assert!(c.convert(Message::Trial(record(3, "zz"))).is_err());
        assert!(c.convert(Message::Evaluation(vec![])).is_err());
        let m = Motion {
            trial: 1,
            goal: 99,
            step: 0,
            poses: vec![],
        };
        assert!(c.convert(Message::Motion(m)).is_err());
        let v = Message::Values {
            trial: 0,
            goal: 0,
            values: vec![0.0; 2],
        };
        assert!(c.convert(v).is_err());
        assert_eq!(c.report.trials, 0);
    }
}
