//! Speed of the core, as a table: `cargo bench --bench speed`.
//!
//! Control steps per second for the world alone (forward kinematics and
//! rapier touch), for an expert alone (act and learn), and for whole training
//! trials; then the wall time of one full experiment-2 run, with the default
//! experts (30 replays of each success) and with the paper's online experts
//! (`expert.replay = 0`), and their ratio. Figures on a shared machine are
//! noisy: compare rows of one run, not runs of different days.

use grail::agent::expert::Expert;
use grail::agent::selector::SelectorKind;
use grail::experiment::config::{Experiment, RunChoice};
use grail::experiment::trial::{Limits, Mode, run_trial};
use grail::rng::stream;
use grail::world::World;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/interdependent.toml");
    let x = Experiment::load(
        &path,
        &RunChoice {
            selector: Some(SelectorKind::MGrail),
            ..Default::default()
        },
    )
    .unwrap();
    let n = if quick { 20_000 } else { 200_000 };

    println!("{:<44} {:>14} {:>12}", "what", "per second", "µs each");
    let row = |what: &str, count: u64, secs: f64| {
        println!(
            "{what:<44} {:>14.0} {:>12.3}",
            count as f64 / secs,
            1e6 * secs / count as f64
        );
    };

    let mut world = World::new(x.scenario.clone(), stream(1, "bench"));
    world.begin_trial();
    let t = Instant::now();
    for i in 0..n {
        let s = if (i / 30) % 2 == 0 { 0.3 } else { -0.3 };
        black_box(world.step(&[s, s, -s, s]));
    }
    row(
        "world step (FK + rapier touch)",
        n,
        t.elapsed().as_secs_f64(),
    );

    let mut expert = Expert::new(&x.file.expert, stream(1, "bench-expert"));
    let obs = [0.3, 0.5, 0.2, 0.7];
    let t = Instant::now();
    for _ in 0..n {
        let a = expert.act(black_box(&obs), true);
        expert.learn(0.0, black_box(&[a[0].abs(), 0.5, 0.2, 0.7]), false);
    }
    row(
        "expert act + learn (625 RBF features)",
        n,
        t.elapsed().as_secs_f64(),
    );

    let trials = n / 60;
    let mut steps = 0u64;
    let t = Instant::now();
    for _ in 0..trials {
        world.begin_trial();
        let limits = Limits {
            max_steps: 60,
            end_at_unlit_touch: false,
        };
        let Ok(outcome) = run_trial(&mut world, &mut expert, 2, limits, Mode::Learn, &mut |_| {});
        steps += outcome.steps as u64;
    }
    row(
        "training control step (world + expert)",
        steps,
        t.elapsed().as_secs_f64(),
    );

    let runs = if quick { 1 } else { 3 };
    let x = if quick {
        Experiment::load(
            &path,
            &RunChoice {
                trials: Some(600),
                ..Default::default()
            },
        )
        .unwrap()
    } else {
        x
    };
    println!();
    println!(
        "{:<44} {:>10} {:>14} {:>12}",
        "full run", "wall s", "control steps", "steps/s"
    );
    for seed in 1..=runs {
        let mut walls = Vec::new();
        for replay in [x.file.expert.replay, 0] {
            let mut x = Experiment { seed, ..x.clone() };
            x.file.expert.replay = replay;
            let t = Instant::now();
            let r = grail::experiment::run(&x, &mut ());
            let secs = t.elapsed().as_secs_f64();
            walls.push(secs);
            let steps = r.summary.train_steps + r.summary.eval_steps;
            println!(
                "{:<44} {:>10.2} {:>14} {:>12.0}",
                format!(
                    "{} {} seed {seed} ({} trials), replay {replay}",
                    x.file.name, x.selector, x.file.protocol.trials
                ),
                secs,
                steps,
                steps as f64 / secs
            );
        }
        println!(
            "{:<44} {:>10.2}",
            format!("  wall ratio, replay {} / replay 0", x.file.expert.replay),
            walls[0] / walls[1]
        );
    }
}
