//! `--secure DIR`: the one place where a Zenoh configuration with mutual TLS
//! and access control is built, for `grail router` and for every role, from
//! the files `grail certs` writes ([`super::certs`]).
//!
//! A secure run meets at a router: the roles are clients that connect to it
//! over QUIC (TLS 1.3; see [`SCHEME`] for why not Zenoh's `tls/` link) only
//! (no listener, no scouting), each presenting the certificate of its role,
//! and the router listens on QUIC only, accepts only certificates
//! signed by the run's CA, and enforces Zenoh's access control by the
//! certificate's common name, denying whatever is not allowed ([`acl`]).
//! Every denial the router makes is printed on its stderr ([`DenialLog`]).

use super::certs;
use crate::wire::keys::role;
use anyhow::{Result, anyhow, bail};
use serde_json::{Value, json};
use std::path::Path;
use zenoh::Config;

/// The roles that join a run (the router is not one of them).
pub const ROLES: [&str; 4] = [role::SIM, role::EXPERT, role::SELECTOR, role::LOGGER];

fn set(c: &mut Config, key: &str, value: &Value) -> Result<()> {
    c.insert_json5(key, &value.to_string())
        .map_err(|e| anyhow!("Zenoh config {key}={value}: {e}"))
}

/// The link a secure run uses: QUIC, i.e. TLS 1.3 with the same
/// certificates and the same mutual authentication. Not `tls/`: Zenoh 1.10's
/// TLS link reads and writes one rustls connection from two tasks at once
/// (https://github.com/eclipse-zenoh/zenoh/issues/2557), and under a run's lockstep traffic a process
/// aborts within seconds ("memory allocation of … bytes failed" inside
/// rustls); its QUIC link keeps a separate send and receive stream.
pub const SCHEME: &str = "quic/";

fn quic_only(endpoints: &[String], what: &str) -> Result<()> {
    for e in endpoints {
        if e.starts_with("tls/") {
            bail!(
                "--secure: {what} `{e}`: use quic/ (Zenoh 1.10's tls/ link is unsound under \
                 two-way traffic: github.com/eclipse-zenoh/zenoh/issues/2557; quic/ is TLS 1.3 with the same certificates)"
            );
        }
        if !e.starts_with(SCHEME) {
            bail!("--secure: {what} `{e}` is not a {SCHEME} endpoint");
        }
    }
    Ok(())
}

fn file(path: std::path::PathBuf) -> Result<Value> {
    if !path.is_file() {
        bail!(
            "--secure: no {} (make the files with `grail certs --out DIR`)",
            path.display()
        );
    }
    Ok(Value::String(path.display().to_string()))
}

/// The common part: no multicast or gossip scouting, mutual TLS trusting
/// only `DIR/ca.pem`.
fn base(dir: &Path, mode: &str) -> Result<Config> {
    let mut c = Config::default();
    set(&mut c, "mode", &json!(mode))?;
    set(&mut c, "scouting/multicast/enabled", &json!(false))?;
    set(&mut c, "scouting/gossip/enabled", &json!(false))?;
    set(
        &mut c,
        "transport/link/tls/root_ca_certificate",
        &file(certs::ca_file(dir))?,
    )?;
    set(&mut c, "transport/link/tls/enable_mtls", &json!(true))?;
    Ok(c)
}

/// Present `DIR/<role>.pem` and its key on the `side` ("listen" or
/// "connect") of the TLS link.
fn identity(c: &mut Config, dir: &Path, role: &str, side: &str) -> Result<()> {
    set(
        c,
        &format!("transport/link/tls/{side}_certificate"),
        &file(certs::cert_file(dir, role))?,
    )?;
    set(
        c,
        &format!("transport/link/tls/{side}_private_key"),
        &file(certs::key_file(dir, role))?,
    )
}

/// The router: listens on `listen` (QUIC endpoints only) with
/// `DIR/router.pem`, and enforces [`acl`].
pub fn router_config(dir: &Path, listen: &[String]) -> Result<Config> {
    if listen.is_empty() {
        bail!("--secure: the router needs a quic/ endpoint to listen on");
    }
    quic_only(listen, "listen endpoint")?;
    super::session::endpoints("--listen", listen)?;
    let mut c = base(dir, "router")?;
    set(&mut c, "listen/endpoints", &json!(listen))?;
    set(&mut c, "connect/endpoints", &json!([]))?;
    identity(&mut c, dir, "router", "listen")?;
    set(&mut c, "access_control", &acl())?;
    Ok(c)
}

/// A role: a client of the router at `connect` (QUIC endpoints only),
/// presenting `DIR/<role>.pem`, listening nowhere.
pub fn role_config(dir: &Path, role: &str, connect: &[String]) -> Result<Config> {
    if !ROLES.contains(&role) {
        bail!("--secure: no certificate for a `{role}` role");
    }
    if connect.is_empty() {
        bail!("--secure: give the router's endpoint, --connect quic/<router>:<port>");
    }
    quic_only(connect, "connect endpoint")?;
    super::session::endpoints("--connect", connect)?;
    let mut c = base(dir, "client")?;
    set(&mut c, "connect/endpoints", &json!(connect))?;
    set(&mut c, "listen/endpoints", &json!([]))?;
    identity(&mut c, dir, role, "connect")?;
    Ok(c)
}

fn keys(suffixes: &[&str]) -> Vec<String> {
    suffixes.iter().map(|s| format!("grail/*/{s}")).collect()
}

fn rule(id: &str, messages: &[&str], flow: &str, on: &[&str]) -> Value {
    json!({
        "id": id,
        "messages": messages,
        "flows": [flow],
        "permission": "allow",
        "key_exprs": keys(on),
    })
}

/// The router's access control: deny by default, and per role (the
/// certificate's common name) only what the role does in a run of any id.
/// "ingress" is what a role sends the router, "egress" what the router
/// passes on to it.
///
/// - every role: watch the run's liveliness tokens, and declare its own,
///   under `alive/<its role>/` only;
/// - sim: query `expert/*/step` and `selector/call` (and get the replies),
///   publish `world/state`, `world/motion` and `control`;
/// - expert: serve and answer `expert/*/step`, hear `control`;
/// - selector: serve and answer `selector/call`, publish `trial/outcome`,
///   `evaluation` and `selector/values`, hear `control`;
/// - logger: subscribe to the run's keys and receive their puts, nothing else.
pub fn acl() -> Value {
    const SIM_ASKS: &[&str] = &["expert/*/step", "selector/call"];
    const SIM_PUTS: &[&str] = &["world/state", "world/motion", "control"];
    const SELECTOR_PUTS: &[&str] = &["trial/outcome", "evaluation", "selector/values"];
    let rules = vec![
        rule(
            "watch-alive",
            &["declare_liveliness_subscriber", "liveliness_query"],
            "ingress",
            &["alive/**"],
        ),
        rule("see-alive", &["liveliness_token"], "egress", &["alive/**"]),
        rule("hear-control", &["put"], "egress", &["control"]),
        rule(
            "listen-control",
            &["declare_subscriber"],
            "ingress",
            &["control"],
        ),
        rule(
            "sim-alive",
            &["liveliness_token"],
            "ingress",
            &["alive/sim/*"],
        ),
        rule("sim-ask", &["query"], "ingress", SIM_ASKS),
        rule(
            "sim-answered",
            &["reply", "declare_queryable"],
            "egress",
            SIM_ASKS,
        ),
        rule("sim-put", &["put"], "ingress", SIM_PUTS),
        rule("sim-heard", &["declare_subscriber"], "egress", SIM_PUTS),
        rule(
            "expert-alive",
            &["liveliness_token"],
            "ingress",
            &["alive/expert/*"],
        ),
        rule(
            "expert-serve",
            &["declare_queryable", "reply"],
            "ingress",
            &["expert/*/step"],
        ),
        rule("expert-asked", &["query"], "egress", &["expert/*/step"]),
        rule(
            "selector-alive",
            &["liveliness_token"],
            "ingress",
            &["alive/selector/*"],
        ),
        rule(
            "selector-serve",
            &["declare_queryable", "reply"],
            "ingress",
            &["selector/call"],
        ),
        rule("selector-asked", &["query"], "egress", &["selector/call"]),
        rule("selector-put", &["put"], "ingress", SELECTOR_PUTS),
        rule(
            "selector-heard",
            &["declare_subscriber"],
            "egress",
            SELECTOR_PUTS,
        ),
        rule(
            "logger-alive",
            &["liveliness_token"],
            "ingress",
            &["alive/logger/*"],
        ),
        rule("logger-listen", &["declare_subscriber"], "ingress", &["**"]),
        rule("logger-hear", &["put"], "egress", &["**"]),
    ];
    let subjects: Vec<Value> = ROLES
        .iter()
        .map(|r| json!({ "id": r, "cert_common_names": [r] }))
        .collect();
    let common = ["watch-alive", "see-alive"];
    let policy = |role: &str, own: &[&str]| {
        let mut rules: Vec<&str> = common.to_vec();
        rules.extend_from_slice(own);
        json!({ "id": role, "rules": rules, "subjects": [role] })
    };
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": [
            policy(role::SIM, &["sim-alive", "sim-ask", "sim-answered", "sim-put", "sim-heard"]),
            policy(role::EXPERT, &[
                "expert-alive", "expert-serve", "expert-asked", "listen-control", "hear-control",
            ]),
            policy(role::SELECTOR, &[
                "selector-alive", "selector-serve", "selector-asked", "selector-put",
                "selector-heard", "listen-control", "hear-control",
            ]),
            policy(role::LOGGER, &["logger-alive", "logger-listen", "logger-hear"]),
        ],
    })
}

/// Where Zenoh's access control reports its decisions (at trace level).
pub const ACL_TARGET: &str = "zenoh::net::routing::interceptor::access_control";

/// A tracing layer that prints every denial of Zenoh's access control:
/// Zenoh reports them only at trace level, among the far more numerous
/// grants, so the router picks them out and prints them on stderr as
/// `grail router: denied: <zid> on <subject> is unauthorized to <what> on <key>`.
pub struct DenialLog;

impl<S: tracing::Subscriber> tracing_subscriber::Layer<S> for DenialLog {
    fn on_event(
        &self,
        event: &tracing::Event<'_>,
        _ctx: tracing_subscriber::layer::Context<'_, S>,
    ) {
        struct Message(String);
        impl tracing::field::Visit for Message {
            fn record_debug(&mut self, f: &tracing::field::Field, v: &dyn std::fmt::Debug) {
                if f.name() == "message" {
                    self.0 = format!("{v:?}");
                }
            }
        }
        let mut m = Message(String::new());
        event.record(&mut m);
        let m = m.0;
        // Zenoh first works out, per key, the permission of every kind of
        // message and caches them (a "caching permissions" line, then one
        // line per kind, on the same thread); those lines are no decision.
        // A decision is a "Using cached result" line, or a decision line
        // outside such a computation (a message with no cache).
        if m.contains("caching permissions for") {
            PRECOMPUTED.set(CACHED_KINDS);
            return;
        }
        let cached = m.starts_with("Using cached result: ");
        if !cached && m.contains("authorized to") && PRECOMPUTED.get() > 0 {
            PRECOMPUTED.set(PRECOMPUTED.get() - 1);
            return;
        }
        if m.contains("unauthorized") {
            let what = m.trim_start_matches("Using cached result: ");
            eprintln!("grail router: denied: {what}");
        }
    }
}

/// How many permissions Zenoh 1.10 computes per key when it fills its cache
/// (`compute_keyexpr_cache` in its access_control.rs).
const CACHED_KINDS: u32 = 9;

thread_local! {
    static PRECOMPUTED: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_acl_is_deny_by_default_and_every_policy_names_known_rules() {
        let acl = acl();
        assert_eq!(acl["default_permission"], "deny");
        assert_eq!(acl["enabled"], true);
        let ids: Vec<&str> = acl["rules"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["id"].as_str().unwrap())
            .collect();
        for p in acl["policies"].as_array().unwrap() {
            for r in p["rules"].as_array().unwrap() {
                assert!(ids.contains(&r.as_str().unwrap()), "{r}");
            }
        }
        // The logger is granted nothing but listening.
        let logger = acl["policies"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["id"] == "logger")
            .unwrap();
        for r in logger["rules"].as_array().unwrap() {
            let rule = acl["rules"]
                .as_array()
                .unwrap()
                .iter()
                .find(|x| x["id"] == *r)
                .unwrap();
            if rule["flows"][0] == "ingress" {
                for m in rule["messages"].as_array().unwrap() {
                    assert!(
                        [
                            "declare_subscriber",
                            "declare_liveliness_subscriber",
                            "liveliness_query",
                            "liveliness_token"
                        ]
                        .contains(&m.as_str().unwrap()),
                        "the logger may send {m}"
                    );
                }
            }
        }
    }

    #[test]
    fn secure_configs_refuse_plain_endpoints_and_missing_files() {
        let dir = std::env::temp_dir().join(format!("grail-secure-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let e = role_config(&dir, "sim", &["quic/127.0.0.1:1".into()]).unwrap_err();
        assert!(e.to_string().contains("grail certs"), "{e}");
        certs::write(&dir, &["localhost".into()], 1).unwrap();
        assert!(role_config(&dir, "sim", &["tcp/127.0.0.1:1".into()]).is_err());
        assert!(role_config(&dir, "sim", &["tls/127.0.0.1:1".into()]).is_err());
        assert!(role_config(&dir, "sim", &[]).is_err());
        assert!(role_config(&dir, "router", &["quic/127.0.0.1:1".into()]).is_err());
        assert!(router_config(&dir, &["tcp/0.0.0.0:7447".into()]).is_err());
        role_config(&dir, "expert", &["quic/127.0.0.1:1".into()]).unwrap();
        router_config(&dir, &["quic/127.0.0.1:1".into()]).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
