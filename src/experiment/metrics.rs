//! Milestones and totals, computed from a run's records.
//!
//! Pure functions of `trials.csv` and `eval.csv` rows, so the report over a
//! sweep and the summary of one run compute the same numbers the same way.

use super::records::{EvalRecord, TrialRecord};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// When something first happened: after `trial` trials, in epoch `epoch`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Milestone {
    pub trial: usize,
    pub epoch: usize,
}

impl Milestone {
    pub fn at(trial: usize, trials_per_epoch: usize) -> Self {
        Milestone {
            trial,
            epoch: trial.div_ceil(trials_per_epoch),
        }
    }
}

/// One evaluation: the trial it ran after, and each goal's performance in goal order.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub trial: usize,
    pub performance: Vec<f64>,
}

impl Evaluation {
    pub fn overall(&self) -> f64 {
        self.performance.iter().sum::<f64>() / self.performance.len() as f64
    }
    pub fn learned(&self, threshold: f64) -> usize {
        self.performance
            .iter()
            .filter(|&&p| p >= threshold - 1e-9)
            .count()
    }
}

/// Group long-format evaluation rows into evaluations (goal order as given).
pub fn evaluations(rows: &[EvalRecord], goals: &[String]) -> Vec<Evaluation> {
    let mut by_trial: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for r in rows {
        if let Some(g) = goals.iter().position(|g| *g == r.goal) {
            by_trial
                .entry(r.trial)
                .or_insert_with(|| vec![f64::NAN; goals.len()])[g] = r.performance;
        }
    }
    by_trial
        .into_iter()
        .map(|(trial, performance)| Evaluation { trial, performance })
        .collect()
}

/// First evaluation at which `pred` holds.
pub fn first(
    evals: &[Evaluation],
    tpe: usize,
    pred: impl Fn(&Evaluation) -> bool,
) -> Option<Milestone> {
    evals
        .iter()
        .find(|e| pred(e))
        .map(|e| Milestone::at(e.trial, tpe))
}

/// Per-goal and overall milestones of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Milestones {
    /// Per goal: first evaluation with performance ≥ the learned threshold.
    pub goal_learned: BTreeMap<String, Option<Milestone>>,
    /// First evaluation with overall performance ≥ 0.95.
    pub overall_095: Option<Milestone>,
    /// First evaluation with overall performance 1.0 ("perfect").
    pub overall_100: Option<Milestone>,
    /// First evaluation with every goal at or above the learned threshold.
    #[serde(default)]
    pub all_learned: Option<Milestone>,
}

pub fn milestones(evals: &[Evaluation], goals: &[String], tpe: usize, learned: f64) -> Milestones {
    let goal_learned = goals
        .iter()
        .enumerate()
        .map(|(g, name)| {
            (
                name.clone(),
                first(evals, tpe, |e| e.performance[g] >= learned - 1e-9),
            )
        })
        .collect();
    Milestones {
        goal_learned,
        overall_095: first(evals, tpe, |e| e.overall() >= 0.95 - 1e-9),
        overall_100: first(evals, tpe, |e| e.overall() >= 1.0 - 1e-9),
        all_learned: first(evals, tpe, |e| e.learned(learned) == goals.len()),
    }
}

/// Goals at or above the learned threshold at the last evaluation at or before `trial`.
pub fn learned_at(evals: &[Evaluation], trial: usize, learned: f64) -> Option<usize> {
    evals
        .iter()
        .take_while(|e| e.trial <= trial)
        .last()
        .map(|e| e.learned(learned))
}

/// Of the successes of goals that have a precondition, the fraction that
/// began with it false (the expert set the precondition itself on its way);
/// `None` when there are no such successes.
pub fn shortcut_share(trials: &[TrialRecord], dependent: &[String]) -> Option<f64> {
    let successes: Vec<&TrialRecord> = trials
        .iter()
        .filter(|t| t.success && dependent.contains(&t.goal))
        .collect();
    (!successes.is_empty())
        .then(|| successes.iter().filter(|t| t.shortcut).count() as f64 / successes.len() as f64)
}

/// Per goal with a precondition: its trials during which the precondition
/// held at some step (the practice that could succeed). How well a selector
/// walks a chain shows here: only these trials can reward the end of a
/// chain. They are not the only ones its expert improves in: after a
/// success it also improves in trials that cannot light (see [`found`];
/// docs/results.md, "Why", measures it).
pub fn possible_trials(trials: &[TrialRecord], dependent: &[String]) -> BTreeMap<String, usize> {
    dependent
        .iter()
        .map(|g| {
            let n = trials.iter().filter(|t| t.goal == *g && !t.wasted).count();
            (g.clone(), n)
        })
        .collect()
}

/// Of the trials up to the evaluation that first found every goal learned
/// (the whole run if none did), the share whose goal an earlier evaluation
/// had already found learned: practice spent on a goal no longer needing
/// it while others still did. Choosing uniformly gives about the mean
/// share of goals learned over that time; a selector that lingers on goals
/// just mastered gives more. `None` without trials in the window.
pub fn on_learned_share(trials: &[TrialRecord], milestones: &Milestones) -> Option<f64> {
    let end = milestones.all_learned.map_or(usize::MAX, |m| m.trial);
    let window: Vec<&TrialRecord> = trials.iter().filter(|t| t.trial <= end).collect();
    let on_learned = window
        .iter()
        .filter(|t| {
            milestones
                .goal_learned
                .get(&t.goal)
                .copied()
                .flatten()
                .is_some_and(|m| m.trial < t.trial)
        })
        .count();
    (!window.is_empty()).then(|| on_learned as f64 / window.len() as f64)
}

/// When a goal was found and what it took to keep it: its first success in
/// training, and its training successes up to the evaluation that found it
/// learned (none if it never was).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Found {
    pub first: Option<Milestone>,
    pub successes_to_learned: Option<usize>,
}

/// [`Found`] for every goal. The gap between a goal's first success and its
/// learned milestone, and how few successes fill it, separate finding a
/// goal (where a selector that looks ahead can help) from consolidating it
/// (the expert's work, from whatever practice the selector gives it).
pub fn found(
    trials: &[TrialRecord],
    goals: &[String],
    tpe: usize,
    learned: &BTreeMap<String, Option<Milestone>>,
) -> BTreeMap<String, Found> {
    goals
        .iter()
        .map(|g| {
            let wins: Vec<usize> = trials
                .iter()
                .filter(|t| t.goal == *g && t.success)
                .map(|t| t.trial)
                .collect();
            let first = wins.first().map(|&t| Milestone::at(t, tpe));
            let successes_to_learned = learned
                .get(g)
                .copied()
                .flatten()
                .map(|m| wins.iter().filter(|&&t| t <= m.trial).count());
            (
                g.clone(),
                Found {
                    first,
                    successes_to_learned,
                },
            )
        })
        .collect()
}

/// Fraction of trials whose goal's precondition held at no step of the trial.
pub fn wasted_fraction(trials: &[TrialRecord]) -> f64 {
    if trials.is_empty() {
        return 0.0;
    }
    trials.iter().filter(|t| t.wasted).count() as f64 / trials.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(data: &[(usize, &str, f64)]) -> Vec<EvalRecord> {
        data.iter()
            .map(|&(trial, g, p)| EvalRecord {
                trial,
                goal: g.into(),
                performance: p,
            })
            .collect()
    }

    #[test]
    fn milestones_on_a_hand_made_run() {
        let goals = vec!["a".to_string(), "b".to_string()];
        let r = rows(&[
            (0, "a", 0.0),
            (0, "b", 0.0),
            (40, "a", 0.9),
            (40, "b", 0.5),
            (80, "a", 0.8),
            (80, "b", 1.0),
            (120, "a", 1.0),
            (120, "b", 1.0),
        ]);
        let e = evaluations(&r, &goals);
        assert_eq!(e.len(), 4);
        assert!((e[2].overall() - 0.9).abs() < 1e-12);
        let m = milestones(&e, &goals, 4, 0.9);
        assert_eq!(
            m.goal_learned["a"],
            Some(Milestone {
                trial: 40,
                epoch: 10
            })
        );
        assert_eq!(
            m.goal_learned["b"],
            Some(Milestone {
                trial: 80,
                epoch: 20
            })
        );
        assert_eq!(
            m.overall_095,
            Some(Milestone {
                trial: 120,
                epoch: 30
            })
        );
        assert_eq!(
            m.overall_100,
            Some(Milestone {
                trial: 120,
                epoch: 30
            })
        );
        // At 80 a has slipped to 0.8: every goal learned together only at 120.
        assert_eq!(
            m.all_learned,
            Some(Milestone {
                trial: 120,
                epoch: 30
            })
        );
        assert_eq!(learned_at(&e, 100, 0.9), Some(1));
        assert_eq!(learned_at(&e, 200, 0.9), Some(2));
        assert_eq!(learned_at(&e, 39, 0.9), Some(0));
        let never = milestones(&e[..2], &goals, 4, 0.9);
        assert_eq!(never.overall_095, None);
        assert_eq!(never.goal_learned["b"], None);
    }

    /// A training trial with only what the metrics read (4 trials an epoch).
    fn record(
        trial: usize,
        goal: &str,
        success: bool,
        wasted: bool,
        shortcut: bool,
    ) -> TrialRecord {
        TrialRecord {
            trial,
            epoch: trial.div_ceil(4),
            goal: goal.into(),
            state: String::new(),
            success,
            steps: 10,
            competence: 0.0,
            intrinsic_reward: 0.0,
            wasted,
            shortcut,
        }
    }

    #[test]
    fn shortcut_share_counts_successes_of_dependent_goals_only() {
        let t = |goal: &str, success, wasted, shortcut| record(1, goal, success, wasted, shortcut);
        let trials = vec![
            t("a", true, false, true),
            t("a", true, false, false),
            t("a", true, false, false),
            t("a", false, true, false),
            t("b", true, false, false),
            t("c", true, false, false),
        ];
        let dep = vec!["a".to_string()];
        assert_eq!(shortcut_share(&trials, &dep), Some(1.0 / 3.0));
        assert_eq!(shortcut_share(&trials, &[]), None);
        assert_eq!(shortcut_share(&trials[3..4], &dep), None);
        assert!((wasted_fraction(&trials) - 1.0 / 6.0).abs() < 1e-12);
        // Three of a's four trials could succeed; b has no precondition.
        let possible = possible_trials(&trials, &dep);
        assert_eq!(possible.into_iter().collect::<Vec<_>>(), [("a".into(), 3)]);
    }

    #[test]
    fn on_learned_share_counts_trials_of_goals_learned_before_them() {
        let t = |trial: usize, goal: &str| record(trial, goal, false, false, false);
        // a learned at the evaluation after trial 4, b after trial 8, when
        // every goal is learned; trial 9 and later are outside the window.
        let trials = vec![
            t(1, "a"),
            t(2, "b"),
            t(4, "a"),
            t(5, "a"),
            t(6, "b"),
            t(7, "a"),
            t(8, "a"),
            t(9, "a"),
        ];
        let learned = |trial| Some(Milestone::at(trial, 4));
        let mut m = Milestones {
            goal_learned: BTreeMap::from([("a".into(), learned(4)), ("b".into(), learned(8))]),
            overall_095: None,
            overall_100: None,
            all_learned: learned(8),
        };
        // Trials 5, 7 and 8 are of a after trial 4: 3 of the 7 up to trial 8.
        assert_eq!(on_learned_share(&trials, &m), Some(3.0 / 7.0));
        // Never all learned: the whole run, 4 of 8 (trial 9 counts too).
        m.all_learned = None;
        assert_eq!(on_learned_share(&trials, &m), Some(4.0 / 8.0));
        // Nothing learned: 0; no trials: none.
        m.goal_learned = BTreeMap::from([("a".into(), None), ("b".into(), None)]);
        assert_eq!(on_learned_share(&trials, &m), Some(0.0));
        assert_eq!(on_learned_share(&[], &m), None);
    }

    #[test]
    fn found_is_the_first_success_and_the_successes_until_learned() {
        let t = |trial: usize, goal: &str, success| record(trial, goal, success, false, false);
        let trials = vec![
            t(1, "a", false),
            t(6, "a", true),
            t(7, "b", true),
            t(9, "a", false),
            t(12, "a", true),
            t(13, "a", true),
        ];
        let goals: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
        // a learned at the evaluation after trial 12, b never, c never lit.
        let learned = BTreeMap::from([
            ("a".to_string(), Some(Milestone::at(12, 4))),
            ("b".to_string(), None),
            ("c".to_string(), None),
        ]);
        let f = found(&trials, &goals, 4, &learned);
        assert_eq!(f["a"].first, Some(Milestone { trial: 6, epoch: 2 }));
        // Trial 13's success came after the evaluation: not counted.
        assert_eq!(f["a"].successes_to_learned, Some(2));
        assert_eq!(f["b"].first, Some(Milestone { trial: 7, epoch: 2 }));
        assert_eq!(f["b"].successes_to_learned, None);
        assert_eq!(f["c"], Found::default());
    }

    #[test]
    fn epoch_of_a_milestone_rounds_up() {
        assert_eq!(Milestone::at(1, 4).epoch, 1);
        assert_eq!(Milestone::at(4, 4).epoch, 1);
        assert_eq!(Milestone::at(5, 4).epoch, 2);
        assert_eq!(Milestone::at(0, 4).epoch, 0);
    }
}
