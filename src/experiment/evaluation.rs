//! Evaluation: how good is each expert, measured outside learning.
//!
//! For each goal the harness puts a world of its own in the state that the
//! shortest way of lighting the goal in training leaves before the goal's own
//! trial (the spheres lit on the way on, the contexts as needed, everything
//! else off: [`crate::world::scenario::feasibility`]), starts the arm at home (with the usual
//! jitter, from the evaluation's own random stream) and runs the expert
//! greedily: no noise, no learning. A goal's performance is its success rate
//! over the attempts; overall performance is the mean over goals. Evaluating
//! never changes the training world, the experts or any training random stream.

use super::trial::{Limits, Mode, Policy, run_trial};
use crate::rng::Rng;
use crate::world::{Scenario, World, WorldSnapshot};
use std::sync::Arc;

pub struct Evaluator {
    world: World,
    /// Per goal: the context and sphere bits that make its precondition hold.
    setups: Vec<(Vec<bool>, Vec<bool>)>,
    attempts: usize,
    limits: Limits,
}

impl Evaluator {
    pub fn new(scenario: Arc<Scenario>, attempts: usize, limits: Limits, rng: Rng) -> Self {
        let setups = scenario
            .reach
            .iter()
            .map(|r| (r.context.clone(), r.on.clone()))
            .collect();
        Evaluator {
            world: World::new(scenario, rng),
            setups,
            attempts,
            limits,
        }
    }

    /// Where the evaluation's world stands (checkpoints).
    pub fn snapshot(&self) -> WorldSnapshot {
        self.world.snapshot()
    }

    pub fn restore(&mut self, s: WorldSnapshot) -> Result<(), String> {
        self.world.restore(s)
    }

    /// Success rate of `goal`'s expert over the attempts, and the control
    /// steps it took.
    pub fn evaluate_goal<P: Policy + ?Sized>(
        &mut self,
        goal: usize,
        expert: &mut P,
    ) -> Result<(f64, u64), P::Error> {
        let mut wins = 0;
        let mut steps = 0;
        for _ in 0..self.attempts {
            let (context, on) = &self.setups[goal];
            self.world.place(context, on);
            self.world.place_arm();
            let outcome = run_trial(
                &mut self.world,
                expert,
                goal,
                self.limits,
                Mode::Greedy,
                &mut |_| {},
            )?;
            wins += usize::from(outcome.success);
            steps += outcome.steps as u64;
        }
        Ok((wins as f64 / self.attempts as f64, steps))
    }
}
