//! Reports over many runs: sweeps over seeds and selectors, the tables and
//! figures that compare them, and the paper's numbers to compare against.

pub mod compare;
pub mod data;
pub mod figures;
pub mod paper;
pub mod stats;
pub mod sweep;
pub mod table;

use std::path::Path;

/// Write the figures, `table.md` and `table.json` of the sweep in the
/// folders `sweeps` (one sweep, or its shards, merged) into `out`.
pub fn report(
    sweeps: &[std::path::PathBuf],
    out: &Path,
    learned: f64,
) -> Result<table::Table, String> {
    let data = data::SweepData::load_all(sweeps, learned)?;
    for note in data.notes() {
        eprintln!("{note}");
    }
    write(&data, out)
}

/// Write the figures and tables of loaded data into `out`.
pub fn write(data: &data::SweepData, out: &Path) -> Result<table::Table, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    figures::write_all(data, out)?;
    let t = table::table(data);
    let io = |e: std::io::Error| format!("{}: {e}", out.display());
    std::fs::write(out.join("table.md"), t.markdown()).map_err(io)?;
    let json = serde_json::to_string_pretty(&t).map_err(|e| e.to_string())?;
    std::fs::write(out.join("table.json"), json + "\n").map_err(io)?;
    std::fs::write(out.join("report.md"), page(data, &t)).map_err(io)?;
    Ok(t)
}

/// The report as one Markdown page, figures linked by relative paths.
fn page(data: &data::SweepData, t: &table::Table) -> String {
    let selectors: Vec<&str> = data.runs.keys().map(String::as_str).collect();
    let seeds: Vec<u64> = data
        .runs
        .values()
        .next()
        .map(|r| r.iter().map(|r| r.summary.seed).collect())
        .unwrap_or_default();
    let trials = data
        .runs
        .values()
        .flatten()
        .map(|r| r.summary.trials)
        .max()
        .unwrap_or(0);
    let wall: f64 = data
        .runs
        .values()
        .flatten()
        .map(|r| r.summary.wall_time_s)
        .sum();
    let mut s = format!(
        "# {}: {} over {} seeds\n\n",
        data.scenario,
        selectors.join(", "),
        seeds.len()
    );
    s += &format!(
        "{trials} trials per run, seeds {:?}; {:.0} s of run time in all (sum over runs).\n\n",
        seeds, wall
    );
    s += &t.markdown();
    s += "\n## Per-goal performance\n\nMean over seeds, band ± one standard deviation; greedy evaluation.\n\n![per-goal performance](per_goal.png)\n";
    s += "\n## Overall performance\n\n![overall performance](overall.png)\n";
    s += &format!(
        "\n## Wasted trials\n\nFraction of trials per window of {} whose goal's precondition held at no step of the trial.\n\n![wasted trials](wasted.png)\n",
        figures::WASTED_WINDOW
    );
    s
}
