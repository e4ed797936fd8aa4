//! Scenarios: which spheres and context features a world has, and what each
//! sphere needs before it lights up.
//!
//! This file holds the world's part of a scenario file (`[[context]]`,
//! `[[sphere]]`, `[world]`) and the checks that make a scenario meaningful:
//! names unique and known, requirements free of cycles and contradictions,
//! every sphere reachable by the arm. Errors name the key that is wrong; the
//! loader in `experiment::config` adds the file name.

use super::activation::{Atom, Literal, Precondition};
use super::robot::{ACTIVE_JOINTS, Arm, Joints};
use serde::{Deserialize, Serialize};

/// A context feature: on with probability `p`, drawn again at the start of
/// every epoch (the default) or of every trial.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContextSpec {
    pub name: String,
    pub p: f64,
    /// When the feature is drawn again: `"epoch"` or `"trial"`.
    #[serde(default)]
    pub every: Redraw,
}

/// When a context feature is drawn again.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Redraw {
    #[default]
    Epoch,
    Trial,
}

/// A sphere as written in a scenario file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    pub name: String,
    /// Centre in the robot's root frame, metres.
    pub position: [f64; 3],
    /// Radius in metres; `world.sphere_radius` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Literals that must hold for a touch to light the sphere: a sphere or
    /// context name, `!` negates.
    #[serde(default)]
    pub requires: Vec<String>,
}

/// Physical and control parameters of the world (`[world]`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct WorldParams {
    /// Control period, seconds.
    pub dt: f64,
    /// Joint speed at a normalised command of 1, rad/s.
    pub max_joint_speed: f64,
    /// Radius of the hand collider, metres.
    pub hand_radius: f64,
    /// Default sphere radius, metres.
    pub sphere_radius: f64,
    /// Each trial starts at home plus a uniform offset of up to this, per joint, degrees.
    pub home_jitter_deg: f64,
    /// Robot description file, relative to the scenario file; the shipped iCub arm when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
}

impl Default for WorldParams {
    fn default() -> Self {
        WorldParams {
            dt: 0.1,
            max_joint_speed: 0.5,
            hand_radius: 0.02,
            sphere_radius: 0.03,
            home_jitter_deg: 2.0,
            robot: None,
        }
    }
}

/// A sphere ready for the world: requirements resolved to indices.
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    pub name: String,
    pub position: [f64; 3],
    pub radius: f64,
    pub requires: Precondition,
}

/// A checked scenario: what the world is made of.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub contexts: Vec<ContextSpec>,
    pub spheres: Vec<Sphere>,
    pub params: WorldParams,
    pub arm: Arm,
    /// Per goal, the fewest trials of one epoch that can light it (1 for a
    /// goal with no sphere among its requirements), and the state those
    /// trials leave the world in just before the last one: the evaluation
    /// sets the world up in it. See [`feasibility`].
    pub reach: Vec<Reach>,
}

/// How a goal can be lit within one epoch.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// Trials one epoch needs to light the goal: one per sphere lit on the way, plus its own.
    pub trials: usize,
    /// Context bits and sphere bits at the start of the goal's own trial.
    pub context: Vec<bool>,
    pub on: Vec<bool>,
}

/// What is wrong with a scenario, and at which key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("key `{key}`: {message}")]
pub struct ScenarioError {
    pub key: String,
    pub message: String,
}

fn err(key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        key: key.into(),
        message: message.into(),
    }
}

impl Scenario {
    /// Check and resolve a scenario's world part.
    pub fn build(
        contexts: Vec<ContextSpec>,
        spheres: Vec<SphereSpec>,
        params: WorldParams,
        arm: Arm,
    ) -> Result<Scenario, ScenarioError> {
        check_params(&params)?;
        if spheres.is_empty() {
            return Err(err("sphere", "a scenario needs at least one [[sphere]]"));
        }
        if spheres.len() + contexts.len() > 63 {
            return Err(err(
                "sphere",
                "at most 63 spheres and context features together",
            ));
        }
        let mut names: Vec<&str> = Vec::new();
        for (i, c) in contexts.iter().enumerate() {
            check_name(&c.name, &format!("context[{i}].name"), &names)?;
            names.push(&c.name);
            if !(0.0..=1.0).contains(&c.p) {
                return Err(err(
                    format!("context[{i}].p"),
                    format!("probability {} is not in [0, 1]", c.p),
                ));
            }
        }
        for (i, s) in spheres.iter().enumerate() {
            check_name(&s.name, &format!("sphere[{i}].name"), &names)?;
            names.push(&s.name);
        }
        let atom_of = |name: &str| -> Option<Atom> {
            if let Some(i) = contexts.iter().position(|c| c.name == name) {
                return Some(Atom::Context(i));
            }
            spheres
                .iter()
                .position(|s| s.name == name)
                .map(Atom::Sphere)
        };
        let mut resolved = Vec::with_capacity(spheres.len());
        for (i, s) in spheres.iter().enumerate() {
            let key = format!("sphere[{i}].requires");
            let mut literals = Vec::new();
            for text in &s.requires {
                let (negated, name) = match text.strip_prefix('!') {
                    Some(rest) => (true, rest.trim()),
                    None => (false, text.trim()),
                };
                let atom = atom_of(name).ok_or_else(|| {
                    err(&key, format!("sphere `{}` requires `{text}`, but no sphere or context is named `{name}`", s.name))
                })?;
                literals.push(Literal { atom, negated });
            }
            let requires = Precondition(literals);
            if requires.witness(contexts.len(), spheres.len()).is_none() {
                return Err(err(
                    &key,
                    format!("sphere `{}` requires a literal and its negation", s.name),
                ));
            }
            let radius = s.radius.unwrap_or(params.sphere_radius);
            if !(radius > 0.0 && radius.is_finite()) {
                return Err(err(
                    format!("sphere[{i}].radius"),
                    format!("radius {radius} must be positive"),
                ));
            }
            if s.position.iter().any(|v| !v.is_finite()) {
                return Err(err(
                    format!("sphere[{i}].position"),
                    "coordinates must be finite numbers",
                ));
            }
            resolved.push(Sphere {
                name: s.name.clone(),
                position: s.position,
                radius,
                requires,
            });
        }
        if let Some(cycle) = find_cycle(&resolved) {
            let path: Vec<&str> = cycle.iter().map(|&i| resolved[i].name.as_str()).collect();
            let first = cycle[0];
            return Err(err(
                format!("sphere[{first}].requires"),
                format!("requirement cycle {} -> {}", path.join(" -> "), path[0]),
            ));
        }
        for (i, s) in resolved.iter().enumerate() {
            if let Some(closest) = unreachable(&arm, s, params.hand_radius) {
                return Err(err(
                    format!("sphere[{i}].position"),
                    format!(
                        "sphere `{}` at {:?} is out of the arm's reach (closest hand approach {:.3} m from its centre, touch needs {:.3} m)",
                        s.name,
                        s.position,
                        closest,
                        s.radius + params.hand_radius
                    ),
                ));
            }
        }
        let mut reach = Vec::with_capacity(resolved.len());
        for (i, s) in resolved.iter().enumerate() {
            match feasibility(&contexts, &resolved, i) {
                Some(r) => reach.push(r),
                None => {
                    return Err(err(
                        format!("sphere[{i}].requires"),
                        format!(
                            "sphere `{}` can never light up: no order of lighting spheres within one epoch meets its requirements {:?} with the context drawn {}",
                            s.name,
                            spheres[i].requires,
                            if contexts.iter().any(|c| c.every == Redraw::Trial) {
                                "as given (per epoch or per trial)"
                            } else {
                                "once per epoch"
                            }
                        ),
                    ));
                }
            }
        }
        Ok(Scenario {
            contexts,
            spheres: resolved,
            params,
            arm,
            reach,
        })
    }

    pub fn sphere_names(&self) -> Vec<String> {
        self.spheres.iter().map(|s| s.name.clone()).collect()
    }

    pub fn context_names(&self) -> Vec<String> {
        self.contexts.iter().map(|c| c.name.clone()).collect()
    }
}

fn check_params(p: &WorldParams) -> Result<(), ScenarioError> {
    let positive = [
        ("world.dt", p.dt),
        ("world.max_joint_speed", p.max_joint_speed),
        ("world.hand_radius", p.hand_radius),
        ("world.sphere_radius", p.sphere_radius),
    ];
    for (key, v) in positive {
        if !(v > 0.0 && v.is_finite()) {
            return Err(err(key, format!("{v} must be a positive number")));
        }
    }
    if !(p.home_jitter_deg >= 0.0 && p.home_jitter_deg.is_finite()) {
        return Err(err("world.home_jitter_deg", "must be zero or positive"));
    }
    Ok(())
}

fn check_name(name: &str, key: &str, taken: &[&str]) -> Result<(), ScenarioError> {
    let ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if !ok {
        return Err(err(
            key,
            format!("name `{name}` must be non-empty ASCII letters, digits, `_` or `-`"),
        ));
    }
    if taken.contains(&name) {
        return Err(err(key, format!("name `{name}` is used twice")));
    }
    Ok(())
}

/// Can `goal` ever light up, and how soonest? A breadth-first search over
/// the sets of spheres lit so far in an epoch, for every value of the
/// features drawn per epoch (a feature drawn per trial may take either value
/// its probability allows in each trial). Spheres only turn on within an
/// epoch, so a requirement `!x` rules out every path that lit `x`. The
/// answer is the shortest sequence of trials, each lighting one sphere,
/// that ends with the goal lit; `None` when there is none. Scenarios with
/// more than 2^16 reachable sets per context are not searched exhaustively
/// (they are accepted, with the goal's own requirements as its setup).
pub fn feasibility(contexts: &[ContextSpec], spheres: &[Sphere], goal: usize) -> Option<Reach> {
    const LIMIT: usize = 1 << 16;
    let (nc, ns) = (contexts.len(), spheres.len());
    let per_epoch: Vec<usize> = (0..nc)
        .filter(|&i| contexts[i].every == Redraw::Epoch)
        .collect();
    let drawable = |i: usize, v: bool| {
        if v {
            contexts[i].p > 0.0
        } else {
            contexts[i].p < 1.0
        }
    };
    // Can sphere `s` light with per-epoch contexts `ctx` and spheres `on`?
    // Returns the context of that trial (per-trial features as `s` needs them).
    let lights = |s: usize, ctx: &[bool], on: &[bool]| -> Option<Vec<bool>> {
        let mut trial = ctx.to_vec();
        for l in &spheres[s].requires.0 {
            match l.atom {
                Atom::Sphere(j) if on[j] == l.negated => return None,
                Atom::Context(i) if contexts[i].every == Redraw::Trial => {
                    if !drawable(i, !l.negated) {
                        return None;
                    }
                    trial[i] = !l.negated;
                }
                Atom::Context(i) if ctx[i] == l.negated => return None,
                _ => {}
            }
        }
        Some(trial)
    };
    let mut best: Option<Reach> = None;
    // Per-epoch assignments in order of how many features are on (fewest first).
    let mut assignments: Vec<u64> = (0..1u64 << per_epoch.len().min(16)).collect();
    assignments.sort_by_key(|m| m.count_ones());
    for mask in assignments {
        let mut ctx = vec![false; nc];
        for (b, &i) in per_epoch.iter().enumerate() {
            ctx[i] = mask >> b & 1 == 1;
        }
        for (i, c) in ctx.iter_mut().enumerate() {
            // Per-trial features and certain ones take the value they can be drawn with.
            if contexts[i].every == Redraw::Trial && !drawable(i, false) {
                *c = true;
            }
        }
        if !per_epoch.iter().all(|&i| drawable(i, ctx[i])) {
            continue;
        }
        let start = vec![false; ns];
        let mut seen = std::collections::HashSet::from([start.clone()]);
        let mut frontier = vec![start];
        let mut depth = 0;
        'search: while !frontier.is_empty() && best.as_ref().is_none_or(|b| depth + 1 < b.trials) {
            for on in &frontier {
                if let Some(trial) = lights(goal, &ctx, on) {
                    best = Some(Reach {
                        trials: depth + 1,
                        context: trial,
                        on: on.clone(),
                    });
                    break 'search;
                }
            }
            let mut next = Vec::new();
            for on in &frontier {
                for s in (0..ns).filter(|&s| s != goal && !on[s]) {
                    if lights(s, &ctx, on).is_some() {
                        let mut lit = on.clone();
                        lit[s] = true;
                        if seen.insert(lit.clone()) {
                            next.push(lit);
                        }
                    }
                }
            }
            if seen.len() > LIMIT {
                let (context, on) = spheres[goal].requires.witness(nc, ns)?;
                return Some(Reach {
                    trials: 1 + on.iter().filter(|&&b| b).count(),
                    context,
                    on,
                });
            }
            frontier = next;
            depth += 1;
        }
    }
    best
}

/// A cycle in the sphere-requires-sphere graph, as sphere indices, if any.
fn find_cycle(spheres: &[Sphere]) -> Option<Vec<usize>> {
    // 0 = unvisited, 1 = on the current path, 2 = done.
    fn visit(
        i: usize,
        spheres: &[Sphere],
        mark: &mut [u8],
        path: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        mark[i] = 1;
        path.push(i);
        for l in &spheres[i].requires.0 {
            if let Atom::Sphere(j) = l.atom {
                if mark[j] == 1 {
                    let start = path.iter().position(|&k| k == j).unwrap_or(0);
                    return Some(path[start..].to_vec());
                }
                if mark[j] == 0
                    && let Some(c) = visit(j, spheres, mark, path)
                {
                    return Some(c);
                }
            }
        }
        path.pop();
        mark[i] = 2;
        None
    }
    let mut mark = vec![0u8; spheres.len()];
    for i in 0..spheres.len() {
        if mark[i] == 0 {
            let mut path = Vec::new();
            if let Some(c) = visit(i, spheres, &mut mark, &mut path) {
                return Some(c);
            }
        }
    }
    None
}

/// `None` when some posture within the joint limits touches the sphere;
/// otherwise the closest approach of the hand to its centre found by a grid
/// search of the joint space followed by local refinement.
pub fn unreachable(arm: &Arm, sphere: &Sphere, hand_radius: f64) -> Option<f64> {
    const GRID: usize = 9;
    let target = nalgebra::Vector3::from(sphere.position);
    let touch = sphere.radius + hand_radius;
    let dist = |q: &Joints| (arm.hand(q) - target).norm();
    let mut best_q = arm.home;
    let mut best = dist(&best_q);
    let mut q = [0.0; ACTIVE_JOINTS];
    for idx in 0..GRID.pow(ACTIVE_JOINTS as u32) {
        let mut rest = idx;
        for j in 0..ACTIVE_JOINTS {
            let k = rest % GRID;
            rest /= GRID;
            q[j] = arm.lower[j] + (arm.upper[j] - arm.lower[j]) * k as f64 / (GRID - 1) as f64;
        }
        let d = dist(&q);
        if d < best {
            best = d;
            best_q = q;
        }
    }
    // Coordinate descent from the best grid point, halving the step.
    let mut step = 0.5 * (arm.upper[0] - arm.lower[0]) / GRID as f64;
    while step > 1e-4 && best >= touch {
        let mut improved = false;
        for j in 0..ACTIVE_JOINTS {
            for sign in [-1.0, 1.0] {
                let mut c = best_q;
                c[j] += sign * step;
                arm.clamp(&mut c);
                let d = dist(&c);
                if d < best {
                    best = d;
                    best_q = c;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    (best >= touch).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(name: &str, position: [f64; 3], requires: &[&str]) -> SphereSpec {
        SphereSpec {
            name: name.into(),
            position,
            radius: None,
            requires: requires.iter().map(|s| s.to_string()).collect(),
        }
    }

    fn build(
        contexts: Vec<ContextSpec>,
        spheres: Vec<SphereSpec>,
    ) -> Result<Scenario, ScenarioError> {
        Scenario::build(contexts, spheres, WorldParams::default(), Arm::icub())
    }

    const A: [f64; 3] = [-0.24, 0.08, -0.04];
    const B: [f64; 3] = [-0.29, 0.18, -0.03];
    const C: [f64; 3] = [-0.23, 0.30, -0.03];

    #[test]
    fn resolves_names_and_negation() {
        // Drawn per trial: a (needs !cf) and then b (needs a and cf) can both light.
        let cf = vec![ContextSpec {
            name: "cf".into(),
            p: 0.5,
            every: Redraw::Trial,
        }];
        let s = build(
            cf,
            vec![sphere("a", A, &["!cf"]), sphere("b", B, &["a", "cf"])],
        )
        .unwrap();
        assert_eq!(
            s.spheres[0].requires.0,
            vec![Literal {
                atom: Atom::Context(0),
                negated: true
            }]
        );
        assert_eq!(s.spheres[1].requires.0.len(), 2);
    }

    #[test]
    fn refuses_unknown_names_cycles_and_contradictions() {
        let e = build(vec![], vec![sphere("a", A, &["zz"])]).unwrap_err();
        assert_eq!(e.key, "sphere[0].requires");
        assert!(e.message.contains("`zz`"), "{e}");

        let e = build(
            vec![],
            vec![
                sphere("a", A, &["c"]),
                sphere("b", B, &["a"]),
                sphere("c", C, &["b"]),
            ],
        )
        .unwrap_err();
        assert!(e.message.contains("cycle a -> c -> b -> a"), "{e}");

        let e = build(vec![], vec![sphere("a", A, &["a"])]).unwrap_err();
        assert!(e.message.contains("cycle"), "{e}");

        let e = build(
            vec![],
            vec![sphere("a", A, &[]), sphere("b", B, &["a", "!a"])],
        )
        .unwrap_err();
        assert!(e.message.contains("negation"), "{e}");

        let e = build(vec![], vec![sphere("a", A, &[]), sphere("a", B, &[])]).unwrap_err();
        assert_eq!(e.key, "sphere[1].name");
    }

    fn context(name: &str, p: f64, every: Redraw) -> ContextSpec {
        ContextSpec {
            name: name.into(),
            p,
            every,
        }
    }

    #[test]
    fn feasibility_finds_the_shortest_way_to_light_each_goal() {
        // c needs cf, f needs c, a needs f: three trials for a, set up with cf and c, f on.
        let (a, c, f) = (A, B, C);
        let chain = |a_needs: &[&str], every| {
            build(
                vec![context("cf", 0.5, every)],
                vec![
                    sphere("a", a, a_needs),
                    sphere("c", c, &["cf"]),
                    sphere("f", f, &["c"]),
                ],
            )
        };
        let s = chain(&["f"], Redraw::Epoch).unwrap();
        let trials: Vec<usize> = s.reach.iter().map(|r| r.trials).collect();
        assert_eq!(trials, vec![3, 1, 2]);
        assert_eq!(s.reach[0].context, vec![true]);
        assert_eq!(s.reach[0].on, vec![false, true, true]);
        assert_eq!(s.reach[1].on, vec![false, false, false]);
        // a also needs !cf: impossible with cf drawn per epoch ...
        let e = chain(&["f", "!cf"], Redraw::Epoch).unwrap_err();
        assert_eq!(e.key, "sphere[0].requires");
        assert!(e.message.contains("can never light up"), "{e}");
        // ... possible when cf is drawn again every trial.
        let s = chain(&["f", "!cf"], Redraw::Trial).unwrap();
        assert_eq!(s.reach[0].trials, 3);
        assert_eq!(s.reach[0].context, vec![false]);
        // A feature that is never on closes the chain.
        let e = build(
            vec![context("cf", 0.0, Redraw::Epoch)],
            vec![sphere("a", a, &[]), sphere("c", c, &["cf"])],
        )
        .unwrap_err();
        assert_eq!(e.key, "sphere[1].requires");
        // Spheres stay lit: a needs b off but c, which a needs, needs b on.
        let e = build(
            vec![],
            vec![
                sphere("a", a, &["c", "!b"]),
                sphere("b", [-0.28, 0.10, 0.06], &[]),
                sphere("c", c, &["b"]),
            ],
        )
        .unwrap_err();
        assert_eq!(e.key, "sphere[0].requires");
        // The evaluation set-up for f in the plain chain is c on, not f's bare requirement.
        let s = build(
            vec![],
            vec![
                sphere("a", a, &["f"]),
                sphere("c", c, &[]),
                sphere("f", f, &["c"]),
            ],
        )
        .unwrap();
        assert_eq!(s.reach[0].on, vec![false, true, true]);
    }

    #[test]
    fn refuses_out_of_reach_spheres_and_bad_probabilities() {
        let e = build(vec![], vec![sphere("far", [-1.0, 0.2, 0.0], &[])]).unwrap_err();
        assert_eq!(e.key, "sphere[0].position");
        assert!(e.message.contains("out of the arm's reach"), "{e}");
        let e = build(
            vec![ContextSpec {
                name: "cf".into(),
                p: 1.5,
                every: Default::default(),
            }],
            vec![sphere("a", A, &[])],
        )
        .unwrap_err();
        assert_eq!(e.key, "context[0].p");
    }

    #[test]
    fn the_reference_spheres_are_reachable() {
        let arm = Arm::icub();
        for p in [
            A,
            B,
            C,
            [-0.28, 0.10, 0.06],
            [-0.28, 0.20, 0.09],
            [-0.24, 0.31, 0.09],
        ] {
            let s = Sphere {
                name: "x".into(),
                position: p,
                radius: 0.03,
                requires: Precondition::default(),
            };
            assert_eq!(unreachable(&arm, &s, 0.02), None, "{p:?}");
        }
    }
}
