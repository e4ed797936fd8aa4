//! `summary.json`: the milestones and totals of one run.

use super::config::Experiment;
use super::metrics::{self, Milestones};
use super::records::{EvalRecord, TrialRecord};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub scenario: String,
    pub selector: String,
    /// The preset the run's learner settings started from.
    #[serde(default)]
    pub preset: crate::experiment::preset::Preset,
    pub seed: u64,
    pub trials: usize,
    pub epochs: usize,
    pub trials_per_epoch: usize,
    pub goals: Vec<String>,
    /// Greedy performance at which a goal counts as learned (`evaluation.learned`).
    #[serde(default = "default_learned")]
    pub learned: f64,
    pub milestones: Milestones,
    /// Goals learned at the last evaluation at or before each multiple of 1000 trials (and the end).
    pub goals_learned_at: BTreeMap<usize, usize>,
    /// Per-goal performance at the last evaluation.
    pub final_performance: BTreeMap<String, f64>,
    pub final_overall: f64,
    pub successes: usize,
    pub wasted_fraction: f64,
    /// Of the successes of goals with a precondition, the share that began
    /// with it false (see [`metrics::shortcut_share`]).
    #[serde(default)]
    pub shortcut_share: Option<f64>,
    /// Per goal with a precondition: its trials during which the
    /// precondition held (see [`metrics::possible_trials`]).
    #[serde(default)]
    pub possible_trials: BTreeMap<String, usize>,
    /// Of the trials until every goal was learned, the share spent on
    /// goals already learned (see [`metrics::on_learned_share`]); none in
    /// summaries written before it was measured.
    #[serde(default)]
    pub on_learned_share: Option<f64>,
    pub train_steps: u64,
    pub eval_steps: u64,
    pub wall_time_s: f64,
    pub steps_per_second: f64,
}

fn default_learned() -> f64 {
    0.9
}

impl Summary {
    pub fn new(
        x: &Experiment,
        trials: &[TrialRecord],
        evals: &[EvalRecord],
        train_steps: u64,
        eval_steps: u64,
        wall_time_s: f64,
    ) -> Summary {
        let goals = x.goals();
        let tpe = x.file.protocol.trials_per_epoch;
        let learned = x.file.evaluation.learned;
        let ev = metrics::evaluations(evals, &goals);
        let n = trials.len();
        let mut checkpoints: Vec<usize> = (1..=n / 1000).map(|k| k * 1000).collect();
        if checkpoints.last() != Some(&n) {
            checkpoints.push(n);
        }
        let goals_learned_at = checkpoints
            .into_iter()
            .filter_map(|t| metrics::learned_at(&ev, t, learned).map(|c| (t, c)))
            .collect();
        let last = ev.last();
        let dependent = x.dependent_goals();
        let milestones = metrics::milestones(&ev, &goals, tpe, learned);
        Summary {
            scenario: x.file.name.clone(),
            selector: x.selector.to_string(),
            preset: x.file.run.as_ref().map(|r| r.preset).unwrap_or_default(),
            seed: x.seed,
            trials: n,
            epochs: n.div_ceil(tpe),
            trials_per_epoch: tpe,
            learned,
            on_learned_share: metrics::on_learned_share(trials, &milestones),
            milestones,
            goals_learned_at,
            final_performance: last
                .map(|e| {
                    goals
                        .iter()
                        .cloned()
                        .zip(e.performance.iter().copied())
                        .collect()
                })
                .unwrap_or_default(),
            final_overall: last.map_or(0.0, |e| e.overall()),
            successes: trials.iter().filter(|t| t.success).count(),
            wasted_fraction: metrics::wasted_fraction(trials),
            shortcut_share: metrics::shortcut_share(trials, &dependent),
            possible_trials: metrics::possible_trials(trials, &dependent),
            train_steps,
            eval_steps,
            wall_time_s,
            steps_per_second: (train_steps + eval_steps) as f64 / wall_time_s.max(1e-9),
            goals,
        }
    }
}
