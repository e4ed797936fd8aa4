//! The slow learning checks (test group `learning`): the experts really learn
//! from reward alone, at the calibrated pace; the sphere layout does not
//! short-cut the chain of experiment 2; and, on a few seeds, the orderings
//! that hold there with the one default setting (in experiment 2 M-GRAIL
//! ahead of random choice and not behind C-GRAIL; in experiment 1 C-GRAIL
//! wasting at most half of GRAIL's trials). Run alone with
//! `cargo test --release --test learning`.
//!
//! Runs are deterministic, so these fail only when a change moves the
//! science. The orderings are checked on the tuning seeds 1–20, where the
//! default was chosen (on a handful of seeds the ordering of two selectors
//! is as noisy as a coin); the reported results use seeds 21–50
//! (docs/results.md).

use grail::agent::selector::SelectorKind;
use grail::experiment::calibration::calibrate;
use grail::experiment::config::{Experiment, RunChoice};
use grail::report::{data::SweepData, sweep, table};
use std::collections::BTreeMap;
use std::path::Path;

fn shipped(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenarios/{name}.toml"))
}

#[test]
fn learning_calibration_one_expert_masters_one_goal_in_tens_of_trials() {
    let x = Experiment::load(&shipped("interdependent"), &RunChoice::default()).unwrap();
    let mut trials = Vec::new();
    for g in 0..x.goals().len() {
        let c = calibrate(&x, g, 1, 600, 10);
        let t = c
            .trials_to_learn
            .unwrap_or_else(|| panic!("goal {} not learned in 600 trials", c.goal));
        trials.push(t);
    }
    trials.sort_unstable();
    let median = trials[trials.len() / 2];
    // docs/results.md, "Calibration" (`grail calibrate --seeds 1..10`): a
    // median of 30 practice trials to 90 % greedy success with replay over 10
    // seeds (40 over the six goals on seed 1), 280 without (the paper's
    // online expert).
    assert!(
        (20..=150).contains(&median),
        "median {median} trials: {trials:?}"
    );
}

/// Sweep `scenario` over `selectors` and the tuning seeds 1–20 with the
/// shipped defaults and return the report's rows by selector.
fn rows(scenario: &str, selectors: &[SelectorKind]) -> BTreeMap<String, table::Row> {
    let seeds: Vec<u64> = (1..=20).collect();
    let out =
        std::env::temp_dir().join(format!("grail-learning-{scenario}-{}", std::process::id()));
    let base = sweep::load(&shipped(scenario), None, None, vec![]).unwrap();
    let plan = sweep::plan(&out, selectors, &seeds)
        .into_iter()
        .map(|(r, _)| r)
        .collect();
    assert!(sweep::run_all(&base, plan, 2, &|_| {}, &|| false).unwrap());
    let t = table::table(&SweepData::load(&out, 0.9).unwrap());
    let _ = std::fs::remove_dir_all(&out);
    t.rows
        .into_iter()
        .map(|r| (r.selector.clone(), r))
        .collect()
}

fn median(v: &[f64]) -> f64 {
    grail::report::stats::median(v).expect("one value per run")
}

/// `first` reaches `milestone` in at most `ratio` × `second`'s time:
/// medians over runs, a run that never got there counted at the run's
/// length.
fn assert_sooner(first: &table::Row, second: &table::Row, milestone: &str, ratio: f64) {
    let (a, b) = (
        median(&first.censored[milestone]),
        median(&second.censored[milestone]),
    );
    assert!(
        a <= ratio * b,
        "{milestone}: {} {a} {} {b}, target ratio {ratio}",
        first.selector,
        second.selector
    );
}

/// Experiment 2: the layout does not short-cut the chain c → f → a, the
/// selectors that see the state waste fewer trials than random choice, and
/// M-GRAIL reaches perfect overall performance in at least 90 % of runs,
/// sooner than random choice (at most 0.8 ×) and in at most 0.8 × C-GRAIL's
/// epochs, and learns a in at most 0.75 × C-GRAIL's epochs (the paper's
/// "25 % sooner"). The runs are the tuning seeds 1–20, so this holds the
/// default to what was tuned, not a mechanism apart: on the reported seeds
/// 21–50 the plain algorithm (`--preset paper`) has M-GRAIL / C-GRAIL at
/// 1.02 [0.89–1.15] (docs/results.md, "The paper's plain algorithm and the
/// paper's pace"), which the epochs check would refuse; it was not run on
/// these seeds.
#[test]
fn learning_experiment_2_the_chain_is_walked_not_short_cut() {
    let r = rows(
        "interdependent",
        &[
            SelectorKind::Random,
            SelectorKind::CGrail,
            SelectorKind::MGrail,
        ],
    );
    let (m, c, random) = (&r["m-grail"], &r["c-grail"], &r["random"]);
    let share = m.shortcut_share.expect("a's and f's successes");
    assert!(share < 0.1, "short-cut share {share}");
    assert!(
        m.wasted_fraction < 0.75 * random.wasted_fraction
            && c.wasted_fraction < 0.75 * random.wasted_fraction,
        "wasted: m-grail {} c-grail {} random {}",
        m.wasted_fraction,
        c.wasted_fraction,
        random.wasted_fraction
    );
    assert!(m.overall_100.reached >= 18, "{:?}", m.overall_100);
    assert_sooner(m, random, "overall = 1.0", 0.8);
    assert_sooner(m, c, "overall = 1.0", 0.8);
    assert_sooner(m, c, &table::learned_milestone("a"), 0.75);
}

/// Experiment 1: C-GRAIL learns every goal in at least 90 % of runs, in a
/// median of at most 2500 trials, and wastes at most half as many trials as
/// GRAIL, and gets there in at most 0.85 × GRAIL's trials: what seeing the
/// context buys a bandit. The paper's "GRAIL + 2 goals at trial 2000" is
/// not checked: every selector has all six by then (docs/results.md,
/// "Reading").
#[test]
fn learning_experiment_1_c_grail_beats_grail() {
    let r = rows("contextual", &[SelectorKind::Grail, SelectorKind::CGrail]);
    let (c, g) = (&r["c-grail"], &r["grail"]);
    assert!(
        c.wasted_fraction <= 0.5 * g.wasted_fraction,
        "wasted: c-grail {} grail {}",
        c.wasted_fraction,
        g.wasted_fraction
    );
    assert!(c.all_learned.reached >= 18, "{:?}", c.all_learned);
    let all = median(&c.censored["all learned"]);
    assert!(all <= 2500.0, "c-grail all learned: median {all} trials");
    assert_sooner(c, g, "all learned", 0.85);
}
