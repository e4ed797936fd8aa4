//! The `grail` command line, run as a user would: outputs, determinism,
//! scenario files deeper than the paper's, and refusals of bad files.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn grail(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grail"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("grail runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("grail-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}/{file}: {e}", dir.display()))
}

#[test]
fn run_writes_four_outputs_and_is_byte_reproducible() {
    let a = scratch("det-a");
    let b = scratch("det-b");
    for dir in [&a, &b] {
        let out = grail(&[
            "run",
            "--scenario",
            "assets/scenarios/interdependent.toml",
            "--selector",
            "m-grail",
            "--seed",
            "1",
            "--trials",
            "400",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        for f in ["config.toml", "trials.csv", "eval.csv", "summary.json"] {
            assert!(dir.join(f).is_file(), "missing {f}");
        }
    }
    assert_eq!(read(&a, "trials.csv"), read(&b, "trials.csv"));
    assert_eq!(read(&a, "eval.csv"), read(&b, "eval.csv"));
    let trials = String::from_utf8(read(&a, "trials.csv")).unwrap();
    assert!(trials.starts_with(
        "trial,epoch,goal,state,success,steps,competence,intrinsic_reward,wasted,shortcut\n"
    ));
    assert_eq!(trials.lines().count(), 401);
    // Epochs of four: trial 400 is in epoch 100.
    assert!(trials.lines().last().unwrap().starts_with("400,100,"));
    let eval = String::from_utf8(read(&a, "eval.csv")).unwrap();
    assert!(eval.starts_with("trial,goal,performance\n"));
    // Evaluations at 0, 40, ..., 400: 11 of 6 goals.
    assert_eq!(eval.lines().count(), 1 + 11 * 6);
    let summary: serde_json::Value = serde_json::from_slice(&read(&a, "summary.json")).unwrap();
    assert_eq!(summary["trials"], 400);
    assert_eq!(summary["selector"], "m-grail");

    // The resolved config reruns the same run.
    let c = scratch("det-c");
    let cfg = a.join("config.toml");
    let out = grail(&[
        "run",
        "--scenario",
        cfg.to_str().unwrap(),
        "--quiet",
        "--out",
        c.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(read(&a, "trials.csv"), read(&c, "trials.csv"));
    // A different seed gives a different run.
    let d = scratch("det-d");
    let out = grail(&[
        "run",
        "--scenario",
        cfg.to_str().unwrap(),
        "--seed",
        "2",
        "--quiet",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert_ne!(read(&a, "trials.csv"), read(&d, "trials.csv"));
}

/// A finished run is never run over, and `grail report` and `grail sweep`
/// refuse run folders whose files disagree, naming the folder and what.
#[test]
fn finished_runs_are_kept_and_reports_refuse_what_grail_did_not_write() {
    let sweep = scratch("kept");
    let run = sweep.join("m-grail").join("seed-1");
    let (s, r) = (sweep.to_str().unwrap(), run.to_str().unwrap());
    let interdependent = "assets/scenarios/interdependent.toml";
    let args = ["--scenario", interdependent, "--trials", "80", "--quiet"];
    let ok = grail(&[&["run"][..], &args, &["--selector", "m-grail", "--out", r]].concat());
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let records = read(&run, "trials.csv");
    let again = grail(&[&["run"][..], &args, &["--seed", "2", "--out", r]].concat());
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(1), "{err}");
    assert!(
        err.contains("holds summary.json from an earlier run"),
        "{err}"
    );
    assert_eq!(
        read(&run, "trials.csv"),
        records,
        "the finished run was run over"
    );
    // An unfinished run beside it is left out, and said so.
    std::fs::create_dir_all(sweep.join("m-grail").join("seed-2")).unwrap();
    let rep = grail(&["report", s, "--out", sweep.join("rep").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&rep.stderr);
    assert!(rep.status.success(), "{err}");
    assert!(err.contains("left out 1 unfinished run(s)"), "{err}");
    assert!(!err.contains("different settings"), "{err}");
    // A run of another setting beside it is read, and said so.
    let other = sweep.join("c-grail").join("seed-1");
    let made = grail(
        &[
            &["run"][..],
            &args,
            &["--selector", "c-grail", "--set", "selector.tau=0.3"],
            &["--out", other.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let rep = grail(&["report", s, "--out", sweep.join("rep").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&rep.stderr);
    assert!(rep.status.success(), "{err}");
    assert!(err.contains("different settings (`selector.tau`"), "{err}");
    std::fs::remove_dir_all(&other).unwrap();
    // Each file made to disagree with the others is refused by name.
    let spoil = |file: &str, text: &str| std::fs::write(run.join(file), text).unwrap();
    // (file, text replaced, by, what the refusal says)
    let cases = [
        (
            "summary.json",
            "\"trials\": 80",
            "\"trials\": 1000000000000000000",
            "summary.json says 1000000000000000000 trials, trials.csv holds 80",
        ),
        (
            "summary.json",
            "\"seed\": 1",
            "\"seed\": 9",
            "its summary.json is of m-grail seed 9, not of the folder's m-grail/seed-1",
        ),
        ("eval.csv", ",a,", ",zz,", "eval.csv has goal `zz`"),
        ("eval.csv", "\n0,b,0.0000", "\n0,b,-7", "performance -7"),
        (
            "eval.csv",
            "\n0,b,",
            "\n0,a,",
            "evaluates goal `a` at trial 0 twice",
        ),
    ];
    for (file, from, to, says) in cases {
        let kept = read(&run, file);
        let text = String::from_utf8(kept.clone())
            .unwrap()
            .replacen(from, to, 1);
        spoil(file, &text);
        assert_ne!(read(&run, file), kept, "{says}: the case spoils nothing");
        for refused in [
            grail(&["report", s, "--out", sweep.join("rep").to_str().unwrap()]),
            grail(&["compare", s, s]),
        ] {
            let err = String::from_utf8_lossy(&refused.stderr);
            assert_eq!(refused.status.code(), Some(1), "{says}: {err}");
            assert!(err.contains(r) && err.contains(says), "{says}: {err}");
        }
        std::fs::write(run.join(file), kept).unwrap();
    }
    // A sweep finds the run whole, or refuses to go on with it.
    let sweep_args = [
        &["sweep", "--scenario", interdependent, "--trials", "80"][..],
        &["--selectors", "m-grail", "--seeds", "1", "--out", s],
    ]
    .concat();
    let whole = grail(&sweep_args);
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    spoil("eval.csv", "trial,goal,performance\n0,a,nan\n");
    let refused = grail(&sweep_args);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{err}");
    assert!(err.contains("remove that run to make it again"), "{err}");
    std::fs::remove_file(run.join("eval.csv")).unwrap();
    let err = String::from_utf8_lossy(&grail(&["report", s]).stderr).into_owned();
    assert!(
        err.contains("cannot read") && err.contains("eval.csv"),
        "{err}"
    );
}

#[test]
fn chains_and_conjunctions_run_to_completion() {
    for (file, trials) in [("chain.toml", "80"), ("conjunction.toml", "60")] {
        let dir = scratch(file);
        let path = format!("assets/scenarios/examples/{file}");
        let out = grail(&[
            "run",
            "--scenario",
            &path,
            "--selector",
            "c-grail",
            "--trials",
            trials,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows = String::from_utf8(read(&dir, "trials.csv"))
            .unwrap()
            .lines()
            .count();
        assert_eq!(rows, 1 + trials.parse::<usize>().unwrap(), "{file}");
    }
}

#[test]
fn bad_scenarios_fail_with_one_line_naming_file_and_key() {
    let cases = [
        ("cycle.toml", "sphere[0].requires", "cycle"),
        ("unknown_name.toml", "sphere[0].requires", "`zz`"),
        ("unknown_key.toml", "sphere[0].colour", "unknown field"),
        (
            "unreachable.toml",
            "sphere[1].position",
            "out of the arm's reach",
        ),
        ("malformed.toml", "sphere[0].position", "invalid type"),
        (
            "infeasible.toml",
            "sphere[0].requires",
            "can never light up",
        ),
        (
            "too_short.toml",
            "sphere[2].requires",
            "needs at least 3 trials",
        ),
    ];
    for (file, key, words) in cases {
        let dir = scratch(file);
        let path = format!("tests/bad/{file}");
        let out = grail(&[
            "run",
            "--scenario",
            &path,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(!out.status.success(), "{file} was accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        let err = err.trim_end();
        assert_eq!(err.lines().count(), 1, "{file}: not one line:\n{err}");
        assert!(err.contains(&path), "{file}: no file name in: {err}");
        assert!(err.contains(key), "{file}: no key {key} in: {err}");
        assert!(err.contains(words), "{file}: no `{words}` in: {err}");
        assert!(!dir.exists(), "{file}: wrote a partial run folder");
    }
    let out = grail(&["run", "--scenario", "no/such/file.toml", "--quiet"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/file.toml"));
    let out = grail(&["run", "--selector", "q-grail"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("q-grail"));
}

/// Bad flags are refused before anything runs, each naming what was wrong.
#[test]
fn bad_flags_are_refused_naming_the_value() {
    let dir = scratch("bad-flags");
    let d = dir.to_str().unwrap();
    let cases: [(&[&str], &str); 19] = [
        (&["sweep", "--jobs", "0", "--out", d], "0"),
        (
            &["sweep", "--seeds", "1,2,1", "--out", d],
            "seed 1 is listed twice",
        ),
        (
            &["sweep", "--selectors", "grail,grail", "--out", d],
            "selector grail is listed twice",
        ),
        (&["calibrate", "--jobs", "0"], "0"),
        (&["calibrate", "--budget", "0"], "0 is not in 1.."),
        (
            &[
                "run",
                "--transport",
                "zenoh",
                "--rerun",
                "spawn",
                "--out",
                d,
            ],
            "--rerun is for headless runs; watch a `--transport zenoh` run",
        ),
        (
            &["run", "--set", "context[0].p=0.5", "--out", d],
            "`context[0].p`: the scenario has no `[[context]]` entries to set",
        ),
        (
            &["run", "--checkpoint-every=-1", "--out", d],
            "not a number of seconds",
        ),
        (
            &["run", "--checkpoint-every", "NaN", "--out", d],
            "not a number of seconds",
        ),
        (
            &["run", "--scenario", "interdependant", "--out", d],
            "the shipped scenarios, named without a path: contextual, interdependent",
        ),
        (
            &[
                "sweep",
                "--seeds",
                "0..18446744073709551615",
                "--print-commands",
                "--out",
                d,
            ],
            "is more than 100000 seeds",
        ),
        (
            &["calibrate", "--seeds", "1..99999999999"],
            "is more than 100000 seeds",
        ),
        (
            &["launch", "--grace", "inf", "--out", d],
            "not a number of seconds",
        ),
        (&["report", d, "--learned", "2"], "not a number in (0, 1]"),
        (
            &["compare", d, d, "--learned", "nan"],
            "not a number in (0, 1]",
        ),
        (
            &["run", "--set", "sphere[0.radius=1", "--out", d],
            "`sphere[0` is not a key",
        ),
        (
            &["run", "--secure", "certs", "--out", d],
            "--secure is for `--transport zenoh`",
        ),
        (
            &["sweep", "--out", "Cargo.toml", "--print-commands"],
            "--out Cargo.toml: a file, not a sweep folder",
        ),
        (
            &["run", "--rerun-every-step", "0", "--out", d],
            "0 is not in 1..",
        ),
    ];
    for (args, says) in cases {
        let out = grail(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        assert!(err.contains(says), "{args:?}: no `{says}` in: {err}");
        assert!(!dir.exists(), "{args:?}: wrote {d}");
    }
    let out = grail(&["router", "--listen", "bogus"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--listen bogus: not a Zenoh endpoint"),
        "{err}"
    );
    assert!(!err.contains(".rs:"), "a source path in: {err}");
    // A viewer that cannot be spawned leaves no half-made run folder behind.
    let out = Command::new(env!("CARGO_BIN_EXE_grail"))
        .args([
            "run", "--trials", "20", "--quiet", "--rerun", "spawn", "--out", d,
        ])
        .env("PATH", dir.with_extension("no-viewer-here"))
        .output()
        .expect("grail runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "spawned a viewer with no PATH");
    assert!(err.contains("cannot open the Rerun recording"), "{err}");
    assert_eq!(
        err.matches("Failed to find Rerun Viewer").count(),
        1,
        "the cause is printed once: {err}"
    );
    assert!(!dir.exists(), "a run folder was left at {d}");
}

/// `grail sweep --print-commands | head` ends quietly when the reader goes.
#[test]
fn print_commands_ends_quietly_when_the_reader_stops() {
    use std::io::{BufRead, BufReader};
    let dir = scratch("print-head");
    let mut child = Command::new(env!("CARGO_BIN_EXE_grail"))
        .args(["sweep", "--seeds", "1..2000", "--print-commands", "--out"])
        .arg(&dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("grail runs");
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("grail run "), "{first}");
    // The reader is gone: 8000 lines do not fit in the pipe.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{:?}: {err}", out.status);
    assert!(!err.contains("panicked"), "{err}");
}

/// `examples/one_file.rs` (plain M-GRAIL in one file) writes the same
/// `trials.csv` as `grail run --selector m-grail` with the paper preset, on
/// every shipped scenario, and with `protocol.end_at_unlit_touch` on (which
/// no shipped scenario sets). `cargo test` builds the example beside the
/// test binaries.
#[test]
fn the_one_file_example_writes_grail_runs_trials_on_every_shipped_scenario() {
    let exe = std::env::current_exe().unwrap();
    let example = exe
        .parent()
        .and_then(Path::parent)
        .unwrap()
        .join("examples")
        .join(format!("one_file{}", std::env::consts::EXE_SUFFIX));
    assert!(
        example.is_file(),
        "{} not built: run the whole `cargo test --release`, which builds the examples",
        example.display()
    );
    let shipped = common::shipped_scenarios();
    assert!(shipped.len() >= 19, "{shipped:?}");
    let unlit = "protocol.end_at_unlit_touch=true";
    let cases = shipped.iter().map(|s| (s.clone(), None)).chain(
        ["interdependent.toml", "contextual.toml"]
            .map(|s| (Path::new("assets/scenarios").join(s), Some(unlit))),
    );
    for (scenario, set) in cases {
        let (a, b) = (scratch("one-file-a"), scratch("one-file-b"));
        let s = scenario.to_str().unwrap();
        let args = ["--scenario", s, "--seed", "1", "--trials", "300"];
        let mut run = vec!["run", "--quiet", "--rerun", "off", "--selector", "m-grail"];
        run.extend(["--preset", "paper"]);
        run.extend(args);
        run.extend(["--out", a.to_str().unwrap()]);
        if let Some(kv) = set {
            run.extend(["--set", kv]);
        }
        common::succeeds(Command::new(env!("CARGO_BIN_EXE_grail")).args(&run));
        let mut one = Command::new(&example);
        one.args(args).args(["--out", b.to_str().unwrap()]);
        if let Some(kv) = set {
            one.args(["--set", kv]);
        }
        common::succeeds(&mut one);
        let want = String::from_utf8(read(&a, "trials.csv")).unwrap();
        let got = String::from_utf8(read(&b, "trials.csv")).unwrap();
        assert_eq!(want.lines().count(), 301, "{s}");
        if let Some((i, (w, g))) = want
            .lines()
            .zip(got.lines())
            .enumerate()
            .find(|(_, (w, g))| w != g)
        {
            panic!(
                "{s} {set:?}: line {}: grail run `{w}`, one_file `{g}`",
                i + 1
            );
        }
        assert_eq!(want, got, "{s} {set:?}");
        if set.is_some() {
            // Some trials did end at an unlit touch: failures short of 60 steps.
            let early = want.lines().skip(1).filter(|l| {
                let f: Vec<&str> = l.split(',').collect();
                f[4] == "0" && f[5] != "60"
            });
            assert!(early.count() > 0, "{s}: no trial ended at an unlit touch");
        }
        let _ = std::fs::remove_dir_all(&a);
        let _ = std::fs::remove_dir_all(&b);
    }
}

#[test]
fn calibrate_choose_lists_the_layouts_the_rule_allows() {
    // Two candidates 0.053 m apart (the old and the new centre of a) and one
    // far away: with the other criteria opened wide, only the distance
    // decides, so the two layouts of two pair each near one with the far one.
    let dir = scratch("choose");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("candidates.toml");
    std::fs::write(
        &file,
        r#"name = "choose"
[protocol]
trials = 100
trials_per_epoch = 1

[[sphere]]
name = "old_a"
position = [-0.256, 0.031, -0.107]

[[sphere]]
name = "new_a"
position = [-0.206, 0.015, -0.110]

[[sphere]]
name = "c"
position = [-0.189, 0.345, -0.016]
"#,
    )
    .unwrap();
    let args = [
        "calibrate",
        "--scenario",
        file.to_str().unwrap(),
        "--seeds",
        "1..2",
        "--budget",
        "20",
        "--choose",
        "2",
        "--spread",
        "100",
        "--touch",
        "1.01",
        "--min-learned",
        "0",
    ];
    let out = grail(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("2 layout(s) of 2"), "{text}");
    // Among candidates a touch of any other is no measure of a layout.
    assert!(!text.contains("touched another sphere"), "{text}");
    let listed: Vec<&str> = text.lines().filter(|l| l.contains("worst touch")).collect();
    assert_eq!(listed.len(), 2, "{text}");
    assert!(listed.iter().all(|l| l.contains("c (")), "{text}");
    assert!(
        !listed
            .iter()
            .any(|l| l.contains("old_a") && l.contains("new_a")),
        "{text}"
    );
    // Goals calibrated on two threads give the same lines in the same order.
    let two = grail(&[&args[..], &["--jobs", "2"]].concat());
    assert!(two.status.success());
    assert_eq!(String::from_utf8_lossy(&two.stdout), text);
    // Asking for more spheres than the scenario has is refused before any
    // calibration, naming the flag.
    let too_many = grail(&[&args[..7], &["--choose", "4"]].concat());
    assert!(!too_many.status.success());
    let err = String::from_utf8_lossy(&too_many.stderr);
    assert!(
        err.contains("--choose 4") && err.contains("3 spheres"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `grail probe` prints the selector's values and choice probabilities in
/// the states asked for, on schedule, and refuses a state it cannot name.
#[test]
fn probe_prints_values_and_choice_probabilities_per_state() {
    let out = grail(&[
        "probe",
        "--scenario",
        "interdependent",
        "--trials",
        "80",
        "--every",
        "40",
        "--states",
        "none,c+f",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(2)
        .map(|l| l.split_whitespace().collect())
        .collect();
    // trial, state, six values, six probabilities.
    let heads: Vec<(&str, &str)> = rows.iter().map(|r| (r[0], r[1])).collect();
    assert_eq!(
        heads,
        [("40", "none"), ("40", "c+f"), ("80", "none"), ("80", "c+f")]
    );
    for r in &rows {
        assert_eq!(r.len(), 14, "{r:?}");
        let p: f64 = r[8..].iter().map(|x| x.parse::<f64>().unwrap()).sum();
        assert!((p - 1.0).abs() < 0.01, "{r:?}");
    }
    let out = grail(&["probe", "--trials", "8", "--states", "c+q"]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("--states") && e.contains("`q`"), "{e}");
}
