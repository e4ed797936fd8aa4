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
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Rows (events) and instances per entity, with the times of each row.
#[derive(Default, Debug)]
struct Entity {
    rows: usize,
    /// Values of `Scalars:scalars`, ordered by trial then step.
    scalars: Vec<(i64, i64, f64)>,
    /// Points per row of `Points3D:positions`.
    points_per_row: Vec<usize>,
    /// Values of `TextLog:text`.
    texts: Vec<String>,
    timelines: std::collections::BTreeSet<String>,
}

fn read(rrd: &Path) -> (BTreeMap<String, Entity>, usize) {
    read_bytes(&std::fs::read(rrd).expect("the .rrd exists"))
}

fn read_bytes(rrd: &[u8]) -> (BTreeMap<String, Entity>, usize) {
    let stores = ChunkStore::from_rrd_reader(&ChunkStoreConfig::ALL_DISABLED, &mut &rrd[..])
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
    let text = rerun::TextLog::descriptor_text().component;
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
        e.texts.extend(
            chunk
                .iter_slices::<String>(text)
                .flat_map(|t| t.into_iter().map(|s| s.to_string())),
        );
    }
    for e in out.values_mut() {
        e.scalars.sort_by_key(|a| (a.0, a.1));
    }
    (out, blueprints)
}

/// A short run of the shipped experiment 2: `seed`, `trials`, evaluated
/// every `every` trials with `attempts` attempts per goal.
fn short_run(seed: u64, trials: usize, every: usize, attempts: usize) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/interdependent.toml");
    let set = vec![
        format!("evaluation.every={every}"),
        format!("evaluation.attempts={attempts}"),
    ];
    let choice = RunChoice {
        seed: Some(seed),
        trials: Some(trials),
        set,
        ..Default::default()
    };
    Experiment::load(&path, &choice).expect("shipped scenario loads")
}

#[test]
fn a_logged_run_reads_back_with_arm_spheres_and_one_series_per_goal() {
    let x = short_run(3, 60, 20, 2);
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

/// The file `rrd` as it is now, checked the way `rerun rrd verify` checks a
/// file: every message decodes, and its footer holds one manifest per store
/// listing every chunk of that store. Returns the bytes read, for the
/// contents to be checked from the same snapshot.
fn complete(rrd: &Path) -> Result<Vec<u8>, String> {
    use rerun::external::re_log_encoding::Decoder;
    use rerun::log::LogMsg;
    let bytes = std::fs::read(rrd).map_err(|e| format!("{}: {e}", rrd.display()))?;
    let mut decoder = Decoder::<LogMsg>::decode_lazy(&bytes[..]);
    let mut chunks: BTreeMap<String, usize> = BTreeMap::new();
    for msg in &mut decoder {
        match msg.map_err(|e| format!("{} bytes: a message does not decode: {e}", bytes.len()))? {
            LogMsg::ArrowMsg(store, _) => *chunks.entry(format!("{store:?}")).or_default() += 1,
            LogMsg::SetStoreInfo(_) | LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    let manifests = decoder
        .rrd_manifests()
        .map_err(|e| format!("{} bytes: the footer does not decode: {e}", bytes.len()))?;
    if manifests.is_empty() {
        return Err(format!("{} bytes: no RRD footer", bytes.len()));
    }
    let mut listed: BTreeMap<String, usize> = BTreeMap::new();
    for m in &manifests {
        let n = m.col_chunk_id().map_err(|e| e.to_string())?.count();
        if listed.insert(format!("{:?}", m.store_id), n).is_some() {
            return Err(format!("two manifests for {:?}", m.store_id));
        }
    }
    if listed != chunks {
        return Err(format!(
            "the footer lists {listed:?} chunks, the file holds {chunks:?}"
        ));
    }
    Ok(bytes)
}

/// Two threads that spin until dropped: a busy machine, so that the
/// recording's last writes fall behind whatever reads it.
struct Load(Arc<AtomicBool>, Vec<std::thread::JoinHandle<()>>);

impl Load {
    fn start() -> Load {
        let stop = Arc::new(AtomicBool::new(false));
        let spin = |stop: Arc<AtomicBool>| {
            move || {
                let mut x = 0u64;
                while !stop.load(Ordering::Relaxed) {
                    x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
                }
            }
        };
        let threads = (0..2)
            .map(|_| std::thread::spawn(spin(stop.clone())))
            .collect();
        Load(stop, threads)
    }
}

impl Drop for Load {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
        for t in self.1.drain(..) {
            let _ = t.join();
        }
    }
}

/// A saved recording is whole the moment the logger says it has finished:
/// every event in it, the footer written. Each of many short runs on a busy
/// machine is read back at once, with nothing left to wait for.
#[test]
fn a_saved_recording_is_complete_when_the_logger_finishes() {
    let x = short_run(1, 6, 3, 1);
    let dir = std::env::temp_dir().join(format!("grail-test-rerun-whole-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let load = Load::start();
    let mut incomplete = Vec::new();
    let runs = 20;
    for i in 0..runs {
        let rrd = dir.join(format!("run-{i}.rrd"));
        let logger =
            Logger::start(&Target::Save(rrd.clone()), "test", DEFAULT_CAPACITY).expect("open .rrd");
        let mut observer = RerunObserver::new(logger, &x, Thinning::FULL);
        let result = grail::experiment::run(&x, &mut observer);
        let stats = observer.finish(&result.summary);
        let bytes = match complete(&rrd) {
            Ok(bytes) => bytes,
            Err(why) => {
                incomplete.push(format!("run {i}: {why}"));
                continue;
            }
        };
        assert!(!stats.stalled, "run {i}: {stats:?}");
        // Every event the run logged is in the file, the last one too.
        let (ents, _) = read_bytes(&bytes);
        let rows = |p: &str| ents.get(p).map_or(0, |e| e.rows);
        assert_eq!(rows(paths::INTRINSIC), result.trials.len(), "run {i}");
        assert_eq!(
            rows(paths::OVERALL),
            3,
            "run {i}: evaluations at 0, 3 and 6"
        );
        let texts = ents
            .get(paths::LOG)
            .map(|e| e.texts.clone())
            .unwrap_or_default();
        assert!(
            texts.iter().any(|t| t.starts_with("run finished")),
            "run {i}: {texts:?}"
        );
    }
    drop(load);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        incomplete.is_empty(),
        "{} of {runs} recordings incomplete when the logger had finished:\n{}",
        incomplete.len(),
        incomplete.join("\n")
    );
}

/// The same for the `run.rrd` every `grail run` saves: complete once the
/// process has exited 0, on a busy machine.
#[test]
fn grail_run_exits_with_its_recording_complete() {
    let dir = std::env::temp_dir().join(format!("grail-test-rerun-exit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let load = Load::start();
    let mut incomplete = Vec::new();
    let runs = 12;
    for i in 0..runs {
        let out = dir.join(format!("run-{i}"));
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_grail"))
            .args([
                "run",
                "--scenario",
                "interdependent",
                "--trials",
                "6",
                "--quiet",
            ])
            .arg("--out")
            .arg(&out)
            .status()
            .expect("grail runs");
        assert!(status.success(), "run {i}");
        match complete(&out.join("run.rrd")) {
            Ok(bytes) => {
                let (ents, _) = read_bytes(&bytes);
                let trials = ents.get(paths::INTRINSIC).map_or(0, |e| e.rows);
                assert_eq!(trials, 6, "run {i}");
            }
            Err(why) => incomplete.push(format!("run {i}: {why}")),
        }
    }
    drop(load);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        incomplete.is_empty(),
        "{} of {runs} recordings incomplete after grail exited 0:\n{}",
        incomplete.len(),
        incomplete.join("\n")
    );
}
