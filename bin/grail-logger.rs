//! `grail-logger`: watch a run over Zenoh in Rerun. Parsing and wiring only.

use clap::Parser;
use grail::actors::cli::{NetFlags, RunFlags, exit_on_error, init_tracing, with_session};
use grail::actors::logger;
use grail::viz::Target;

/// Joins a running grail run (any time: it shows from the point it joined)
/// and logs the arm, the spheres and every curve to Rerun. It only listens:
/// attaching or detaching it never disturbs the run.
#[derive(Parser)]
#[command(name = "grail-logger", version)]
struct Args {
    /// The run's scenario flags (the arm and spheres are drawn from them).
    #[command(flatten)]
    run: RunFlags,
    #[command(flatten)]
    net: NetFlags,
    /// Where the recording goes: spawn, connect[=URL] or save=FILE.
    #[arg(long, default_value = "spawn", value_name = "TARGET")]
    rerun: Target,
}

#[tokio::main(flavor = "multi_thread")]
async fn main() {
    init_tracing();
    exit_on_error(run(Args::parse()).await);
}

async fn run(args: Args) -> anyhow::Result<()> {
    if args.rerun == Target::Off {
        anyhow::bail!("--rerun off: a logger with nowhere to log has nothing to do");
    }
    let id = std::process::id().to_string();
    let wait = args.net.wait_timeout();
    let r = with_session(
        &args.run,
        &args.net,
        grail::wire::keys::role::LOGGER,
        grail::actors::shutdown::LOGGER_GRACE,
        |s, keys, x| logger::run(s, keys, x, &args.rerun, id, wait),
    )
    .await?;
    eprintln!(
        "logger: {} trials (from trial {}), {} evaluations, {} trials of arm motion into {}; \
         rerun: {} logged, {} dropped, {} failed; wire: {}",
        r.trials,
        r.first_trial,
        r.evaluations,
        r.motions,
        args.rerun,
        r.logger.logged,
        r.logger.dropped,
        r.logger.failed,
        r.wire
    );
    // What reached the recording, or what of it is incomplete.
    let (Ok(line) | Err(line)) = r.logger.line(&args.rerun);
    eprintln!("logger: {line}");
    Ok(())
}
