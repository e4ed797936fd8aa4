//! `grail sweep` and `grail report` as a user runs them: a sweep interrupted
//! and restarted finishes without redoing finished runs, and the report
//! writes its figures and tables.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

fn grail() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_grail"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn summaries(out: &Path) -> Vec<(PathBuf, SystemTime)> {
    let mut v = Vec::new();
    for sel in ["grail", "c-grail", "m-grail"] {
        for seed in [1, 2] {
            let p = out
                .join(sel)
                .join(format!("seed-{seed}"))
                .join("summary.json");
            if let Ok(m) = std::fs::metadata(&p) {
                v.push((p, m.modified().unwrap()));
            }
        }
    }
    v
}

#[test]
fn an_interrupted_sweep_resumes_and_the_report_draws_it() {
    let out = std::env::temp_dir().join(format!("grail-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let args = [
        "sweep",
        "--scenario",
        "interdependent",
        "--selectors",
        "grail,c-grail,m-grail",
        "--seeds",
        "1..2",
        "--jobs",
        "1",
        "--trials",
        "800",
        "--out",
    ];
    // Start, and stop it as soon as the first run is complete.
    let mut child = grail()
        .args(args)
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while summaries(&out).is_empty() && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().ok();
    child.wait().unwrap();
    let before = summaries(&out);
    assert!(
        !before.is_empty(),
        "no run finished before the interruption"
    );

    let done = grail().args(args).arg(&out).output().unwrap();
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let after = summaries(&out);
    assert_eq!(after.len(), 6, "every run complete after the restart");
    for (p, t) in &before {
        let now = after.iter().find(|(q, _)| q == p).unwrap().1;
        assert_eq!(*t, now, "{} was run again", p.display());
    }
    if before.len() < 6 {
        let said = String::from_utf8_lossy(&done.stdout).to_string()
            + &String::from_utf8_lossy(&done.stderr);
        assert!(said.contains("already complete"), "{said}");
    }

    let report = out.join("report");
    let r = grail()
        .arg("report")
        .arg(&out)
        .arg("--out")
        .arg(&report)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "per_goal.png",
        "per_goal.svg",
        "overall.png",
        "overall.svg",
        "wasted.png",
        "wasted.svg",
        "table.md",
        "table.json",
    ] {
        let len = std::fs::metadata(report.join(f))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 200, "{f} missing or empty");
    }
    let table: serde_json::Value =
        serde_json::from_slice(&std::fs::read(report.join("table.json")).unwrap()).unwrap();
    let rows = table["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    assert!(
        rows.iter()
            .all(|r| r["seeds"].as_array().unwrap().len() == 2)
    );
    let png = std::fs::read(report.join("per_goal.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}
