//! One trial: an expert drives the arm from home until its goal lights up or
//! the step budget runs out.
//!
//! This is the inner loop of everything grail does, training and evaluation
//! alike: proprioception → expert → joint command → world step → reward.

use crate::agent::expert::Expert;
use crate::world::World;

/// How a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrialOutcome {
    pub success: bool,
    pub steps: usize,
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
pub fn run_trial(
    world: &mut World,
    expert: &mut Expert,
    goal: usize,
    max_steps: usize,
    mode: Mode,
    on_step: &mut dyn FnMut(&World),
) -> TrialOutcome {
    let learn = mode == Mode::Learn;
    expert.begin_trial();
    let mut obs = world.proprioception();
    for step in 1..=max_steps {
        let action = expert.act(&obs, learn);
        let success = world.step(&action).contains(&goal);
        let next = world.proprioception();
        if learn {
            expert.learn(if success { 1.0 } else { 0.0 }, &next, success);
        }
        on_step(world);
        if success {
            return TrialOutcome {
                success: true,
                steps: step,
            };
        }
        obs = next;
    }
    TrialOutcome {
        success: false,
        steps: max_steps,
    }
}
