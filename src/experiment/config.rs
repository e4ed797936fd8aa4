//! The run's configuration: a scenario file, every hyperparameter in it
//! (each with a default), and the selector and seed that make a run.
//!
//! A scenario file is TOML. Its world part (`[[context]]`, `[[sphere]]`,
//! `[world]`) is checked by [`crate::world::scenario`]; this module adds the
//! protocol, evaluation, learner and selector sections, applies `--set`
//! overrides, and turns every problem into one line that names the file and
//! the key. The resolved configuration of a run is itself a valid scenario
//! file (with a `[run]` table), so a run folder's `config.toml` reruns it.

use crate::agent::competence::{CompetenceParams, LEARNED_SKILL};
use crate::agent::expert::ExpertParams;
use crate::agent::selector::{SelectorKind, SelectorParams};
pub use crate::experiment::preset::Preset;
use crate::world::Scenario;
use crate::world::robot::{Arm, ICUB_RIGHT_ARM, RobotSpec};
use crate::world::scenario::{ContextSpec, SphereSpec, WorldParams};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The scenarios grail ships, by name: `--scenario contextual` works from any folder.
pub const SHIPPED: [(&str, &str); 2] = [
    (
        "contextual",
        include_str!("../../assets/scenarios/contextual.toml"),
    ),
    (
        "interdependent",
        include_str!("../../assets/scenarios/interdependent.toml"),
    ),
];

/// `[protocol]`: how long a run is and how trials group into epochs.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Protocol {
    /// Trials in the run.
    pub trials: usize,
    /// Trials per epoch; every sphere goes off and contexts are redrawn between epochs.
    #[serde(default = "one")]
    pub trials_per_epoch: usize,
    /// Control steps a trial may last.
    #[serde(default = "sixty")]
    pub max_steps: usize,
    /// End a trial when the hand touches the goal's sphere and it does not
    /// light (its precondition is missing), with no learning from that step.
    /// Off (the paper): the trial goes on to the step limit.
    #[serde(default)]
    pub end_at_unlit_touch: bool,
}

fn one() -> usize {
    1
}
fn sixty() -> usize {
    60
}

/// `[evaluation]`: how and how often experts are tested greedily.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluationParams {
    /// Evaluate every this many trials (and before the first and after the last).
    pub every: usize,
    /// Greedy attempts per goal per evaluation.
    pub attempts: usize,
    /// Performance at which a goal counts as learned.
    pub learned: f64,
}

impl Default for EvaluationParams {
    fn default() -> Self {
        EvaluationParams {
            every: 50,
            attempts: 10,
            learned: LEARNED_SKILL,
        }
    }
}

/// `[run]`: what makes a run out of a scenario. Command-line flags override
/// it; a key left out takes the command line's default (M-GRAIL, seed 1).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    #[serde(default = "default_selector")]
    pub selector: SelectorKind,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// The learner settings the file's own sections start from
    /// ([`Preset`]).
    #[serde(default)]
    pub preset: Preset,
}

fn default_selector() -> SelectorKind {
    SelectorKind::MGrail
}

fn default_seed() -> u64 {
    1
}

/// The sections of a scenario file that hold settings (beside `[run]`
/// and the `[[sphere]]` and `[[context]]` entries).
pub const SETTINGS: [&str; 6] = [
    "protocol",
    "evaluation",
    "world",
    "expert",
    "competence",
    "selector",
];

/// A scenario file as written.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<RunSection>,
    pub protocol: Protocol,
    #[serde(default)]
    pub evaluation: EvaluationParams,
    #[serde(default)]
    pub world: WorldParams,
    #[serde(default)]
    pub expert: ExpertParams,
    #[serde(default)]
    pub competence: CompetenceParams,
    #[serde(default)]
    pub selector: SelectorParams,
    #[serde(default, rename = "context")]
    pub contexts: Vec<ContextSpec>,
    #[serde(rename = "sphere")]
    pub spheres: Vec<SphereSpec>,
}

/// A scenario file refused, with the file and the key that is wrong.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{file}: {key}{message}")]
pub struct ConfigError {
    pub file: String,
    /// `key `…`: ` or empty when the problem is not at one key (a syntax error).
    pub key: String,
    pub message: String,
}

impl ConfigError {
    fn at(file: &str, key: &str, message: impl Into<String>) -> Self {
        let key = if key.is_empty() {
            String::new()
        } else {
            format!("key `{key}`: ")
        };
        // One line, whatever the underlying parser wrote.
        let message: String = message
            .into()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        ConfigError {
            file: file.into(),
            key,
            message,
        }
    }
}

/// Everything a run needs, checked.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The resolved file: defaults filled in, overrides applied, `[run]` set.
    pub file: ScenarioFile,
    pub scenario: Arc<Scenario>,
    pub selector: SelectorKind,
    pub seed: u64,
}

/// Choices that come from the command line rather than the file.
#[derive(Debug, Clone, Default)]
pub struct RunChoice {
    /// The preset, over the file's `[run] preset`.
    pub preset: Option<Preset>,
    pub selector: Option<SelectorKind>,
    pub seed: Option<u64>,
    pub trials: Option<usize>,
    /// `key.path=value` overrides, applied before checking.
    pub set: Vec<String>,
}

impl Experiment {
    /// Load and check a scenario file, or a shipped scenario by name when no
    /// such file exists (a folder of that name, such as a sweep's output
    /// folder `interdependent/`, does not hide the shipped scenario).
    pub fn load(path: &Path, choice: &RunChoice) -> Result<Experiment, ConfigError> {
        let name = path.display().to_string();
        if let (false, Some((_, text))) = (path.is_file(), SHIPPED.iter().find(|(n, _)| *n == name))
        {
            return Experiment::from_text(text, &format!("{name} (shipped)"), None, choice);
        }
        let text = std::fs::read_to_string(path).map_err(|e| {
            let shipped: Vec<&str> = SHIPPED.iter().map(|(n, _)| *n).collect();
            ConfigError::at(
                &name,
                "",
                format!(
                    "cannot read the scenario file: {e} (the shipped scenarios, named without a path: {})",
                    shipped.join(", ")
                ),
            )
        })?;
        Experiment::from_text(&text, &name, path.parent(), choice)
    }

    /// Check a scenario given as text; `file` names it in errors and `dir`
    /// resolves a relative `world.robot`.
    pub fn from_text(
        text: &str,
        file: &str,
        dir: Option<&Path>,
        choice: &RunChoice,
    ) -> Result<Experiment, ConfigError> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let where_ = e
                .span()
                .map(|s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!("line {line}: ")
                })
                .unwrap_or_default();
            ConfigError::at(file, "", format!("{where_}{}", e.message().trim()))
        })?;
        let preset = match choice.preset {
            Some(p) => p,
            None => preset_of(&table).map_err(|m| ConfigError::at(file, "run.preset", m))?,
        };
        apply_preset(&mut table, preset);
        for kv in &choice.set {
            apply_override(&mut table, kv).map_err(|m| ConfigError::at(file, "--set", m))?;
        }
        // A section given as anything but a table (`protocol = [1, 2]`)
        // would be read field by field in order: refused instead.
        if let Some(key) = std::iter::once("run")
            .chain(SETTINGS)
            .find(|k| table.get(*k).is_some_and(|v| !v.is_table()))
        {
            return Err(ConfigError::at(
                file,
                key,
                format!("must be a table (a `[{key}]` section)"),
            ));
        }
        let mut parsed: ScenarioFile = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| {
                let key = e.path().to_string();
                let key = if key == "." { String::new() } else { key };
                ConfigError::at(file, &key, e.into_inner().to_string())
            })?;
        if let Some(t) = choice.trials {
            parsed.protocol.trials = t;
        }
        let selector = choice
            .selector
            .or(parsed.run.as_ref().map(|r| r.selector))
            .unwrap_or_else(default_selector);
        let seed = choice
            .seed
            .or(parsed.run.as_ref().map(|r| r.seed))
            .unwrap_or_else(default_seed);
        parsed.run = Some(RunSection {
            selector,
            seed,
            preset,
        });
        check(&parsed).map_err(|(k, m)| ConfigError::at(file, k, m))?;

        let arm = match &parsed.world.robot {
            None => {
                Arm::from_spec(&RobotSpec::parse(ICUB_RIGHT_ARM).expect("shipped robot parses"))
            }
            Some(rel) => {
                let p: PathBuf = dir.map_or_else(|| PathBuf::from(rel), |d| d.join(rel));
                let text = std::fs::read_to_string(&p).map_err(|e| {
                    ConfigError::at(
                        file,
                        "world.robot",
                        format!("cannot read {}: {e}", p.display()),
                    )
                })?;
                RobotSpec::parse(&text).and_then(|s| Arm::from_spec(&s))
            }
        }
        .map_err(|e| ConfigError::at(file, "world.robot", e.to_string()))?;
        let scenario = Scenario::build(
            parsed.contexts.clone(),
            parsed.spheres.clone(),
            parsed.world.clone(),
            arm,
        )
        .map_err(|e| ConfigError::at(file, &e.key, e.message))?;
        check_epoch_length(&parsed, &scenario).map_err(|(k, m)| ConfigError::at(file, &k, m))?;
        Ok(Experiment {
            file: parsed,
            scenario: Arc::new(scenario),
            selector,
            seed,
        })
    }

    /// The resolved configuration as TOML (written to a run's `config.toml`).
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).expect("a scenario file serialises")
    }

    pub fn goals(&self) -> Vec<String> {
        self.scenario.sphere_names()
    }

    /// Goals with a precondition (their successes can be short-cuts).
    pub fn dependent_goals(&self) -> Vec<String> {
        self.scenario
            .spheres
            .iter()
            .filter(|s| !s.requires.0.is_empty())
            .map(|s| s.name.clone())
            .collect()
    }
}

fn check(f: &ScenarioFile) -> Result<(), (&'static str, String)> {
    let p = &f.protocol;
    if p.trials == 0 {
        return Err(("protocol.trials", "must be at least 1".into()));
    }
    if p.trials_per_epoch == 0 {
        return Err(("protocol.trials_per_epoch", "must be at least 1".into()));
    }
    if p.max_steps == 0 || p.max_steps > 100_000 {
        return Err(("protocol.max_steps", "must be between 1 and 100000".into()));
    }
    let e = &f.evaluation;
    if e.every == 0 {
        return Err(("evaluation.every", "must be at least 1".into()));
    }
    if e.attempts == 0 {
        return Err(("evaluation.attempts", "must be at least 1".into()));
    }
    if !(e.learned > 0.0 && e.learned <= 1.0) {
        return Err(("evaluation.learned", "must be in (0, 1]".into()));
    }
    f.competence.check()?;
    f.expert.check()?;
    f.selector.check()?;
    Ok(())
}

/// Every goal must be reachable within one epoch: the shortest chain of
/// trials that lights it must fit in `trials_per_epoch`.
fn check_epoch_length(f: &ScenarioFile, scenario: &Scenario) -> Result<(), (String, String)> {
    let tpe = f.protocol.trials_per_epoch;
    for (i, (s, r)) in scenario.spheres.iter().zip(&scenario.reach).enumerate() {
        if r.trials > tpe {
            return Err((
                format!("sphere[{i}].requires"),
                format!(
                    "sphere `{}` needs at least {} trials in one epoch (one per sphere lit on the way, then its own), but protocol.trials_per_epoch is {tpe}",
                    s.name, r.trials
                ),
            ));
        }
    }
    Ok(())
}

/// Apply `a.b.c=value` to a TOML table; the value is read as TOML, or as a
/// string when it is not valid TOML (`selector.tau=0.02`, `name=quick`).
/// An array of tables (`[[sphere]]`, `[[context]]`) is reached by index or by
/// the `name` of an entry: `sphere[2].position=[-0.2,0.1,0.0]`,
/// `sphere.a.requires=["f"]`, `context.cf.p=0.3`.
/// The preset a scenario file names in `[run]`, else the default.
fn preset_of(table: &toml::Table) -> Result<Preset, String> {
    match table.get("run").and_then(|r| r.get("preset")) {
        None => Ok(Preset::default()),
        Some(toml::Value::String(name)) => name.parse(),
        Some(other) => Err(format!("{other} is not a preset name (default or paper)")),
    }
}

/// Fill in the settings of `preset` that the file does not set itself.
fn apply_preset(table: &mut toml::Table, preset: Preset) {
    for kv in preset.overrides() {
        let (path, _) = kv.split_once('=').expect("a preset's override has a value");
        let (section, key) = path.split_once('.').expect("a preset's key has a section");
        // A section that is not a table is refused after this, naming it.
        let set = match table.get(section) {
            None => false,
            Some(toml::Value::Table(s)) => s.contains_key(key),
            Some(_) => true,
        };
        if !set {
            apply_override(table, kv).expect("a preset's override applies");
        }
    }
}

fn apply_override(table: &mut toml::Table, kv: &str) -> Result<(), String> {
    /// The scenario's arrays of tables, reached by index or by name.
    const LISTS: [&str; 2] = ["sphere", "context"];
    let (path, raw) = kv
        .split_once('=')
        .ok_or_else(|| format!("`{kv}` is not of the form key.path=value"))?;
    let value: toml::Value = format!("v = {raw}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    let path = path.trim();
    // `sphere[2]` is the same as `sphere.2`; a bracket holds an index and
    // closes its key.
    let mut keys: Vec<String> = Vec::new();
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            None => (part, None),
            Some((key, rest)) => match rest.strip_suffix(']') {
                Some(n) if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => (key, Some(n)),
                _ => {
                    return Err(format!(
                        "`{path}`: `{part}` is not a key or a key with an index like `sphere[2]`"
                    ));
                }
            },
        };
        if key.is_empty() || key.contains(']') {
            return Err(format!("`{path}` has an empty or malformed key"));
        }
        keys.push(key.to_string());
        keys.extend(index.map(str::to_string));
    }
    let mut here = table;
    let mut i = 0;
    while i + 1 < keys.len() {
        let k = &keys[i];
        // An entry of a list the scenario does not have cannot be set.
        let list = (i == 0 && LISTS.contains(&k.as_str())) || keys[i + 1].parse::<usize>().is_ok();
        if list && !here.contains_key(k) {
            return Err(format!(
                "`{path}`: the scenario has no `[[{k}]]` entries to set"
            ));
        }
        let entry = here
            .entry(k.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        here = match entry {
            toml::Value::Table(t) => t,
            toml::Value::Array(items) => {
                // The next key picks an entry: an index or a name.
                i += 1;
                let pick = &keys[i];
                let found = match pick.parse::<usize>() {
                    Ok(n) => items.get_mut(n),
                    Err(_) => items
                        .iter_mut()
                        .find(|it| it.get("name").and_then(|n| n.as_str()) == Some(pick)),
                };
                match found {
                    Some(toml::Value::Table(t)) => t,
                    _ => return Err(format!("`{path}`: `{k}` has no entry `{pick}`")),
                }
            }
            _ => return Err(format!("`{path}`: `{k}` is not a table")),
        };
        i += 1;
    }
    if i >= keys.len() {
        return Err(format!("`{path}` names an entry, not a key inside it"));
    }
    here.insert(keys[i].clone(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINI: &str = r#"
name = "mini"
[protocol]
trials = 10
[[sphere]]
name = "a"
position = [-0.24, 0.08, -0.04]
"#;

    fn load(text: &str) -> Result<Experiment, ConfigError> {
        Experiment::from_text(text, "t.toml", None, &RunChoice::default())
    }

    #[test]
    fn minimal_file_gets_every_default() {
        let x = load(MINI).unwrap();
        assert_eq!(x.file.protocol.trials_per_epoch, 1);
        assert_eq!(x.file.protocol.max_steps, 60);
        assert_eq!(x.file.expert, ExpertParams::default());
        assert_eq!(x.selector, SelectorKind::MGrail);
        // The resolved file reloads to the same configuration.
        let again = load(&x.to_toml()).unwrap();
        assert_eq!(again.file, x.file);
    }

    #[test]
    fn errors_name_the_file_and_the_key() {
        let e = load(&MINI.replace("position", "radiuss = 1\nposition"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.toml: key `sphere[0].radiuss`"), "{e}");
        assert!(e.contains("unknown field"), "{e}");

        let e = load(&MINI.replace("trials = 10", "trials = \"ten\""))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.toml: key `protocol.trials`"), "{e}");

        let e = load(&MINI.replace("[protocol]", "[protocol"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.toml: line 3"), "{e}");

        let e = load(&format!("{MINI}\n[selector]\ntau = -1\n"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.toml: key `selector.tau`"), "{e}");

        let e = load(&format!("{MINI}\n[expert]\nreplay = 101\n"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.toml: key `expert.replay`"), "{e}");

        for (section, key) in [
            ("[competence]\nunlit_cost = 2", "competence.unlit_cost"),
            ("[competence]\nnoise_floor = -1", "competence.noise_floor"),
            ("[competence]\nnoise_floor = 11", "competence.noise_floor"),
            ("[competence]\nnoise_floor = nan", "competence.noise_floor"),
            (
                "[competence]\nsettle_above = -0.1",
                "competence.settle_above",
            ),
            (
                "[competence]\nsettle_above = 1.5",
                "competence.settle_above",
            ),
            (
                "[competence]\nsettle_above = nan",
                "competence.settle_above",
            ),
        ] {
            let e = load(&format!("{MINI}\n{section}\n"))
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(&format!("t.toml: key `{key}`")), "{e}");
        }

        // A removed setting is an unknown key, named.
        let e = load(&format!("{MINI}\n[selector]\nepoch_clock = true\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("epoch_clock"), "{e}");

        let e = load(&MINI.replace("[protocol]", "bogus = 1\n[protocol]"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bogus"), "{e}");

        let e = load(&MINI.replace(
            "position = [-0.24, 0.08, -0.04]",
            "position = [-0.24, 0.08]",
        ))
        .unwrap_err();
        assert!(e.to_string().contains("sphere[0].position"), "{e}");
        assert!(!e.to_string().contains('\n'), "one line: {e}");
    }

    #[test]
    fn a_preset_sits_under_the_file_and_set_and_is_recorded() {
        use crate::agent::competence::Measure;
        let paper = RunChoice {
            preset: Some(Preset::Paper),
            ..Default::default()
        };
        let x = Experiment::from_text(MINI, "t.toml", None, &paper).unwrap();
        assert_eq!(x.file.competence.progress, Measure::Step);
        assert_eq!((x.file.selector.planning, x.file.expert.replay), (0, 0));
        assert_eq!(x.file.run.as_ref().unwrap().preset, Preset::Paper);
        // The resolved file read back is the same run, and names its preset.
        let again = Experiment::from_text(&x.to_toml(), "c.toml", None, &Default::default());
        assert_eq!(again.unwrap().file, x.file);
        // Named in the file's [run]; the file's own keys and --set win.
        let file = format!("{MINI}\n[selector]\ntau = 0.2\n")
            .replace("[protocol]", "[run]\npreset = \"paper\"\n[protocol]");
        let set = RunChoice {
            set: vec!["selector.alpha=0.4".into()],
            ..Default::default()
        };
        let x = Experiment::from_text(&file, "t.toml", None, &set).unwrap();
        let s = &x.file.selector;
        assert_eq!((s.tau, s.alpha, s.planning), (0.2, 0.4, 0));
        // The command line's preset wins over the file's.
        let default = RunChoice {
            preset: Some(Preset::Default),
            ..Default::default()
        };
        let x = Experiment::from_text(&file, "t.toml", None, &default).unwrap();
        assert_eq!(x.file.selector.planning, 10);
        let bad = MINI.replace("[protocol]", "[run]\npreset = \"fast\"\n[protocol]");
        let e = Experiment::from_text(&bad, "t.toml", None, &Default::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("t.toml: key `run.preset`: unknown preset `fast`"),
            "{e}"
        );
    }

    #[test]
    fn overrides_and_command_line_choices() {
        let choice = RunChoice {
            selector: Some(SelectorKind::Grail),
            seed: Some(9),
            trials: Some(3),
            set: vec![
                "selector.tau=0.5".into(),
                "expert.centres_per_joint=4".into(),
            ],
            ..Default::default()
        };
        let x = Experiment::from_text(MINI, "t.toml", None, &choice).unwrap();
        assert_eq!(
            (x.selector, x.seed, x.file.protocol.trials),
            (SelectorKind::Grail, 9, 3)
        );
        assert_eq!(x.file.selector.tau, 0.5);
        assert_eq!(x.file.expert.centres_per_joint, 4);
        let arrays = RunChoice {
            set: vec![
                "sphere.a.position=[-0.2, 0.1, 0.0]".into(),
                "sphere[0].radius=0.04".into(),
            ],
            ..Default::default()
        };
        let x = Experiment::from_text(MINI, "t.toml", None, &arrays).unwrap();
        assert_eq!(x.file.spheres[0].position, [-0.2, 0.1, 0.0]);
        assert_eq!(x.file.spheres[0].radius, Some(0.04));
        for (set, says) in [
            ("sphere.zz.position=[0,0,0]", "no entry `zz`"),
            ("sphere[3].radius=0.1", "no entry `3`"),
            ("sphere.a=1", "names an entry"),
            ("context[0].p=0.5", "no `[[context]]` entries"),
            ("context.cf.p=0.5", "no `[[context]]` entries"),
            ("competence.model=table", "unknown field `model`"),
            ("sphere[0.radius=1", "`sphere[0` is not a key"),
            (
                "protocol=[1, 2]",
                "must be a table (a `[protocol]` section)",
            ),
            ("sphere[a].radius=1", "`sphere[a]` is not a key"),
            ("sphere]0.radius=1", "malformed key"),
            ("selector..tau=1", "empty or malformed key"),
        ] {
            let bad = RunChoice {
                set: vec![set.into()],
                ..Default::default()
            };
            let e = Experiment::from_text(MINI, "t.toml", None, &bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains(says), "{set}: {e}");
        }
        let bad = RunChoice {
            set: vec!["selector.nope=1".into()],
            ..Default::default()
        };
        let e = Experiment::from_text(MINI, "t.toml", None, &bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("selector.nope"), "{e}");
        // A `[run]` with one key, in the file or set alone, takes the other's default.
        let one = Experiment::from_text(
            &format!("{MINI}[run]\nselector = \"grail\"\n"),
            "t.toml",
            None,
            &RunChoice::default(),
        )
        .unwrap();
        assert_eq!((one.selector, one.seed), (SelectorKind::Grail, 1));
        let set = RunChoice {
            set: vec!["run.seed=5".into()],
            ..Default::default()
        };
        let x = Experiment::from_text(MINI, "t.toml", None, &set).unwrap();
        assert_eq!((x.selector, x.seed), (SelectorKind::MGrail, 5));
    }

    /// Every scenario file shipped under assets/scenarios (the two
    /// experiments, the examples, the held-out checks) loads and passes the
    /// checks, and all of them place the six spheres where the two
    /// experiments do: one layout, so results compare across scenarios.
    #[test]
    fn every_shipped_scenario_loads_on_the_one_layout() {
        fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    files(&p, out);
                } else if p.extension().is_some_and(|x| x == "toml") {
                    out.push(p);
                }
            }
        }
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios");
        let mut found = Vec::new();
        files(&root, &mut found);
        found.sort();
        let layout = |x: &Experiment| {
            let mut l: Vec<(String, [f64; 3])> = x
                .file
                .spheres
                .iter()
                .map(|s| (s.name.clone(), s.position))
                .collect();
            l.sort_by(|a, b| a.0.cmp(&b.0));
            l
        };
        let reference = layout(
            &Experiment::load(&root.join("interdependent.toml"), &RunChoice::default()).unwrap(),
        );
        // The two experiments, three examples and seven held-out checks.
        let held_out = found
            .iter()
            .filter(|f| f.parent().is_some_and(|d| d.ends_with("held_out")));
        assert_eq!(held_out.count(), 7, "{found:?}");
        assert!(found.len() >= 12, "{found:?}");
        assert_eq!(reference.len(), 6);
        for f in &found {
            let x = Experiment::load(f, &RunChoice::default())
                .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            assert_eq!(layout(&x), reference, "{}", f.display());
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]

        /// Arbitrary edits of a valid file are accepted or refused with a
        /// one-line error naming the file; never a panic.
        #[test]
        fn arbitrary_files_never_panic(cut in 0usize..200, junk in "[a-z\\[\\]=\"!0-9.,\n -]{0,40}") {
            let cut = cut.min(MINI.len());
            let text = format!("{}{}{}", &MINI[..cut], junk, &MINI[cut..]);
            if let Err(e) = Experiment::from_text(&text, "p.toml", None, &RunChoice::default()) {
                let line = e.to_string();
                proptest::prop_assert!(line.starts_with("p.toml: "), "{}", line);
                proptest::prop_assert!(!line.contains('\n'), "{}", line);
            }
        }
    }
}
