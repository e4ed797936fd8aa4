//! Every role in one process over one Zenoh session (`grail run --transport
//! zenoh`): the sim, one expert hosting every goal, and the selector, as
//! tokio tasks. Nothing else to install and, unless told to listen, nothing
//! leaves the process.

use super::cli::NetFlags;
use super::{expert, selector, session, sim};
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
    let keys = Keys::new(&net.run)?;
    let session = session::open(net, true).await?;
    let wait = net.wait_timeout();
    let goals: Vec<usize> = (0..x.goals().len()).collect();
    let id = std::process::id().to_string();
    let selector = tokio::spawn(selector::run(
        session.clone(),
        keys.clone(),
        x.clone(),
        out.to_path_buf(),
        id.clone(),
        wait,
        net.state_dir(),
    ));
    let experts = tokio::spawn(expert::run(
        session.clone(),
        keys.clone(),
        x.clone(),
        goals,
        wait,
        net.state_dir(),
    ));
    let sim = sim::run(
        session.clone(),
        keys,
        x.clone(),
        id,
        sim::SimOptions::of(net),
    )
    .await;
    let joined = |e: tokio::task::JoinError| anyhow!("an actor stopped: {e}");
    let (summary, _) = selector.await.map_err(joined)??;
    experts.await.map_err(joined)??;
    session::close(session).await;
    Ok(LocalReport { summary, sim: sim? })
}
