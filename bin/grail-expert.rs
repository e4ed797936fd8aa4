//! `grail-expert`: the expert role of a run over Zenoh, hosting every goal
//! or a subset. Parsing and wiring only.

use clap::Parser;
use grail::actors::cli::{NetFlags, RunFlags, hosted_goals, init_tracing};
use grail::actors::{expert, session};
use grail::wire::Keys;

/// The expert-learners of a grail run: answers the sim's step queries for
/// the goals it hosts until the run ends.
#[derive(Parser)]
#[command(name = "grail-expert", version)]
struct Args {
    #[command(flatten)]
    run: RunFlags,
    #[command(flatten)]
    net: NetFlags,
    /// Goals to host, e.g. a,c,f (default: all).
    #[arg(long, value_delimiter = ',')]
    goals: Vec<String>,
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
    let hosted = hosted_goals(&x, &args.goals)?;
    let keys = Keys::new(&args.net.run)?;
    let s = session::open(&args.net, false).await?;
    let r = expert::run(s.clone(), keys, x, hosted, args.net.wait_timeout()).await;
    session::close(s).await;
    eprintln!("expert: wire: {}", r?);
    Ok(())
}
