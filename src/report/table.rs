//! The milestone table of a sweep: per selector, over seeds, the trials (or
//! epochs) to learn each goal and to reach overall 0.95 and 1.0, goals
//! learned at fixed trials, and the wasted fraction, beside the paper.

use super::data::{RunData, SweepData};
use super::paper;
use super::stats::{mean, median};
use crate::experiment::metrics::{self, Milestone};
use serde::Serialize;
use std::collections::BTreeMap;

/// A milestone over seeds: median and range of those that reached it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    pub reached: usize,
    pub runs: usize,
    pub median: Option<f64>,
    pub min: Option<usize>,
    pub max: Option<usize>,
}

impl Spread {
    /// `values`: per run, the milestone if it was reached.
    pub fn of(values: &[Option<usize>]) -> Spread {
        let got: Vec<usize> = values.iter().flatten().copied().collect();
        let as_f: Vec<f64> = got.iter().map(|&v| v as f64).collect();
        Spread {
            reached: got.len(),
            runs: values.len(),
            median: median(&as_f),
            min: got.iter().min().copied(),
            max: got.iter().max().copied(),
        }
    }

    pub fn text(&self) -> String {
        match (self.median, self.min, self.max) {
            (Some(m), Some(lo), Some(hi)) => {
                format!("{m:.0} [{lo}–{hi}] ({}/{})", self.reached, self.runs)
            }
            _ => format!("— (0/{})", self.runs),
        }
    }
}

/// One selector's row.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub selector: String,
    pub seeds: Vec<u64>,
    /// In epochs when the scenario has epochs of several trials, else trials.
    pub unit: &'static str,
    pub goal_learned: BTreeMap<String, Spread>,
    pub overall_095: Spread,
    pub overall_100: Spread,
    /// Median over seeds of goals learned at each checkpoint trial.
    pub goals_learned_at: BTreeMap<usize, f64>,
    pub wasted_fraction: f64,
    pub paper: Option<&'static str>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Table {
    pub scenario: String,
    pub goals: Vec<String>,
    pub rows: Vec<Row>,
}

pub fn table(data: &SweepData) -> Table {
    let epochs = data.trials_per_epoch > 1;
    let unit = if epochs { "epochs" } else { "trials" };
    let pick = |m: Option<Milestone>| m.map(|m| if epochs { m.epoch } else { m.trial });
    let rows = data
        .runs
        .iter()
        .map(|(sel, runs)| {
            let ms: Vec<_> = runs
                .iter()
                .map(|r| {
                    metrics::milestones(&r.evals, &data.goals, data.trials_per_epoch, data.learned)
                })
                .collect();
            let goal_learned = data
                .goals
                .iter()
                .map(|g| {
                    (
                        g.clone(),
                        Spread::of(
                            &ms.iter()
                                .map(|m| pick(m.goal_learned[g]))
                                .collect::<Vec<_>>(),
                        ),
                    )
                })
                .collect();
            let checkpoints = checkpoints(runs);
            let goals_learned_at = checkpoints
                .into_iter()
                .filter_map(|t| {
                    let v: Vec<f64> = runs
                        .iter()
                        .filter_map(|r| {
                            metrics::learned_at(&r.evals, t, data.learned).map(|n| n as f64)
                        })
                        .collect();
                    median(&v).map(|m| (t, m))
                })
                .collect();
            Row {
                selector: sel.clone(),
                seeds: runs.iter().map(|r| r.summary.seed).collect(),
                unit,
                goal_learned,
                overall_095: Spread::of(
                    &ms.iter().map(|m| pick(m.overall_095)).collect::<Vec<_>>(),
                ),
                overall_100: Spread::of(
                    &ms.iter().map(|m| pick(m.overall_100)).collect::<Vec<_>>(),
                ),
                goals_learned_at,
                wasted_fraction: mean(
                    &runs
                        .iter()
                        .map(|r| r.summary.wasted_fraction)
                        .collect::<Vec<_>>(),
                ),
                paper: paper::claim(&data.scenario, sel),
            }
        })
        .collect();
    Table {
        scenario: data.scenario.clone(),
        goals: data.goals.clone(),
        rows,
    }
}

fn checkpoints(runs: &[RunData]) -> Vec<usize> {
    let n = runs.iter().map(|r| r.summary.trials).max().unwrap_or(0);
    let mut c: Vec<usize> = (1..=n / 1000).map(|k| k * 1000).collect();
    if c.last() != Some(&n) && n > 0 {
        c.push(n);
    }
    c
}

impl Table {
    /// The table as Markdown: milestones first, then goals learned over time.
    pub fn markdown(&self) -> String {
        let Some(first) = self.rows.first() else {
            return String::new();
        };
        let unit = first.unit;
        let mut s = format!(
            "Milestones in {unit}: median [range] over the seeds that reached it (reached/runs). A goal is learned at greedy performance ≥ 0.9.\n\n"
        );
        s += "| selector | seeds |";
        for g in &self.goals {
            s += &format!(" {g} |");
        }
        s += " overall ≥ 0.95 | overall = 1.0 | wasted |\n|---|---|";
        s += &"---|".repeat(self.goals.len() + 3);
        s += "\n";
        for r in &self.rows {
            s += &format!("| {} | {} |", r.selector, r.seeds.len());
            for g in &self.goals {
                s += &format!(" {} |", r.goal_learned[g].text());
            }
            s += &format!(
                " {} | {} | {:.0} % |\n",
                r.overall_095.text(),
                r.overall_100.text(),
                100.0 * r.wasted_fraction
            );
        }
        let cps: Vec<usize> = first.goals_learned_at.keys().copied().collect();
        s += &format!(
            "\nGoals learned (of {}), median over seeds, at trial:\n\n| selector |",
            self.goals.len()
        );
        for t in &cps {
            s += &format!(" {t} |");
        }
        s += " the paper |\n|---|";
        s += &"---|".repeat(cps.len() + 1);
        s += "\n";
        for r in &self.rows {
            s += &format!("| {} |", r.selector);
            for t in &cps {
                s += &r
                    .goals_learned_at
                    .get(t)
                    .map_or(" — |".to_string(), |v| format!(" {v} |"));
            }
            s += &format!(" {} |\n", r.paper.unwrap_or(""));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_of_reached_runs_only() {
        let s = Spread::of(&[Some(400), None, Some(200), Some(300)]);
        assert_eq!(
            (s.reached, s.runs, s.median, s.min, s.max),
            (3, 4, Some(300.0), Some(200), Some(400))
        );
        assert_eq!(s.text(), "300 [200–400] (3/4)");
        assert_eq!(Spread::of(&[None, None]).text(), "— (0/2)");
    }

    #[test]
    fn table_on_a_hand_made_sweep() {
        use crate::experiment::metrics::{Evaluation, Milestones};
        use crate::experiment::summary::Summary;
        let goals = vec!["a".to_string(), "b".to_string()];
        let run = |seed: u64, curve: &[(usize, f64, f64)], wasted: usize| {
            let evals: Vec<Evaluation> = curve
                .iter()
                .map(|&(trial, a, b)| Evaluation {
                    trial,
                    performance: vec![a, b],
                })
                .collect();
            let summary = Summary {
                scenario: "x".into(),
                selector: "grail".into(),
                seed,
                trials: 2000,
                epochs: 1000,
                trials_per_epoch: 2,
                goals: goals.clone(),
                milestones: Milestones {
                    goal_learned: Default::default(),
                    overall_095: None,
                    overall_100: None,
                },
                goals_learned_at: Default::default(),
                final_performance: Default::default(),
                final_overall: 0.0,
                successes: 0,
                wasted_fraction: wasted as f64 / 2000.0,
                train_steps: 0,
                eval_steps: 0,
                wall_time_s: 0.0,
                steps_per_second: 0.0,
            };
            RunData {
                dir: "x".into(),
                summary,
                evals,
                wasted: vec![false; 2000],
            }
        };
        let data = SweepData {
            scenario: "x".into(),
            goals: goals.clone(),
            trials_per_epoch: 2,
            learned: 0.9,
            runs: BTreeMap::from([(
                "grail".to_string(),
                vec![
                    run(1, &[(0, 0.0, 0.0), (1000, 0.9, 0.5), (2000, 1.0, 1.0)], 200),
                    run(2, &[(0, 0.0, 0.0), (1000, 1.0, 1.0), (2000, 1.0, 1.0)], 600),
                ],
            )]),
        };
        let t = table(&data);
        let r = &t.rows[0];
        assert_eq!(r.unit, "epochs");
        // a learned at trial 1000 in both seeds: epoch 500.
        assert_eq!(r.goal_learned["a"].median, Some(500.0));
        // b at epoch 1000 (seed 1) and 500 (seed 2): median 750.
        assert_eq!(
            (r.goal_learned["b"].min, r.goal_learned["b"].max),
            (Some(500), Some(1000))
        );
        assert_eq!(r.goal_learned["b"].median, Some(750.0));
        assert_eq!(r.overall_100.reached, 2);
        assert_eq!(r.goals_learned_at[&1000], 1.5);
        assert_eq!(r.goals_learned_at[&2000], 2.0);
        assert!((r.wasted_fraction - 0.2).abs() < 1e-12);
        assert!(t.markdown().contains("| grail | 2 |"));
    }
}
