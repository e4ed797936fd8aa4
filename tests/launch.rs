//! `grail launch`: the roles as separate processes from a launch file give
//! the headless records; a role that dies is started again and the records
//! hold; one that keeps failing stops the rest; a signal stops them all.

mod common;

use common::{Proc, under_way};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grail-launch-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn grail(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_grail"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

const FLAGS: [&str; 6] = [
    "--scenario",
    "interdependent",
    "--trials",
    "120",
    "--set",
    "evaluation.every=60",
];

#[test]
fn a_launch_file_runs_the_roles_as_processes_with_the_headless_records() {
    let dir = scratch("ok");
    let port = 27611;
    let file = dir.join("launch.toml");
    std::fs::write(
        &file,
        format!(
            "no_multicast = true\n\
             [[process]]\nrole = \"selector\"\nlisten = [\"tcp/127.0.0.1:{port}\"]\n\
             [[process]]\nrole = \"expert\"\ngoals = \"a,b,c\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\n\
             [[process]]\nrole = \"expert\"\ngoals = \"d,e,f\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\n\
             [[process]]\nrole = \"sim\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\n"
        ),
    )
    .unwrap();
    let out = dir.join("launched");
    let mut args = vec![
        "launch",
        "--file",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(FLAGS);
    let l = grail(&args);
    let said = String::from_utf8_lossy(&l.stderr).to_string() + &String::from_utf8_lossy(&l.stdout);
    assert!(l.status.success(), "{said}");
    assert!(
        said.contains(" sim] ") && said.contains("[expert a,b,c] "),
        "no role prefixes in:\n{said}"
    );

    same_as_headless(&out, &dir.join("headless"), &FLAGS);
}

/// `out`'s records are those of `grail run` with `flags` (run into `headless`).
fn same_as_headless(out: &Path, headless: &Path, flags: &[&str]) {
    let mut args = vec!["run", "--quiet", "--rerun", "off", "--out"];
    args.push(headless.to_str().unwrap());
    args.extend(flags);
    assert!(grail(&args).status.success());
    for f in ["trials.csv", "eval.csv"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(headless.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

#[test]
fn one_failing_process_stops_the_others() {
    let dir = scratch("fail");
    let port = 27612;
    let file = dir.join("launch.toml");
    // The expert is given a flag it does not know: it fails at once, every
    // time it is started (a goal the scenario does not have is refused
    // before anything starts, below).
    let launch_file = |goals: &str| {
        format!(
            "no_multicast = true\n\
             [[process]]\nrole = \"selector\"\nlisten = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--wait-timeout\", \"300\"]\n\
             [[process]]\nrole = \"expert\"\ngoals = \"{goals}\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--no-such-flag\"]\n\
             [[process]]\nrole = \"sim\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--wait-timeout\", \"300\"]\n"
        )
    };
    std::fs::write(&file, launch_file("a,b,c,d,e,f")).unwrap();
    let out = dir.join("run");
    let mut args = vec![
        "launch",
        "--file",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(FLAGS);
    let start = Instant::now();
    let l = grail(&args);
    assert!(!l.status.success());
    let err = String::from_utf8_lossy(&l.stderr);
    assert!(err.contains("expert a,b,c,d,e,f exited"), "{err}");
    // The others were stopped, not left waiting out their 300 s timeout.
    assert!(start.elapsed() < Duration::from_secs(120));
    assert!(!out.exists(), "the failed launch left its run folder");
    // Goals nobody hosts would leave the sim waiting: refused at once.
    std::fs::write(&file, launch_file("zz")).unwrap();
    let l = grail(&args);
    let err = String::from_utf8_lossy(&l.stderr);
    assert_eq!(l.status.code(), Some(1), "{err}");
    assert!(
        err.contains("expert process 1: --goals: no goal `zz`"),
        "{err}"
    );
    assert!(!out.exists(), "the refused launch made its run folder");
}

/// A launch file for run `id` on `port`: selector (listening), two expert
/// processes, sim; every role keeps its state in `state`, the sim
/// checkpointing every 0.2 s.
fn supervised(dir: &Path, id: &str, port: u16) -> PathBuf {
    let state = dir.join("state");
    let s = state.display();
    let file = dir.join("launch.toml");
    std::fs::write(
        &file,
        format!(
            "run = \"{id}\"\nno_multicast = true\n\
             [[process]]\nrole = \"selector\"\nlisten = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--state\", \"{s}\"]\n\
             [[process]]\nrole = \"expert\"\ngoals = \"a,b,c\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--state\", \"{s}\"]\n\
             [[process]]\nrole = \"expert\"\ngoals = \"d,e,f\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--state\", \"{s}\"]\n\
             [[process]]\nrole = \"sim\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--state\", \"{s}\", \"--checkpoint-every\", \"0.2\"]\n"
        ),
    )
    .unwrap();
    file
}

fn launched(file: &Path, out: &Path, trials: &str, log: PathBuf) -> Proc {
    let mut c = Command::new(env!("CARGO_BIN_EXE_grail"));
    c.args(["launch", "--file"])
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--scenario", "interdependent", "--trials", trials])
        .args(["--set", "evaluation.every=100"]);
    Proc::start(c, log, "grail launch")
}

/// Processes of run `id` still alive.
fn alive(id: &str) -> String {
    let o = Command::new("pgrep")
        .args(["-a", "-f", &format!("--run {id}")])
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_killed_role_is_started_again_and_the_records_are_the_headless_ones() {
    let dir = scratch("restart");
    let id = format!("restart-{}", std::process::id());
    let file = supervised(&dir, &id, 27613);
    let out = dir.join("launched");
    let p = launched(&file, &out, "400", dir.join("launch.log"));
    under_way(&dir.join("state"), &p);
    let killed = Command::new("pkill")
        .args([
            "-KILL",
            "-f",
            &format!("grail-expert .*--run {id} .*--goals d,e,f"),
        ])
        .status()
        .unwrap();
    assert!(killed.success(), "no expert process to kill");
    let err = p.finish();
    assert!(err.contains("starting it again"), "{err}");
    assert!(err.contains("every role goes back"), "{err}");

    let flags = ["--scenario", "interdependent", "--trials", "400"];
    let flags = [&flags[..], &["--set", "evaluation.every=100"]].concat();
    same_as_headless(&out, &dir.join("headless"), &flags);
}

#[test]
fn sigterm_to_launch_is_forwarded_and_every_process_stops() {
    let dir = scratch("term");
    let id = format!("term-{}", std::process::id());
    let file = supervised(&dir, &id, 27614);
    let p = launched(&file, &dir.join("run"), "6000", dir.join("launch.log"));
    under_way(&dir.join("state"), &p);
    let t = Instant::now();
    p.signal("TERM");
    let (code, err) = p.exit();
    eprintln!("grail launch stopped {:?} after SIGTERM", t.elapsed());
    assert_eq!(code, Some(143), "{err}");
    assert!(err.contains("stopped by SIGTERM"), "{err}");
    // The roles that answer the sim kept serving long enough for its last
    // save at a trial boundary, so that a launch started again goes on
    // from there.
    assert!(err.contains("every role saved the run at trial"), "{err}");
    // The roles got SIGTERM too and stopped by it, not by SIGKILL.
    for role in ["sim]", "selector]", "expert a,b,c]", "expert d,e,f]"] {
        assert!(
            err.contains(&format!("{role} error: stopped by SIGTERM")),
            "{err}"
        );
    }
    assert_eq!(alive(&id), "", "processes left running");
}
