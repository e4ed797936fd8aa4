//! The whole of grail's learning loop in one file, top to bottom: experts,
//! competence, goal selection, trials and epochs, on the crate's core types
//! and nothing else (no actors, no Zenoh, no Rerun, no evaluation).
//!
//! ```sh
//! cargo run --release --example one_file -- --scenario assets/scenarios/interdependent.toml \
//!     --selector m-grail --seed 1 --trials 400 --out runs/one-file
//! ```
//!
//! It writes `trials.csv`, byte for byte the one `grail run` writes for the
//! same scenario, selector, seed and trials (a test holds it to that). The
//! equations are in docs/design.md, sections 4–7; every hyperparameter is in
//! the scenario's resolved configuration (`Experiment::file`).

use clap::Parser;
use grail::agent::competence::Progress;
use grail::agent::expert::Expert;
use grail::agent::selector::{GoalSelector, SelectorKind};
use grail::experiment::config::{Experiment, RunChoice};
use grail::experiment::records::TrialRecord;
use grail::experiment::runner::streams;
use grail::experiment::schedule::Schedule;
use grail::rng::stream;
use grail::world::World;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Parser)]
struct Args {
    /// Scenario file, or the name of a shipped one.
    #[arg(long, default_value = "interdependent")]
    scenario: PathBuf,
    #[arg(long, default_value = "m-grail")]
    selector: SelectorKind,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Trials to run (default: the scenario's).
    #[arg(long)]
    trials: Option<usize>,
    /// Folder to write `trials.csv` into.
    #[arg(long, default_value = "runs/one-file")]
    out: PathBuf,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    // 1. The configuration: the scenario with every default filled in.
    let x = Experiment::load(
        &args.scenario,
        &RunChoice {
            selector: Some(args.selector),
            seed: Some(args.seed),
            trials: args.trials,
            ..Default::default()
        },
    )?;
    let f = &x.file;
    // The run's clock: which trial opens and closes an epoch.
    let schedule = Schedule::of(&x);
    let (trials, max_steps) = (schedule.trials, f.protocol.max_steps);
    let goals = x.goals();

    // 2. The parts, each with its own named random stream of the run's seed.
    let mut world = World::new(x.scenario.clone(), stream(x.seed, streams::WORLD));
    let mut experts: Vec<Expert> = goals
        .iter()
        .map(|g| Expert::new(&f.expert, stream(x.seed, &streams::expert(g))))
        .collect();
    let mut selector = GoalSelector::new(
        x.selector,
        &f.selector,
        &f.competence,
        goals.len(),
        stream(x.seed, streams::SELECTOR),
    );

    let mut csv = format!("{}\n", TrialRecord::HEADER);
    for t in 0..trials {
        // 3. An epoch opens: every sphere off, per-epoch contexts drawn again.
        if schedule.opens_epoch(t) {
            world.begin_epoch();
        }
        // 4. A trial opens: per-trial contexts drawn, the arm at home (+ jitter).
        world.begin_trial();
        let state = world.state();

        // 5. The selector chooses a goal from the state (softmax over its
        //    values, or uniform with probability ε).
        let goal = selector.choose(&state).goal;
        let ready = world.precondition_holds(goal);

        // 6. The goal's expert drives the arm until the goal lights up or the
        //    step budget runs out, learning from its own reward (CACLA).
        let expert = &mut experts[goal];
        expert.begin_trial();
        let mut obs = world.proprioception();
        let (mut success, mut steps, mut achievable) = (false, max_steps, false);
        for step in 1..=max_steps {
            achievable = achievable || world.precondition_holds(goal);
            let action = expert.act(&obs, true);
            let lit = world.step(&action).contains(&goal);
            let next = world.proprioception();
            expert.learn(if lit { 1.0 } else { 0.0 }, &next, lit);
            if lit {
                (success, steps, achievable) = (true, step, true);
                break;
            }
            obs = next;
        }

        // 7. Competence of (state, goal) moves towards the outcome; its change
        //    is the intrinsic reward the selector learns its values from.
        //    M-GRAIL bootstraps from the next trial's state within an epoch.
        let next = (!schedule.closes_epoch(t)).then(|| world.state());
        let progress: Progress = selector.feedback(&state, goal, success, next.as_ref());

        // 8. The record of the trial.
        let record = TrialRecord {
            trial: t + 1,
            epoch: schedule.epoch_of(t),
            goal: goals[goal].clone(),
            state: state.label(),
            success,
            steps,
            competence: progress.after,
            intrinsic_reward: progress.im,
            wasted: !achievable,
            shortcut: success && !ready,
        };
        writeln!(csv, "{}", record.csv())?;
    }
    std::fs::create_dir_all(&args.out)?;
    std::fs::write(args.out.join("trials.csv"), csv)?;
    println!(
        "{} trials of {} with {} (seed {}) written to {}",
        trials,
        f.name,
        x.selector,
        x.seed,
        args.out.join("trials.csv").display()
    );
    Ok(())
}
