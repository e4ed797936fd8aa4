//! `grail sweep`: every (selector, seed) pair of one scenario, run in
//! parallel into one folder, or listed as `grail run` commands for a batch
//! system. Owns the sweep's refusals (a repeated selector, a file for a
//! folder, runs of another scenario in the folder) and its resumption: what
//! is complete is skipped, what was interrupted goes on from its checkpoint.

use super::{Seeds, first_repeat, parse_seeds};
use crate::actors::cli::{RunFlags, ScenarioFlags, Stopped};
use crate::agent::selector::SelectorKind;
use crate::report::sweep::{self, ShardArg, SweepRun};
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    scenario: ScenarioFlags,
    /// Comma-separated selectors.
    #[arg(long, default_value = "grail,c-grail,m-grail", value_delimiter = ',')]
    selectors: Vec<SelectorKind>,
    /// Seeds: a range `1..10` (inclusive) or a list `1,2,7`.
    #[arg(long, default_value = "1..10", value_parser = parse_seeds)]
    seeds: Seeds,
    /// Runs at a time.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..))]
    jobs: u64,
    /// Number of trials of every run, overriding protocol.trials.
    #[arg(long)]
    trials: Option<usize>,
    /// Sweep folder: one run folder per selector and seed.
    #[arg(long)]
    out: PathBuf,
    /// Run only shard K of N (1-based) of the (selector, seed) pairs, e.g.
    /// `--shard 2/3` on the second of three machines; `auto` takes K and N
    /// from a Slurm job array (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT),
    /// `auto/N` from a Kubernetes Indexed Job (JOB_COMPLETION_INDEX) of N
    /// completions (deploy/slurm, deploy/k8s); `grail report A B C` merges
    /// the shards' folders.
    #[arg(long, value_name = "K/N|auto|auto/N")]
    shard: Option<ShardArg>,
    /// Print one `grail run` command per (selector, seed) pair still to run
    /// (after --shard), for GNU parallel, a Slurm array or any batch system,
    /// and run nothing.
    #[arg(long)]
    print_commands: bool,
}

/// `grail sweep`.
pub fn sweep(args: SweepArgs) -> Result<()> {
    let base = sweep::load(
        &args.scenario.scenario,
        args.scenario.preset,
        args.trials,
        args.scenario.set.clone(),
    )
    .map_err(anyhow::Error::msg)?;
    if let Some(twice) = first_repeat(&args.selectors) {
        anyhow::bail!("selector {twice} is listed twice in --selectors");
    }
    if args.out.exists() && !args.out.is_dir() {
        anyhow::bail!("--out {}: a file, not a sweep folder", args.out.display());
    }
    let mut plan = sweep::plan(&args.out, &args.selectors, &args.seeds.0);
    if let Some(shard) = args.shard {
        let env = |k: &str| std::env::var(k).ok();
        let (shard, from) = shard.resolve(&env).map_err(anyhow::Error::msg)?;
        if matches!(args.shard, Some(ShardArg::Auto(_))) {
            eprintln!("shard {}/{} (from {from})", shard.k, shard.n);
        }
        plan = shard.take(plan);
    }
    if let Some(e) = sweep::foreign(&base, &plan) {
        anyhow::bail!(e);
    }
    if args.print_commands {
        return print_commands(&args, &plan);
    }
    let skipped = plan.iter().filter(|(_, done)| *done).count();
    let todo: Vec<_> = plan
        .into_iter()
        .filter(|(_, done)| !done)
        .map(|(r, _)| r)
        .collect();
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] run {pos}/{len} {msg} ({elapsed}, eta {eta})",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("sweep {}", base.file.name));
    if skipped > 0 {
        say!(
            "{skipped} run(s) already complete in {}: skipped",
            args.out.display()
        );
    }
    let start = Instant::now();
    let stop = crate::actors::cli::stop_watch();
    let stopped = || stop.load(Ordering::SeqCst) != 0;
    let finished = sweep::run_all(
        &base,
        todo,
        args.jobs as usize,
        &|r| {
            bar.inc(1);
            bar.set_message(format!("done {} seed {}", r.selector, r.seed));
        },
        &stopped,
    )
    .map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    if !finished {
        eprintln!(
            "sweep stopped, unfinished runs checkpointed; the same command goes on from there"
        );
        return Err(Stopped(stop.load(Ordering::SeqCst)).into());
    }
    say!(
        "sweep of {} complete in {}: {:.1} s",
        base.file.name,
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--print-commands`: one `grail run` line per run still to do.
fn print_commands(args: &SweepArgs, plan: &[(SweepRun, bool)]) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    for (r, done) in plan {
        if *done {
            continue;
        }
        let run = RunFlags {
            scenario: args.scenario.clone(),
            selector: Some(r.selector),
            seed: Some(r.seed),
            trials: args.trials,
        };
        let mut words = vec!["grail".to_string(), "run".into()];
        words.extend(run.to_args());
        words.extend([
            "--rerun".into(),
            "off".into(),
            "--quiet".into(),
            "--out".into(),
        ]);
        words.push(r.dir.display().to_string());
        let line: Vec<String> = words.iter().map(|w| shell_word(w)).collect();
        // A reader that has had enough (`| head`) ends the listing quietly.
        match writeln!(out, "{}", line.join(" ")) {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
            written => written?,
        }
    }
    Ok(())
}

/// `word` as one shell word: quoted when it holds anything but plain characters.
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_word("a.toml"), "a.toml");
        assert_eq!(shell_word("selector.tau=0.02"), "selector.tau=0.02");
        assert_eq!(shell_word(""), "''");
        assert_eq!(shell_word("a b"), "'a b'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
    }
}
