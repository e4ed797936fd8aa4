//! `grail-expert`: the expert role of a run over Zenoh, hosting every goal
//! or a subset. Parsing and wiring only.

use clap::Parser;
use grail::actors::cli::{
    NetFlags, RunFlags, exit_on_error, hosted_goals, init_tracing, with_session,
};
use grail::actors::expert;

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
    exit_on_error(run(Args::parse()).await);
}

async fn run(args: Args) -> anyhow::Result<()> {
    // Refuse unknown goals before joining the network.
    hosted_goals(&args.run.experiment()?, &args.goals)?;
    let wait = args.net.wait_timeout();
    let state = args.net.state_dir();
    let wire = with_session(
        &args.run,
        &args.net,
        grail::wire::keys::role::EXPERT,
        grail::actors::shutdown::SERVE_GRACE,
        |s, keys, x| async move {
            let hosted = hosted_goals(&x, &args.goals)?;
            expert::run(s, keys, x, hosted, wait, state).await
        },
    )
    .await?;
    eprintln!("expert: wire: {wire}");
    Ok(())
}
