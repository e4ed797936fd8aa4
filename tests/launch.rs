//! `grail launch`: the roles as separate processes from a launch file give
//! the headless records, and one failing process stops the rest.

use std::path::PathBuf;
use std::process::Command;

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

    let headless = dir.join("headless");
    let mut args = vec![
        "run",
        "--quiet",
        "--rerun",
        "off",
        "--out",
        headless.to_str().unwrap(),
    ];
    args.extend(FLAGS);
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
    // The expert is given a goal the scenario does not have: it fails at once.
    std::fs::write(
        &file,
        format!(
            "no_multicast = true\n\
             [[process]]\nrole = \"selector\"\nlisten = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--wait-timeout\", \"300\"]\n\
             [[process]]\nrole = \"expert\"\ngoals = \"zz\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\n\
             [[process]]\nrole = \"sim\"\nconnect = [\"tcp/127.0.0.1:{port}\"]\nargs = [\"--wait-timeout\", \"300\"]\n"
        ),
    )
    .unwrap();
    let out = dir.join("run");
    let mut args = vec![
        "launch",
        "--file",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(FLAGS);
    let start = std::time::Instant::now();
    let l = grail(&args);
    assert!(!l.status.success());
    let err = String::from_utf8_lossy(&l.stderr);
    assert!(err.contains("expert zz exited"), "{err}");
    // The others were stopped, not left waiting out their 300 s timeout.
    assert!(start.elapsed() < std::time::Duration::from_secs(120));
}
