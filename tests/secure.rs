//! `--secure` as deploy/README.md walks through it, over 127.0.0.1: `grail
//! certs`, `grail router --secure`, and the roles with `--secure`, held to
//! the records of the headless `grail run`; strangers without a certificate
//! of the run's CA cannot connect; a holder of the logger's certificate can
//! neither serve the run's queries nor control it, and the router logs its
//! denials; and (over plain TCP) answers for another seq or goal are dropped
//! and counted, never acted on.

mod common;

use common::{EVERY, Proc, TRIALS, probe_session, runtime, same_records, scratch, succeeds};
use grail::wire::messages::{Answer, Command, Control, Message, SelectorReply};
use grail::wire::{Keys, decode, encode};
use grail::world::robot::ACTIVE_JOINTS;
use std::path::{Path, PathBuf};
use std::process::Command as Process;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

const GRAIL: &str = env!("CARGO_BIN_EXE_grail");
const SIM: &str = env!("CARGO_BIN_EXE_grail-sim");
const EXPERT: &str = env!("CARGO_BIN_EXE_grail-expert");
const SELECTOR: &str = env!("CARGO_BIN_EXE_grail-selector");
const GOALS: [&str; 6] = ["a", "b", "c", "d", "e", "f"];

/// `grail certs --out DIR --hosts localhost,127.0.0.1`, as in deploy/README.md.
fn certs(dir: &Path) -> PathBuf {
    succeeds(Process::new(GRAIL).args(["certs", "--out"]).arg(dir).args([
        "--hosts",
        "localhost,127.0.0.1",
        "--days",
        "2",
    ]));
    dir.to_path_buf()
}

/// Start `bin` with `args`, its stderr into `dir/<name>.log` (see [`Proc`]).
fn start(bin: &str, args: &[String], dir: &Path, name: &str) -> Proc {
    let mut command = Process::new(bin);
    command.args(args);
    Proc::start(command, dir.join(format!("{name}.log")), name)
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

/// `grail router --secure DIR --listen quic/127.0.0.1:<port>`.
fn router(certs: &Path, port: u16, dir: &Path) -> Proc {
    let mut a = s(&["router", "--secure", certs.to_str().unwrap()]);
    a.extend(s(&["--listen", &format!("quic/127.0.0.1:{port}")]));
    let r = start(GRAIL, &a, dir, "router");
    r.wait_for("grail router listening", Duration::from_secs(60));
    r
}

/// A role with `--secure DIR --connect quic/127.0.0.1:<port>` and the run flags.
fn role(bin: &str, run: &str, net: &[String], extra: &[&str], dir: &Path, name: &str) -> Proc {
    let mut a = s(&[
        "--scenario",
        "interdependent",
        "--seed",
        "1",
        "--trials",
        TRIALS,
    ]);
    a.extend(s(&["--set", EVERY, "--run", run, "--wait-timeout", "60"]));
    a.extend(net.iter().cloned());
    a.extend(s(extra));
    start(bin, &a, dir, name)
}

/// Selector (writing `dir/run`), expert and sim of `run` on `net`.
fn roles(run: &str, net: &[String], dir: &Path) -> [Proc; 3] {
    let out = dir.join("run");
    [
        role(
            SELECTOR,
            run,
            net,
            &["--out", out.to_str().unwrap()],
            dir,
            "selector",
        ),
        role(EXPERT, run, net, &[], dir, "expert"),
        role(SIM, run, net, &[], dir, "sim"),
    ]
}

fn secure(certs: &Path, port: u16) -> Vec<String> {
    s(&[
        "--secure",
        certs.to_str().unwrap(),
        "--connect",
        &format!("quic/127.0.0.1:{port}"),
    ])
}

/// A client of the test itself: `cert` (and its key) presented, `ca`
/// trusted, connecting to `endpoint`; gives up after 3 s.
fn client(
    rt: &tokio::runtime::Runtime,
    endpoint: &str,
    ca: &Path,
    cert: Option<(&Path, &Path)>,
) -> zenoh::Result<zenoh::Session> {
    let mut c = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: String| c.insert_json5(k, &v).unwrap();
    set(&mut c, "mode", "\"client\"".into());
    set(&mut c, "scouting/multicast/enabled", "false".into());
    set(&mut c, "connect/endpoints", format!("[\"{endpoint}\"]"));
    set(&mut c, "connect/timeout_ms", "3000".into());
    let tls = "transport/link/tls";
    set(
        &mut c,
        &format!("{tls}/root_ca_certificate"),
        format!("{ca:?}"),
    );
    if let Some((cert, key)) = cert {
        set(&mut c, &format!("{tls}/enable_mtls"), "true".into());
        set(
            &mut c,
            &format!("{tls}/connect_certificate"),
            format!("{cert:?}"),
        );
        set(
            &mut c,
            &format!("{tls}/connect_private_key"),
            format!("{key:?}"),
        );
    }
    rt.block_on(async { zenoh::open(c).await })
}

fn close(rt: &tokio::runtime::Runtime, session: zenoh::Session) {
    rt.block_on(async {
        let _ = tokio::time::timeout(Duration::from_secs(3), session.close()).await;
    });
}

fn pair(dir: &Path, role: &str) -> (PathBuf, PathBuf) {
    (
        dir.join(format!("{role}.pem")),
        dir.join(format!("{role}-key.pem")),
    )
}

#[test]
fn secure_roles_give_the_headless_records_and_strangers_cannot_join() {
    let port = 27471;
    let dir = scratch("run");
    let certs = certs(&dir.join("certs"));
    let other = self::certs(&dir.join("other-ca"));
    let run = format!("secure-{}", std::process::id());
    let router = router(&certs, port, &dir);
    let net = secure(&certs, port);
    let [selector, expert, sim] = roles(&run, &net, &dir);

    let rt = runtime();
    let endpoint = format!("quic/127.0.0.1:{port}");
    let ca = certs.join("ca.pem");
    // The test's client works with a certificate of the run's CA ...
    let (cert, key) = pair(&certs, "logger");
    let ok = client(&rt, &endpoint, &ca, Some((&cert, &key)));
    assert!(
        ok.is_ok(),
        "the logger's certificate should connect: {:?}",
        ok.err()
    );
    close(&rt, ok.unwrap());
    // ... and not without one, nor with one of another CA, nor over TCP.
    let none = client(&rt, &endpoint, &ca, None);
    assert!(none.is_err(), "a client without a certificate connected");
    let (cert, key) = pair(&other, "expert");
    let foreign = client(&rt, &endpoint, &ca, Some((&cert, &key)));
    assert!(foreign.is_err(), "a certificate of another CA connected");
    let (cert, key) = pair(&certs, "expert");
    let tcp = client(
        &rt,
        &format!("tcp/127.0.0.1:{port}"),
        &ca,
        Some((&cert, &key)),
    );
    assert!(tcp.is_err(), "the router accepted plain TCP");

    let sim_err = sim.finish();
    selector.finish();
    expert.finish();
    same_records(&dir.join("run"), 1);
    assert!(sim_err.contains("200 trials"), "{sim_err}");
    drop(router);
}

/// Queries received by a rogue's queryables.
fn rogue_queryables(
    rt: &tokio::runtime::Runtime,
    session: &zenoh::Session,
    keys: &[String],
    answer: fn(&Message) -> Option<Message>,
) -> Arc<AtomicU64> {
    let got = Arc::new(AtomicU64::new(0));
    for k in keys {
        let q = rt
            .block_on(async { session.declare_queryable(k.clone()).await })
            .unwrap();
        let got = got.clone();
        rt.spawn(async move {
            while let Ok(query) = q.recv_async().await {
                got.fetch_add(1, Ordering::Relaxed);
                let Some(m) = query.payload().and_then(|p| decode(&p.to_bytes()).ok()) else {
                    continue;
                };
                if let Some(reply) = answer(&m) {
                    let key = query.key_expr().clone();
                    let _ = query.reply(key, encode(&reply).unwrap()).await;
                }
            }
        });
    }
    got
}

#[test]
fn a_logger_certificate_can_neither_serve_nor_control_the_run() {
    let port = 27472;
    let dir = scratch("rogue");
    let certs = certs(&dir.join("certs"));
    let run = format!("rogue-{}", std::process::id());
    let keys = Keys::new(&run).unwrap();
    let router = router(&certs, port, &dir);
    let rt = runtime();
    let (cert, key) = pair(&certs, "logger");
    let rogue = client(
        &rt,
        &format!("quic/127.0.0.1:{port}"),
        &certs.join("ca.pem"),
        Some((&cert, &key)),
    )
    .expect("the logger's certificate connects");
    // Before the roles come: serve every expert's steps and the selector's
    // calls (answering with a wrong command), and claim goal a's token.
    let mut served: Vec<String> = GOALS.iter().map(|g| keys.expert_step(g)).collect();
    served.push(keys.selector_call());
    let asked = rogue_queryables(&rt, &rogue, &served, |m| match m {
        Message::Step(r) => Some(Message::Command(Command {
            seq: r.seq,
            goal: r.goal,
            action: r.act.map(|_| [0.0; ACTIVE_JOINTS]),
        })),
        _ => None,
    });
    let token = rt
        .block_on(async {
            rogue
                .liveliness()
                .declare_token(keys.alive("expert", "a"))
                .await
        })
        .unwrap();
    // What a logger may do: hear the trial records.
    let heard = rt
        .block_on(async { rogue.declare_subscriber(keys.trials()).await })
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));

    let net = secure(&certs, port);
    let [selector, expert, sim] = roles(&run, &net, &dir);
    // Once the run is going, try to end it.
    let first = rt.block_on(async {
        tokio::time::timeout(Duration::from_secs(120), heard.recv_async()).await
    });
    assert!(
        matches!(first, Ok(Ok(_))),
        "the logger's certificate heard no trial record"
    );
    let end = encode(&Message::Control(Control::End { trials: 1 })).unwrap();
    for _ in 0..3 {
        rt.block_on(async { rogue.put(keys.control(), end.clone()).await })
            .unwrap();
    }
    sim.finish();
    selector.finish();
    expert.finish();
    same_records(&dir.join("run"), 1);
    assert_eq!(
        asked.load(Ordering::Relaxed),
        0,
        "the rogue's queryables were asked"
    );
    let zid = rogue.zid().to_string();
    drop(token);
    close(&rt, rogue);
    std::thread::sleep(Duration::from_millis(300));
    let log = router.stderr();
    let denied = |what: &str, key: &str| {
        log.lines().any(|l| {
            l.starts_with(&format!("grail router: denied: {zid} "))
                && l.contains(what)
                && l.ends_with(key)
        })
    };
    assert!(denied("Put (ingress)", &keys.control()), "{log}");
    assert!(
        denied("Queryable (ingress)", &keys.expert_step("a")),
        "{log}"
    );
    assert!(
        denied("Queryable (ingress)", &keys.selector_call()),
        "{log}"
    );
    assert!(
        denied("Liveliness Token (ingress)", &keys.alive("expert", "a")),
        "{log}"
    );
    // Zenoh names the subject where it knows it: the logger's certificate.
    assert!(
        log.lines()
            .any(|l| l.contains(&zid) && l.contains("CertCommonName(logger)")),
        "{log}"
    );
    // The roles themselves were denied nothing.
    assert!(
        !log.lines()
            .any(|l| l.starts_with("grail router: denied:") && !l.contains(&zid)),
        "{log}"
    );
}

/// Over plain TCP, where anyone may answer: a peer answering every query
/// first, with another seq or another goal, changes no record; the sim
/// drops and counts those answers.
#[test]
fn answers_for_another_seq_or_goal_are_dropped_and_counted() {
    let port = 27473;
    let dir = scratch("replies");
    let run = format!("replies-{}", std::process::id());
    let keys = Keys::new(&run).unwrap();
    let listen = s(&[
        "--no-multicast",
        "--listen",
        &format!("tcp/127.0.0.1:{port}"),
    ]);
    let connect = s(&[
        "--no-multicast",
        "--connect",
        &format!("tcp/127.0.0.1:{port}"),
    ]);
    let selector = role(
        SELECTOR,
        &run,
        &listen,
        &["--out", dir.join("run").to_str().unwrap()],
        &dir,
        "selector",
    );
    let rt = runtime();
    let rogue = probe_session(&rt, port);
    let mut served: Vec<String> = GOALS.iter().map(|g| keys.expert_step(g)).collect();
    served.push(keys.selector_call());
    let asked = rogue_queryables(&rt, &rogue, &served, |m| match m {
        Message::Step(r) if r.seq % 2 == 0 => Some(Message::Command(Command {
            seq: r.seq + 1,
            goal: r.goal,
            action: r.act.map(|_| [0.0; ACTIVE_JOINTS]),
        })),
        Message::Step(r) => Some(Message::Command(Command {
            seq: r.seq,
            goal: (r.goal + 1) % 6,
            action: r.act.map(|_| [0.0; ACTIVE_JOINTS]),
        })),
        Message::Call(c) => Some(Message::Reply(SelectorReply {
            seq: c.seq + 1,
            reply: Answer::Goal(0),
        })),
        _ => None,
    });
    std::thread::sleep(Duration::from_millis(500));
    let expert = role(EXPERT, &run, &connect, &[], &dir, "expert");
    let sim = role(SIM, &run, &connect, &[], &dir, "sim");
    let sim_err = sim.finish();
    selector.finish();
    expert.finish();
    close(&rt, rogue);
    same_records(&dir.join("run"), 1);
    let asked = asked.load(Ordering::Relaxed);
    assert!(asked > 1000, "the rogue was asked only {asked} times");
    let line = sim_err.lines().rev().find(|l| l.contains("wire:")).unwrap();
    let unexpected: u64 = line
        .rsplit(", ")
        .next()
        .and_then(|t| t.strip_suffix(" unexpected"))
        .unwrap_or_else(|| panic!("{line}"))
        .parse()
        .unwrap();
    assert!(
        unexpected > 1000,
        "only {unexpected} answers dropped: {line}"
    );
}
