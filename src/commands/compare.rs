//! `grail compare`: two sweeps of one scenario under two settings, seed by
//! seed, as a markdown table of what changed (what an ablation reads).

use crate::actors::cli::performance;
use crate::report::{compare, data::SweepData};
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CompareArgs {
    /// The base sweep folder (as written by `grail sweep`).
    base: PathBuf,
    /// The sweep of the same scenario and seeds under the other setting.
    other: PathBuf,
    /// Also each goal's "learned", beside overall = 1.0 and all learned.
    #[arg(long)]
    goals: bool,
    /// Performance at which a goal counts as learned.
    #[arg(long, default_value_t = 0.9, value_parser = performance)]
    learned: f64,
}

/// `grail compare`: the notes of both sweeps on stderr, the table on stdout.
pub fn compare(args: CompareArgs) -> Result<()> {
    let base = SweepData::load(&args.base, args.learned).map_err(anyhow::Error::msg)?;
    let other = SweepData::load(&args.other, args.learned).map_err(anyhow::Error::msg)?;
    for note in [&base, &other].iter().flat_map(|d| d.notes()) {
        eprintln!("{note}");
    }
    let changes = compare::compare(&base, &other, args.goals).map_err(anyhow::Error::msg)?;
    say!(
        "{}",
        compare::markdown(
            &changes,
            &args.base.display().to_string(),
            &args.other.display().to_string()
        )
    );
    Ok(())
}
