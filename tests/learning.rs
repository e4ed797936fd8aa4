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
    // SPEC §3: roughly 200–400 practice trials to 90 % greedy success.
    assert!(
        (100..=450).contains(&median),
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
