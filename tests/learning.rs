//! The slow learning checks (test group `learning`): the experts really learn
//! from reward alone, at the calibrated pace, and each selector's mechanism
//! does what it is for, checked against the same selector with that
//! mechanism taken away: M-GRAIL's look-ahead against M-GRAIL at γ = 0
//! (which is C-GRAIL, byte for byte), and C-GRAIL's view of the context
//! against GRAIL (C-GRAIL blind to the state). Run alone with
//! `cargo test --release --test learning`.
//!
//! Runs are deterministic, so these fail only when a change moves the
//! science. They run on the tuning seeds (1–20), where settings may be
//! looked at; what the selectors do on fresh seeds is in docs/results.md,
//! decided by the rules in docs/preregistered/.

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

/// Sweep `scenario` over `selectors` and `seeds` with the shipped defaults
/// (plus `set`) and return the report's rows by selector.
fn rows(
    scenario: &str,
    selectors: &[SelectorKind],
    seeds: std::ops::RangeInclusive<u64>,
    set: &[&str],
) -> BTreeMap<String, table::Row> {
    let seeds: Vec<u64> = seeds.collect();
    let tag = scenario.replace('/', "-");
    let out = std::env::temp_dir().join(format!("grail-learning-{tag}-{}", std::process::id()));
    let set = set.iter().map(|s| s.to_string()).collect();
    let base = sweep::load(&shipped(scenario), None, None, set).unwrap();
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

/// Per run, the last of `goals` learned (a run that never got there counts
/// at its length).
fn last_learned(row: &table::Row, goals: &[&str]) -> Vec<f64> {
    let per_goal: Vec<&Vec<f64>> = goals
        .iter()
        .map(|g| &row.censored[&table::learned_milestone(g)])
        .collect();
    (0..row.seeds.len())
        .map(|k| per_goal.iter().map(|v| v[k]).fold(0.0, f64::max))
        .collect()
}

/// `a` gets there sooner than `b` in at most `ratio` × `b`'s median, and
/// sooner on at least `seeds` of the runs (paired by seed).
fn assert_sooner(what: &str, a: &[f64], b: &[f64], ratio: f64, seeds: usize) {
    let (ma, mb) = (median(a), median(b));
    let sooner = a.iter().zip(b).filter(|(x, y)| x < y).count();
    assert!(
        ma <= ratio * mb && sooner >= seeds,
        "{what}: medians {ma} against {mb} (target ratio {ratio}), sooner on {sooner} of {} runs (target {seeds})",
        a.len()
    );
}

/// C-GRAIL plans as M-GRAIL does, with nothing ahead: its runs are M-GRAIL's
/// at γ = 0, byte for byte, so M-GRAIL against C-GRAIL measures look-ahead
/// alone (docs/preregistered/fair-baselines.md). And look-ahead changes
/// what M-GRAIL does.
#[test]
fn learning_c_grail_is_m_grail_without_look_ahead() {
    let run = |selector: SelectorKind, set: &[&str]| {
        let r = rows(
            "interdependent",
            &[selector],
            1..=1,
            &[&["protocol.trials=800"], set].concat(),
        );
        let row = &r[selector.name()];
        (row.censored.clone(), row.wasted_fraction)
    };
    let c = run(SelectorKind::CGrail, &[]);
    let m0 = run(SelectorKind::MGrail, &["selector.gamma=0"]);
    let m = run(SelectorKind::MGrail, &[]);
    assert_eq!(c, m0);
    assert_ne!(c, m);
}

/// Experiment 2: M-GRAIL reaches overall 1.0 in at most 0.75 × the epochs of
/// M-GRAIL at γ = 0 (C-GRAIL), sooner on at least 13 of the 20 tuning
/// seeds (measured: medians 300 and 485 epochs, sooner on 15), and the
/// layout does not short-cut the chain c → f → a. At γ = 0 the two are the
/// same runs, and the check fails.
#[test]
fn learning_look_ahead_m_grail_beats_its_own_gamma_0_in_experiment_2() {
    let r = rows(
        "interdependent",
        &[SelectorKind::CGrail, SelectorKind::MGrail],
        1..=20,
        &[],
    );
    let (m, c) = (&r["m-grail"], &r["c-grail"]);
    let share = m.shortcut_share.expect("a's and f's successes");
    assert!(share < 0.1, "short-cut share {share}");
    assert_sooner(
        "overall = 1.0, m-grail against its gamma 0",
        &m.censored["overall = 1.0"],
        &c.censored["overall = 1.0"],
        0.75,
        13,
    );
}

/// Among distractors (assets/scenarios/motivation/distractors.toml: a and c
/// need a context on in 15 % of trials, e and f one on in 1 %), C-GRAIL,
/// which sees the context, wastes at most 0.7 × GRAIL's share of trials
/// and learns the four learnable goals in at most 0.6 × GRAIL's trials,
/// sooner on at least 7 of the tuning seeds 1–10 (measured: waste 0.48
/// against 0.85, means over runs; 1125 against 3875 trials, medians,
/// sooner on 8 of 10). Without its
/// view of the context C-GRAIL is GRAIL, and the check fails. C-GRAIL is
/// not faster than uniform choice here (1125 against 1100 trials on these
/// seeds: docs/results.md, "Where intrinsic motivation pays"), so that is
/// not checked.
#[test]
fn learning_context_c_grail_beats_grail_among_distractors() {
    let r = rows(
        "motivation/distractors",
        &[SelectorKind::Grail, SelectorKind::CGrail],
        1..=10,
        &[],
    );
    let (c, g) = (&r["c-grail"], &r["grail"]);
    assert!(
        c.wasted_fraction <= 0.7 * g.wasted_fraction,
        "wasted: c-grail {} grail {}",
        c.wasted_fraction,
        g.wasted_fraction
    );
    let learnable = ["a", "b", "c", "d"];
    assert_sooner(
        "a, b, c and d learned, c-grail against grail",
        &last_learned(c, &learnable),
        &last_learned(g, &learnable),
        0.6,
        7,
    );
}
