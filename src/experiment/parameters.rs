//! The parameter reference: every key of a scenario file's settings
//! sections, with its range and meaning, in one table.
//!
//! The defaults are not written here: they are read from the code
//! (`ScenarioFile`'s `Default`s, serialised), so the reference cannot drift
//! from what runs. A unit test checks that the table names exactly the keys
//! the code has, and `docs/parameters.md` is [`markdown`]'s output, checked
//! by the same test (`GRAIL_DOCS=write cargo test --release --lib
//! parameters` writes it anew).

use super::config::{Experiment, RunChoice};
use super::preset::Preset;

/// One key of a scenario file.
pub struct Parameter {
    /// `section.key`.
    pub key: &'static str,
    /// What values it takes.
    pub range: &'static str,
    /// What it does, in one line.
    pub meaning: &'static str,
}

const fn p(key: &'static str, range: &'static str, meaning: &'static str) -> Parameter {
    Parameter {
        key,
        range,
        meaning,
    }
}

/// Every setting, section by section, in the order a reader needs them.
pub const PARAMETERS: &[Parameter] = &[
    p(
        "protocol.trials",
        "≥ 1 (required)",
        "Training trials in the run.",
    ),
    p(
        "protocol.trials_per_epoch",
        "≥ 1",
        "Trials per epoch; every sphere goes off and per-epoch contexts are redrawn between epochs.",
    ),
    p(
        "protocol.max_steps",
        "1 – 100000",
        "Control steps a trial may last.",
    ),
    p(
        "protocol.end_at_unlit_touch",
        "true, false",
        "End a trial when the hand touches the goal's sphere and it does not light (off in the paper).",
    ),
    p(
        "evaluation.every",
        "≥ 1",
        "Trials between greedy evaluations (also before the first and after the last).",
    ),
    p(
        "evaluation.attempts",
        "≥ 1",
        "Greedy attempts per goal per evaluation.",
    ),
    p(
        "evaluation.learned",
        "(0, 1]",
        "Performance at which a goal counts as learned.",
    ),
    p("world.dt", "> 0", "Control period, seconds."),
    p(
        "world.max_joint_speed",
        "> 0",
        "Joint speed at a command of 1, rad/s.",
    ),
    p(
        "world.hand_radius",
        "> 0",
        "Radius of the hand collider, metres.",
    ),
    p(
        "world.sphere_radius",
        "> 0",
        "Radius of a sphere that gives none of its own, metres.",
    ),
    p(
        "world.home_jitter_deg",
        "≥ 0",
        "Each trial starts at home plus a uniform offset of up to this per joint, degrees.",
    ),
    p(
        "world.robot",
        "a file path",
        "Robot description, relative to the scenario file (default: the shipped iCub right arm).",
    ),
    p(
        "expert.centres_per_joint",
        "2 – 12",
        "Radial basis centres per joint of the expert's features (the grid has this to the 4th).",
    ),
    p(
        "expert.width",
        "> 0",
        "Gaussian width of the features, as a fraction of the spacing between centres.",
    ),
    p(
        "expert.critic_rate",
        "> 0",
        "Critic learning rate (features sum to 1).",
    ),
    p(
        "expert.actor_rate",
        "> 0",
        "Actor learning rate (CACLA: the actor moves towards actions the critic found better).",
    ),
    p(
        "expert.gamma",
        "[0, 1)",
        "Discount per control step: faster reaches are worth more.",
    ),
    p(
        "expert.noise_decay",
        "[0, 1)",
        "Ornstein–Uhlenbeck exploration: n ← decay · n + scale · ε.",
    ),
    p(
        "expert.noise_scale",
        "≥ 0",
        "Scale of the exploration noise.",
    ),
    p(
        "expert.replay",
        "0 – 100",
        "Replays of a successful trial's steps, last to first, after it ends; 0 is the paper's online learner.",
    ),
    p(
        "competence.beta",
        "(0, 1]",
        "Rate of the competence average (the fast average of the skill under progress = \"skill\").",
    ),
    p(
        "competence.absolute",
        "true, false",
        "Learn from \\|im\\| rather than the signed im (false is the paper's).",
    ),
    p(
        "competence.prior",
        "\"best\", \"zero\"",
        "Where a (state, goal) met for the first time starts: the goal's best competence elsewhere, or 0 (the paper's).",
    ),
    p(
        "competence.progress",
        "\"skill\", \"step\"",
        "im as the gain of the goal's skill pooled over the states where it has lit, or the step of the pair's own competence (the paper's).",
    ),
    p(
        "competence.beta_slow",
        "(0, beta)",
        "progress = \"skill\": rate of the slow average; im = fast − slow.",
    ),
    p(
        "competence.unlit_cost",
        "[0, 1]",
        "progress = \"skill\": a failure where the goal has never lit pays −this × the goal's skill.",
    ),
    p(
        "competence.noise_floor",
        "[0, 10]",
        "progress = \"skill\": the part of fast − slow within this many chance standard deviations counts as no progress.",
    ),
    p(
        "competence.settle_above",
        "[0, 1]",
        "progress = \"skill\": once the fast average reaches this, the slow one follows at the fast rate (0: off).",
    ),
    p(
        "selector.alpha",
        "(0, 1]",
        "Learning rate of the selector's values.",
    ),
    p(
        "selector.tau",
        "> 0",
        "Softmax temperature, read as `temperature` says.",
    ),
    p(
        "selector.epsilon",
        "[0, 1]",
        "Probability of a uniform choice instead of the softmax.",
    ),
    p(
        "selector.gamma",
        "[0, 1)",
        "M-GRAIL: discount from one trial to the next within an epoch.",
    ),
    p(
        "selector.temperature",
        "\"relative\", \"fixed\"",
        "τ times a running mean of \\|im\\|, or τ itself (the paper's).",
    ),
    p(
        "selector.standstill",
        "\"terminal\", \"bootstrap\"",
        "M-GRAIL: a trial that changed nothing bootstraps from nothing, or from its own state as plain Q-learning does (the paper's).",
    ),
    p(
        "selector.novelty",
        "≥ 0",
        "κ of the count bonus κ/√n on the values' reward while a goal has never lit; n the fewest of its trials with any one bit of the state as it is now.",
    ),
    p(
        "selector.planning",
        "0 – 100",
        "Sweeps per trial of the values through a model of the selector's own trials, at what each pair would pay now; GRAIL and C-GRAIL sweep with γ 0, so C-GRAIL is M-GRAIL at γ 0 (0 is the paper's).",
    ),
];

/// Every setting's default in code, as the TOML a run's `config.toml`
/// would hold (`None` for a key with no default value).
fn defaults() -> toml::Table {
    const MINIMAL: &str = "name = \"defaults\"\n[protocol]\ntrials = 1\n[[sphere]]\nname = \"a\"\nposition = [-0.24, 0.08, -0.04]\n";
    let x = Experiment::from_text(MINIMAL, "defaults", None, &RunChoice::default())
        .expect("a minimal scenario loads");
    x.to_toml().parse().expect("config.toml parses")
}

/// The value of `key` in a resolved configuration, as TOML writes it.
fn value(table: &toml::Table, key: &str) -> Option<String> {
    let (section, name) = key.split_once('.')?;
    table.get(section)?.get(name).map(|v| v.to_string())
}

/// The reference as a Markdown page.
pub fn markdown() -> String {
    let defaults = defaults();
    let mut preset_rows = String::new();
    for kv in Preset::Paper.overrides() {
        let (key, v) = kv.split_once('=').expect("key=value");
        preset_rows += &format!("| `{key}` | `{v}` |\n");
    }
    let mut rows = String::new();
    for p in PARAMETERS {
        let default = match p.key {
            "protocol.trials" => "—".to_string(),
            _ => value(&defaults, p.key).map_or("—".into(), |v| format!("`{v}`")),
        };
        rows += &format!(
            "| `{}` | {default} | {} | {} |\n",
            p.key, p.range, p.meaning
        );
    }
    format!(
        "# Parameters\n\n\
         Every setting of a scenario file, with the default that runs when the file \
         and the command line say nothing (`--preset default`). Generated from the \
         code by `src/experiment/parameters.rs`; a unit test fails when this page \
         and the code disagree (`GRAIL_DOCS=write cargo test --release --lib parameters` \
         writes it anew). Set any of them in the file's section or with \
         `--set section.key=value`; the scenario's spheres and contexts are in \
         `[[sphere]]` and `[[context]]` (see docs/design.md, \"The world\").\n\n\
         | key | default | range | meaning |\n|---|---|---|---|\n{rows}\n\
         ## `--preset paper`\n\n\
         The paper's plain algorithm changes these keys, under the file's own keys \
         and `--set`. The paper gives the form of each part but none of these numbers: \
         β, τ and α are ours.\n\n\
         | key | value |\n|---|---|\n{preset_rows}\n\
         `[run]` takes `selector` (random, grail, c-grail, m-grail), `seed` and \
         `preset` (default, paper); the command line's `--selector`, `--seed` and \
         `--preset` win over them.\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_names_every_key_the_code_has_and_no_other() {
        let defaults = defaults();
        let mut in_code: Vec<String> = crate::experiment::config::SETTINGS
            .iter()
            .flat_map(|s| {
                let keys: Vec<String> = defaults[*s]
                    .as_table()
                    .expect("a section")
                    .keys()
                    .map(|k| format!("{s}.{k}"))
                    .collect();
                keys
            })
            // The robot has no default value, so it is not serialised.
            .chain(["world.robot".to_string()])
            .collect();
        in_code.sort();
        let mut listed: Vec<String> = PARAMETERS.iter().map(|p| p.key.to_string()).collect();
        listed.sort();
        assert_eq!(listed, in_code);
        // Every override of the paper preset is a key of the table.
        for kv in Preset::Paper.overrides() {
            let key = kv.split_once('=').unwrap().0;
            assert!(listed.iter().any(|k| k == key), "{key}");
        }
    }

    #[test]
    fn docs_parameters_md_is_the_table() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/parameters.md");
        let page = markdown();
        if std::env::var_os("GRAIL_DOCS").is_some_and(|v| v == "write") {
            std::fs::write(path, &page).unwrap();
        }
        let on_disk = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            on_disk == page,
            "docs/parameters.md is not the table in src/experiment/parameters.rs: \
             GRAIL_DOCS=write cargo test --release --lib parameters"
        );
    }
}
