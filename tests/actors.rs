//! The actors as a user starts them: `grail-sim`, `grail-expert` and
//! `grail-selector` as separate OS processes over tcp/127.0.0.1 with
//! multicast scouting off, held to the per-trial records of the headless
//! `grail run` of the same scenario, selector and seed; and `grail-logger`
//! attached to a run already going, or killed mid-run, without disturbing it.

mod common;

use common::{
    EVERY, Proc, TRIALS, probe_session, read, runtime, same_records, scratch, succeeds, under_way,
};
use grail::wire::codec::{VERSION, encode, encode_as};
use grail::wire::messages::{Call, Control, Message, SelectorCall};
use grail::wire::{Keys, decode};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// One role process of run `run` (see [`Proc`]).
fn role(bin: &str, run: &str, seed: u64, net: &[String], extra: &[&str], dir: &Path) -> Proc {
    let name = format!(
        "{}{}",
        Path::new(bin).file_name().unwrap().to_string_lossy(),
        extra.join("").replace(['/', '-', ','], "")
    );
    let log = dir.join(format!(
        "{name}-{}.log",
        Instant::now().elapsed().as_nanos()
    ));
    let mut command = Command::new(bin);
    command
        .args(["--scenario", "interdependent", "--seed", &seed.to_string()])
        .args(["--trials", TRIALS, "--set", EVERY, "--run", run])
        .args(["--no-multicast", "--wait-timeout", "60"])
        .args(net)
        .args(extra);
    Proc::start(command, log, &name)
}

/// The selector of `run` (seed 1), listening on `port`, writing `dir/run`.
fn selector_on(run: &str, port: u16, dir: &Path) -> Proc {
    role(SELECTOR, run, 1, &listen(port), &out(&dir.join("run")), dir)
}

const SIM: &str = env!("CARGO_BIN_EXE_grail-sim");
const EXPERT: &str = env!("CARGO_BIN_EXE_grail-expert");
const SELECTOR: &str = env!("CARGO_BIN_EXE_grail-selector");
const LOGGER: &str = env!("CARGO_BIN_EXE_grail-logger");

fn listen(port: u16) -> Vec<String> {
    vec!["--listen".into(), format!("tcp/127.0.0.1:{port}")]
}

fn connect(port: u16) -> Vec<String> {
    vec!["--connect".into(), format!("tcp/127.0.0.1:{port}")]
}

fn out(dir: &Path) -> Vec<&str> {
    vec!["--out", dir.to_str().unwrap()]
}

#[test]
fn three_processes_give_the_headless_records() {
    let port = 27431;
    let dir = scratch("three");
    let run = format!("three-{}", std::process::id());
    let selector = selector_on(&run, port, &dir);
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);
    let sim = role(SIM, &run, 1, &connect(port), &[], &dir);
    let sim_err = sim.finish();
    selector.finish();
    expert.finish();
    same_records(&dir.join("run"), 1);
    assert!(sim_err.contains("200 trials"), "{sim_err}");
}

#[test]
fn experts_split_over_two_processes() {
    let port = 27432;
    let dir = scratch("split");
    let run = format!("split-{}", std::process::id());
    let sim = role(SIM, &run, 1, &listen(port), &[], &dir);
    let abc = role(EXPERT, &run, 1, &connect(port), &["--goals", "a,b,c"], &dir);
    let def = role(EXPERT, &run, 1, &connect(port), &["--goals", "d,e,f"], &dir);
    let selector = role(
        SELECTOR,
        &run,
        1,
        &connect(port),
        &out(&dir.join("run")),
        &dir,
    );
    sim.finish();
    selector.finish();
    assert!(abc.finish().contains("hosting goals a, b, c"));
    assert!(def.finish().contains("hosting goals d, e, f"));
    same_records(&dir.join("run"), 1);
}

#[test]
fn start_order_does_not_matter() {
    let port = 27433;
    let dir = scratch("order");
    let run = format!("order-{}", std::process::id());
    let selector = selector_on(&run, port, &dir);
    // The selector, then an expert, each up and waiting before the next starts.
    selector.wait_for("waiting for the sim", Duration::from_secs(60));
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);
    expert.wait_for("waiting for the sim", Duration::from_secs(60));
    let sim = role(SIM, &run, 1, &connect(port), &[], &dir);
    sim.finish();
    selector.finish();
    expert.finish();
    same_records(&dir.join("run"), 1);
}

#[test]
fn two_runs_on_one_network_do_not_interfere() {
    let port = 27434;
    let dir = scratch("two");
    let pid = std::process::id();
    let (r1, r2) = (format!("first-{pid}"), format!("second-{pid}"));
    let mut roles = vec![role(
        SELECTOR,
        &r1,
        1,
        &listen(port),
        &out(&dir.join("one")),
        &dir,
    )];
    roles.push(role(
        SELECTOR,
        &r2,
        2,
        &connect(port),
        &out(&dir.join("two")),
        &dir,
    ));
    for (run, seed) in [(&r1, 1), (&r2, 2)] {
        roles.push(role(EXPERT, run, seed, &connect(port), &[], &dir));
        roles.push(role(SIM, run, seed, &connect(port), &[], &dir));
    }
    for r in roles {
        r.finish();
    }
    same_records(&dir.join("one"), 1);
    same_records(&dir.join("two"), 2);
}

/// The counts of a role's wire report ("wire: received A, dropped B
/// undecodable, C of another version, D unexpected"), in that order.
fn counts(report: &str) -> Vec<u64> {
    let line = report
        .lines()
        .rev()
        .find(|l| l.contains("wire:"))
        .unwrap_or_else(|| panic!("no wire report in:\n{report}"));
    let tail = &line[line.find("wire:").unwrap()..];
    tail.split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect()
}

#[test]
fn bad_input_on_every_key_is_dropped_and_counted() {
    let port = 27435;
    let dir = scratch("bad");
    let run = format!("bad-{}", std::process::id());
    let selector = selector_on(&run, port, &dir);
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);
    let sim = role(SIM, &run, 1, &connect(port), &[], &dir);

    let rt = runtime();
    let session = probe_session(&rt, port);
    let keys = Keys::new(&run).unwrap();
    let goals: Vec<String> = ["a", "b", "c", "d", "e", "f"].map(String::from).to_vec();
    let mut every = keys.listened(&goals);
    every.extend([
        keys.world_state(),
        keys.trials(),
        keys.evaluations(),
        keys.values(),
        keys.alive("sim", "0"),
    ]);
    let valid = encode(&Message::Call(SelectorCall {
        seq: 1,
        call: Call::Finish {
            train_steps: 1,
            eval_steps: 1,
        },
    }))
    .unwrap();
    let end = Message::Control(Control::End { trials: 0 });
    let bad: Vec<Vec<u8>> = vec![
        b"certainly not bincode".to_vec(),
        vec![0xff; 64],
        valid[..valid.len() / 2].to_vec(),
        [valid.clone(), vec![0]].concat(),
        encode_as(VERSION + 8, &end).unwrap(),
    ];
    assert!(bad.iter().all(|b| decode(b).is_err()));
    rt.block_on(async {
        // Once every role is seen (and so reachable), two rounds over every key, puts and queries, while the run goes on.
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let replies = session.liveliness().get(keys.alive_all()).await.unwrap();
            let mut n = 0;
            while let Ok(r) = replies.recv_async().await {
                n += usize::from(r.result().is_ok());
            }
            if n >= 8 {
                break;
            }
            assert!(Instant::now() < deadline, "the roles never came up");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        tokio::time::sleep(Duration::from_millis(300)).await;
        for _ in 0..2 {
            for key in &every {
                for b in &bad {
                    session.put(key, b.clone()).await.unwrap();
                    let replies = session
                        .get(key)
                        .payload(b.clone())
                        .timeout(Duration::from_millis(50))
                        .await
                        .unwrap();
                    while let Ok(r) = replies.recv_async().await {
                        assert!(r.result().is_err(), "a role answered bad input on {key}");
                    }
                }
            }
        }
    });
    let sim_err = sim.finish();
    let sel_err = selector.finish();
    let exp_err = expert.finish();
    rt.block_on(async {
        let _ = tokio::time::timeout(Duration::from_secs(3), session.close()).await;
    });
    same_records(&dir.join("run"), 1);
    for (role, err) in [("selector", &sel_err), ("expert", &exp_err)] {
        let c = counts(err);
        assert!(c[1] > 0, "{role} dropped nothing: {err}");
        assert!(c[2] > 0, "{role} saw no other version: {err}");
        let reported = err
            .matches(&format!("speaks grail protocol version {}", VERSION + 8))
            .count();
        assert_eq!(reported, 1, "{role} should report the version once:\n{err}");
        assert!(!err.contains("panicked"), "{role}: {err}");
    }
    assert!(!sim_err.contains("panicked"));
}

#[test]
fn killing_the_expert_pauses_the_run_and_it_resumes() {
    let port = 27436;
    let dir = scratch("kill");
    let run = format!("kill-{}", std::process::id());
    let selector = selector_on(&run, port, &dir);
    let sim = role(SIM, &run, 1, &connect(port), &[], &dir);
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);

    // Kill the expert mid-run.
    let rt = runtime();
    let session = probe_session(&rt, port);
    let trials = Trials::watch(&session, &rt, &run, &dir);
    trials.wait(&rt, 30);
    drop(expert);
    // Restart it once the sim has seen it gone (the "away" path; the test
    // below restarts roles at once, and they answer that they are new).
    sim.wait_for("waiting for expert(s) for goals", Duration::from_secs(30));
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);
    let sim_err = sim.finish();
    selector.finish();
    expert.finish();
    rt.block_on(async {
        let _ = tokio::time::timeout(Duration::from_secs(3), session.close()).await;
    });
    assert!(sim_err.contains("found expert(s) for goals"), "{sim_err}");
    // The expert came back as a new process: every role went back to the
    // last checkpoint (here the start) and the run gave the headless records.
    assert!(sim_err.contains("every role goes back"), "{sim_err}");
    same_records(&dir.join("run"), 1);
}

/// Every role as a task of one process gives the headless records and,
/// told to be quiet, says nothing of the tasks meeting.
#[test]
fn every_actor_in_one_process_gives_the_headless_records() {
    let dir = scratch("local");
    let ran = succeeds(
        Command::new(env!("CARGO_BIN_EXE_grail"))
            .args(["run", "--transport", "zenoh", "--seed", "1"])
            .args(["--trials", TRIALS, "--set", EVERY])
            .args(["--scenario", "interdependent", "--quiet"])
            .args(["--run", &format!("local-{}", std::process::id()), "--out"])
            .arg(dir.join("run")),
    );
    same_records(&dir.join("run"), 1);
    let err = String::from_utf8_lossy(&ran.stderr);
    for meeting in ["waiting for", "going on", "hosting goals"] {
        assert!(
            !err.contains(meeting),
            "a quiet run said {meeting:?}:\n{err}"
        );
    }
    assert!(ran.stdout.is_empty(), "a quiet run printed a summary");
}

/// Two `grail run --transport zenoh` under one run id and state folder
/// would overwrite each other's checkpoints: the second is refused at once,
/// naming what to change, and the first goes on. SIGTERM then has every
/// role save, and the same command goes on to the headless records.
#[test]
fn a_second_run_under_a_run_id_in_use_is_refused_and_a_stopped_one_goes_on() {
    let dir = scratch("twice");
    let id = format!("twice-{}", std::process::id());
    let trials = "2000";
    let run = |out: &str| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_grail"));
        c.args(["run", "--transport", "zenoh", "--quiet", "--seed", "1"])
            .args(["--trials", trials, "--set", EVERY])
            .args(["--scenario", "interdependent", "--run", &id])
            .args(["--checkpoint-every", "0.2", "--state"])
            .arg(dir.join("state"))
            .arg("--out")
            .arg(dir.join(out));
        c
    };
    let first = Proc::start(run("first"), dir.join("first.log"), "first");
    under_way(&dir.join("state"), &first);
    let second = run("second").output().unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(err.contains("another process is playing"), "{err}");
    assert!(err.contains("needs its own `--run` id"), "{err}");
    assert!(
        !dir.join("second").exists(),
        "the refused run made its folder"
    );
    first.signal("TERM");
    let (code, err) = first.exit();
    assert_eq!(code, Some(143), "the first run was not stopped: {err}");
    assert!(err.contains("every role saved the run at trial"), "{err}");
    let again = Proc::start(run("first"), dir.join("again.log"), "again").finish();
    assert!(
        again.contains("going on from the checkpoint of trial"),
        "{again}"
    );
    succeeds(
        Command::new(env!("CARGO_BIN_EXE_grail"))
            .args(["run", "--quiet", "--seed", "1", "--trials", trials])
            .args(["--set", EVERY, "--scenario", "interdependent", "--out"])
            .arg(dir.join("headless")),
    );
    for file in ["trials.csv", "eval.csv"] {
        assert!(
            read(&dir.join("first"), file) == read(&dir.join("headless"), file),
            "{file} differs from the headless run's"
        );
    }
}

#[test]
fn roles_meet_as_clients_of_grail_router() {
    let port = 27437;
    let dir = scratch("router");
    let run = format!("router-{}", std::process::id());
    let mut command = Command::new(env!("CARGO_BIN_EXE_grail"));
    command.args(["router", "--listen", &format!("tcp/127.0.0.1:{port}")]);
    let router = Proc::start(command, dir.join("router.log"), "router");
    router.wait_for("grail router listening", Duration::from_secs(60));
    let mut client = connect(port);
    client.extend(["--mode".to_string(), "client".to_string()]);
    let selector = role(SELECTOR, &run, 1, &client, &out(&dir.join("run")), &dir);
    let expert = role(EXPERT, &run, 1, &client, &[], &dir);
    let sim = role(SIM, &run, 1, &client, &[], &dir);
    sim.finish();
    selector.finish();
    expert.finish();
    same_records(&dir.join("run"), 1);
}

/// A `grail router` on `port`, and the network flags of roles that are its
/// clients, keep their state in `dir/state` and checkpoint every `every` s.
fn router_and_clients(port: u16, dir: &Path, every: &str) -> (Proc, Vec<String>) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_grail"));
    command.args(["router", "--listen", &format!("tcp/127.0.0.1:{port}")]);
    let router = Proc::start(command, dir.join("router.log"), "router");
    router.wait_for("grail router listening", Duration::from_secs(60));
    let mut net = connect(port);
    net.extend(["--mode".into(), "client".into()]);
    net.extend(["--checkpoint-every".into(), every.into()]);
    let state = dir.join("state");
    net.extend(["--state".into(), state.to_str().unwrap().into()]);
    (router, net)
}

#[test]
fn each_role_killed_in_turn_and_started_again_gives_the_headless_records() {
    let port = 27441;
    let dir = scratch("recover");
    let run = format!("recover-{}", std::process::id());
    let (_router, net) = router_and_clients(port, &dir, "0.3");
    let state = dir.join("state");
    let rundir = dir.join("run");
    let start = |bin: &str| {
        let extra = if bin == SELECTOR {
            out(&rundir)
        } else {
            vec![]
        };
        role(bin, &run, 1, &net, &extra, &dir)
    };
    let mut roles = vec![start(SELECTOR), start(EXPERT), start(SIM)];
    let rt = runtime();
    let session = probe_session(&rt, port);
    let trials = Trials::watch(&session, &rt, &run, &dir);
    // SIGKILL the expert, then the selector, then the sim, each mid-run, and
    // start each again with the same command line at once.
    for (i, at) in [(1, 40), (0, 90), (2, 140)] {
        trials.wait(&rt, at);
        roles[i].signal("KILL");
        let bin = [SELECTOR, EXPERT, SIM][i];
        roles[i] = start(bin);
    }
    let [selector, expert, sim] = <[Proc; 3]>::try_from(roles).ok().unwrap();
    let sim_err = sim.finish();
    selector.finish();
    expert.finish();
    rt.block_on(async {
        let _ = tokio::time::timeout(Duration::from_secs(3), session.close()).await;
    });
    assert!(
        sim_err.contains("going on from the checkpoint of trial"),
        "{sim_err}"
    );
    same_records(&rundir, 1);
    let left: Vec<_> = std::fs::read_dir(&state).unwrap().flatten().collect();
    assert!(
        left.is_empty(),
        "a finished run leaves no checkpoints: {left:?}"
    );
}

#[test]
fn a_sim_stopped_by_sigterm_has_every_role_save_and_goes_on_from_there() {
    let port = 27442;
    let dir = scratch("simterm");
    let run = format!("simterm-{}", std::process::id());
    // No checkpoint but the one the stop makes.
    let (_router, net) = router_and_clients(port, &dir, "600");
    let rundir = dir.join("run");
    let selector = role(SELECTOR, &run, 1, &net, &out(&rundir), &dir);
    let expert = role(EXPERT, &run, 1, &net, &[], &dir);
    let sim = role(SIM, &run, 1, &net, &[], &dir);
    let rt = runtime();
    let session = probe_session(&rt, port);
    let trials = Trials::watch(&session, &rt, &run, &dir);
    trials.wait(&rt, 50);
    let t = Instant::now();
    sim.signal("TERM");
    let (code, err) = sim.exit();
    eprintln!("sim stopped {:?} after SIGTERM", t.elapsed());
    assert_eq!(code, Some(143), "{err}");
    let saved = err
        .lines()
        .find_map(|l| l.strip_prefix("sim: every role saved the run at trial "))
        .and_then(|l| l.split(';').next())
        .unwrap_or_else(|| panic!("no save at the stop:\n{err}"))
        .to_string();
    let sim = role(SIM, &run, 1, &net, &[], &dir);
    let sim_err = sim.finish();
    selector.finish();
    expert.finish();
    rt.block_on(async {
        let _ = tokio::time::timeout(Duration::from_secs(3), session.close()).await;
    });
    let from = format!("going on from the checkpoint of trial {saved}\n");
    assert!(sim_err.contains(&from), "{sim_err}");
    same_records(&rundir, 1);
}

#[test]
fn shipped_zenoh_configs_parse() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy/zenoh");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json5") {
            zenoh::Config::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            n += 1;
        }
    }
    assert!(n >= 5, "expected the five shipped configs, found {n}");
}

/// Wait until the selector of `run` has published the record of trial `n`.
/// The run's trial records as a probe sees them, through one subscriber
/// declared before the waits: a subscriber declared afresh for each wait
/// could start after the record it waits for, or miss records while it is
/// being declared.
struct Trials {
    sub: zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    run: String,
    logs: PathBuf,
}

impl Trials {
    /// Watch `run`'s trial records; the roles' logs are in `logs`.
    fn watch(
        session: &zenoh::Session,
        rt: &tokio::runtime::Runtime,
        run: &str,
        logs: &Path,
    ) -> Self {
        let keys = Keys::new(run).unwrap();
        // Room for every record of a run and its replays after a restart.
        let sub = rt.block_on(async {
            session
                .declare_subscriber(keys.trials())
                .with(zenoh::handlers::FifoChannel::new(1 << 16))
                .await
                .unwrap()
        });
        Trials {
            sub,
            run: run.into(),
            logs: logs.into(),
        }
    }

    /// Until a record of trial `n` or later arrives; after two minutes the
    /// test fails with the end of every role's log.
    fn wait(&self, rt: &tokio::runtime::Runtime, n: usize) {
        let wait = async {
            while let Ok(s) = self.sub.recv_async().await {
                if let Ok(Message::Trial(r)) = decode(&s.payload().to_bytes())
                    && r.trial >= n
                {
                    return;
                }
            }
        };
        let waited =
            rt.block_on(async { tokio::time::timeout(Duration::from_secs(120), wait).await });
        if waited.is_err() {
            panic!(
                "trial {n} of {} never published\n{}",
                self.run,
                log_tails(&self.logs)
            );
        }
    }
}

/// The last lines of every `.log` in `dir`, for a failure's message.
fn log_tails(dir: &Path) -> String {
    let mut out = String::new();
    let mut logs: Vec<_> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    logs.retain(|p| p.extension().is_some_and(|e| e == "log"));
    logs.sort();
    for log in logs {
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        out += &format!("== {}\n", log.display());
        for l in &lines[lines.len().saturating_sub(8)..] {
            out += &format!("{l}\n");
        }
    }
    out
}

/// Points of each `competence/<goal>` series and rows of each sphere in an `.rrd`.
fn rrd_points(rrd: &Path) -> (Vec<i64>, usize, usize) {
    use rerun::{ChunkStore, ChunkStoreConfig, StoreKind};
    let file = std::fs::File::open(rrd).expect("the .rrd exists");
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::ALL_DISABLED, &mut &file)
        .expect("Rerun decodes the .rrd");
    let (mut trials, mut spheres, mut arm) = (Vec::new(), 0, 0);
    for (_, store) in stores
        .iter()
        .filter(|(id, _)| id.kind() == StoreKind::Recording)
    {
        for chunk in store.iter_physical_chunks() {
            let path = chunk.entity_path().to_string();
            let path = path.trim_start_matches('/');
            if path.starts_with("world/spheres") || path.contains("sphere") {
                spheres += 1;
            }
            if chunk.is_static() {
                continue;
            }
            if path == grail::viz::paths::LINKS {
                arm += chunk.num_rows();
            }
            // One raw point per trial (the goal practised); its running
            // mean beside it (`competence/<goal>/mean`) is not counted.
            if path.starts_with("competence/") && !path.ends_with("/mean") {
                let t = chunk
                    .timelines()
                    .get(&grail::viz::paths::TRIAL.into())
                    .map(|t| t.times_raw().to_vec())
                    .unwrap_or_default();
                trials.extend(t);
            }
        }
    }
    trials.sort();
    (trials, spheres, arm)
}

#[test]
fn a_logger_joining_late_shows_from_there_and_disturbs_nothing() {
    let port = 27438;
    let dir = scratch("logger-late");
    let run = format!("logger-late-{}", std::process::id());
    let selector = selector_on(&run, port, &dir);
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);
    let sim = role(SIM, &run, 1, &connect(port), &[], &dir);
    let rt = runtime();
    let probe = probe_session(&rt, port);
    let trials = Trials::watch(&probe, &rt, &run, &dir);
    trials.wait(&rt, 20);
    let rrd = dir.join("late.rrd");
    let save = format!("save={}", rrd.display());
    let logger = role(LOGGER, &run, 1, &connect(port), &["--rerun", &save], &dir);
    // Garbage on the logger's keys once it is up (its liveliness token is
    // declared after its subscriber): dropped and counted, no panic.
    trials.wait(&rt, 60);
    let keys = Keys::new(&run).unwrap();
    rt.block_on(async {
        let deadline = Instant::now() + Duration::from_secs(60);
        'up: while Instant::now() < deadline {
            let replies = probe.liveliness().get(keys.alive_all()).await.unwrap();
            while let Ok(r) = replies.recv_async().await {
                if let Ok(sample) = r.result()
                    && sample.key_expr().as_str().contains("/alive/logger/")
                {
                    break 'up;
                }
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        for k in [
            keys.motion(),
            keys.trials(),
            keys.values(),
            keys.evaluations(),
        ] {
            probe.put(k, b"not grail".to_vec()).await.unwrap();
        }
    });
    sim.finish();
    selector.finish();
    expert.finish();
    let report = logger.finish();
    rt.block_on(async { probe.close().await }).unwrap();
    same_records(&dir.join("run"), 1);
    let line = report
        .lines()
        .find(|l| l.starts_with("logger:"))
        .unwrap_or_else(|| panic!("{report}"));
    let first: u64 = line
        .split("from trial ")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(first > 20 && first < 200, "joined at trial {first}: {line}");
    assert!(counts(&report)[1] >= 4, "garbage not counted: {line}");
    let (trials, spheres, arm) = rrd_points(&rrd);
    assert!(
        !trials.is_empty(),
        "no competence points in {}",
        rrd.display()
    );
    assert!(
        trials.len() < 200,
        "{} competence points: more than the trials after joining",
        trials.len()
    );
    assert_eq!(
        trials[0], first as i64,
        "competence starts where the logger joined"
    );
    assert_eq!(*trials.last().unwrap(), 200, "competence to the last trial");
    assert_eq!(
        trials.len() as u64,
        201 - first,
        "one competence point per trial since joining"
    );
    assert!(spheres > 0, "no sphere entities");
    assert!(arm > 0, "no arm motion");
}

#[test]
fn killing_the_logger_mid_run_disturbs_nothing() {
    let port = 27439;
    let dir = scratch("logger-kill");
    let run = format!("logger-kill-{}", std::process::id());
    let selector = selector_on(&run, port, &dir);
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);
    let sim = role(SIM, &run, 1, &connect(port), &[], &dir);
    let rt = runtime();
    let probe = probe_session(&rt, port);
    let trials = Trials::watch(&probe, &rt, &run, &dir);
    trials.wait(&rt, 10);
    let save = format!("save={}", dir.join("killed.rrd").display());
    let logger = role(LOGGER, &run, 1, &connect(port), &["--rerun", &save], &dir);
    trials.wait(&rt, 60);
    drop(logger); // SIGKILL, mid-run
    rt.block_on(async { probe.close().await }).unwrap();
    let sim_err = sim.finish();
    selector.finish();
    expert.finish();
    same_records(&dir.join("run"), 1);
    assert!(sim_err.contains("200 trials"), "{sim_err}");
}

#[test]
fn sigterm_and_sigint_stop_a_role_with_143_and_130() {
    let port = 27440;
    let dir = scratch("signals");
    let run = format!("signals-{}", std::process::id());
    let selector = selector_on(&run, port, &dir);
    let expert = role(EXPERT, &run, 1, &connect(port), &[], &dir);
    // Both are up and waiting for the sim.
    expert.wait_for("hosting goals", Duration::from_secs(60));
    std::thread::sleep(Duration::from_millis(300));
    let t = Instant::now();
    expert.signal("TERM");
    let (code, err) = expert.exit();
    eprintln!("expert stopped {:?} after SIGTERM", t.elapsed());
    assert_eq!(code, Some(143), "{err}");
    assert!(err.contains("stopped by SIGTERM"), "{err}");
    let t = Instant::now();
    selector.signal("INT");
    let (code, err) = selector.exit();
    eprintln!("selector stopped {:?} after SIGINT", t.elapsed());
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("stopped by SIGINT"), "{err}");
}
