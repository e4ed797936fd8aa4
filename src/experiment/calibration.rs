//! Calibration: how many practice trials one expert needs to master one goal.
//!
//! One expert practises one sphere (its precondition held true, the world
//! reset after every trial), and is evaluated greedily every `check_every`
//! practice trials. The figure of merit is the number of practice trials
//! until greedy success first reaches the learned threshold (docs/design.md,
//! "Calibration", says what it is for and what it measures on the shipped
//! layout). [`calibrate_goals`] runs every goal of a scenario over seeds, a
//! few goals at a time, for `grail calibrate` and its layout search.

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

/// One goal's calibrations over several seeds, in the seeds' order.
#[derive(Debug, Clone)]
pub struct GoalCalibration {
    /// The goal's index in the scenario.
    pub goal: usize,
    /// Practice trials each run was allowed.
    pub budget: usize,
    pub runs: Vec<Calibration>,
}

impl GoalCalibration {
    /// Practice trials to the threshold per seed; `budget + 1` where the
    /// run never got there.
    pub fn trials(&self) -> Vec<usize> {
        self.runs
            .iter()
            .map(|c| c.trials_to_learn.unwrap_or(self.budget + 1))
            .collect()
    }

    /// The median of [`Self::trials`] (the upper one of an even count).
    pub fn median(&self) -> usize {
        upper_median(self.trials()).unwrap_or(self.budget + 1)
    }

    /// Seeds on which the goal reached the threshold.
    pub fn learned(&self) -> usize {
        self.runs
            .iter()
            .filter(|c| c.trials_to_learn.is_some())
            .count()
    }

    /// Share of its successful practice trials, over all seeds, that touched
    /// another sphere on the way.
    pub fn touched_share(&self) -> f64 {
        let touched: usize = self.runs.iter().map(|c| c.touched_on_way).sum();
        let successes: usize = self.runs.iter().map(|c| c.successes).sum();
        touched as f64 / successes.max(1) as f64
    }
}

/// The upper median (of an even count, the upper of the middle two).
fn upper_median(mut v: Vec<usize>) -> Option<usize> {
    v.sort_unstable();
    v.get(v.len() / 2).copied()
}

/// How much harder the hardest goal is than the easiest: the largest median
/// over the smallest (1 for none), the figure `grail calibrate` prints and
/// the layout search bounds.
pub fn spread(medians: &[usize]) -> f64 {
    let (lo, hi) = (medians.iter().min(), medians.iter().max());
    *hi.unwrap_or(&1) as f64 / (*lo.unwrap_or(&1)).max(1) as f64
}

/// How unevenly hard the goals are, and how much of that seed noise alone
/// would give.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Unevenness {
    /// The hardest goal's median over the easiest's.
    pub spread: f64,
    /// 95 % bootstrap interval of `spread`, the seeds resampled together
    /// for every goal (a seed is one draw of every goal's streams).
    pub low: f64,
    pub high: f64,
    /// The same statistic where every goal is equally hard: each goal's
    /// seeds drawn from all goals' trials pooled. Its median, and the share
    /// of such draws with a spread at least `spread`: how often seed noise
    /// alone makes a perfectly even layout look this uneven. (The largest of
    /// several noisy medians over the smallest is biased upwards, which is
    /// why the bootstrap interval can start at the point itself, and why
    /// this comparison is the one to read.)
    pub chance: f64,
    pub chance_share: f64,
}

/// Bootstrap resamples behind [`unevenness`].
pub const RESAMPLES: usize = 2000;

/// The [`Unevenness`] of goals calibrated on the same seeds, `trials` being
/// each goal's [`GoalCalibration::trials`] in the seeds' order; `None`
/// without goals or seeds. Medians are upper ones, as
/// [`GoalCalibration::median`]'s. Deterministic: its random stream is fixed.
pub fn unevenness(trials: &[Vec<usize>]) -> Option<Unevenness> {
    use rand::Rng as _;
    let n = trials.first()?.len();
    if n == 0 || trials.iter().any(|t| t.len() != n) {
        return None;
    }
    // Every sample below has n ≥ 1 values, so each has a median.
    let spread_of =
        |medians: Vec<Option<usize>>| spread(&medians.into_iter().flatten().collect::<Vec<_>>());
    let quantile = |mut v: Vec<f64>, p: f64| {
        v.sort_by(f64::total_cmp);
        v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)]
    };
    let mut rng = stream(0, "calibration/unevenness");
    let point = spread_of(trials.iter().map(|t| upper_median(t.clone())).collect());
    let resampled: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            let seeds: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            spread_of(
                trials
                    .iter()
                    .map(|t| upper_median(seeds.iter().map(|&i| t[i]).collect()))
                    .collect(),
            )
        })
        .collect();
    let pool: Vec<usize> = trials.concat();
    let even: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            spread_of(
                (0..trials.len())
                    .map(|_| {
                        upper_median(
                            (0..n)
                                .map(|_| pool[rng.random_range(0..pool.len())])
                                .collect(),
                        )
                    })
                    .collect(),
            )
        })
        .collect();
    Some(Unevenness {
        spread: point,
        low: quantile(resampled.clone(), 0.025),
        high: quantile(resampled, 0.975),
        chance_share: even.iter().filter(|&&e| e >= point - 1e-12).count() as f64
            / even.len() as f64,
        chance: quantile(even, 0.5),
    })
}

/// Calibrate every goal of `x` on every seed, `jobs` goals at a time (each
/// on its own thread; a goal's figures do not depend on it), handing each
/// goal to `on_goal` in goal order as soon as it and every goal before it
/// are done.
pub fn calibrate_goals(
    x: &Experiment,
    seeds: &[u64],
    budget: usize,
    check_every: usize,
    jobs: usize,
    on_goal: &mut dyn FnMut(GoalCalibration),
) {
    let goals = x.goals().len();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, goals.max(1)) {
            let (tx, next) = (tx.clone(), &next);
            scope.spawn(move || {
                loop {
                    let goal = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if goal >= goals {
                        break;
                    }
                    let runs = seeds
                        .iter()
                        .map(|&seed| calibrate(x, goal, seed, budget, check_every))
                        .collect();
                    let done = GoalCalibration { goal, budget, runs };
                    if tx.send(done).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        // Goals finish out of order; hold each until those before it are out.
        let mut ready = std::collections::BTreeMap::new();
        for goal in 0..goals {
            while !ready.contains_key(&goal) {
                // A worker that panicked closes the channel; the scope then
                // carries its panic on.
                let Ok(g) = rx.recv() else { return };
                ready.insert(g.goal, g);
            }
            if let Some(g) = ready.remove(&goal) {
                on_goal(g);
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::config::RunChoice;

    fn run(trials_to_learn: Option<usize>, touched_on_way: usize, successes: usize) -> Calibration {
        Calibration {
            goal: "a".into(),
            seed: 1,
            trials_to_learn,
            early_successes: 0,
            final_performance: 0.0,
            touched_on_way,
            successes,
            paths: vec![],
        }
    }

    #[test]
    fn a_goals_median_counts_a_seed_never_learned_at_budget_plus_one() {
        let g = GoalCalibration {
            goal: 0,
            budget: 600,
            runs: vec![
                run(Some(30), 1, 10),
                run(None, 0, 0),
                run(Some(50), 3, 10),
                run(Some(40), 0, 20),
            ],
        };
        assert_eq!(g.trials(), vec![30, 601, 50, 40]);
        assert_eq!(g.median(), 50, "upper median of 30, 40, 50, 601");
        assert_eq!(g.learned(), 3);
        assert!((g.touched_share() - 4.0 / 40.0).abs() < 1e-12);
        let none = GoalCalibration {
            goal: 0,
            budget: 600,
            runs: vec![],
        };
        assert_eq!(
            (none.median(), none.learned(), none.touched_share()),
            (601, 0, 0.0)
        );
    }

    /// One goal's trials to learn per seed, as a calibration reports them.
    fn goal(trials: &[usize]) -> Vec<usize> {
        GoalCalibration {
            goal: 0,
            budget: 600,
            runs: trials.iter().map(|&t| run(Some(t), 0, 1)).collect(),
        }
        .trials()
    }

    #[test]
    fn unevenness_sets_the_spread_against_what_seed_noise_gives() {
        // Identical goals: no spread, in the data or by chance.
        let same = [goal(&[20; 9]), goal(&[20; 9])];
        let u = unevenness(&same).unwrap();
        assert_eq!((u.spread, u.low, u.high, u.chance), (1.0, 1.0, 1.0, 1.0));
        assert_eq!(u.chance_share, 1.0);
        // One goal of six three times as hard on every seed: spread 3
        // whatever the resample. Pooled, five sixths of the draws are easy,
        // so an even layout rarely looks this uneven.
        let easy = [10, 11, 12, 10, 11, 12, 10, 11, 12];
        let mut uneven: Vec<Vec<usize>> = (0..5).map(|_| goal(&easy)).collect();
        uneven.push(goal(&easy.map(|t| 3 * t)));
        let u = unevenness(&uneven).unwrap();
        assert_eq!(u.spread, 3.0);
        // Seeds are resampled together for every goal: always 3 (per goal,
        // the easy goals' medians would differ and the spread would move).
        assert_eq!((u.low, u.high), (3.0, 3.0));
        assert!(u.chance >= 1.0 && u.chance < 1.5, "{u:?}");
        assert!(u.chance_share < 0.05, "{u:?}");
        // Deterministic.
        assert_eq!(unevenness(&uneven), Some(u));
        assert_eq!(unevenness(&[]), None);
        assert_eq!(unevenness(&[goal(&[1, 2]), goal(&[1])]), None);
    }

    #[test]
    fn goals_come_in_order_and_alike_on_one_thread_or_three() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/scenarios/interdependent.toml");
        let x = Experiment::load(&path, &RunChoice::default()).unwrap();
        let collect = |jobs| {
            let mut out = Vec::new();
            calibrate_goals(&x, &[1, 2], 10, 5, jobs, &mut |g| {
                out.push((g.goal, g.trials(), g.touched_share()));
            });
            out
        };
        let one = collect(1);
        assert_eq!(
            one.iter().map(|g| g.0).collect::<Vec<_>>(),
            (0..6).collect::<Vec<_>>()
        );
        assert_eq!(collect(3), one);
    }
}
