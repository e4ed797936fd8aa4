//! `grail-sim`: the sim role (the world) of a run over Zenoh. Parsing and wiring only.

use clap::Parser;
use grail::actors::cli::{NetFlags, RunFlags, exit_on_error, init_tracing, with_session};
use grail::actors::sim;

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
    exit_on_error(run(Args::parse()).await);
}

async fn run(args: Args) -> anyhow::Result<()> {
    let id = std::process::id().to_string();
    let options = sim::SimOptions {
        motion_every: args.motion_every,
        ..sim::SimOptions::of(&args.net)
    };
    let r = with_session(
        &args.run,
        &args.net,
        grail::wire::keys::role::SIM,
        grail::actors::shutdown::STOP_GRACE,
        |s, keys, x| sim::run(s, keys, x, id, options),
    )
    .await?;
    eprintln!(
        "sim: {} trials, {} training + {} evaluation control steps, {} requests resent; wire: {}",
        r.trials, r.train_steps, r.eval_steps, r.resent, r.wire
    );
    Ok(())
}
