//! The slow learning checks (test group `learning`): the experts really learn
//! from reward alone, at the calibrated pace, and M-GRAIL masters the chain
//! c → f → a of experiment 2. Run alone with `cargo test --release --test learning`.

use grail::agent::selector::SelectorKind;
use grail::experiment::calibration::calibrate;
use grail::experiment::config::{Experiment, RunChoice};
use grail::experiment::metrics;
use std::path::Path;

fn interdependent(choice: RunChoice) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/interdependent.toml");
    Experiment::load(&path, &choice).expect("shipped scenario loads")
}

#[test]
fn learning_calibration_one_expert_masters_one_goal_in_a_few_hundred_trials() {
    let x = interdependent(RunChoice::default());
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
    // docs/design.md, "Calibration": roughly 200–400 practice trials to 90 % greedy success.
    assert!(
        (200..=400).contains(&median),
        "median {median} trials: {trials:?}"
    );
}

#[test]
fn learning_m_grail_masters_the_chain_c_f_a_in_experiment_2() {
    let x = interdependent(RunChoice {
        selector: Some(SelectorKind::MGrail),
        seed: Some(1),
        ..Default::default()
    });
    let result = grail::experiment::run(&x, &mut ());
    let goals = x.goals();
    let ev = metrics::evaluations(&result.evals, &goals);
    let m = metrics::milestones(&ev, &goals, 4, 0.9);
    for g in ["c", "f", "a"] {
        assert!(
            m.goal_learned[g].is_some(),
            "M-GRAIL never learned {g}: {:?}",
            result.summary.final_performance
        );
    }
}

/// The paper's orderings, as measured on the results page: over seeds 1–10,
/// C-GRAIL ahead of GRAIL on experiment 1 and M-GRAIL ahead of C-GRAIL on
/// experiment 2 (median milestones; runs are deterministic, so this fails
/// only when a change moves the science).
#[test]
fn learning_the_papers_orderings_hold_over_ten_seeds() {
    use grail::report::{data::SweepData, sweep, table};
    let seeds: Vec<u64> = (1..=10).collect();
    let root = std::env::temp_dir().join(format!("grail-ordering-{}", std::process::id()));
    let mut rows = std::collections::BTreeMap::new();
    for (scenario, selectors) in [
        ("contextual", [SelectorKind::Grail, SelectorKind::CGrail]),
        (
            "interdependent",
            [SelectorKind::CGrail, SelectorKind::MGrail],
        ),
    ] {
        let out = root.join(scenario);
        let base = sweep::load(
            Path::new(&format!(
                "{}/assets/scenarios/{scenario}.toml",
                env!("CARGO_MANIFEST_DIR")
            )),
            None,
            vec![],
        )
        .unwrap();
        let plan = sweep::plan(&out, &selectors, &seeds)
            .into_iter()
            .map(|(r, _)| r)
            .collect();
        sweep::run_all(&base, plan, 2, &|_| {}).unwrap();
        let t = table::table(&SweepData::load(&out, 0.9).unwrap());
        for r in t.rows {
            rows.insert((scenario, r.selector.clone()), r);
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    let g = &rows[&("contextual", "grail".to_string())];
    let c = &rows[&("contextual", "c-grail".to_string())];
    assert!(
        c.overall_095.reached > g.overall_095.reached,
        "exp 1 reach: c-grail {:?} grail {:?}",
        c.overall_095,
        g.overall_095
    );
    assert!(c.goals_learned_at[&4000] > g.goals_learned_at[&4000]);
    assert!(c.wasted_fraction < g.wasted_fraction);
    let c = &rows[&("interdependent", "c-grail".to_string())];
    let m = &rows[&("interdependent", "m-grail".to_string())];
    assert!(
        m.overall_095.median.unwrap() < c.overall_095.median.unwrap(),
        "exp 2: m-grail {:?} c-grail {:?}",
        m.overall_095,
        c.overall_095
    );
    assert!(m.wasted_fraction < c.wasted_fraction);
}
