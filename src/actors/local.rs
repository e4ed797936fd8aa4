//! Every role in one process over one Zenoh session (`grail run --transport
//! zenoh`): the sim, one expert hosting every goal, and the selector, as
//! tokio tasks. Nothing else to install and, unless told to listen, nothing
//! leaves the process. A role that fails ends the run at once; SIGINT or
//! SIGTERM has every role save at the next trial boundary, as for the role
//! binaries, and the same command then goes on from there.

use super::cli::NetFlags;
use super::{expert, selector, session, shutdown, sim};
use crate::experiment::config::Experiment;
use crate::experiment::summary::Summary;
use crate::wire::Keys;
use anyhow::{Result, anyhow};
use std::path::Path;

/// What an in-process run reports.
pub struct LocalReport {
    pub summary: Summary,
    pub sim: sim::SimReport,
}

pub async fn run(x: &Experiment, net: &NetFlags, out: &Path) -> Result<LocalReport> {
    // Tasks of one process meet at once: "waiting for the sim" would only
    // be noise here (a role that fails says so below).
    super::presence::tell_meetings(false);
    let keys = Keys::new(&net.run)?;
    let session = session::open(net, true).await?;
    let wait = net.wait_timeout();
    let goals: Vec<usize> = (0..x.goals().len()).collect();
    let id = std::process::id().to_string();
    // A role that fails (its state held by another run under the same id,
    // say) ends the run at once, rather than leaving the sim waiting for it.
    let (failed, mut failure) = tokio::sync::mpsc::unbounded_channel();
    let selector = tokio::spawn(telling(
        failed.clone(),
        selector::run(
            session.clone(),
            keys.clone(),
            x.clone(),
            out.to_path_buf(),
            id.clone(),
            wait,
            net.state_dir(),
        ),
    ));
    let experts = tokio::spawn(telling(
        failed,
        expert::run(
            session.clone(),
            keys.clone(),
            x.clone(),
            goals,
            wait,
            net.state_dir(),
        ),
    ));
    let sim = sim::run(
        session.clone(),
        keys,
        x.clone(),
        id,
        sim::SimOptions::of(net),
    );
    tokio::pin!(sim);
    let sim = tokio::select! {
        sim = &mut sim => sim,
        // `None` once both roles have ended well: then only the sim is awaited.
        Some(why) = failure.recv() => Err(anyhow!("{why}")),
        // The sim sees the stop between trials, has every role save at the
        // next trial boundary and returns `Stopped`.
        signal = super::cli::stop_on_signal() => {
            match tokio::time::timeout(shutdown::STOP_GRACE, &mut sim).await {
                Ok(ended) => ended,
                Err(_) => Err(super::cli::Stopped(signal).into()),
            }
        }
    };
    let sim = match sim {
        Ok(sim) => sim,
        Err(e) => {
            selector.abort();
            experts.abort();
            session::close(session).await;
            return Err(e);
        }
    };
    let joined = |e: tokio::task::JoinError| anyhow!("an actor stopped: {e}");
    let (summary, _) = selector.await.map_err(joined)??;
    experts.await.map_err(joined)??;
    session::close(session).await;
    Ok(LocalReport { summary, sim })
}

/// `role`, whose failure is also told on `failed` (its whole chain, as text).
async fn telling<T>(
    failed: tokio::sync::mpsc::UnboundedSender<String>,
    role: impl std::future::Future<Output = Result<T>>,
) -> Result<T> {
    role.await.inspect_err(|e| {
        let _ = failed.send(format!("{e:#}"));
    })
}
