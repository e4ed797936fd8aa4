//! `grail report`: figures and a milestone table from one sweep folder, or
//! from the folders of a sweep's shards merged.

use crate::actors::cli::performance;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ReportArgs {
    /// Sweep folder(s) as written by `grail sweep`: several (the shards of
    /// one sweep) are merged, each (selector, seed) counted once.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write figures and tables (default: the first sweep folder).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Performance at which a goal counts as learned.
    #[arg(long, default_value_t = 0.9, value_parser = performance)]
    learned: f64,
}

/// `grail report`.
pub fn report(args: ReportArgs) -> Result<()> {
    let out = args.out.unwrap_or_else(|| args.dirs[0].clone());
    let table =
        crate::report::report(&args.dirs, &out, args.learned).map_err(anyhow::Error::msg)?;
    say!("{}", table.markdown());
    say!("figures and tables written to {}", out.display());
    Ok(())
}
