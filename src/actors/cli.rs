//! The flags every role shares, so that each binary is parsing and wiring
//! only: the run flags of `grail run`, and where and how to meet on Zenoh.

use crate::agent::selector::SelectorKind;
use crate::experiment::config::{Experiment, Preset, RunChoice};
use anyhow::Result;
use std::path::PathBuf;
use std::time::Duration;

/// The scenario and its overrides: the flags `grail run`, `sweep`,
/// `calibrate` and every role share.
#[derive(clap::Args, Debug, Clone)]
pub struct ScenarioFlags {
    /// Scenario file, or the name of a shipped one (contextual, interdependent).
    #[arg(long, default_value = "interdependent")]
    pub scenario: PathBuf,
    /// Learner settings to start from: default (the settings in code) or
    /// paper (the plain published algorithm); default: the file's [run], else default.
    #[arg(long)]
    pub preset: Option<Preset>,
    /// Override any parameter of the scenario file: --set selector.tau=0.02 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl Default for ScenarioFlags {
    fn default() -> Self {
        ScenarioFlags {
            scenario: "interdependent".into(),
            preset: None,
            set: Vec::new(),
        }
    }
}

/// What to run: the flags of `grail run`, which every role takes too.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RunFlags {
    #[command(flatten)]
    pub scenario: ScenarioFlags,
    /// Goal selector: random, grail, c-grail or m-grail (default: the file's [run], else m-grail).
    #[arg(long)]
    pub selector: Option<SelectorKind>,
    /// Seed of every random stream (default: the file's [run], else 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of trials, overriding protocol.trials.
    #[arg(long)]
    pub trials: Option<usize>,
}

impl RunFlags {
    pub fn experiment(&self) -> Result<Experiment> {
        let choice = RunChoice {
            preset: self.scenario.preset,
            selector: self.selector,
            seed: self.seed,
            trials: self.trials,
            set: self.scenario.set.clone(),
        };
        Ok(Experiment::load(&self.scenario.scenario, &choice)?)
    }

    /// The same flags as arguments, to start another process with them.
    pub fn to_args(&self) -> Vec<String> {
        let mut args = vec![
            "--scenario".to_string(),
            self.scenario.scenario.display().to_string(),
        ];
        if let Some(p) = self.scenario.preset {
            args.extend(["--preset".into(), p.to_string()]);
        }
        if let Some(s) = self.selector {
            args.extend(["--selector".into(), s.to_string()]);
        }
        if let Some(s) = self.seed {
            args.extend(["--seed".into(), s.to_string()]);
        }
        if let Some(t) = self.trials {
            args.extend(["--trials".into(), t.to_string()]);
        }
        for kv in &self.scenario.set {
            args.extend(["--set".into(), kv.clone()]);
        }
        args
    }
}

/// Zenoh session mode.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    #[default]
    Peer,
    Client,
}

/// Where the roles of a run meet.
#[derive(clap::Args, Debug, Clone)]
pub struct NetFlags {
    /// Run id: every key of the run lives under grail/<run-id>/.
    #[arg(long = "run", default_value = "grail")]
    pub run: String,
    /// Zenoh endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Zenoh endpoint to connect to, e.g. tcp/10.0.0.5:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Zenoh mode: peer (meet directly) or client (through a router).
    #[arg(long, value_enum, default_value_t = Mode::Peer)]
    pub mode: Mode,
    /// A Zenoh JSON5 configuration file; the flags above override it.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Turn off multicast scouting (find peers only through --listen/--connect).
    #[arg(long)]
    pub no_multicast: bool,
    /// Seconds to wait for a needed role before giving up (at start or mid-run).
    #[arg(long, default_value_t = 60.0, value_name = "SECONDS", value_parser = seconds)]
    pub wait_timeout: f64,
    /// Join through a `grail router --secure` with mutual TLS (over QUIC),
    /// presenting this role's certificate from DIR (made by `grail certs`):
    /// client mode, --connect quic/... only, no --listen.
    #[arg(long, value_name = "DIR")]
    pub secure: Option<PathBuf>,
    /// Where this role keeps its checkpoints, so that the run survives the
    /// death of any of its processes [default: <temp>/grail-state/<run>].
    #[arg(long, value_name = "DIR")]
    pub state: Option<PathBuf>,
    /// Seconds of wall time between checkpoints (0: after every trial); the
    /// sim sets the pace for every role, `grail run` for itself.
    #[arg(long, default_value_t = 5.0, value_name = "SECONDS", value_parser = seconds)]
    pub checkpoint_every: f64,
}

/// A number on the command line, finite and in [lo, hi] (`f64::MAX`: no
/// upper bound), for clap's `value_parser`.
pub(crate) fn bounded(s: &str, lo: f64, hi: f64) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        _ if hi == f64::MAX => Err(format!("`{s}` is not a number ≥ {lo}")),
        _ => Err(format!("`{s}` is not a number in [{lo}, {hi}]")),
    }
}

/// A greedy performance on the command line at which a goal counts as
/// learned: in (0, 1].
pub(crate) fn performance(s: &str) -> std::result::Result<f64, String> {
    match bounded(s, 0.0, 1.0) {
        Ok(v) if v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a number in (0, 1]")),
    }
}

/// A number of seconds on the command line: [`bounded`] to [0, a day].
pub(crate) fn seconds(s: &str) -> std::result::Result<f64, String> {
    bounded(s, 0.0, 86_400.0).map_err(|_| format!("`{s}` is not a number of seconds in [0, 86400]"))
}

impl Default for NetFlags {
    fn default() -> Self {
        NetFlags {
            run: "grail".into(),
            listen: Vec::new(),
            connect: Vec::new(),
            mode: Mode::Peer,
            zenoh_config: None,
            no_multicast: false,
            wait_timeout: 60.0,
            secure: None,
            state: None,
            checkpoint_every: 5.0,
        }
    }
}

impl NetFlags {
    /// The first flag given that only a run over Zenoh reads (a headless
    /// run refuses it rather than ignore it).
    pub fn network_flag(&self) -> Option<&'static str> {
        [
            ("--listen", !self.listen.is_empty()),
            ("--connect", !self.connect.is_empty()),
            ("--zenoh-config", self.zenoh_config.is_some()),
            ("--secure", self.secure.is_some()),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }

    /// The folder this role keeps its checkpoints in.
    pub fn state_dir(&self) -> PathBuf {
        self.state
            .clone()
            .unwrap_or_else(|| super::state::default_dir(&self.run))
    }

    pub fn checkpoint_every(&self) -> Duration {
        Duration::from_secs_f64(self.checkpoint_every.max(0.0))
    }

    pub fn wait_timeout(&self) -> Duration {
        Duration::from_secs_f64(self.wait_timeout.max(0.0))
    }
}

/// Goals an expert process hosts: `a,c,f` (spaces around a name ignored,
/// so `--goals "a, c"` and a launch file's `goals = "a, c"` mean the same),
/// or every goal when empty.
pub fn hosted_goals(x: &Experiment, list: &[String]) -> Result<Vec<usize>> {
    let goals = x.goals();
    if list.is_empty() {
        return Ok((0..goals.len()).collect());
    }
    list.iter()
        .map(|g| {
            let g = g.trim();
            goals.iter().position(|n| n == g).ok_or_else(|| {
                anyhow::anyhow!(
                    "--goals: no goal `{g}` in {} (goals: {})",
                    x.file.name,
                    goals.join(", ")
                )
            })
        })
        .collect()
}

/// Logging for every binary (`grail` and the roles): warnings and errors
/// unless RUST_LOG says otherwise, so the wire's drop counts show by default.
/// Zenoh's access-control denials (only a `grail router --secure` makes
/// any) are printed too, whatever RUST_LOG says.
pub fn init_tracing() {
    use std::io::IsTerminal;
    use tracing_subscriber::prelude::*;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let fmt = tracing_subscriber::fmt::layer()
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr)
        .with_filter(filter);
    let denials = super::secure::DenialLog.with_filter(
        tracing_subscriber::filter::Targets::new()
            .with_target(super::secure::ACL_TARGET, tracing::Level::TRACE),
    );
    tracing_subscriber::registry()
        .with(fmt)
        .with(denials)
        .init();
}

/// What every role binary does around its role: load the experiment from the
/// run flags, open the Zenoh session the network flags describe (as
/// `role_name`, whose certificate `--secure` presents), run the role, and
/// close the session whatever the role returned.
///
/// On SIGINT or SIGTERM the role is given `grace` to stop by itself (it
/// sees [`stop_requested`]; the sim saves a checkpoint and returns
/// [`Stopped`]), then dropped: its liveliness tokens are withdrawn and the
/// session closed, all within [`ROLE_STOP`](super::shutdown::ROLE_STOP) of
/// the signal (the graces are in [`super::shutdown`]).
pub async fn with_session<T, F, Fut>(
    run: &RunFlags,
    net: &NetFlags,
    role_name: &str,
    grace: std::time::Duration,
    role: F,
) -> Result<T>
where
    F: FnOnce(zenoh::Session, crate::wire::Keys, Experiment) -> Fut,
    Fut: std::future::Future<Output = Result<T>>,
{
    let x = run.experiment()?;
    let keys = crate::wire::Keys::new(&net.run)?;
    let session = super::session::open_as(net, role_name).await?;
    let role = role(session.clone(), keys, x);
    tokio::pin!(role);
    let result = tokio::select! {
        r = &mut role => r,
        signal = stop_on_signal() => {
            // Everything below within ROLE_STOP of the signal.
            let deadline = tokio::time::Instant::now() + super::shutdown::ROLE_STOP;
            let ended = tokio::time::timeout(grace, &mut role).await;
            // Otherwise the role is dropped here: its liveliness tokens are
            // withdrawn. Then the session is closed.
            let _ = tokio::time::timeout_at(deadline, session.close()).await;
            return match ended {
                Ok(r) => r.and(Err(Stopped(signal).into())),
                Err(_) => Err(Stopped(signal).into()),
            };
        }
    };
    super::session::close(session).await;
    result
}

/// The signal a role binary got (0: none yet), set by [`with_session`].
static STOP: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

/// The SIGINT (2) or SIGTERM (15) this role binary got, if any: a role that
/// can stop cleanly (the sim) looks at it between trials.
pub fn stop_requested() -> Option<i32> {
    match STOP.load(std::sync::atomic::Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// A role stopped by SIGINT (2) or SIGTERM (15): it exits with 128 + signal.
#[derive(Debug, thiserror::Error)]
#[error("stopped by {}", if self.0 == 2 { "SIGINT" } else { "SIGTERM" })]
pub struct Stopped(pub i32);

/// The number of the first SIGINT or SIGTERM this process gets, 0 until
/// then: for code that is not async (a headless run) to poll between trials.
/// The handlers are installed before this returns; a thread of its own waits.
pub(crate) fn stop_watch() -> std::sync::Arc<std::sync::atomic::AtomicI32> {
    use std::sync::atomic::{AtomicI32, Ordering};
    let flag = std::sync::Arc::new(AtomicI32::new(0));
    let set = flag.clone();
    let Ok(runtime) = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    else {
        return flag;
    };
    let signals = {
        let _in = runtime.enter();
        stop_signals()
    };
    if let Some(mut signals) = signals {
        std::thread::spawn(move || {
            let signal = runtime.block_on(first_of(&mut signals));
            set.store(signal, Ordering::SeqCst);
        });
    }
    flag
}

type Signals = (tokio::signal::unix::Signal, tokio::signal::unix::Signal);

/// SIGINT and SIGTERM handlers (inside a runtime), if they can be had.
fn stop_signals() -> Option<Signals> {
    use tokio::signal::unix::{SignalKind, signal};
    Some((
        signal(SignalKind::interrupt()).ok()?,
        signal(SignalKind::terminate()).ok()?,
    ))
}

async fn first_of((int, term): &mut Signals) -> i32 {
    tokio::select! {
        _ = int.recv() => 2,
        _ = term.recv() => 15,
    }
}

/// Wait for the first SIGINT or SIGTERM and record it for
/// [`stop_requested`], as [`with_session`] does: for a process that runs the
/// roles as tasks (`grail run --transport zenoh`).
pub(crate) async fn stop_on_signal() -> i32 {
    let signal = stop_signal().await;
    STOP.store(signal, std::sync::atomic::Ordering::SeqCst);
    signal
}

/// The first SIGINT or SIGTERM, as its number.
async fn stop_signal() -> i32 {
    match stop_signals() {
        Some(mut s) => first_of(&mut s).await,
        // No signal handling available: never stop this way.
        None => std::future::pending().await,
    }
}

/// The end of a role binary's `main`: on error, print its chain and exit 1;
/// stopped by a signal, say so and exit 130 (SIGINT) or 143 (SIGTERM).
pub fn exit_on_error(result: Result<()>) {
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        let code = e.downcast_ref::<Stopped>().map_or(1, |s| 128 + s.0);
        std::process::exit(code);
    }
}
