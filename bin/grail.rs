//! `grail`: the command line. Argument parsing and dispatch only; each
//! subcommand's flags and work are in [`grail::commands`].

use clap::{Parser, Subcommand};
use grail::commands::{
    calibrate::{self, CalibrateArgs},
    certs::{self, CertsArgs},
    compare::{self, CompareArgs},
    launch::{self, LaunchArgs},
    probe::{self, ProbeArgs},
    report::{self, ReportArgs},
    router::{self, RouterArgs},
    run::{self, RunArgs},
    sweep::{self, SweepArgs},
};

#[derive(Parser)]
#[command(
    name = "grail",
    version,
    about = "Intrinsically motivated goal selection for a simulated iCub arm"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run one experiment (default: experiment 2 with M-GRAIL into runs/).
    Run(RunArgs),
    /// Run every (selector, seed) pair of a scenario in parallel; resumes an interrupted sweep.
    Sweep(SweepArgs),
    /// Figures and a milestone table from a sweep folder.
    Report(ReportArgs),
    /// Two sweeps of one scenario under two settings, seed by seed (what an ablation reads).
    Compare(CompareArgs),
    /// Measure how many practice trials one expert needs per goal (the calibration figure).
    Calibrate(CalibrateArgs),
    /// Run one experiment headless and print, every so many trials, the selector's
    /// values and choice probabilities in chosen world states.
    Probe(ProbeArgs),
    /// A Zenoh router where the roles of runs on several machines meet.
    Router(RouterArgs),
    /// Start the roles of one run as separate processes from a launch file (default: deploy/launch/local.toml).
    Launch(LaunchArgs),
    /// Make a CA and one certificate per role (router, sim, expert, selector, logger) for --secure.
    Certs(CertsArgs),
}

fn main() {
    grail::actors::cli::init_tracing();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => run::run(args),
        Some(Command::Calibrate(args)) => calibrate::calibrate(args),
        Some(Command::Probe(args)) => probe::probe(args),
        Some(Command::Sweep(args)) => sweep::sweep(args),
        Some(Command::Report(args)) => report::report(args),
        Some(Command::Compare(args)) => compare::compare(args),
        Some(Command::Router(args)) => router::router(args),
        Some(Command::Launch(args)) => launch::launch(args),
        Some(Command::Certs(args)) => certs::certs(args),
        None => run::run(RunArgs::default()),
    };
    grail::actors::cli::exit_on_error(result);
}
