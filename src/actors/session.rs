//! Opening the Zenoh session of a role from its [`NetFlags`].

use super::cli::{Mode, NetFlags};
use anyhow::{Result, anyhow, bail};
use zenoh::{Config, Session};

fn json_list(v: &[String]) -> String {
    serde_json::to_string(v).expect("strings serialise")
}

/// The Zenoh configuration the flags describe. `isolated` (one process,
/// nothing given) listens nowhere and scouts nobody.
pub fn config(net: &NetFlags, isolated: bool) -> Result<Config> {
    let mut c = match &net.zenoh_config {
        Some(p) => Config::from_file(p)
            .map_err(|e| anyhow!("cannot read Zenoh config {}: {e}", p.display()))?,
        None => Config::default(),
    };
    let set = |c: &mut Config, k: &str, v: &str| {
        c.insert_json5(k, v)
            .map_err(|e| anyhow!("Zenoh config {k}={v}: {e}"))
    };
    let mode = match net.mode {
        Mode::Peer => "\"peer\"",
        Mode::Client => "\"client\"",
    };
    set(&mut c, "mode", mode)?;
    for (flag, list) in [("--listen", &net.listen), ("--connect", &net.connect)] {
        endpoints(flag, list)?;
    }
    if !net.listen.is_empty() || (isolated && net.zenoh_config.is_none()) {
        set(&mut c, "listen/endpoints", &json_list(&net.listen))?;
    }
    if !net.connect.is_empty() {
        set(&mut c, "connect/endpoints", &json_list(&net.connect))?;
        // A client may start before its router: keep trying for as long as
        // it would wait for a role (Zenoh's client default is to give up at once;
        // peers already retry in the background).
        if net.mode == Mode::Client {
            let wait_ms = (net.wait_timeout().as_millis() as u64).max(1);
            set(&mut c, "connect/timeout_ms", &wait_ms.to_string())?;
        }
    }
    if net.no_multicast || (isolated && net.zenoh_config.is_none()) {
        set(&mut c, "scouting/multicast/enabled", "false")?;
    }
    Ok(c)
}

/// Refuse, in one line, an endpoint Zenoh would not parse (its own error
/// carries a debug dump with source paths).
pub(crate) fn endpoints(flag: &str, list: &[String]) -> Result<()> {
    for e in list {
        if e.parse::<zenoh::config::EndPoint>().is_err() {
            bail!(
                "{flag} {e}: not a Zenoh endpoint; expected PROTOCOL/ADDRESS, such as tcp/127.0.0.1:7447 or quic/10.0.0.5:7447"
            );
        }
    }
    Ok(())
}

/// With `--secure DIR`: the [`secure`](super::secure) configuration of
/// `role`, a mutual-TLS (QUIC) client of the router; otherwise what [`config`] makes of
/// the flags.
pub fn config_as(net: &NetFlags, role: &str) -> Result<Config> {
    let Some(dir) = &net.secure else {
        return config(net, false);
    };
    if !net.listen.is_empty() {
        bail!("--secure: a role listens nowhere; connect to the router with --connect quic/...");
    }
    if net.zenoh_config.is_some() {
        bail!("--secure and --zenoh-config do not mix: --secure makes the whole configuration");
    }
    let mut c = super::secure::role_config(dir, role, &net.connect)?;
    // As for any client (see `config`): wait for a router that is not up yet.
    let wait_ms = (net.wait_timeout().as_millis() as u64).max(1);
    c.insert_json5("connect/timeout_ms", &wait_ms.to_string())
        .map_err(|e| anyhow!("Zenoh config connect/timeout_ms: {e}"))?;
    Ok(c)
}

pub async fn open(net: &NetFlags, isolated: bool) -> Result<Session> {
    if net.secure.is_some() {
        bail!("--secure is for roles meeting at a `grail router --secure`, not for one process");
    }
    let c = config(net, isolated)?;
    zenoh::open(c)
        .await
        .map_err(|e| anyhow!("cannot open a Zenoh session: {e}"))
}

/// The session of one role of a run (see [`config_as`]).
pub async fn open_as(net: &NetFlags, role: &str) -> Result<Session> {
    let c = config_as(net, role)?;
    zenoh::open(c)
        .await
        .map_err(|e| anyhow!("cannot open a Zenoh session: {e}"))
}

/// Close a session, giving up after [`SESSION_CLOSE`](super::shutdown::SESSION_CLOSE).
pub async fn close(session: Session) {
    let _ = tokio::time::timeout(super::shutdown::SESSION_CLOSE, session.close()).await;
}
