//! Calibration: how many practice trials one expert needs to master one goal.
//!
//! One expert practises one sphere (its precondition held true, the world
//! reset after every trial), and is evaluated greedily every `check_every`
//! practice trials. The figure of merit is the number of practice trials
//! until greedy success first reaches the learned threshold. The world and
//! learner parameters in `assets/` are tuned so that this lands in roughly
//! 200–400 trials: that is what makes the paper's time scales come out.

use super::config::Experiment;
use super::evaluation::Evaluator;
use super::trial::{Mode, run_trial};
use crate::agent::expert::Expert;
use crate::rng::stream;
use crate::world::World;
use serde::Serialize;

/// One expert's calibration on one goal with one seed.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    pub goal: String,
    pub seed: u64,
    /// Practice trials until greedy success ≥ threshold, if reached.
    pub trials_to_learn: Option<usize>,
    /// Successes in the first 20 practice trials.
    pub early_successes: usize,
    /// Greedy performance at the end of the budget.
    pub final_performance: f64,
}

/// Practise `goal` alone for up to `budget` trials.
pub fn calibrate(
    x: &Experiment,
    goal: usize,
    seed: u64,
    budget: usize,
    check_every: usize,
) -> Calibration {
    let f = &x.file;
    let name = x.goals()[goal].clone();
    let mut world = World::new(
        x.scenario.clone(),
        stream(seed, &format!("calibration/world/{name}")),
    );
    let mut eval = Evaluator::new(
        x.scenario.clone(),
        f.evaluation.attempts,
        f.protocol.max_steps,
        stream(seed, &format!("calibration/eval/{name}")),
    );
    let mut expert = Expert::new(&f.expert, stream(seed, &format!("expert/{name}")));
    let (nc, ns) = (x.scenario.contexts.len(), x.scenario.spheres.len());
    let (context, on) = x.scenario.spheres[goal]
        .requires
        .witness(nc, ns)
        .expect("checked scenario");
    let learned = f.evaluation.learned;
    let mut trials_to_learn = None;
    let mut early_successes = 0;
    let mut performance = 0.0;
    for t in 1..=budget {
        world.place(&context, &on);
        world.begin_trial();
        let outcome = run_trial(
            &mut world,
            &mut expert,
            goal,
            f.protocol.max_steps,
            Mode::Learn,
            &mut |_| {},
        );
        if t <= 20 && outcome.success {
            early_successes += 1;
        }
        if t % check_every == 0 || t == budget {
            performance = eval.evaluate_goal(goal, &mut expert).0;
            if trials_to_learn.is_none() && performance >= learned - 1e-9 {
                trials_to_learn = Some(t);
            }
        }
    }
    Calibration {
        goal: name,
        seed,
        trials_to_learn,
        early_successes,
        final_performance: performance,
    }
}
