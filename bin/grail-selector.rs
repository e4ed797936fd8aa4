//! `grail-selector`: the selector role of a run over Zenoh; writes the run
//! folder. Parsing and wiring only.

use clap::Parser;
use grail::actors::cli::{NetFlags, RunFlags, init_tracing};
use grail::actors::{selector, session};
use grail::wire::Keys;
use std::path::PathBuf;

/// The goal selector of a grail run: chooses goals, keeps competence and
/// writes the run folder (config.toml, trials.csv, eval.csv, summary.json).
#[derive(Parser)]
#[command(name = "grail-selector", version)]
struct Args {
    #[command(flatten)]
    run: RunFlags,
    #[command(flatten)]
    net: NetFlags,
    /// Output folder of the run.
    #[arg(long)]
    out: PathBuf,
}

#[tokio::main(flavor = "multi_thread")]
async fn main() {
    init_tracing();
    let args = Args::parse();
    if let Err(e) = run(args).await {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

async fn run(args: Args) -> anyhow::Result<()> {
    let x = args.run.experiment()?;
    let keys = Keys::new(&args.net.run)?;
    let s = session::open(&args.net, false).await?;
    let id = std::process::id().to_string();
    let r = selector::run(
        s.clone(),
        keys,
        x,
        args.out.clone(),
        id,
        args.net.wait_timeout(),
    )
    .await;
    session::close(s).await;
    let (summary, wire) = r?;
    eprintln!(
        "selector: {} trials written to {}; wire: {wire}",
        summary.trials,
        args.out.display()
    );
    Ok(())
}
