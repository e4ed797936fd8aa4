//! `grail probe`: one headless run that prints, every so many trials, the
//! selector's values and choice probabilities in chosen world states: what
//! a selector has come to prefer, and where.

use crate::actors::cli::RunFlags;
use crate::experiment::probe;
use anyhow::Result;

#[derive(clap::Args)]
pub struct ProbeArgs {
    #[command(flatten)]
    run: RunFlags,
    /// World states to read, comma-separated: each the spheres lit and the
    /// context features on, by name, joined by `+` (`c+f`); `none` (or `-`)
    /// for nothing on.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "none",
        allow_hyphen_values = true
    )]
    states: Vec<String>,
    /// Read every this many trials (and after the last). Under the epoch
    /// clock or horizon the values are those of the next trial's place in
    /// its epoch.
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(1..))]
    every: u32,
}

/// `grail probe`: a header, then one line per (reading, state).
pub fn probe(args: ProbeArgs) -> Result<()> {
    let x = args.run.experiment()?;
    let states = args
        .states
        .iter()
        .map(|spec| probe::state(&x, spec))
        .collect::<Result<Vec<_>, String>>()
        .map_err(|e| anyhow::anyhow!("--states: {e}"))?;
    let goals = x.goals();
    let width = states
        .iter()
        .map(|p| p.name.len())
        .max()
        .unwrap_or(1)
        .max(5);
    let columns = |prefix: &str| {
        goals
            .iter()
            .map(|g| format!("{:>8}", format!("{prefix}{g}")))
            .collect::<String>()
    };
    say!(
        "{} seed {}: values (V) and choice probabilities (P) per goal",
        x.selector,
        x.seed
    );
    say!(
        "{:>7}  {:<width$}{}  {}",
        "trial",
        "state",
        columns("V "),
        columns("P ")
    );
    probe::probe(&x, &states, args.every as usize, &mut |r| {
        let cells = |v: &[f64]| v.iter().map(|x| format!("{x:>8.3}")).collect::<String>();
        say!(
            "{:>7}  {:<width$}{}  {}",
            r.trial,
            r.state,
            cells(&r.values),
            cells(&r.choice)
        );
    });
    Ok(())
}
