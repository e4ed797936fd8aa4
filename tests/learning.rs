//! The slow learning checks (test group `learning`): the experts really learn
//! from reward alone, at the calibrated pace; the sphere layout does not
//! short-cut the chain of experiment 2; and, on a few seeds, the paper's
//! orderings hold with the one default setting (M-GRAIL ahead of C-GRAIL in
//! experiment 2, C-GRAIL ahead of GRAIL in experiment 1). Run alone with
//! `cargo test --release --test learning`.
//!
//! Runs are deterministic, so these fail only when a change moves the
//! science. The seeds here are 1–4 (inside the tuning range 1–20); the
//! reported results use seeds 21–50 (docs/results.md).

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
    // docs/results.md, "Calibration": a median of about 40 practice trials to
    // 90 % greedy success with replay over 10 seeds (50 on seed 1), about 220
    // without (the paper's online expert).
    assert!(
        (20..=150).contains(&median),
        "median {median} trials: {trials:?}"
    );
}

/// Sweep `scenario` over `selectors` and seeds 1–4 with the shipped defaults
/// and return the report's rows by selector.
fn rows(scenario: &str, selectors: &[SelectorKind]) -> BTreeMap<String, table::Row> {
    let seeds: Vec<u64> = (1..=4).collect();
    let out =
        std::env::temp_dir().join(format!("grail-learning-{scenario}-{}", std::process::id()));
    let base = sweep::load(&shipped(scenario), None, vec![]).unwrap();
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

/// `first` reaches `milestone` sooner than `second`: medians over runs, a
/// run that never got there counted at the run's length.
fn assert_sooner(first: &table::Row, second: &table::Row, milestone: &str) {
    let (a, b) = (
        median(&first.censored[milestone]),
        median(&second.censored[milestone]),
    );
    assert!(
        a < b,
        "{milestone}: {} {a} {} {b}",
        first.selector,
        second.selector
    );
}

/// Experiment 2: the layout does not short-cut the chain c → f → a, the
/// selectors that see the state waste fewer trials than random choice, and
/// M-GRAIL reaches perfect overall performance in most runs, sooner than
/// C-GRAIL (issue 8, item 1, on seeds 1–4; the reported seeds are 21–50).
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
    assert!(m.overall_100.reached >= 3, "{:?}", m.overall_100);
    assert_sooner(m, c, "overall = 1.0");
}

/// Experiment 1: C-GRAIL learns every goal, wastes at most half as many
/// trials as GRAIL (issue 8, item 2; the session-16 default, at 0.52 × on
/// these seeds, failed this) and gets there sooner.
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
    assert!(c.all_learned.reached >= 3, "{:?}", c.all_learned);
    assert_sooner(c, g, "all learned");
}
