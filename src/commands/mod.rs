//! The subcommands of the `grail` binary, one module each: their flags
//! (clap derive) and what they do with them, so that `bin/grail.rs` is
//! parsing and dispatch only. The rules a command applies (what may be
//! resumed, which folders are refused, where a recording goes, how results
//! are printed) live here, beside the code they govern, and can be read and
//! tested without the binary.

use crate::actors::cli::bounded;
use crate::experiment::config::Experiment;
use std::path::{Path, PathBuf};

/// `println!` that tolerates a closed stdout (`grail report dir | head`).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

pub mod calibrate;
pub mod certs;
pub mod compare;
pub mod launch;
pub mod probe;
pub mod report;
pub mod router;
#[cfg(feature = "viz")]
pub mod run;
pub mod sweep;
#[cfg(feature = "viz")]
mod watch;

/// A finite number at least 1, for the layout rule's spread.
fn at_least_one(s: &str) -> Result<f64, String> {
    bounded(s, 1.0, f64::MAX)
}

fn non_negative(s: &str) -> Result<f64, String> {
    bounded(s, 0.0, f64::MAX)
}

fn share(s: &str) -> Result<f64, String> {
    bounded(s, 0.0, 1.0)
}

/// The first item of a list that an earlier one repeats.
fn first_repeat<T: PartialEq>(items: &[T]) -> Option<&T> {
    items
        .iter()
        .enumerate()
        .find_map(|(i, x)| items[..i].contains(x).then_some(x))
}

/// The seeds of `--seeds`: distinct, in the order given.
#[derive(Clone, Debug)]
pub(crate) struct Seeds(pub Vec<u64>);

/// The most seeds one `--seeds` takes (a sweep of more is a mistake, or
/// several sweeps).
const MAX_SEEDS: usize = 100_000;

/// `--seeds`: a range `1..10` (inclusive, `1..=10` too) or a list `1,2,7`.
fn parse_seeds(s: &str) -> Result<Seeds, String> {
    let bad = || format!("`{s}` is not a seed range like 1..10 or a list like 1,2,7");
    if let Some((a, b)) = s.split_once("..") {
        let a: u64 = a.trim().parse().map_err(|_| bad())?;
        let b: u64 = b
            .trim()
            .trim_start_matches('=')
            .parse()
            .map_err(|_| bad())?;
        if b < a {
            return Err(bad());
        }
        if b - a >= MAX_SEEDS as u64 {
            return Err(format!("`{s}` is more than {MAX_SEEDS} seeds"));
        }
        return Ok(Seeds((a..=b).collect()));
    }
    let seeds: Vec<u64> = s
        .split(',')
        .map(|v| v.trim().parse().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if seeds.len() > MAX_SEEDS {
        return Err(format!("`{s}` is more than {MAX_SEEDS} seeds"));
    }
    if let Some(twice) = first_repeat(&seeds) {
        return Err(format!("seed {twice} is listed twice in `{s}`"));
    }
    Ok(Seeds(seeds))
}

/// A run folder under `runs/` no earlier run has taken: named by scenario,
/// selector, seed and the time, with `-1`, `-2`, … on a clash.
fn fresh_run_dir(x: &Experiment) -> PathBuf {
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let base = format!("{}-{}-s{}-{stamp}", x.file.name, x.selector, x.seed);
    let mut dir = Path::new("runs").join(&base);
    let mut k = 1;
    while dir.exists() {
        dir = Path::new("runs").join(format!("{base}-{k}"));
        k += 1;
    }
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_ranges_and_lists() {
        assert_eq!(parse_seeds("1..3").unwrap().0, vec![1, 2, 3]);
        assert_eq!(parse_seeds("2..=4").unwrap().0, vec![2, 3, 4]);
        assert_eq!(parse_seeds("7, 1,2").unwrap().0, vec![7, 1, 2]);
        assert!(parse_seeds("3..1").is_err());
        assert!(parse_seeds("1,x").is_err());
        assert!(parse_seeds("0..100000").unwrap_err().contains("more than"));
        assert_eq!(
            parse_seeds("1,2,1").unwrap_err(),
            "seed 1 is listed twice in `1,2,1`"
        );
    }

    #[test]
    fn first_repeat_finds_the_second_occurrence() {
        assert_eq!(first_repeat(&[1, 2, 3]), None);
        assert_eq!(first_repeat(&[1, 2, 2, 1]), Some(&2));
    }
}
