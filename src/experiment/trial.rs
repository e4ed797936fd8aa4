//! One trial: an expert drives the arm from home until its goal lights up or
//! the step budget runs out.
//!
//! This is the inner loop of everything grail does, training and evaluation
//! alike: proprioception → expert → joint command → world step → reward.

use crate::agent::expert::Expert;
use crate::world::World;
use crate::world::robot::{ACTIVE_JOINTS, Joints};
use std::convert::Infallible;

/// Whatever drives the arm through a trial: an [`Expert`] in this process, or
/// a stand-in that forwards each call to an expert elsewhere (the actors).
/// The calls come in the order [`run_trial`] makes them, which is the whole
/// contract: `begin_trial`, then per step `act` and (learning) `learn`, then
/// `end_trial`.
///
/// A stand-in can fail (its expert is out of reach): `act` and `end_trial`
/// then return its error and the trial stops there, so a failure never turns
/// into a made-up command. An expert in memory cannot fail
/// (`Error = Infallible`).
pub trait Policy {
    type Error;
    fn begin_trial(&mut self);
    fn act(&mut self, obs: &Joints, explore: bool) -> Result<[f64; ACTIVE_JOINTS], Self::Error>;
    fn learn(&mut self, reward: f64, next_obs: &Joints, success: bool);
    /// The trial is over (no more calls until the next `begin_trial`).
    fn end_trial(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

impl Policy for Expert {
    type Error = Infallible;
    fn begin_trial(&mut self) {
        Expert::begin_trial(self);
    }
    fn act(&mut self, obs: &Joints, explore: bool) -> Result<[f64; ACTIVE_JOINTS], Infallible> {
        Ok(Expert::act(self, obs, explore))
    }
    fn learn(&mut self, reward: f64, next_obs: &Joints, success: bool) {
        Expert::learn(self, reward, next_obs, success);
    }
}

/// How a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrialOutcome {
    pub success: bool,
    pub steps: usize,
    /// The goal's precondition held before at least one control step: the
    /// trial could have succeeded. A trial where it never held is wasted.
    pub achievable: bool,
}

/// How a trial may end besides success.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Control steps a trial may last (`protocol.max_steps`).
    pub max_steps: usize,
    /// End the trial, without a learning step, when the hand touches the
    /// goal's sphere and it does not light (`protocol.end_at_unlit_touch`).
    pub end_at_unlit_touch: bool,
}

impl Limits {
    pub fn of(p: &crate::experiment::config::Protocol) -> Self {
        Limits {
            max_steps: p.max_steps,
            end_at_unlit_touch: p.end_at_unlit_touch,
        }
    }
}

/// Whether the expert explores and learns (training) or acts greedily (evaluation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Learn,
    Greedy,
}

/// Run one trial of `goal` with `expert`. The world must already be in the
/// trial's starting state (epoch begun, arm placed). `on_step` sees the world
/// after every control step (the logger draws from it).
pub fn run_trial<P: Policy + ?Sized>(
    world: &mut World,
    expert: &mut P,
    goal: usize,
    limits: Limits,
    mode: Mode,
    on_step: &mut dyn FnMut(&World),
) -> Result<TrialOutcome, P::Error> {
    let learn = mode == Mode::Learn;
    expert.begin_trial();
    let mut obs = world.proprioception();
    let mut achievable = false;
    for step in 1..=limits.max_steps {
        // Touches resolve against the state before the step.
        achievable = achievable || world.precondition_holds(goal);
        let action = expert.act(&obs, learn)?;
        let success = world.step(&action).contains(&goal);
        // Reached and not lit: the precondition is missing. With
        // `end_at_unlit_touch` nothing is learned from this step and the
        // trial ends.
        let unlit = !success && limits.end_at_unlit_touch && world.touched()[goal];
        let next = world.proprioception();
        if learn && !unlit {
            expert.learn(if success { 1.0 } else { 0.0 }, &next, success);
        }
        on_step(world);
        if success || unlit {
            expert.end_trial()?;
            return Ok(TrialOutcome {
                success,
                steps: step,
                achievable: achievable || success,
            });
        }
        obs = next;
    }
    expert.end_trial()?;
    Ok(TrialOutcome {
        success: false,
        steps: limits.max_steps,
        achievable,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::config::{Experiment, RunChoice};
    use std::path::Path;
    use std::sync::Arc;

    /// Stands still and counts what it is asked.
    #[derive(Default)]
    struct Still {
        acts: usize,
        learns: usize,
    }

    impl Policy for Still {
        type Error = Infallible;
        fn begin_trial(&mut self) {}
        fn act(&mut self, _: &Joints, _: bool) -> Result<[f64; ACTIVE_JOINTS], Infallible> {
            self.acts += 1;
            Ok([0.0; ACTIVE_JOINTS])
        }
        fn learn(&mut self, _: f64, _: &Joints, _: bool) {
            self.learns += 1;
        }
    }

    #[test]
    fn an_unlit_touch_ends_the_trial_without_learning_only_when_asked() {
        // Goal a (needs f on) with its sphere moved to where the hand rests.
        let x = Experiment::load(Path::new("interdependent"), &RunChoice::default()).unwrap();
        let mut scenario = (*x.scenario).clone();
        let a = scenario.spheres.iter().position(|s| s.name == "a").unwrap();
        let hand = scenario.arm.hand(&scenario.arm.home);
        scenario.spheres[a].position = [hand.x, hand.y, hand.z];
        let scenario = Arc::new(scenario);
        for (end, steps, learns) in [(false, 60, 60), (true, 1, 0)] {
            let mut world = World::new(scenario.clone(), crate::rng::stream(1, "world"));
            let limits = Limits {
                max_steps: 60,
                end_at_unlit_touch: end,
            };
            let mut still = Still::default();
            let Ok(o) = run_trial(&mut world, &mut still, a, limits, Mode::Learn, &mut |_| {});
            assert!(world.touched()[a] && !world.is_on(a));
            assert_eq!((o.success, o.steps, o.achievable), (false, steps, false));
            assert_eq!(
                (still.acts, still.learns),
                (steps, learns),
                "end_at_unlit_touch {end}"
            );
        }
    }
}
