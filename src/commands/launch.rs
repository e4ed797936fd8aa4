//! `grail launch`: the roles of one run started as separate processes from
//! a launch file, supervised (restarted with backoff when they die) and
//! stopped together on SIGINT or SIGTERM.

use super::fresh_run_dir;
use crate::actors::cli::{RunFlags, seconds};
use crate::actors::{launch, shutdown};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct LaunchArgs {
    /// Launch file: which processes, which goals each expert hosts, endpoints.
    #[arg(long)]
    file: Option<PathBuf>,
    #[command(flatten)]
    run: RunFlags,
    /// Output folder of the run (default: a fresh folder under runs/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Times a process that dies is started again (with backoff) before the run is stopped.
    #[arg(long, default_value_t = 3, value_name = "N")]
    restarts: u32,
    /// Seconds processes have to exit after SIGTERM before they are killed.
    #[arg(long, default_value_t = shutdown::LAUNCH_GRACE.as_secs_f64(), value_name = "SECONDS", value_parser = seconds)]
    grace: f64,
}

/// `grail launch`: the processes are the `grail-*` binaries beside this one.
pub fn launch(args: LaunchArgs) -> Result<()> {
    let x = args.run.experiment()?;
    let file = launch::LaunchFile::load(args.file.as_deref())?;
    file.check(&x)?;
    let out = args.out.unwrap_or_else(|| fresh_run_dir(&x));
    // A folder made for a launch that failed is taken away again if empty.
    let fresh = !out.exists();
    let bin_dir = std::env::current_exe()?
        .parent()
        .map(Path::to_path_buf)
        .context("cannot find the folder of the grail binaries")?;
    let stop = crate::actors::cli::stop_watch();
    let supervision = launch::Supervision {
        restarts: args.restarts,
        grace: std::time::Duration::from_secs_f64(args.grace),
    };
    launch::launch(file.commands(&args.run, &out, &bin_dir), stop, supervision).inspect_err(
        |_| {
            if fresh {
                let _ = std::fs::remove_dir(&out);
            }
        },
    )?;
    say!("run written to {}", out.display());
    Ok(())
}
