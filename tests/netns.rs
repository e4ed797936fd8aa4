//! Several machines for real: the roles in three Linux network namespaces
//! joined by veth links, each with its own addresses and nothing outside
//! this machine; the experts' link is cut for a few seconds mid-run and the
//! run still gives the headless records.
//!
//! ```text
//!   ns sim  10.77.1.2 ──veth── 10.77.1.1  ns hub  10.77.2.1 ──veth── 10.77.2.2  ns experts
//!                                  grail router + selector
//! ```
//!
//! Needs root and `ip netns`; where namespaces cannot be made the test says
//! so and passes without running.

mod common;

use common::{EVERY, Proc, TRIALS, same_records, scratch, under_way};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

const PORT: u16 = 27621;

fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("ip: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Three namespaces and two links, removed when dropped.
struct Network {
    names: [String; 3],
}

impl Network {
    fn new() -> Result<Network, String> {
        let id = std::process::id() % 100_000;
        let names = [
            format!("grail-hub-{id}"),
            format!("grail-sim-{id}"),
            format!("grail-exp-{id}"),
        ];
        let net = Network { names };
        let [hub, sim, exp] = &net.names;
        for n in &net.names {
            ip(&["netns", "add", n])?;
            ip(&["-n", n, "link", "set", "lo", "up"])?;
        }
        for (other, i, hub_end, other_end) in [
            (sim, 1, format!("gh{id}s"), format!("gs{id}")),
            (exp, 2, format!("gh{id}e"), format!("ge{id}")),
        ] {
            ip(&[
                "link", "add", &hub_end, "netns", hub, "type", "veth", "peer", "name", &other_end,
                "netns", other,
            ])?;
            ip(&[
                "-n",
                hub,
                "addr",
                "add",
                &format!("10.77.{i}.1/24"),
                "dev",
                &hub_end,
            ])?;
            ip(&[
                "-n",
                other,
                "addr",
                "add",
                &format!("10.77.{i}.2/24"),
                "dev",
                &other_end,
            ])?;
            ip(&["-n", hub, "link", "set", &hub_end, "up"])?;
            ip(&["-n", other, "link", "set", &other_end, "up"])?;
        }
        Ok(net)
    }

    /// The experts' link, seen from the hub.
    fn experts_link(&self) -> String {
        format!("gh{}e", std::process::id() % 100_000)
    }

    fn set_experts_link(&self, state: &str) {
        ip(&[
            "-n",
            &self.names[0],
            "link",
            "set",
            &self.experts_link(),
            state,
        ])
        .unwrap();
    }
}

impl Drop for Network {
    fn drop(&mut self) {
        for n in &self.names {
            let _ = ip(&["netns", "del", n]);
        }
    }
}

/// `bin` with the run flags, started inside namespace `ns`.
fn in_ns(ns: &str, bin: &str, args: &[String], dir: &Path, name: &str) -> Proc {
    let mut c = Command::new("ip");
    c.args(["netns", "exec", ns, bin])
        .args(["--scenario", "interdependent", "--seed", "1"])
        .args(["--trials", TRIALS, "--set", EVERY])
        .args(["--wait-timeout", "120"])
        .args(args);
    Proc::start(c, dir.join(format!("{name}.log")), name)
}

#[test]
fn roles_in_three_namespaces_survive_a_cut_link_with_the_headless_records() {
    let net = match Network::new() {
        Ok(n) => n,
        Err(e) => {
            eprintln!("skipped: cannot make network namespaces here ({e})");
            return;
        }
    };
    let [hub, sim_ns, exp_ns] = net.names.clone();
    let dir = scratch("netns");
    let run = format!("netns-{}", std::process::id());
    let state = dir.join("state");
    let st = state.to_str().unwrap();
    let rundir = dir.join("run");
    let grail = env!("CARGO_BIN_EXE_grail");
    let router = {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", &hub, grail, "router", "--listen"])
            .arg(format!("tcp/0.0.0.0:{PORT}"));
        Proc::start(c, dir.join("router.log"), "router")
    };
    router.wait_for("grail router listening", Duration::from_secs(60));
    let client = |at: &str| {
        vec![
            "--run".to_string(),
            run.clone(),
            "--mode".into(),
            "client".into(),
            "--connect".into(),
            format!("tcp/{at}:{PORT}"),
            "--state".into(),
            st.into(),
            "--checkpoint-every".into(),
            "0.2".into(),
            "--no-multicast".into(),
        ]
    };
    let mut sel = client("127.0.0.1");
    sel.extend(["--out".into(), rundir.to_str().unwrap().into()]);
    let selector = in_ns(
        &hub,
        env!("CARGO_BIN_EXE_grail-selector"),
        &sel,
        &dir,
        "selector",
    );
    let experts = in_ns(
        &exp_ns,
        env!("CARGO_BIN_EXE_grail-expert"),
        &client("10.77.2.1"),
        &dir,
        "experts",
    );
    let sim = in_ns(
        &sim_ns,
        env!("CARGO_BIN_EXE_grail-sim"),
        &client("10.77.1.1"),
        &dir,
        "sim",
    );
    // Under way once the sim has saved a checkpoint; then cut the experts off.
    under_way(&state, &sim);
    net.set_experts_link("down");
    std::thread::sleep(Duration::from_secs(4));
    assert!(
        !rundir.join("summary.json").exists(),
        "the run finished with the experts cut off"
    );
    net.set_experts_link("up");
    let sim_err = sim.finish();
    selector.finish();
    experts.finish();
    eprintln!("{sim_err}");
    same_records(&rundir, 1);
    drop(router);
}
