//! Two sweeps of one scenario under two settings, seed by seed: what an
//! ablation reads.
//!
//! A seed fixes the experts', world's and evaluation's random streams, so
//! the runs of one (selector, seed) under the two settings share their
//! start and differ by the setting and what it changed downstream. Per
//! selector and milestone (a run that never got there counted at the run's
//! length, as in the report's ratios): runs that got there, median and
//! mean under each setting, the mean of the per-seed differences with its
//! standard error, and on how many seeds the second setting was sooner,
//! later or the same, with the exact two-sided sign test.

use super::data::SweepData;
use super::stats::{mean, median, sign_test, std_dev};
use super::table::{self, Row};

/// One (selector, milestone) under the two settings, over the seeds both ran.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    pub selector: String,
    pub milestone: String,
    /// Epochs when epochs have several trials, else trials.
    pub unit: &'static str,
    pub seeds: usize,
    /// Runs that reached the milestone, of each sweep's runs of the
    /// selector (reached, runs): base, then the other setting.
    pub reached: ((usize, usize), (usize, usize)),
    pub median: (f64, f64),
    pub mean: (f64, f64),
    /// Mean over seeds of (other − base), and its standard error.
    pub change: f64,
    pub se: f64,
    /// Seeds on which the other setting got there sooner, later, the same.
    pub sooner: usize,
    pub later: usize,
    pub same: usize,
    pub p: f64,
}

impl Change {
    /// The change in standard errors; none when it has no spread (one
    /// seed, or every seed moved alike), unless nothing moved at all.
    pub fn z(&self) -> Option<f64> {
        if self.se > 0.0 {
            Some(self.change / self.se)
        } else if self.change == 0.0 {
            Some(0.0)
        } else {
            None
        }
    }
}

/// One setting's runs of a (selector, milestone): the seeds, the milestone
/// per run in the same order (never = the run's length), and how many of
/// its runs got there, of how many.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    pub seeds: &'a [u64],
    pub values: &'a [f64],
    pub reached: (usize, usize),
}

/// Pair `base` and `other` seed by seed. None when the two share no seed.
pub fn change(
    selector: &str,
    milestone: &str,
    unit: &'static str,
    base: Sample,
    other: Sample,
) -> Option<Change> {
    let pairs: Vec<(f64, f64)> = base
        .seeds
        .iter()
        .zip(base.values)
        .filter_map(|(s, &x)| {
            let i = other.seeds.iter().position(|o| o == s)?;
            Some((x, *other.values.get(i)?))
        })
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let (a, b): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
    let d: Vec<f64> = pairs.iter().map(|(x, y)| y - x).collect();
    let sooner = d.iter().filter(|&&v| v < 0.0).count();
    let later = d.iter().filter(|&&v| v > 0.0).count();
    Some(Change {
        selector: selector.into(),
        milestone: milestone.into(),
        unit,
        seeds: pairs.len(),
        reached: (base.reached, other.reached),
        median: (
            median(&a).unwrap_or(f64::NAN),
            median(&b).unwrap_or(f64::NAN),
        ),
        mean: (mean(&a), mean(&b)),
        change: mean(&d),
        se: std_dev(&d) / (d.len() as f64).sqrt(),
        sooner,
        later,
        same: d.len() - sooner - later,
        p: sign_test(sooner, later),
    })
}

/// Every (selector, milestone) the two sweeps share; `goals` adds each
/// goal's "learned" to "overall = 1.0" and "all learned". Refused when the
/// sweeps are of different scenarios or share no (selector, seed).
pub fn compare(base: &SweepData, other: &SweepData, goals: bool) -> Result<Vec<Change>, String> {
    if base.scenario != other.scenario {
        return Err(format!(
            "the sweeps are of different scenarios: `{}` and `{}`",
            base.scenario, other.scenario
        ));
    }
    if base.trials_per_epoch != other.trials_per_epoch {
        return Err(format!(
            "the sweeps have epochs of {} and {} trials: their milestones are not in one unit",
            base.trials_per_epoch, other.trials_per_epoch
        ));
    }
    let (lb, lo) = (length(base), length(other));
    if lb != lo {
        return Err(format!(
            "the sweeps' runs are {lb} and {lo} trials long: a milestone never reached would count at different lengths"
        ));
    }
    let (tb, to) = (table::table(base), table::table(other));
    let mut out = Vec::new();
    for rb in &tb.rows {
        let Some(ro) = to.rows.iter().find(|r| r.selector == rb.selector) else {
            eprintln!("{}: in the base sweep only, not compared", rb.selector);
            continue;
        };
        let milestones = std::iter::once(table::OVERALL_100.to_string())
            .chain(std::iter::once(table::ALL_LEARNED.to_string()))
            .chain(
                base.goals
                    .iter()
                    .filter(|_| goals)
                    .map(|g| table::learned_milestone(g)),
            );
        for m in milestones {
            let (Some(xs), Some(ys)) = (rb.censored.get(&m), ro.censored.get(&m)) else {
                continue;
            };
            let base = Sample {
                seeds: &rb.seeds,
                values: xs,
                reached: reached(rb, &m),
            };
            let other = Sample {
                seeds: &ro.seeds,
                values: ys,
                reached: reached(ro, &m),
            };
            out.extend(change(&rb.selector, &m, rb.unit, base, other));
        }
    }
    for ro in &to.rows {
        if !tb.rows.iter().any(|r| r.selector == ro.selector) {
            eprintln!("{}: in the other sweep only, not compared", ro.selector);
        }
    }
    if out.is_empty() {
        let held = |t: &table::Table| {
            t.rows
                .iter()
                .map(|r| format!("{} seeds {:?}", r.selector, r.seeds))
                .collect::<Vec<_>>()
                .join(", ")
        };
        return Err(format!(
            "the sweeps share no (selector, seed) run: the base has {}; the other {}",
            held(&tb),
            held(&to)
        ));
    }
    Ok(out)
}

/// How many of a row's runs reached `milestone`, and of how many.
fn reached(row: &Row, milestone: &str) -> (usize, usize) {
    row.spread(milestone)
        .map_or((0, row.seeds.len()), |s| (s.reached, s.runs))
}

/// The longest run of a sweep, in trials.
fn length(data: &SweepData) -> usize {
    data.runs
        .values()
        .flatten()
        .map(|r| r.summary.trials)
        .max()
        .unwrap_or(0)
}

/// The changes as a Markdown table, `base` and `other` naming the settings.
pub fn markdown(changes: &[Change], base: &str, other: &str) -> String {
    let mut s = format!(
        "Base: {base}; other: {other}. Over the seeds both ran, a run that never got there \
         counted at the run's length (so the medians are not the report's, which are over \
         the runs that got there); a change is other − base, negative when the other \
         setting got there sooner; its standard error is sd / √n of the per-seed \
         differences.\n\n\
         | selector | milestone | seeds | reached, base / other | median, base → other | mean, base → other | mean change (SE; in SE) | other sooner / later / same | sign test p |\n\
         |---|---|---|---|---|---|---|---|---|\n"
    );
    for c in changes {
        s += &format!(
            "| {} | {} ({}) | {} | {}/{} / {}/{} | {:.1} → {:.1} | {:.1} → {:.1} | {:+.1} ({:.1}; {}) | {} / {} / {} | {} |\n",
            c.selector,
            c.milestone,
            c.unit,
            c.seeds,
            c.reached.0.0,
            c.reached.0.1,
            c.reached.1.0,
            c.reached.1.1,
            c.median.0,
            c.median.1,
            c.mean.0,
            c.mean.1,
            c.change,
            c.se,
            c.z().map_or("—".into(), |z| format!("{z:+.2}")),
            c.sooner,
            c.later,
            c.same,
            if c.p < 0.001 {
                "< 0.001".to_string()
            } else {
                format!("{:.3}", c.p)
            }
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `change` of (seeds, milestone per run) pairs, the counts left at 0.
    fn pair(base: (&[u64], &[f64]), other: (&[u64], &[f64])) -> Option<Change> {
        let (b, o) = (
            Sample {
                seeds: base.0,
                values: base.1,
                reached: (0, 0),
            },
            Sample {
                seeds: other.0,
                values: other.1,
                reached: (0, 0),
            },
        );
        change("x", "m", "epochs", b, o)
    }

    #[test]
    fn pairs_by_seed_and_counts_against_the_run_length() {
        // Base seeds 1, 2, 3; the other setting ran 3, 2, 9 (9 has no pair).
        // Seed 1 is dropped, seed 2: 500 → 400, seed 3: 1500 (never) → 700.
        let c = change(
            "m-grail",
            "overall = 1.0",
            "epochs",
            Sample {
                seeds: &[1, 2, 3],
                values: &[300.0, 500.0, 1500.0],
                reached: (2, 3),
            },
            Sample {
                seeds: &[3, 2, 9],
                values: &[700.0, 400.0, 10.0],
                reached: (3, 3),
            },
        )
        .unwrap();
        assert_eq!(c.seeds, 2);
        assert_eq!(c.reached, ((2, 3), (3, 3)));
        assert_eq!(c.median, (1000.0, 550.0));
        assert_eq!(c.mean, (1000.0, 550.0));
        // Differences −100 and −800: mean −450, sd 494.97, SE 350.
        assert_eq!(c.change, -450.0);
        assert!((c.se - 350.0).abs() < 1e-9);
        assert!((c.z().unwrap() + 450.0 / 350.0).abs() < 1e-12);
        assert_eq!((c.sooner, c.later, c.same), (2, 0, 0));
        assert!((c.p - 0.5).abs() < 1e-12);
        // The other way round: the change and the counts turn over.
        let back = pair(
            (&[3, 2, 9], &[700.0, 400.0, 10.0]),
            (&[1, 2, 3], &[300.0, 500.0, 1500.0]),
        )
        .unwrap();
        assert_eq!((back.change, back.se), (450.0, c.se));
        assert_eq!(
            (back.median, back.sooner, back.later),
            ((550.0, 1000.0), 0, 2)
        );
        // No common seed: nothing to compare.
        assert!(pair((&[1], &[1.0]), (&[2], &[1.0])).is_none());
        // The same runs: no change, every seed the same, z 0.
        let same = pair((&[1, 2], &[5.0, 7.0]), (&[1, 2], &[5.0, 7.0])).unwrap();
        assert_eq!(
            (same.change, same.se, same.z(), same.same),
            (0.0, 0.0, Some(0.0), 2)
        );
        // Every seed 100 later: a change with no spread has no z.
        let alike = pair((&[1, 2], &[5.0, 7.0]), (&[1, 2], &[105.0, 107.0])).unwrap();
        assert_eq!((alike.change, alike.se, alike.z()), (100.0, 0.0, None));
        assert_eq!((alike.sooner, alike.later), (0, 2));
        assert_eq!(same.p, 1.0);
    }
}
