//! The core (world, agent, experiment, report, wire, rng) stands on its own:
//! it names nothing of Zenoh, tokio or Rerun, nor the shell modules built on
//! them (actors, viz, commands), and it builds with every optional feature
//! off. The first test reads the sources and names the file and line of any
//! such use; the second asks cargo to check the library with
//! `--no-default-features`, which also catches what a text search cannot.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The core's sources, relative to the crate root: folders and single files.
const CORE: &[&str] = &[
    "src/world",
    "src/agent",
    "src/experiment",
    "src/report",
    "src/wire",
    "src/rng.rs",
];

/// Paths the core must not name: the crates of the shell, and its modules.
const FORBIDDEN: &[&str] = &[
    "zenoh::",
    "tokio::",
    "rerun::",
    "crate::actors",
    "crate::viz",
    "crate::commands",
    "grail::actors",
    "grail::viz",
    "grail::commands",
];

/// A line without its `//` comment (doc comments included); a `//` inside a
/// string literal (`"tcp://…"`) is kept.
fn code(line: &str) -> &str {
    let mut in_string = false;
    let mut escaped = false;
    let bytes = line.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            _ if escaped => escaped = false,
            b'\\' if in_string => escaped = true,
            b'"' => in_string = !in_string,
            b'/' if !in_string && bytes.get(i + 1) == Some(&b'/') => return &line[..i],
            _ => {}
        }
    }
    line
}

/// The first forbidden path `line` uses in code, if any: a whole path (not
/// the tail of another name, like `my_tokio::`), or `use zenoh;`-style.
fn forbidden_use(line: &str) -> Option<&'static str> {
    let code = code(line);
    FORBIDDEN.iter().copied().find(|pat| {
        code.match_indices(pat).any(|(i, _)| {
            !code[..i]
                .chars()
                .next_back()
                .is_some_and(|c| c.is_alphanumeric() || c == '_')
        })
    })
}

fn rust_files(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        let mut entries: Vec<_> = std::fs::read_dir(path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .map(|e| e.expect("directory entry").path())
            .collect();
        entries.sort();
        for e in entries {
            rust_files(&e, out);
        }
    } else if path.extension().is_some_and(|x| x == "rs") {
        out.push(path.to_path_buf());
    }
}

#[test]
fn the_scan_sees_uses_and_not_comments() {
    assert_eq!(forbidden_use("use zenoh::Session;"), Some("zenoh::"));
    assert_eq!(
        forbidden_use("    let rt = tokio::runtime::Runtime::new();"),
        Some("tokio::")
    );
    assert_eq!(
        forbidden_use("use crate::viz::Target; // the logger"),
        Some("crate::viz")
    );
    assert_eq!(forbidden_use("//! what rerun::RecordingStream takes"), None);
    assert_eq!(forbidden_use("let x = 1; // not tokio::spawn"), None);
    assert_eq!(
        forbidden_use("let url = \"tcp://h\"; rerun::log()"),
        Some("rerun::")
    );
    assert_eq!(forbidden_use("use my_tokio::Thing;"), None);
}

#[test]
fn the_core_names_no_shell() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in CORE {
        let path = root.join(dir);
        assert!(path.exists(), "{} is gone: update CORE", path.display());
        rust_files(&path, &mut files);
    }
    let mut found = Vec::new();
    for file in &files {
        let text =
            std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        for (n, line) in text.lines().enumerate() {
            if let Some(what) = forbidden_use(line) {
                let name = file.strip_prefix(root).unwrap_or(file).display();
                found.push(format!("{name}:{}: uses {what}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "the core must not use Zenoh, tokio, Rerun or the shell's modules:\n{}",
        found.join("\n")
    );
}

/// `cargo check --lib --no-default-features`, in a target folder of its own
/// inside this test's (so it never waits for the build lock of the
/// `cargo test` that runs it, whether or not CARGO_TARGET_DIR is set). The
/// first run checks every dependency (minutes); later ones only grail.
#[test]
fn the_core_builds_without_the_network_and_rerun() {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("layering");
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let out = Command::new(&cargo)
        .args(["check", "--lib", "--no-default-features"])
        .args(["--offline", "--locked", "--quiet", "--manifest-path"])
        .arg(&manifest)
        .env("CARGO_TARGET_DIR", &target)
        .output()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", Path::new(&cargo).display()));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the library does not build with --no-default-features ({}):\n{err}",
        out.status
    );
    // A warning there (code only the shell uses, say) is a leak too.
    assert!(
        !err.contains("--> src/"),
        "the library warns with --no-default-features:\n{err}"
    );
}
