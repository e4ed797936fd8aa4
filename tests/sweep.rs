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

    // The same sweep under another setting is refused, not taken as done:
    // it names a run folder and the key, and leaves every run as it was.
    let other = grail()
        .args(args)
        .arg(&out)
        .args(["--set", "competence.settle_above=0"])
        .output()
        .unwrap();
    assert_eq!(other.status.code(), Some(1));
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(
        err.contains("another configuration") && err.contains("`competence.settle_above` is 0"),
        "{err}"
    );
    assert!(err.contains("seed-"), "{err}");
    for (p, t) in &after {
        let now = summaries(&out).into_iter().find(|(q, _)| q == p).unwrap().1;
        assert_eq!(*t, now, "{} was touched", p.display());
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

    // A sweep compared with itself: every seed the same, no change.
    let c = grail().arg("compare").arg(&out).arg(&out).output().unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let said = String::from_utf8_lossy(&c.stdout);
    for sel in ["grail", "c-grail", "m-grail"] {
        let row = said
            .lines()
            .find(|l| l.starts_with(&format!("| {sel} | overall = 1.0")))
            .unwrap_or_else(|| panic!("no overall row for {sel}: {said}"));
        // Columns: selector, milestone, seeds, reached base / other, …
        let cols: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cols[3], "2", "{row}");
        let (b, o) = cols[4].split_once(" / ").unwrap();
        assert!(b == o && b.ends_with("/2"), "{row}");
        assert!(
            row.contains("| +0.0 (0.0; +0.00) | 0 / 0 / 2 | 1.000 |"),
            "{row}"
        );
    }
    // A folder that is not a sweep is named.
    let missing = out.join("no-such-sweep");
    let c = grail()
        .arg("compare")
        .arg(&out)
        .arg(&missing)
        .output()
        .unwrap();
    assert_eq!(c.status.code(), Some(1));
    let err = String::from_utf8_lossy(&c.stderr);
    assert!(err.contains("no-such-sweep"), "{err}");
}

/// Runs of a sweep folder, as (selector, seed) names.
fn pairs(out: &Path) -> Vec<(String, String)> {
    let mut v = Vec::new();
    for sel in std::fs::read_dir(out).unwrap().flatten() {
        for run in std::fs::read_dir(sel.path()).unwrap().flatten() {
            if run.path().join("summary.json").is_file() {
                v.push((
                    sel.file_name().to_string_lossy().into_owned(),
                    run.file_name().to_string_lossy().into_owned(),
                ));
            }
        }
    }
    v.sort();
    v
}

#[test]
fn shards_split_a_sweep_and_the_report_merges_them() {
    let root = std::env::temp_dir().join(format!("grail-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let (a, b) = (root.join("a"), root.join("b"));
    // One sweep: 2 selectors × 3 seeds of 80 trials.
    const SWEEP: [&str; 9] = [
        "sweep",
        "--scenario",
        "interdependent",
        "--selectors",
        "grail,m-grail",
        "--seeds",
        "1..3",
        "--trials",
        "80",
    ];
    let sweep = |shard: &str, out: &Path| {
        let s = grail()
            .args(SWEEP)
            .args(["--shard", shard, "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .unwrap();
        assert!(s.success());
    };
    sweep("1/2", &a);
    sweep("2/2", &b);
    let (pa, pb) = (pairs(&a), pairs(&b));
    assert_eq!((pa.len(), pb.len()), (3, 3), "{pa:?} {pb:?}");
    assert!(pa.iter().all(|p| !pb.contains(p)), "{pa:?} {pb:?}");
    // The printed commands of a shard are its runs, and rerun them to the same bytes.
    let printed = grail()
        .args(SWEEP)
        .args(["--shard", "1/2", "--print-commands", "--out"])
        .arg(root.join("c"))
        .output()
        .unwrap();
    let text = String::from_utf8(printed.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(!root.join("c").exists(), "--print-commands ran something");
    let first: Vec<&str> = lines[0].split_whitespace().collect();
    assert_eq!(first[..2], ["grail", "run"]);
    let s = grail()
        .args(&first[1..])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(s.success());
    // Plan order is seed-major: the first command is grail, seed 1, which shard 1/2 ran.
    let ran = root.join("c").join("grail").join("seed-1");
    assert_eq!(
        std::fs::read(ran.join("trials.csv")).unwrap(),
        std::fs::read(a.join("grail").join("seed-1").join("trials.csv")).unwrap()
    );
    // `grail report a b` counts every seed once, even with a folder given twice.
    let report = root.join("report");
    let s = grail()
        .args([
            "report",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            a.to_str().unwrap(),
            "--out",
            report.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(s.success());
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("table.json")).unwrap()).unwrap();
    for row in table["rows"].as_array().unwrap() {
        assert_eq!(row["seeds"], serde_json::json!([1, 2, 3]), "{row}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

/// Every batch system's variable removed, so a test sees only its own.
fn no_batch_env(c: &mut Command) -> &mut Command {
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_CPUS_PER_TASK",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(v);
    }
    c
}

#[test]
fn deploy_slurm_array_tasks_run_disjoint_shards_that_cover_the_grid() {
    let root = std::env::temp_dir().join(format!("grail-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let out = root.join("sweep");
    for task in 0..4 {
        let run = no_batch_env(&mut Command::new("bash"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .arg("deploy/slurm/sweep.sbatch")
            .env("GRAIL", env!("CARGO_BIN_EXE_grail"))
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "4")
            .env("SCENARIO", "interdependent")
            .env("SELECTORS", "grail,m-grail")
            .env("SEEDS", "1..5")
            .env("OUT", &out)
            .env("EXTRA", "--trials 40")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "task {task}: {err}");
        assert!(
            err.contains(&format!(
                "shard {}/4 (from SLURM_ARRAY_TASK_ID={task}",
                task + 1
            )),
            "{err}"
        );
    }
    let shards: Vec<_> = (0..4)
        .map(|k| pairs(&out.join(format!("shard-{k}"))))
        .collect();
    let mut all: Vec<_> = shards.iter().flatten().cloned().collect();
    let count = all.len();
    all.sort();
    all.dedup();
    assert_eq!((count, all.len()), (10, 10), "{shards:?}");
    for sel in ["grail", "m-grail"] {
        for seed in 1..=5 {
            assert!(
                all.contains(&(sel.into(), format!("seed-{seed}"))),
                "{all:?}"
            );
        }
    }
    let mut report = grail();
    report.arg("report");
    for k in 0..4 {
        report.arg(out.join(format!("shard-{k}")));
    }
    let s = report
        .arg("--out")
        .arg(root.join("report"))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(s.success());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn deploy_k8s_indexed_job_runs_the_shard_of_its_completion_index() {
    let manifest = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy/k8s/sweep-job.yaml"),
    )
    .unwrap();
    let command = manifest
        .lines()
        .map(str::trim)
        .find_map(|l| l.strip_prefix("- grail sweep "))
        .expect("the manifest's `grail sweep` command");
    let root = std::env::temp_dir().join(format!("grail-k8s-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    // The manifest's command as the pod runs it (`sh -c`, the index in the
    // environment), on a folder of this test's for the volume, listing its
    // runs instead of running them.
    let bin = Path::new(env!("CARGO_BIN_EXE_grail")).parent().unwrap();
    let line = format!(
        "grail sweep {} --print-commands",
        command.replace("/sweeps/", &format!("{}/", root.display()))
    );
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let listed = |index: &str| {
        let out = no_batch_env(&mut Command::new("sh"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["-c", &line])
            .env("PATH", &path)
            .env("JOB_COMPLETION_INDEX", index)
            .output()
            .unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (ok, text, err) = listed("1");
    assert!(ok, "{err}");
    assert!(
        err.contains("shard 2/4 (from JOB_COMPLETION_INDEX=1"),
        "{err}"
    );
    // Shard 2 of 4 of 4 selectors × 20 seeds: 20 runs, into shard-1.
    let runs: Vec<&str> = text.lines().collect();
    assert_eq!(runs.len(), 20, "{text}");
    assert!(
        runs.iter().all(|r| r.contains("interdependent/shard-1/")),
        "{text}"
    );
    let (ok, _, err) = listed("4");
    assert!(!ok && err.contains("out of range"), "{err}");
    assert!(!root.exists(), "--print-commands ran something");
}

#[test]
fn shard_auto_outside_a_batch_system_is_refused_in_one_line() {
    let out = no_batch_env(&mut grail())
        .args(["sweep", "--shard", "auto", "--seeds", "1..2", "--out"])
        .arg(std::env::temp_dir().join(format!("grail-noshard-{}", std::process::id())))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("SLURM_ARRAY_TASK_ID") && err.contains("JOB_COMPLETION_INDEX"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
