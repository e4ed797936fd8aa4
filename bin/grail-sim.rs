//! `grail-sim`: the sim role (the world) of a run over Zenoh. Parsing and wiring only.

use clap::Parser;
use grail::actors::cli::{NetFlags, RunFlags, init_tracing};
use grail::actors::{session, sim};
use grail::wire::Keys;

/// The world of a grail run: waits for the selector and the experts, then
/// drives every trial and evaluation in lockstep.
#[derive(Parser)]
#[command(name = "grail-sim", version)]
struct Args {
    #[command(flatten)]
    run: RunFlags,
    #[command(flatten)]
    net: NetFlags,
    /// Publish the arm's motion of every Nth training trial for a logger (0: none).
    #[arg(long, default_value_t = sim::MOTION_EVERY, value_name = "N")]
    motion_every: usize,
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
    let r = sim::run_with(
        s.clone(),
        keys,
        x,
        id,
        args.net.wait_timeout(),
        args.motion_every,
    )
    .await;
    session::close(s).await;
    let r = r?;
    eprintln!(
        "sim: {} trials, {} training + {} evaluation control steps, {} requests resent; wire: {}",
        r.trials, r.train_steps, r.eval_steps, r.resent, r.wire
    );
    Ok(())
}
