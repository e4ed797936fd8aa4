//! The milestone table of a sweep: per selector, over seeds, the trials (or
//! epochs) to learn each goal and to reach overall 0.95 and 1.0, goals
//! learned at fixed trials, and the wasted fraction, beside the paper.

use super::data::{RunData, SweepData};
use super::paper;
use super::stats::{bootstrap2, iqm, mean, median, sign_test};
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

/// A goal with a precondition under one selector: when it was found and
/// what it took to keep it (see [`metrics::found`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoundRow {
    /// Its first success in training, in the row's unit.
    pub first: Spread,
    /// Median, over the runs that learned it, of learned − first success.
    pub to_learned: Option<f64>,
    /// Median, over the runs that learned it, of its training successes
    /// until the evaluation that found it learned.
    pub successes: Option<f64>,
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
    /// Every goal learned at one evaluation.
    pub all_learned: Spread,
    /// Per run, in the row's unit: overall = 1.0, each goal learned and all
    /// learned, with a run that never got there counted at the run's length.
    #[serde(skip)]
    pub censored: BTreeMap<String, Vec<f64>>,
    /// Mean over runs of the short-cut share (runs with dependent successes only).
    pub shortcut_share: Option<f64>,
    /// Median over runs of the share of trials, until every goal was
    /// learned, spent on goals already learned (runs that measured it).
    pub on_learned_share: Option<f64>,
    /// Per goal with a precondition: median over runs of its trials during
    /// which the precondition held.
    pub possible_trials: BTreeMap<String, f64>,
    /// Per goal with a precondition: found and kept.
    pub found: BTreeMap<String, FoundRow>,
    /// Median over seeds of goals learned at each checkpoint trial.
    pub goals_learned_at: BTreeMap<usize, f64>,
    pub wasted_fraction: f64,
    pub paper: Option<&'static str>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Table {
    pub scenario: String,
    pub goals: Vec<String>,
    /// The greedy performance at which a goal counts as learned.
    pub learned: f64,
    pub rows: Vec<Row>,
    /// Ratios of medians between selectors, with bootstrap intervals.
    pub ratios: Vec<Ratio>,
}

/// median(numerator) / median(denominator) of a milestone over seeds (runs
/// that never reached it counted at the run's length), with a 95 %
/// percentile bootstrap interval over seeds. Below 1: the numerator is faster.
#[derive(Debug, Clone, Serialize)]
pub struct Ratio {
    pub numerator: String,
    pub denominator: String,
    pub milestone: String,
    pub ratio: f64,
    pub low: f64,
    pub high: f64,
    /// iqm(numerator) / iqm(denominator) ([`iqm`](super::stats::iqm)), with
    /// its interval from the same kind of bootstrap.
    pub iqm_ratio: f64,
    pub iqm_low: f64,
    pub iqm_high: f64,
    /// The seeds both selectors ran, compared one by one (a seed fixes the
    /// experts', world's and evaluation's random streams, so the two runs
    /// of a seed share their start); none when they share no seed.
    pub paired: Option<Paired>,
}

/// Same-seed comparison of a milestone: on how many seeds the numerator got
/// there sooner, later, or at the same time (both never counts as the
/// same), and the exact two-sided sign test over the seeds that differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Paired {
    pub seeds: usize,
    pub sooner: usize,
    pub later: usize,
    pub same: usize,
    pub p: f64,
}

impl Paired {
    /// `xs` and `ys`: the milestone per run of each row, in its seeds' order.
    fn of(n: &Row, xs: &[f64], d: &Row, ys: &[f64]) -> Option<Paired> {
        let (mut sooner, mut later, mut same) = (0, 0, 0);
        for (seed, a) in n.seeds.iter().zip(xs) {
            let Some(b) = d.seeds.iter().position(|s| s == seed).map(|i| ys[i]) else {
                continue;
            };
            match a.total_cmp(&b) {
                std::cmp::Ordering::Less => sooner += 1,
                std::cmp::Ordering::Greater => later += 1,
                std::cmp::Ordering::Equal => same += 1,
            }
        }
        let seeds = sooner + later + same;
        (seeds > 0).then(|| Paired {
            seeds,
            sooner,
            later,
            same,
            p: sign_test(sooner, later),
        })
    }
}

/// The names of the milestones of [`Row::censored`] and of the ratios.
pub const OVERALL_100: &str = "overall = 1.0";
pub const ALL_LEARNED: &str = "all learned";

/// The name of the milestone "`goal` learned".
pub fn learned_milestone(goal: &str) -> String {
    format!("{goal} learned")
}

impl Row {
    /// The spread of the milestone named `name` (a key of `censored`).
    pub fn spread(&self, name: &str) -> Option<&Spread> {
        match name {
            OVERALL_100 => Some(&self.overall_100),
            ALL_LEARNED => Some(&self.all_learned),
            m => m
                .strip_suffix(" learned")
                .and_then(|g| self.goal_learned.get(g)),
        }
    }
}

/// The selector pairs a report compares, when both are in the sweep.
pub const PAIRS: [(&str, &str); 3] = [
    ("m-grail", "c-grail"),
    ("c-grail", "grail"),
    ("m-grail", "random"),
];
/// Bootstrap resamples per ratio.
pub const RESAMPLES: usize = 2000;

pub fn table(data: &SweepData) -> Table {
    let epochs = data.trials_per_epoch > 1;
    let unit = if epochs { "epochs" } else { "trials" };
    let pick = |m: Option<Milestone>| m.map(|m| if epochs { m.epoch } else { m.trial });
    let rows: Vec<Row> = data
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
            let founds: Vec<_> = runs
                .iter()
                .zip(&ms)
                .map(|(r, m)| {
                    metrics::found(&r.wins, &data.goals, data.trials_per_epoch, &m.goal_learned)
                })
                .collect();
            // Goals without a precondition have no practice counts, and no entry.
            let possible_trials: BTreeMap<String, f64> = data
                .goals
                .iter()
                .filter_map(|g| {
                    let v: Vec<f64> = runs
                        .iter()
                        .filter_map(|r| r.summary.possible_trials.get(g))
                        .map(|&n| n as f64)
                        .collect();
                    median(&v).map(|m| (g.clone(), m))
                })
                .collect();
            let found = possible_trials
                .keys()
                .map(|g| {
                    let first: Vec<_> = founds.iter().map(|f| pick(f[g].first)).collect();
                    let mut gaps = Vec::new();
                    for (f, m) in founds.iter().zip(&ms) {
                        if let (Some(a), Some(b)) = (pick(f[g].first), pick(m.goal_learned[g])) {
                            gaps.push(b as f64 - a as f64);
                        }
                    }
                    let wins: Vec<f64> = founds
                        .iter()
                        .filter_map(|f| f[g].successes_to_learned)
                        .map(|n| n as f64)
                        .collect();
                    let row = FoundRow {
                        first: Spread::of(&first),
                        to_learned: median(&gaps),
                        successes: median(&wins),
                    };
                    (g.clone(), row)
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
                all_learned: Spread::of(
                    &ms.iter().map(|m| pick(m.all_learned)).collect::<Vec<_>>(),
                ),
                censored: {
                    let cap = runs
                        .iter()
                        .map(|r| {
                            if epochs {
                                r.summary.epochs
                            } else {
                                r.summary.trials
                            }
                        })
                        .max()
                        .unwrap_or(0) as f64;
                    let c = |f: &dyn Fn(&metrics::Milestones) -> Option<Milestone>| {
                        ms.iter()
                            .map(|m| pick(f(m)).map_or(cap, |v| v as f64))
                            .collect::<Vec<f64>>()
                    };
                    let mut out = BTreeMap::new();
                    out.insert(OVERALL_100.to_string(), c(&|m| m.overall_100));
                    out.insert(ALL_LEARNED.to_string(), c(&|m| m.all_learned));
                    for g in &data.goals {
                        out.insert(learned_milestone(g), c(&|m| m.goal_learned[g]));
                    }
                    out
                },
                shortcut_share: {
                    let v: Vec<f64> = runs
                        .iter()
                        .filter_map(|r| r.summary.shortcut_share)
                        .collect();
                    (!v.is_empty()).then(|| mean(&v))
                },
                on_learned_share: median(
                    &runs
                        .iter()
                        .filter_map(|r| r.summary.on_learned_share)
                        .collect::<Vec<_>>(),
                ),
                possible_trials,
                found,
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
    let ratios = ratios(&rows);
    Table {
        scenario: data.scenario.clone(),
        goals: data.goals.clone(),
        learned: data.learned,
        rows,
        ratios,
    }
}

fn ratios(rows: &[Row]) -> Vec<Ratio> {
    let find = |name: &str| rows.iter().find(|r| r.selector == name);
    let ratio = |a: &[f64], b: &[f64]| {
        median(a).unwrap_or(f64::NAN) / median(b).unwrap_or(f64::NAN).max(1e-9)
    };
    let iqm_ratio =
        |a: &[f64], b: &[f64]| iqm(a).unwrap_or(f64::NAN) / iqm(b).unwrap_or(f64::NAN).max(1e-9);
    let mut out = Vec::new();
    for (num, den) in PAIRS {
        let (Some(n), Some(d)) = (find(num), find(den)) else {
            continue;
        };
        for (milestone, xs) in &n.censored {
            let ys = &d.censored[milestone];
            if xs.is_empty() || ys.is_empty() {
                continue;
            }
            let (r, low, high) = bootstrap2(xs, ys, RESAMPLES, ratio);
            let (iqm_ratio, iqm_low, iqm_high) = bootstrap2(xs, ys, RESAMPLES, iqm_ratio);
            out.push(Ratio {
                numerator: num.into(),
                denominator: den.into(),
                milestone: milestone.clone(),
                ratio: r,
                low,
                high,
                iqm_ratio,
                iqm_low,
                iqm_high,
                paired: Paired::of(n, xs, d, ys),
            });
        }
    }
    out
}

fn checkpoints(runs: &[RunData]) -> Vec<usize> {
    let n = runs.iter().map(|r| r.summary.trials).max().unwrap_or(0);
    let mut c: Vec<usize> = (1..=n / 1000).map(|k| k * 1000).collect();
    if c.last() != Some(&n) && n > 0 {
        c.push(n);
    }
    c
}

/// A Markdown table cell for a median, or a dash where there is none.
fn cell(v: Option<&f64>) -> String {
    v.map_or(" — |".to_string(), |v| format!(" {v} |"))
}

impl Table {
    /// The table as Markdown: milestones first, then goals learned over time.
    pub fn markdown(&self) -> String {
        let Some(first) = self.rows.first() else {
            return String::new();
        };
        let unit = first.unit;
        let mut s = format!(
            "Milestones in {unit}: median [range] over the seeds that reached it (reached/runs). A goal is learned at greedy performance ≥ {}.\n\n",
            self.learned
        );
        s += "| selector | seeds |";
        for g in &self.goals {
            s += &format!(" {g} |");
        }
        s += " all learned | overall ≥ 0.95 | overall = 1.0 | wasted | short-cuts | on learned goals |\n|---|---|";
        s += &"---|".repeat(self.goals.len() + 6);
        s += "\n";
        for r in &self.rows {
            s += &format!("| {} | {} |", r.selector, r.seeds.len());
            for g in &self.goals {
                s += &format!(" {} |", r.goal_learned[g].text());
            }
            s += &format!(
                " {} | {} | {} | {:.0} % | {} | {} |\n",
                r.all_learned.text(),
                r.overall_095.text(),
                r.overall_100.text(),
                100.0 * r.wasted_fraction,
                r.shortcut_share
                    .map_or("—".to_string(), |v| format!("{:.1} %", 100.0 * v)),
                r.on_learned_share
                    .map_or("—".to_string(), |v| format!("{:.0} %", 100.0 * v))
            );
        }
        let dependent: Vec<&String> = first.possible_trials.keys().collect();
        if !dependent.is_empty() {
            s += "\nPractice that could succeed: trials of each goal with a precondition during which the precondition held, median per run (only these can reward the end of a chain).\n\n| selector |";
            for g in &dependent {
                s += &format!(" {g} |");
            }
            s += "\n|---|";
            s += &"---|".repeat(dependent.len());
            s += "\n";
            for r in &self.rows {
                s += &format!("| {} |", r.selector);
                for g in &dependent {
                    s += &cell(r.possible_trials.get(*g));
                }
                s += "\n";
            }
        }
        if !first.found.is_empty() {
            s += &format!(
                "\nFound and kept: per goal with a precondition, its first success in training (median [range] (runs)), then, over the runs that learned it, the median {unit} from that success to learned and the median training successes until learned.\n\n| selector | goal | first success | first success → learned | successes until learned |\n|---|---|---|---|---|\n"
            );
            for r in &self.rows {
                for (g, f) in &r.found {
                    let num = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v}"));
                    s += &format!(
                        "| {} | {g} | {} | {} | {} |\n",
                        r.selector,
                        f.first.text(),
                        num(f.to_learned),
                        num(f.successes)
                    );
                }
            }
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
                s += &cell(r.goals_learned_at.get(t));
            }
            s += &format!(" {} |\n", r.paper.unwrap_or(""));
        }
        if !self.ratios.is_empty() {
            s += &format!(
                "\nRatios of medians over seeds, in {unit} (a run that never reached the milestone counts at the run's length), with 95 % bootstrap intervals ({RESAMPLES} resamples of the seeds); below 1 the first selector is faster; beside them the ratio of interquartile means (the mean of the middle half of the runs, Agarwal et al. 2021) with its interval from the same bootstrap. Same seeds: on how many of the seeds both ran the first selector got there sooner / later / at the same time, and the two-sided sign test over the seeds that differ:\n\n| ratio | milestone | median ratio | 95 % interval | IQM ratio | 95 % interval | same seeds: sooner / later / same | sign test p |\n|---|---|---|---|---|---|---|---|\n"
            );
            for r in &self.ratios {
                let (counts, p) = match &r.paired {
                    Some(q) => (
                        format!("{} / {} / {}", q.sooner, q.later, q.same),
                        if q.p < 0.001 {
                            "< 0.001".into()
                        } else {
                            format!("{:.3}", q.p)
                        },
                    ),
                    None => ("—".into(), "—".into()),
                };
                s += &format!(
                    "| {} / {} | {} | {:.2} | {:.2}–{:.2} | {:.2} | {:.2}–{:.2} | {counts} | {p} |\n",
                    r.numerator,
                    r.denominator,
                    r.milestone,
                    r.ratio,
                    r.low,
                    r.high,
                    r.iqm_ratio,
                    r.iqm_low,
                    r.iqm_high
                );
            }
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
        use crate::experiment::records::TrialRecord;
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
                preset: Default::default(),
                seed,
                trials: 2000,
                epochs: 1000,
                trials_per_epoch: 2,
                goals: goals.clone(),
                learned: 0.9,
                milestones: Milestones {
                    goal_learned: Default::default(),
                    overall_095: None,
                    overall_100: None,
                    all_learned: None,
                },
                goals_learned_at: Default::default(),
                final_performance: Default::default(),
                final_overall: 0.0,
                successes: 0,
                wasted_fraction: wasted as f64 / 2000.0,
                shortcut_share: Some(0.1),
                possible_trials: BTreeMap::from([("b".to_string(), wasted / 10)]),
                on_learned_share: [0.2, 0.3].get(seed as usize - 1).copied(),
                train_steps: 0,
                eval_steps: 0,
                wall_time_s: 0.0,
                steps_per_second: 0.0,
            };
            // b lit first at trial 100 (epoch 50) and at 300; c-grail's
            // seed-2 b never learned.
            let won = |trial: usize| TrialRecord {
                trial,
                epoch: trial.div_ceil(2),
                goal: "b".into(),
                state: String::new(),
                success: true,
                steps: 1,
                competence: 0.0,
                intrinsic_reward: 0.0,
                wasted: false,
                shortcut: false,
            };
            RunData {
                dir: "x".into(),
                summary,
                evals,
                wasted: vec![false; 2000],
                wins: vec![won(100), won(300)],
            }
        };
        let data = SweepData {
            scenario: "x".into(),
            goals: goals.clone(),
            trials_per_epoch: 2,
            learned: 0.9,
            runs: BTreeMap::from([
                (
                    "grail".to_string(),
                    vec![
                        run(1, &[(0, 0.0, 0.0), (1000, 0.9, 0.5), (2000, 1.0, 1.0)], 200),
                        run(2, &[(0, 0.0, 0.0), (1000, 1.0, 1.0), (2000, 1.0, 1.0)], 600),
                    ],
                ),
                (
                    "c-grail".to_string(),
                    vec![
                        run(1, &[(0, 0.0, 0.0), (1000, 0.9, 0.9), (2000, 1.0, 1.0)], 0),
                        run(2, &[(0, 0.0, 0.0), (1000, 0.5, 0.5), (2000, 0.5, 0.5)], 0),
                    ],
                ),
            ]),
            unfinished: Vec::new(),
            mixed: None,
        };
        let t = table(&data);
        let r = &t.rows[1];
        assert_eq!(r.selector, "grail");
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
        assert_eq!(r.censored["overall = 1.0"], vec![1000.0, 500.0]);
        assert_eq!(r.censored["all learned"], vec![1000.0, 500.0]);
        assert_eq!(r.shortcut_share, Some(0.1));
        // Trials on goals already learned: 20 % and 30 %, median 25 %.
        assert!((r.on_learned_share.unwrap() - 0.25).abs() < 1e-12);
        assert!(t.markdown().contains("| 10.0 % | 25 % |\n"));
        // b's practice where it could succeed: 20 and 60 trials, median 40.
        assert_eq!(r.possible_trials["b"], 40.0);
        assert!(t.markdown().contains("| grail | 40 |"));
        // b found at epoch 50 in both seeds; learned at 1000 and 500: gaps
        // 950 and 450, median 700, with both successes before learned.
        let b = &r.found["b"];
        assert_eq!(b.first.median, Some(50.0));
        assert_eq!((b.to_learned, b.successes), (Some(700.0), Some(2.0)));
        assert!(!r.found.contains_key("a"));
        assert!(
            t.markdown()
                .contains("| grail | b | 50 [50–50] (2/2) | 700 | 2 |")
        );
        // c-grail: b learned in seed 1 only (epoch 500).
        let cb = &t.rows[0].found["b"];
        assert_eq!((cb.to_learned, cb.successes), (Some(450.0), Some(2.0)));
        // c-grail: seed 1 all learned at epoch 500, perfect at 1000; seed 2
        // never: counted at the run's 1000 epochs.
        let c = &t.rows[0];
        assert_eq!(c.censored["all learned"], vec![500.0, 1000.0]);
        assert_eq!(c.censored["overall = 1.0"], vec![1000.0, 1000.0]);
        let q = t
            .ratios
            .iter()
            .find(|q| q.milestone == "overall = 1.0")
            .unwrap();
        // median 1000 / median 750.
        assert_eq!(
            (q.numerator.as_str(), q.denominator.as_str()),
            ("c-grail", "grail")
        );
        assert!((q.ratio - 1000.0 / 750.0).abs() < 1e-12);
        assert!(q.low <= q.ratio && q.ratio <= q.high);
        // Two runs: nothing cut, the IQM is the mean, 1000 / 750 again.
        assert!((q.iqm_ratio - 1000.0 / 750.0).abs() < 1e-12);
        assert!(q.iqm_low <= q.iqm_ratio && q.iqm_ratio <= q.iqm_high);
        // Seed by seed: 1000 against 1000 (the same), 1000 against 500
        // (later); one seed that differs, so p = 1.
        let paired = q.paired.as_ref().unwrap();
        assert_eq!(
            (paired.seeds, paired.sooner, paired.later, paired.same),
            (2, 0, 1, 1)
        );
        assert_eq!(paired.p, 1.0);
        assert!(t.markdown().contains("| 0 / 1 / 1 | 1.000 |"));
    }
}
