//! `grail-selector`: the selector role of a run over Zenoh; writes the run
//! folder. Parsing and wiring only.

use clap::Parser;
use grail::actors::cli::{NetFlags, RunFlags, exit_on_error, init_tracing, with_session};
use grail::actors::selector;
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
    exit_on_error(run(Args::parse()).await);
}

async fn run(args: Args) -> anyhow::Result<()> {
    let id = std::process::id().to_string();
    let wait = args.net.wait_timeout();
    let state = args.net.state_dir();
    let (summary, wire) = with_session(
        &args.run,
        &args.net,
        grail::wire::keys::role::SELECTOR,
        grail::actors::shutdown::SERVE_GRACE,
        |s, keys, x| selector::run(s, keys, x, args.out.clone(), id, wait, state),
    )
    .await?;
    eprintln!(
        "selector: {} trials written to {}; wire: {wire}",
        summary.trials,
        args.out.display()
    );
    Ok(())
}
