//! Golden records: every shipped scenario under every selector, with the
//! default settings and with the paper's plain algorithm, must give exactly
//! the `trials.csv` and `eval.csv` bytes recorded in `tests/golden/records.txt`.
//!
//! The records were made at the tag `lab-2026-12`, before the rejected
//! variants were deleted and the presets named (the paper's runs then as
//! the eleven `--set` overrides that `--preset paper` now stands for), so
//! this test is what shows that neither changed a byte of any run. A
//! change to the default made on purpose rewrites them in the same commit:
//!
//! ```sh
//! GRAIL_GOLDEN=write cargo test --release --test golden
//! ```

mod common;

use grail::agent::selector::SelectorKind;
use grail::experiment::config::{Experiment, RunChoice};
use grail::experiment::outputs::RunFolder;
use std::path::{Path, PathBuf};

const RECORDS: &str = "tests/golden/records.txt";

/// One run whose records are held.
struct Case {
    scenario: PathBuf,
    selector: SelectorKind,
    seed: u64,
    trials: usize,
    preset: &'static str,
}

impl Case {
    fn id(&self) -> String {
        format!(
            "{} {} {} {} {}",
            self.scenario.display(),
            self.selector,
            self.seed,
            self.trials,
            self.preset
        )
    }
}

fn cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for scenario in common::shipped_scenarios() {
        let main = ["interdependent.toml", "contextual.toml"]
            .iter()
            .any(|m| scenario == Path::new("assets/scenarios").join(m));
        for selector in SelectorKind::ALL {
            for seed in [1, 2] {
                cases.push(Case {
                    scenario: scenario.clone(),
                    selector,
                    seed,
                    trials: 600,
                    preset: "default",
                });
            }
            cases.push(Case {
                scenario: scenario.clone(),
                selector,
                seed: 3,
                trials: 600,
                preset: "paper",
            });
            if main {
                cases.push(Case {
                    scenario: scenario.clone(),
                    selector,
                    seed: 4,
                    trials: 3000,
                    preset: "default",
                });
            }
        }
    }
    cases
}

/// FNV-1a, 64 bits: a fixed, stable fingerprint of a file's bytes.
fn fingerprint(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Run one case headless and write its folder as `grail run` does; the
/// fingerprints of its trials.csv and eval.csv.
fn run(case: &Case, scratch: &Path) -> (u64, u64) {
    let choice = RunChoice {
        preset: Some(case.preset.parse().unwrap()),
        selector: Some(case.selector),
        seed: Some(case.seed),
        trials: Some(case.trials),
        ..Default::default()
    };
    let x = Experiment::load(&case.scenario, &choice).unwrap();
    let r = grail::experiment::run(&x, &mut ());
    let dir = scratch.join(fingerprint(case.id().as_bytes()).to_string());
    let folder = RunFolder::create(&dir).unwrap();
    folder
        .write_all(&x, &r.trials, &r.evals, &r.summary)
        .unwrap();
    let read = |f: &str| fingerprint(&std::fs::read(dir.join(f)).unwrap());
    (read("trials.csv"), read("eval.csv"))
}

#[test]
fn every_shipped_scenario_and_selector_gives_its_recorded_bytes() {
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
    let scratch = std::env::temp_dir().join(format!("grail-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    let cases = cases();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut got: Vec<(usize, String)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(case) = cases.get(i) else { break };
                        let (t, e) = run(case, &scratch);
                        mine.push((i, format!("{} {t:016x} {e:016x}", case.id())));
                    }
                    mine
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    let _ = std::fs::remove_dir_all(&scratch);
    got.sort();
    let got: Vec<String> = got.into_iter().map(|(_, l)| l).collect();
    if std::env::var_os("GRAIL_GOLDEN").is_some_and(|v| v == "write") {
        std::fs::create_dir_all("tests/golden").unwrap();
        std::fs::write(RECORDS, got.join("\n") + "\n").unwrap();
        return;
    }
    let want = std::fs::read_to_string(RECORDS).unwrap();
    let want: Vec<&str> = want.lines().collect();
    let differ: Vec<String> = got
        .iter()
        .zip(&want)
        .filter(|(g, w)| g != *w)
        .map(|(g, w)| format!("  recorded {w}\n  now      {g}"))
        .collect();
    assert!(
        differ.is_empty() && got.len() == want.len(),
        "{} of {} runs differ from {RECORDS} ({} recorded):\n{}",
        differ.len(),
        got.len(),
        want.len(),
        differ.join("\n")
    );
}
