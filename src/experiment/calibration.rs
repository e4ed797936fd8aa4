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
use super::trial::{Limits, Mode, run_trial};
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
    /// Successful practice trials in which the hand touched another sphere
    /// on its way to the goal: how often practising this goal would light
    /// other spheres as a side effect (a short-cut through a chain).
    pub touched_on_way: usize,
    /// Successful practice trials.
    pub successes: usize,
    /// The hand's path (one point per control step) of every successful
    /// trial among the last [`PATHS_KEPT`] practice trials: where the learned
    /// reach goes, to check a layout for spheres in the way.
    #[serde(skip)]
    pub paths: Vec<Vec<[f64; 3]>>,
}

/// Practice trials at the end of the budget whose successful paths are kept.
pub const PATHS_KEPT: usize = 100;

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
        Limits::of(&f.protocol),
        stream(seed, &format!("calibration/eval/{name}")),
    );
    let mut expert = Expert::new(&f.expert, stream(seed, &format!("expert/{name}")));
    let reach = &x.scenario.reach[goal];
    let (context, on) = (reach.context.clone(), reach.on.clone());
    let learned = f.evaluation.learned;
    let mut trials_to_learn = None;
    let mut early_successes = 0;
    let mut performance = 0.0;
    let (mut touched_on_way, mut successes) = (0, 0);
    let mut paths = Vec::new();
    for t in 1..=budget {
        let mut other = false;
        let mut path = Vec::new();
        // Only the last trials' paths are kept: no forward kinematics before.
        let keep = t + PATHS_KEPT > budget;
        world.place(&context, &on);
        world.place_arm();
        let Ok(outcome) = run_trial(
            &mut world,
            &mut expert,
            goal,
            Limits::of(&f.protocol),
            Mode::Learn,
            &mut |w| {
                if keep {
                    let h = w.hand();
                    path.push([h.x, h.y, h.z]);
                }
                other |= w
                    .touched()
                    .iter()
                    .enumerate()
                    .any(|(s, &touch)| touch && s != goal)
            },
        );
        if outcome.success {
            successes += 1;
            touched_on_way += usize::from(other);
            if keep {
                paths.push(path);
            }
        }
        if t <= 20 && outcome.success {
            early_successes += 1;
        }
        if t % check_every == 0 || t == budget {
            let Ok((p, _)) = eval.evaluate_goal(goal, &mut expert);
            performance = p;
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
        touched_on_way,
        successes,
        paths,
    }
}
