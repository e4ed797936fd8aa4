//! `grail calibrate`: how many practice trials one expert needs per goal
//! (the calibration figure), and with `--choose N` the sets of N spheres
//! that make a fair layout. Owns the aggregation of the per-(goal, seed)
//! results into medians, spreads and success shares, and their printing.

use super::{Seeds, at_least_one, non_negative, parse_seeds, share};
use crate::actors::cli::ScenarioFlags;
use crate::experiment::calibration::{self, GoalCalibration, calibrate_goals};
use crate::experiment::config::{Experiment, RunChoice};
use crate::experiment::layout::{self, Candidate, LayoutRule};
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    scenario: ScenarioFlags,
    /// Seeds: a range `1..5` (inclusive) or a list `1,2,7`.
    #[arg(long, default_value = "1..5", value_parser = parse_seeds)]
    seeds: Seeds,
    /// Practice trials per (goal, seed).
    #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u64).range(1..))]
    budget: u64,
    /// Evaluate greedily every this many practice trials.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..))]
    check_every: u32,
    /// Goals calibrated at a time (each on its own thread; the figures do
    /// not depend on it).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    jobs: u64,
    /// Write the hand's paths of the successful trials among the last 100
    /// practice trials of every (goal, seed) to this CSV (goal,seed,trial,x,y,z):
    /// where the learned reaches go, to check a sphere layout for spheres in the way.
    #[arg(long, value_name = "FILE")]
    paths: Option<PathBuf>,
    /// Then list the sets of this many goals that make a fair layout (the
    /// scenario's spheres as candidates; docs/design.md, "The world"), best
    /// first: centres `--min-distance` apart, each learned on `--min-learned`
    /// of the seeds, each goal's learned reaches passing another member in
    /// under `--touch` of its successes, medians within `--spread` ×.
    #[arg(long, value_name = "N")]
    choose: Option<usize>,
    #[arg(long, default_value_t = 1.5, requires = "choose", value_parser = at_least_one)]
    spread: f64,
    #[arg(long, default_value_t = 0.10, requires = "choose", value_parser = non_negative)]
    touch: f64,
    #[arg(long, default_value_t = 0.08, requires = "choose", value_parser = non_negative)]
    min_distance: f64,
    #[arg(long, default_value_t = 0.9, requires = "choose", value_parser = share)]
    min_learned: f64,
    /// Also write every layout found to this CSV, best first, one row per
    /// member (rank,spread,worst_touch,member,name,x,y,z): what a study over
    /// many layouts draws from (docs/analysis/layouts.py).
    #[arg(long, value_name = "FILE", requires = "choose")]
    layouts: Option<PathBuf>,
}

/// `grail calibrate`: one line per goal as it finishes, then the summary
/// over goals and seeds, then (`--choose`) the layouts.
pub fn calibrate(args: CalibrateArgs) -> Result<()> {
    let x = Experiment::load(
        &args.scenario.scenario,
        &RunChoice {
            preset: args.scenario.preset,
            set: args.scenario.set,
            ..Default::default()
        },
    )?;
    let goals = x.goals();
    if let Some(n) = args.choose.filter(|&n| n == 0 || n > goals.len()) {
        anyhow::bail!(
            "--choose {n}: the scenario {} has {} spheres; choose 1 to {}",
            args.scenario.scenario.display(),
            goals.len(),
            goals.len()
        );
    }
    let seeds = &args.seeds.0;
    say!(
        "practice trials to greedy success ≥ {} (budget {}, checked every {})",
        x.file.evaluation.learned,
        args.budget,
        args.check_every
    );
    say!(
        "{:<6}{}",
        "goal",
        seeds
            .iter()
            .map(|s| format!("{:>8}", format!("s{s}")))
            .collect::<String>()
    );
    let mut learned_at = Vec::new();
    let mut early = 0;
    let mut medians = Vec::new();
    let mut paths_csv = String::from("goal,seed,trial,x,y,z\n");
    let mut candidates = Vec::new();
    let mut calibrated = Vec::new();
    let pool = args.choose.is_some();
    let on_goal = &mut |g: GoalCalibration| {
        let name = &goals[g.goal];
        let mut line = format!("{name:<6}");
        for c in &g.runs {
            if args.paths.is_some() {
                for (k, path) in c.paths.iter().enumerate() {
                    for p in path {
                        paths_csv += &format!(
                            "{name},{},{k},{:.4},{:.4},{:.4}\n",
                            c.seed, p[0], p[1], p[2]
                        );
                    }
                }
            }
            early += c.early_successes;
            match c.trials_to_learn {
                Some(t) => {
                    learned_at.push(t);
                    line += &format!("{t:>8}");
                }
                None => line += &format!("{:>8}", "-"),
            }
            if c.final_performance < x.file.evaluation.learned {
                line += "*";
            }
        }
        let median = g.median();
        medians.push(median);
        // Among candidates every other one is a sphere in the way: what a
        // layout's reaches touch is judged within each set, listed below.
        let touched = if pool {
            String::new()
        } else {
            format!(
                "   touched another sphere on the way in {:.1}% of successes",
                100.0 * g.touched_share()
            )
        };
        say!("{line}   median {median:>4}{touched}");
        calibrated.push(g.trials());
        if pool {
            candidates.push(Candidate::of(&x.scenario.spheres[g.goal], g));
        }
    };
    calibrate_goals(
        &x,
        seeds,
        args.budget as usize,
        args.check_every as usize,
        args.jobs as usize,
        on_goal,
    );
    if let Some(file) = &args.paths {
        std::fs::write(file, paths_csv).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
    }
    if let (Some(lo), Some(hi)) = (medians.iter().min(), medians.iter().max()) {
        say!(
            "per-goal medians {lo}–{hi}: the hardest goal needs {:.2}× the easiest",
            calibration::spread(&medians)
        );
    }
    if let Some(u) = calibration::unevenness(&calibrated) {
        say!(
            "spread {:.2}× (seeds resampled: 95 % within {:.2}–{:.2}×); were every goal equally hard, seed noise alone would give a median {:.2}×, and {:.2}× or more in {:.0} % of draws",
            u.spread,
            u.low,
            u.high,
            u.chance,
            u.spread,
            100.0 * u.chance_share
        );
    }
    learned_at.sort_unstable();
    let runs = goals.len() * seeds.len();
    if let (Some(lo), Some(hi)) = (learned_at.first(), learned_at.last()) {
        say!(
            "median {} (range {lo}–{hi}), learned in {}/{runs} runs; {:.0}% success in the first 20 trials; * = below threshold at the end",
            learned_at[learned_at.len() / 2],
            learned_at.len(),
            100.0 * early as f64 / (20 * runs) as f64
        );
    }
    let failed = runs - learned_at.len();
    if failed > 0 {
        say!("{failed} run(s) did not learn within the budget");
    }
    if let Some(size) = args.choose {
        let rule = LayoutRule {
            size,
            max_spread: args.spread,
            max_touch: args.touch,
            min_distance: args.min_distance,
            min_learned: args.min_learned,
            hand_radius: x.scenario.params.hand_radius,
        };
        choose_layout(&candidates, &rule, args.layouts.as_deref())?;
    }
    Ok(())
}

/// `grail calibrate --choose N`: the layouts the calibration allows, and
/// with `csv` every one of them written there.
fn choose_layout(
    candidates: &[Candidate],
    rule: &LayoutRule,
    csv: Option<&std::path::Path>,
) -> Result<()> {
    let found = layout::search(candidates, rule);
    if let Some(file) = csv {
        let mut out = String::from("rank,spread,worst_touch,member,name,x,y,z\n");
        for (rank, l) in found.iter().enumerate() {
            for (k, &i) in l.members.iter().enumerate() {
                let (c, name) = (&candidates[i].centre, &candidates[i].name);
                out += &format!(
                    "{},{:.4},{:.4},{k},{name},{:.3},{:.3},{:.3}\n",
                    rank + 1,
                    l.spread,
                    l.worst_touch,
                    c[0],
                    c[1],
                    c[2]
                );
            }
        }
        std::fs::write(file, out).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
        say!("{} layout(s) written to {}", found.len(), file.display());
    }
    let size = rule.size;
    say!(
        "{} layout(s) of {size}: centres ≥ {} m apart, learned on ≥ {:.0}% of seeds, learned reaches passing another member in < {:.0}% of successes, medians within {}×",
        found.len(),
        rule.min_distance,
        100.0 * rule.min_learned,
        100.0 * rule.max_touch,
        rule.max_spread
    );
    for l in found.iter().take(10) {
        let members: Vec<String> = l
            .members
            .iter()
            .map(|&i| format!("{} ({})", candidates[i].name, candidates[i].median))
            .collect();
        say!(
            "  {:.2}×, worst touch {:.1}%: {}",
            l.spread,
            100.0 * l.worst_touch,
            members.join(", ")
        );
    }
    if let Some(best) = found.first() {
        say!("the first, as scenario spheres (rename them, add their preconditions):");
        for &i in &best.members {
            let c = &candidates[i].centre;
            say!(
                "\n[[sphere]]\nname = \"{}\"\nposition = [{:.3}, {:.3}, {:.3}]",
                candidates[i].name,
                c[0],
                c[1],
                c[2]
            );
        }
    }
    Ok(())
}
