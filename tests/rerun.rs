//! The Rerun logger, end to end: a short experiment logged to an `.rrd`,
//! read back with Rerun's own decoder, and the recording checked against the
//! run's records: the arm's chain at every kept step, the six spheres, one
//! competence series per goal with one point per trial of that goal, one
//! performance point per evaluation, and the blueprint.

use grail::experiment::config::{Experiment, RunChoice};
use grail::viz::logger::DEFAULT_CAPACITY;
use grail::viz::{Logger, RerunObserver, Target, Thinning, paths};
use rerun::{ChunkStore, ChunkStoreConfig, StoreKind};
use std::collections::BTreeMap;
use std::path::Path;

/// Rows (events) and instances per entity, with the times of each row.
#[derive(Default, Debug)]
struct Entity {
    rows: usize,
    /// Values of `Scalars:scalars`, ordered by trial then step.
    scalars: Vec<(i64, i64, f64)>,
    /// Points per row of `Points3D:positions`.
    points_per_row: Vec<usize>,
    timelines: std::collections::BTreeSet<String>,
}

fn read(rrd: &Path) -> (BTreeMap<String, Entity>, usize) {
    let file = std::fs::File::open(rrd).expect("the .rrd exists");
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::ALL_DISABLED, &mut &file)
        .expect("Rerun decodes the .rrd");
    let blueprints = stores
        .keys()
        .filter(|id| id.kind() == StoreKind::Blueprint)
        .count();
    let recordings: Vec<_> = stores
        .iter()
        .filter(|(id, _)| id.kind() == StoreKind::Recording)
        .collect();
    assert_eq!(recordings.len(), 1, "one recording in the file");
    let store = recordings[0].1;
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let positions = rerun::Points3D::descriptor_positions().component;
    let mut out: BTreeMap<String, Entity> = BTreeMap::new();
    for chunk in store.iter_physical_chunks() {
        let path = chunk.entity_path().to_string();
        let path = path.trim_start_matches('/').to_string();
        let e = out.entry(path).or_default();
        if chunk.is_static() {
            continue;
        }
        e.rows += chunk.num_rows();
        e.timelines
            .extend(chunk.timelines().keys().map(|t| t.to_string()));
        let step = chunk
            .timelines()
            .get(&paths::STEP.into())
            .map(|t| t.times_raw().to_vec());
        let trial = chunk
            .timelines()
            .get(&paths::TRIAL.into())
            .map(|t| t.times_raw().to_vec());
        if let (Some(step), Some(trial)) = (step, trial) {
            for (i, v) in chunk.iter_slices::<f64>(scalars).enumerate() {
                e.scalars.push((trial[i], step[i], v[0]));
            }
        }
        e.points_per_row
            .extend(chunk.iter_slices::<[f32; 3]>(positions).map(|p| p.len()));
    }
    for e in out.values_mut() {
        e.scalars.sort_by_key(|a| (a.0, a.1));
    }
    (out, blueprints)
}

#[test]
fn a_logged_run_reads_back_with_arm_spheres_and_one_series_per_goal() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/interdependent.toml");
    let x = Experiment::load(
        &path,
        &RunChoice {
            seed: Some(3),
            trials: Some(60),
            set: vec!["evaluation.every=20".into(), "evaluation.attempts=2".into()],
            ..Default::default()
        },
    )
    .expect("shipped scenario loads");
    let dir = std::env::temp_dir().join(format!("grail-test-rerun-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rrd = dir.join("run.rrd");
    let thinning = Thinning {
        every_step: 2,
        every_trial: 3,
    };
    let logger =
        Logger::start(&Target::Save(rrd.clone()), "test", DEFAULT_CAPACITY).expect("open .rrd");
    let mut observer = RerunObserver::new(logger, &x, thinning);
    let result = grail::experiment::run(&x, &mut observer);
    let stats = observer.finish(&result.summary);

    // What the recording must hold, from the run's own records.
    let goals = x.goals();
    let kept: Vec<_> = result
        .trials
        .iter()
        .filter(|t| thinning.keeps_trial(t.trial))
        .collect();
    // Steps 1, 3, 5, … of each kept trial, and its last step.
    let frames: usize = kept
        .iter()
        .map(|t| t.steps.div_ceil(2) + usize::from(t.steps % 2 == 0))
        .sum();
    assert_eq!(kept.len(), 20, "trials 1, 4, 7, …, 58");
    assert!(
        frames > kept.len(),
        "several frames per kept trial: {frames}"
    );
    let evaluations = result.evals.len() / goals.len();
    assert_eq!(evaluations, 4, "evaluations at 0, 20, 40 and 60 trials");

    let (ents, blueprints) = read(&rrd);
    assert!(blueprints >= 1, "the blueprint travels with the recording");
    let get = |p: &str| {
        ents.get(p)
            .unwrap_or_else(|| panic!("no entity {p} in {:?}", ents.keys().collect::<Vec<_>>()))
    };

    // The arm: one pose per kept frame on every timeline, 11 frame origins each.
    let chain_len = x.scenario.arm.frames(&x.scenario.arm.home).len();
    assert_eq!(chain_len, 11);
    // Nothing was dropped, so every kept frame is in the file.
    assert_eq!(stats.dropped, 0, "the logger kept up with a short run");
    for p in [paths::LINKS, paths::JOINTS, paths::HAND, paths::TRAIL] {
        let e = get(p);
        assert_eq!(e.rows, frames, "{p}: one row per kept frame");
        for t in [paths::STEP, paths::TRIAL, paths::EPOCH] {
            assert!(e.timelines.contains(t), "{p} is on the {t} timeline");
        }
    }
    let joints = get(paths::JOINTS);
    assert!(joints.points_per_row.iter().all(|&n| n == chain_len));
    assert!(get(paths::HAND).points_per_row.iter().all(|&n| n == 1));
    assert_eq!(
        get(paths::GOAL_MARK).rows,
        kept.len(),
        "the goal marked once per kept trial"
    );

    // The six spheres, each logged at least at the start.
    assert_eq!(goals.len(), 6);
    for g in &goals {
        assert!(get(&paths::sphere(g)).rows >= 1, "sphere {g}");
    }

    // One competence series per goal, one point per trial of that goal, equal to trials.csv.
    for g in &goals {
        let mine: Vec<_> = result.trials.iter().filter(|t| t.goal == *g).collect();
        let e = get(&paths::competence(g));
        assert_eq!(e.rows, mine.len(), "competence/{g}");
        for (t, (trial, _, v)) in mine.iter().zip(&e.scalars) {
            assert_eq!(*trial as usize, t.trial);
            assert_eq!(*v, t.competence, "competence/{g} at trial {trial}");
        }
        let e = get(&paths::performance(g));
        assert_eq!(e.rows, evaluations, "performance/{g}");
        assert_eq!(get(&paths::value(g)).rows, result.trials.len(), "value/{g}");
    }
    let overall = get(paths::OVERALL);
    assert_eq!(overall.rows, evaluations);
    let last = overall.scalars.last().unwrap().2;
    assert!((last - result.summary.final_overall).abs() < 1e-12);
    for p in [paths::INTRINSIC, paths::WASTED, paths::VALUES] {
        assert_eq!(get(p).rows, result.trials.len(), "{p}: one point per trial");
    }
    let wasted = result.trials.iter().filter(|t| t.wasted).count() as f64;
    let rate = get(paths::WASTED).scalars.last().unwrap().2;
    assert!(
        (rate - wasted / 60.0).abs() < 1e-12,
        "window of 100 covers all 60 trials"
    );
    // Start and finish at least, in the text log.
    assert!(get(paths::LOG).rows >= 2);

    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn grail_run_saves_run_rrd_by_default_and_not_with_rerun_off() {
    let dir = std::env::temp_dir().join(format!("grail-test-rerun-cli-{}", std::process::id()));
    let run = |out: &Path, extra: &[&str]| {
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_grail"))
            .args([
                "run",
                "--scenario",
                "interdependent",
                "--trials",
                "8",
                "--quiet",
            ])
            .arg("--out")
            .arg(out)
            .args(extra)
            .status()
            .expect("grail runs");
        assert!(status.success());
    };
    let (on, off) = (dir.join("default"), dir.join("off"));
    run(&on, &[]);
    run(&off, &["--rerun", "off"]);
    assert!(
        !off.join("run.rrd").exists(),
        "--rerun off writes no recording"
    );
    let (ents, _) = read(&on.join("run.rrd"));
    // Curves in full; motion of trial 1 only (every 100th trial).
    let trials = ents.get(paths::INTRINSIC).map_or(0, |e| e.rows);
    assert_eq!(trials, 8);
    assert!(ents.get(paths::LINKS).is_some_and(|e| e.rows > 0));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A viewer address where nothing listens: the run still finishes, writes
/// all its records and says the recording is incomplete, instead of
/// waiting for a viewer for good (it waits `viz::logger::STALL`).
#[test]
fn a_viewer_that_never_answers_does_not_hold_the_run() {
    let out = std::env::temp_dir().join(format!("grail-rerun-deaf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    // A port that was free a moment ago: nothing listens there.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_grail"))
        .args(["run", "--trials", "120", "--quiet", "--rerun"])
        .arg(format!("connect=rerun+http://127.0.0.1:{port}/proxy"))
        .arg("--out")
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("grail runs");
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{err}");
    assert!(err.contains("did not take the recording"), "{err}");
    for f in ["config.toml", "trials.csv", "eval.csv", "summary.json"] {
        assert!(out.join(f).is_file(), "{f} missing: {err}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
