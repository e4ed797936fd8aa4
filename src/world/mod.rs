//! The world: an iCub arm in front of spheres that light up when touched.
//!
//! The world owns the arm's joint state, which spheres are on, the context
//! features, and a rapier3d sensor world for touch. It advances one control
//! step per command. It knows nothing of goals, experts or selectors: it only
//! reports which spheres lit up.

pub mod activation;
pub mod robot;
pub mod scenario;
pub mod touch;

use crate::rng::{Rng, RngState};
use activation::{Precondition, apply_touches};
use nalgebra::Vector3;
use rand::Rng as _;
use robot::{ACTIVE_JOINTS, Joints};
use scenario::Redraw;
pub use scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use touch::TouchSensor;

/// What the selector sees of the world: context features and sphere bits.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct WorldState {
    pub context: Vec<bool>,
    pub on: Vec<bool>,
}

impl WorldState {
    /// The state as one bit pattern: context features first, then spheres.
    pub fn key(&self) -> u64 {
        self.context
            .iter()
            .chain(&self.on)
            .enumerate()
            .fold(0, |k, (i, &b)| k | (u64::from(b) << i))
    }

    /// Compact text form, e.g. `cf=1|a=0,b=1`; used in `trials.csv`.
    pub fn label(&self) -> String {
        let bits = |v: &[bool]| {
            v.iter()
                .map(|&b| if b { '1' } else { '0' })
                .collect::<String>()
        };
        if self.context.is_empty() {
            bits(&self.on)
        } else {
            format!("{}|{}", bits(&self.context), bits(&self.on))
        }
    }
}

/// Everything of a world that changes as it runs (checkpoints): the arm,
/// the spheres and contexts, the last touches and the random stream. The
/// touch sensor keeps nothing between steps and is not part of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldSnapshot {
    q: Joints,
    on: Vec<bool>,
    context: Vec<bool>,
    touched: Vec<bool>,
    lit: Vec<usize>,
    rng: RngState,
}

pub struct World {
    pub scenario: Arc<Scenario>,
    preconditions: Vec<Precondition>,
    q: Joints,
    on: Vec<bool>,
    context: Vec<bool>,
    touch: TouchSensor,
    touched: Vec<bool>,
    lit: Vec<usize>,
    rng: Rng,
    max_step_angle: f64,
}

impl World {
    /// A world with every sphere off, every context off and the arm at home.
    pub fn new(scenario: Arc<Scenario>, rng: Rng) -> Self {
        let q = scenario.arm.home;
        let spheres: Vec<_> = scenario
            .spheres
            .iter()
            .map(|s| (s.position, s.radius))
            .collect();
        let touch = TouchSensor::new(
            scenario.params.hand_radius,
            &scenario.arm.hand(&q),
            &spheres,
        );
        let n = scenario.spheres.len();
        World {
            preconditions: scenario
                .spheres
                .iter()
                .map(|s| s.requires.clone())
                .collect(),
            q,
            on: vec![false; n],
            context: vec![false; scenario.contexts.len()],
            touch,
            touched: vec![false; n],
            lit: Vec::new(),
            rng,
            max_step_angle: scenario.params.max_joint_speed * scenario.params.dt,
            scenario,
        }
    }

    pub fn snapshot(&self) -> WorldSnapshot {
        WorldSnapshot {
            q: self.q,
            on: self.on.clone(),
            context: self.context.clone(),
            touched: self.touched.clone(),
            lit: self.lit.clone(),
            rng: RngState::of(&self.rng),
        }
    }

    /// Go on from `s`; refused if it has another number of spheres or
    /// context features than this world.
    pub fn restore(&mut self, s: WorldSnapshot) -> Result<(), String> {
        if s.on.len() != self.on.len()
            || s.touched.len() != self.on.len()
            || s.context.len() != self.context.len()
        {
            return Err(format!(
                "the saved world has {} spheres and {} context features, this one {} and {}",
                s.on.len(),
                s.context.len(),
                self.on.len(),
                self.context.len()
            ));
        }
        self.set_joints(s.q);
        self.on = s.on;
        self.context = s.context;
        self.touched = s.touched;
        self.lit = s.lit;
        self.rng = s.rng.rng();
        Ok(())
    }

    /// Start of an epoch: every sphere off, the context features drawn per
    /// epoch drawn again.
    pub fn begin_epoch(&mut self) {
        self.on.fill(false);
        self.draw_contexts(Redraw::Epoch);
    }

    fn draw_contexts(&mut self, when: Redraw) {
        for (c, spec) in self.context.iter_mut().zip(&self.scenario.contexts) {
            if spec.every == when {
                *c = self.rng.random::<f64>() < spec.p;
            }
        }
    }

    /// Start of a training trial: the features drawn per trial drawn again,
    /// then the arm placed at home.
    pub fn begin_trial(&mut self) {
        self.draw_contexts(Redraw::Trial);
        self.place_arm();
    }

    /// The arm at home plus a small uniform jitter (the evaluation places
    /// the world itself and calls only this).
    pub fn place_arm(&mut self) {
        let jitter = self.scenario.params.home_jitter_deg.to_radians();
        let mut q = self.scenario.arm.home;
        for v in q.iter_mut() {
            *v += jitter * (2.0 * self.rng.random::<f64>() - 1.0);
        }
        self.set_joints(q);
    }

    /// Put the world in a given state (the evaluation harness does this).
    pub fn place(&mut self, context: &[bool], on: &[bool]) {
        self.context.copy_from_slice(context);
        self.on.copy_from_slice(on);
    }

    /// Move the arm to `q` (clamped to the limits) without stepping.
    pub fn set_joints(&mut self, mut q: Joints) {
        self.scenario.arm.clamp(&mut q);
        self.q = q;
    }

    /// One control step: joint velocities `action` in [-1, 1] (times the
    /// maximum joint speed), then touch. Returns the spheres touched with
    /// their precondition holding (they are on from now on).
    pub fn step(&mut self, action: &[f64; ACTIVE_JOINTS]) -> &[usize] {
        let mut q = self.q;
        for (v, a) in q.iter_mut().zip(action) {
            let a = if a.is_finite() {
                a.clamp(-1.0, 1.0)
            } else {
                0.0
            };
            *v += a * self.max_step_angle;
        }
        self.set_joints(q);
        let hand = self.scenario.arm.hand(&self.q);
        self.touch.sense(&hand, &mut self.touched);
        apply_touches(
            &self.preconditions,
            &self.context,
            &mut self.on,
            &self.touched,
            &mut self.lit,
        );
        &self.lit
    }

    pub fn joints(&self) -> Joints {
        self.q
    }

    /// The expert's input: joint angles scaled to [0, 1] over the limits.
    pub fn proprioception(&self) -> Joints {
        self.scenario.arm.normalise(&self.q)
    }

    pub fn hand(&self) -> Vector3<f64> {
        self.scenario.arm.hand(&self.q)
    }

    pub fn state(&self) -> WorldState {
        WorldState {
            context: self.context.clone(),
            on: self.on.clone(),
        }
    }

    /// Spheres the hand touched in the last step, lit or not.
    pub fn touched(&self) -> &[bool] {
        &self.touched
    }

    pub fn is_on(&self, sphere: usize) -> bool {
        self.on[sphere]
    }

    /// Does `sphere`'s precondition hold right now?
    pub fn precondition_holds(&self, sphere: usize) -> bool {
        self.preconditions[sphere].holds(&self.context, &self.on)
    }

    pub fn spheres(&self) -> usize {
        self.on.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;
    use scenario::{ContextSpec, SphereSpec, WorldParams};

    fn world(contexts: Vec<ContextSpec>, spheres: &[(&str, [f64; 3], &[&str])]) -> World {
        let spheres = spheres
            .iter()
            .map(|(n, p, r)| SphereSpec {
                name: n.to_string(),
                position: *p,
                radius: None,
                requires: r.iter().map(|s| s.to_string()).collect(),
            })
            .collect();
        let s = Scenario::build(
            contexts,
            spheres,
            WorldParams::default(),
            robot::Arm::icub(),
        )
        .unwrap();
        World::new(Arc::new(s), stream(7, "world"))
    }

    /// Drive the hand to a sphere by moving straight in joint space to a
    /// posture found by search (test scaffolding, never used by the agent).
    fn posture_touching(w: &World, p: [f64; 3]) -> Joints {
        let arm = &w.scenario.arm;
        let target = Vector3::from(p);
        let mut best = (f64::MAX, arm.home);
        let n: usize = 16;
        for i in 0..n.pow(4) {
            let mut q = [0.0; 4];
            let mut r = i;
            for j in 0..4 {
                q[j] =
                    arm.lower[j] + (arm.upper[j] - arm.lower[j]) * (r % n) as f64 / (n - 1) as f64;
                r /= n;
            }
            let d = (arm.hand(&q) - target).norm();
            if d < best.0 {
                best = (d, q);
            }
        }
        assert!(best.0 < 0.05, "test posture search failed: {}", best.0);
        best.1
    }

    const A: [f64; 3] = [-0.24, 0.08, -0.04];
    const B: [f64; 3] = [-0.29, 0.18, -0.03];

    #[test]
    fn touch_lights_a_sphere_and_it_stays_on_until_the_epoch_ends() {
        let mut w = world(vec![], &[("a", A, &[]), ("b", B, &["a"])]);
        w.begin_epoch();
        let qa = posture_touching(&w, A);
        let qb = posture_touching(&w, B);
        // b first: its precondition (a on) is false, so nothing lights.
        w.set_joints(qb);
        assert!(w.step(&[0.0; 4]).is_empty());
        assert!(!w.is_on(1));
        // a lights; moving away keeps it on.
        w.set_joints(qa);
        assert_eq!(w.step(&[0.0; 4]), &[0]);
        w.begin_trial();
        w.step(&[0.0; 4]);
        assert!(w.is_on(0));
        // Now b's precondition holds: touching b lights it (a side effect of any goal).
        w.set_joints(qb);
        assert_eq!(w.step(&[0.0; 4]), &[1]);
        assert_eq!(w.state().on, vec![true, true]);
        // A new epoch resets every sphere.
        w.begin_epoch();
        assert_eq!(w.state().on, vec![false, false]);
    }

    #[test]
    fn context_gates_activation_and_is_resampled_each_epoch() {
        let cf = vec![ContextSpec {
            name: "cf".into(),
            p: 0.5,
            every: Default::default(),
        }];
        let mut w = world(cf, &[("a", A, &["cf"])]);
        let qa = posture_touching(&w, A);
        let mut seen = [0usize; 2];
        for _ in 0..400 {
            w.begin_epoch();
            let cf_on = w.state().context[0];
            seen[usize::from(cf_on)] += 1;
            w.set_joints(qa);
            let lit = !w.step(&[0.0; 4]).is_empty();
            assert_eq!(lit, cf_on);
        }
        // p = 0.5 over 400 draws: both values come up often.
        assert!(seen[0] > 150 && seen[1] > 150, "{seen:?}");
    }

    #[test]
    fn commands_are_clamped_and_limits_hold() {
        let mut w = world(vec![], &[("a", A, &[])]);
        w.begin_trial();
        let q0 = w.joints();
        w.step(&[10.0, f64::NAN, -10.0, 0.0]);
        let q1 = w.joints();
        let step = 0.5 * 0.1;
        assert!((q1[0] - q0[0] - step).abs() < 1e-12);
        assert_eq!(q1[1], q0[1]);
        for _ in 0..200 {
            w.step(&[1.0, 1.0, 1.0, 1.0]);
        }
        assert_eq!(w.joints(), w.scenario.arm.upper);
        assert!(w.proprioception().iter().all(|v| (v - 1.0).abs() < 1e-12));
    }

    #[test]
    fn state_key_and_label() {
        let s = WorldState {
            context: vec![true],
            on: vec![false, true],
        };
        assert_eq!(s.key(), 0b101);
        assert_eq!(s.label(), "1|01");
    }
}
