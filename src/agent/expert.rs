//! An expert: the actor-critic learner that owns one goal.
//!
//! CACLA (Van Hasselt & Wiering, 2007) on a normalised Gaussian radial basis
//! grid over the arm's joint angles, with a linear critic and a linear actor.
//! The expert sees only proprioception (joint angles scaled to [0, 1]), never
//! where its sphere is: it learns that from reward alone, 1 when its goal
//! lights up and 0 otherwise. Exploration is Ornstein–Uhlenbeck noise on the
//! joint-velocity command, which wanders far enough from home to find
//! spheres that white noise of the same scale rarely reaches.
//!
//! Per control step:
//! 1. `act`: features φ(s), mean action μ = clip(W φ), action a = clip(μ + n).
//! 2. `learn`: δ = r + γ V(s') − V(s) (no bootstrap at success);
//!    critic v += α_c δ φ(s); if δ > 0 (the action did better than expected)
//!    the actor moves its mean towards the action: W += α_a (a − μ) φ(s)ᵀ.
//!
//! With `replay` = k > 0 (30 by default; 0 is the paper's online learner), a
//! trial that ends in success is learned k times more, its steps taken
//! again from the last to the first with the same update: the few
//! successes of a goal that can light only in rare states are consolidated
//! rather than outweighed by the many trials in which it could not.

use crate::rng::{Rng, RngState};
use crate::world::robot::{ACTIVE_JOINTS, Joints};
use nalgebra::{DMatrix, DVector};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Every hyperparameter of an expert (`[expert]` in a scenario file).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ExpertParams {
    /// Radial basis centres per joint; the grid has this to the 4th features.
    pub centres_per_joint: usize,
    /// Gaussian width as a fraction of the spacing between centres.
    pub width: f64,
    /// Critic learning rate (features are normalised to sum to 1).
    pub critic_rate: f64,
    /// Actor learning rate.
    pub actor_rate: f64,
    /// Discount per control step: faster reaches are worth more.
    pub gamma: f64,
    /// Ornstein–Uhlenbeck noise: n ← decay · n + scale · ε, ε ~ N(0, 1).
    pub noise_decay: f64,
    pub noise_scale: f64,
    /// Replays of a successful trial: after its last step, its steps are
    /// learned this many times more, last to first. 0 (the paper) learns
    /// each step once, online; the default is 30.
    pub replay: usize,
}

impl Default for ExpertParams {
    fn default() -> Self {
        ExpertParams {
            centres_per_joint: 5,
            width: 1.0,
            critic_rate: 0.2,
            actor_rate: 0.2,
            gamma: 0.95,
            noise_decay: 0.8,
            noise_scale: 0.3,
            replay: 30,
        }
    }
}

impl ExpertParams {
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if !(2..=12).contains(&self.centres_per_joint) {
            return Err((
                "expert.centres_per_joint",
                "must be between 2 and 12".into(),
            ));
        }
        for (k, v) in [
            ("expert.width", self.width),
            ("expert.critic_rate", self.critic_rate),
            ("expert.actor_rate", self.actor_rate),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err((k, format!("{v} must be a positive number")));
            }
        }
        for (k, v) in [
            ("expert.gamma", self.gamma),
            ("expert.noise_decay", self.noise_decay),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Err((k, format!("{v} must be in [0, 1)")));
            }
        }
        if !(self.noise_scale >= 0.0 && self.noise_scale.is_finite()) {
            return Err(("expert.noise_scale", "must be zero or positive".into()));
        }
        if self.replay > MAX_REPLAY {
            return Err((
                "expert.replay",
                format!("{} is more than {MAX_REPLAY}", self.replay),
            ));
        }
        Ok(())
    }
}

/// The most replays of a successful trial `expert.replay` accepts.
pub const MAX_REPLAY: usize = 100;

/// One learned step of the current trial, kept for replay. Its next
/// observation is the next step's `obs` (a trial acts from where its last
/// step went), and only a trial's last step can be its success.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Step {
    obs: Joints,
    action: [f64; ACTIVE_JOINTS],
    reward: f64,
}

/// A normalised Gaussian grid over [0, 1]^4. Because the Gaussians are
/// separable, so is the normalisation: each feature is a product of
/// per-joint normalised activations.
#[derive(Debug, Clone)]
struct RbfGrid {
    n: usize,
    inv_two_sigma2: f64,
}

impl RbfGrid {
    fn new(n: usize, width: f64) -> Self {
        let spacing = 1.0 / (n - 1) as f64;
        let sigma = width * spacing;
        RbfGrid {
            n,
            inv_two_sigma2: 1.0 / (2.0 * sigma * sigma),
        }
    }

    fn len(&self) -> usize {
        self.n.pow(ACTIVE_JOINTS as u32)
    }

    fn features(&self, x: &Joints, out: &mut DVector<f64>) {
        let n = self.n;
        let mut per_joint = [[0.0f64; 12]; ACTIVE_JOINTS];
        for (j, g) in per_joint.iter_mut().enumerate() {
            let mut sum = 0.0;
            for (k, gk) in g.iter_mut().take(n).enumerate() {
                let d = x[j] - k as f64 / (n - 1) as f64;
                *gk = (-d * d * self.inv_two_sigma2).exp();
                sum += *gk;
            }
            for gk in g.iter_mut().take(n) {
                *gk /= sum;
            }
        }
        let out = out.as_mut_slice();
        let mut i = 0;
        for a in &per_joint[0][..n] {
            for b in &per_joint[1][..n] {
                let ab = a * b;
                for c in &per_joint[2][..n] {
                    let abc = ab * c;
                    for d in &per_joint[3][..n] {
                        out[i] = abc * d;
                        i += 1;
                    }
                }
            }
        }
    }
}

/// What an expert has learned and where its noise and random stream stand
/// (checkpoints; the working memory of a step is not part of it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExpertState {
    actor: Vec<f64>,
    critic: Vec<f64>,
    noise: [f64; ACTIVE_JOINTS],
    action: [f64; ACTIVE_JOINTS],
    has_step: bool,
    /// The trial's steps so far (kept only under `replay`).
    steps: Vec<Step>,
    obs: Joints,
    rng: RngState,
}

/// The learner for one goal.
#[derive(Debug, Clone)]
pub struct Expert {
    params: ExpertParams,
    grid: RbfGrid,
    actor: DMatrix<f64>,
    critic: DVector<f64>,
    noise: [f64; ACTIVE_JOINTS],
    rng: Rng,
    // Working memory of the current step (no allocation on the hot path).
    phi: DVector<f64>,
    phi_next: DVector<f64>,
    /// The observation whose features `phi_next` holds, if it still does:
    /// the next `act` is usually at the observation `learn` just took the
    /// features of, and takes them over instead of computing them again.
    phi_next_of: Option<Joints>,
    mean: DVector<f64>,
    diff: DVector<f64>,
    action: [f64; ACTIVE_JOINTS],
    has_step: bool,
    /// The trial's learned steps, for `replay` (empty otherwise), and the
    /// observation of the last `act`.
    steps: Vec<Step>,
    obs: Joints,
    /// Working memory of a replay: each step's features, computed once for
    /// all its passes (they depend on the step's observation only).
    replayed: Vec<DVector<f64>>,
}

impl Expert {
    pub fn new(params: &ExpertParams, rng: Rng) -> Self {
        let grid = RbfGrid::new(params.centres_per_joint, params.width);
        let f = grid.len();
        Expert {
            params: params.clone(),
            actor: DMatrix::zeros(ACTIVE_JOINTS, f),
            critic: DVector::zeros(f),
            noise: [0.0; ACTIVE_JOINTS],
            rng,
            phi: DVector::zeros(f),
            phi_next: DVector::zeros(f),
            phi_next_of: None,
            mean: DVector::zeros(ACTIVE_JOINTS),
            diff: DVector::zeros(ACTIVE_JOINTS),
            action: [0.0; ACTIVE_JOINTS],
            has_step: false,
            steps: Vec::new(),
            obs: [0.0; ACTIVE_JOINTS],
            replayed: Vec::new(),
            grid,
        }
    }

    pub fn state(&self) -> ExpertState {
        ExpertState {
            actor: self.actor.as_slice().to_vec(),
            critic: self.critic.as_slice().to_vec(),
            noise: self.noise,
            action: self.action,
            has_step: self.has_step,
            steps: self.steps.clone(),
            obs: self.obs,
            rng: RngState::of(&self.rng),
        }
    }

    /// Go on from `state`; refused if its sizes do not fit this expert's
    /// features (another `expert.centres_per_joint`).
    pub fn restore(&mut self, state: ExpertState) -> Result<(), String> {
        let f = self.grid.len();
        if state.critic.len() != f || state.actor.len() != ACTIVE_JOINTS * f {
            return Err(format!(
                "the saved expert has {} features, this one {f}",
                state.critic.len()
            ));
        }
        self.actor = DMatrix::from_vec(ACTIVE_JOINTS, f, state.actor);
        self.critic = DVector::from_vec(state.critic);
        self.noise = state.noise;
        self.action = state.action;
        self.has_step = state.has_step;
        self.steps = state.steps;
        self.phi_next_of = None;
        self.obs = state.obs;
        self.rng = state.rng.rng();
        // Saved between `act` and `learn`: the step's features and mean are
        // working memory, not saved, so take them again from its observation.
        if self.has_step {
            self.grid.features(&self.obs, &mut self.phi);
            self.mean.gemv(1.0, &self.actor, &self.phi, 0.0);
        }
        Ok(())
    }

    /// A new trial: the noise process restarts at zero.
    pub fn begin_trial(&mut self) {
        self.noise = [0.0; ACTIVE_JOINTS];
        self.has_step = false;
        self.steps.clear();
    }

    /// The command for proprioception `obs`, with exploration noise when `explore`.
    pub fn act(&mut self, obs: &Joints, explore: bool) -> [f64; ACTIVE_JOINTS] {
        let scale = self.params.noise_scale;
        self.obs = *obs;
        match self.phi_next_of.take() {
            Some(seen) if seen == *obs => std::mem::swap(&mut self.phi, &mut self.phi_next),
            _ => self.grid.features(obs, &mut self.phi),
        }
        self.mean.gemv(1.0, &self.actor, &self.phi, 0.0);
        for j in 0..ACTIVE_JOINTS {
            let mu = self.mean[j].clamp(-1.0, 1.0);
            let a = if explore {
                let eps: f64 = StandardNormal.sample(&mut self.rng);
                self.noise[j] = self.params.noise_decay * self.noise[j] + scale * eps;
                mu + self.noise[j]
            } else {
                mu
            };
            self.action[j] = a.clamp(-1.0, 1.0);
        }
        self.has_step = true;
        self.action
    }

    /// Learn from the outcome of the last `act`: reward, the next
    /// proprioception, and whether the trial ended in success (no bootstrap).
    pub fn learn(&mut self, reward: f64, next_obs: &Joints, success: bool) {
        if !self.has_step {
            return;
        }
        if !success {
            self.grid.features(next_obs, &mut self.phi_next);
            self.phi_next_of = Some(*next_obs);
        }
        // Out of `self` for the update's borrow (a pointer swap, no copy).
        let phi = std::mem::replace(&mut self.phi, DVector::zeros(0));
        let next = std::mem::replace(&mut self.phi_next, DVector::zeros(0));
        self.update(&phi, (!success).then_some(&next), reward);
        (self.phi, self.phi_next) = (phi, next);
        self.has_step = false;
        if self.params.replay == 0 {
            return;
        }
        self.steps.push(Step {
            obs: self.obs,
            action: self.action,
            reward,
        });
        if success {
            let steps = std::mem::take(&mut self.steps);
            let mut phis = std::mem::take(&mut self.replayed);
            let f = self.grid.len();
            if phis.len() < steps.len() {
                phis.resize(steps.len(), DVector::zeros(f));
            }
            for (s, phi) in steps.iter().zip(phis.iter_mut()) {
                self.grid.features(&s.obs, phi);
            }
            let last = steps.len() - 1;
            for _ in 0..self.params.replay {
                // Last to first: a step's next observation is the next
                // step's, replayed just before it; the last step succeeded.
                for (i, s) in steps.iter().enumerate().rev() {
                    self.mean.gemv(1.0, &self.actor, &phis[i], 0.0);
                    self.action = s.action;
                    self.update(&phis[i], phis[..=last].get(i + 1), s.reward);
                }
            }
            // Keep the buffers' room for the next trial.
            self.steps = steps;
            self.steps.clear();
            self.replayed = phis;
        }
    }

    /// One CACLA update of the step with features `phi`, mean in `mean` and
    /// action in `action`; `next` holds the features of where it went, or
    /// is `None` after a success (no bootstrap).
    fn update(&mut self, phi: &DVector<f64>, next: Option<&DVector<f64>>, reward: f64) {
        let v = self.critic.dot(phi);
        let target = match next {
            None => reward,
            Some(next) => reward + self.params.gamma * self.critic.dot(next),
        };
        let delta = target - v;
        self.critic.axpy(self.params.critic_rate * delta, phi, 1.0);
        if delta > 0.0 {
            for j in 0..ACTIVE_JOINTS {
                self.diff[j] = self.action[j] - self.mean[j];
            }
            // W += α_a (a − μ) φᵀ
            self.actor.ger(self.params.actor_rate, &self.diff, phi, 1.0);
        }
    }

    /// The critic's estimate of the value of `obs`.
    pub fn value(&mut self, obs: &Joints) -> f64 {
        self.grid.features(obs, &mut self.phi_next);
        self.phi_next_of = Some(*obs);
        self.critic.dot(&self.phi_next)
    }

    pub fn feature_count(&self) -> usize {
        self.grid.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    #[test]
    fn features_are_normalised_and_peak_at_the_nearest_centre() {
        let grid = RbfGrid::new(5, 1.0);
        let mut phi = DVector::zeros(grid.len());
        grid.features(&[0.0, 0.25, 0.5, 1.0], &mut phi);
        assert!((phi.sum() - 1.0).abs() < 1e-12);
        let (imax, _) = phi
            .iter()
            .enumerate()
            .fold((0, 0.0), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
        // Index of centres (0, 1, 2, 4) in row-major order over 5 per joint.
        assert_eq!(imax, (5 + 2) * 5 + 4);
    }

    /// The paper's online expert: each step learned once.
    fn online() -> ExpertParams {
        ExpertParams {
            replay: 0,
            ..ExpertParams::default()
        }
    }

    #[test]
    fn critic_moves_towards_the_reward_and_actor_towards_good_actions() {
        let mut e = Expert::new(&online(), stream(1, "e"));
        let s = [0.5; 4];
        e.begin_trial();
        let a = e.act(&s, true);
        assert!(a.iter().all(|v| v.abs() <= 1.0));
        e.learn(1.0, &s, true);
        // δ = 1 and V(s) moves by α_c · |φ|² towards 1; the mean moves towards a.
        let v = e.value(&s);
        assert!(v > 0.0 && v < 1.0, "{v}");
        let greedy = e.act(&s, false);
        for j in 0..4 {
            assert!(greedy[j] * a[j] > 0.0 || a[j] == 0.0, "{greedy:?} vs {a:?}");
        }
    }

    #[test]
    fn no_actor_update_on_negative_td_error() {
        let mut e = Expert::new(&online(), stream(1, "e"));
        let s = [0.3; 4];
        e.begin_trial();
        e.act(&s, true);
        e.learn(1.0, &s, true);
        let before = e.act(&s, false);
        // A failure from a state with positive value: δ < 0, actor unchanged.
        e.act(&s, true);
        e.learn(0.0, &[0.9; 4], false);
        assert_eq!(e.act(&s, false), before);
    }

    #[test]
    fn a_successful_trial_is_replayed_last_step_first() {
        let params = ExpertParams {
            replay: 1,
            ..ExpertParams::default()
        };
        let (s0, s1, s2) = ([0.2; 4], [0.4, 0.5, 0.6, 0.7], [0.9; 4]);
        let mut e = Expert::new(&params, stream(1, "e"));
        // Greedy with a zero actor: every action is 0 = the mean, so only
        // the critic learns, and its updates can be written out.
        e.begin_trial();
        e.act(&s0, false);
        e.learn(0.0, &s1, false);
        e.act(&s1, false);
        e.learn(1.0, &s2, true);
        let grid = RbfGrid::new(5, 1.0);
        let phi = |x: &Joints| {
            let mut p = DVector::zeros(grid.len());
            grid.features(x, &mut p);
            p
        };
        let (p0, p1, p2) = (phi(&s0), phi(&s1), phi(&s2));
        let (a, g) = (params.critic_rate, params.gamma);
        // v += α (r + γ v·φ′ − v·φ) φ, without the bootstrap at a success.
        let learn =
            |v: &mut DVector<f64>, p: &DVector<f64>, r: f64, next: Option<&DVector<f64>>| {
                let d = r + next.map_or(0.0, |q| g * v.dot(q)) - v.dot(p);
                *v += p * (a * d);
            };
        // Online: s0 (bootstraps on s1), then s1 (success); then the replay,
        // last step first: s1, then s0.
        let mut v = DVector::zeros(grid.len());
        learn(&mut v, &p0, 0.0, Some(&p1));
        learn(&mut v, &p1, 1.0, None);
        learn(&mut v, &p1, 1.0, None);
        learn(&mut v, &p0, 0.0, Some(&p1));
        assert!((e.value(&s0) - v.dot(&p0)).abs() < 1e-12);
        assert!((e.value(&s1) - v.dot(&p1)).abs() < 1e-12);
        // With replay 0 nothing is replayed.
        let mut plain = Expert::new(&online(), stream(1, "e"));
        plain.begin_trial();
        plain.act(&s1, false);
        plain.learn(1.0, &s2, true);
        assert!((plain.value(&s1) - a * p1.dot(&p1)).abs() < 1e-12);
        // A success from s1 (learned once, replayed once), then a failure
        // from s1 that bootstraps on s2: learned once only.
        let mut failed = Expert::new(&params, stream(1, "e"));
        failed.begin_trial();
        failed.act(&s1, false);
        failed.learn(1.0, &s2, true);
        failed.begin_trial();
        failed.act(&s1, false);
        failed.learn(0.0, &s2, false);
        let mut v = DVector::zeros(grid.len());
        learn(&mut v, &p1, 1.0, None);
        learn(&mut v, &p1, 1.0, None);
        learn(&mut v, &p1, 0.0, Some(&p2));
        assert!((failed.value(&s1) - v.dot(&p1)).abs() < 1e-12);
    }

    #[test]
    fn replay_moves_the_actor_further_towards_a_successful_action() {
        let replayed = ExpertParams {
            replay: 3,
            ..ExpertParams::default()
        };
        let s = [0.5; 4];
        let after = |params: &ExpertParams| {
            let mut e = Expert::new(params, stream(4, "e"));
            e.begin_trial();
            let a = e.act(&s, true);
            e.learn(1.0, &s, true);
            (a, e.act(&s, false))
        };
        let (a, once) = after(&online());
        let (a3, thrice) = after(&replayed);
        assert_eq!(a, a3, "the same stream explores the same way");
        let dist = |m: [f64; 4]| (0..4).map(|j| (a[j] - m[j]).powi(2)).sum::<f64>();
        assert!(
            dist(thrice) < dist(once),
            "{thrice:?} vs {once:?} towards {a:?}"
        );
    }

    /// A default expert on stream `seed` after one successful step, so
    /// that its actor's mean depends on the features.
    fn after_a_success(seed: u64) -> Expert {
        let mut e = Expert::new(&ExpertParams::default(), stream(seed, "e"));
        e.begin_trial();
        e.act(&[0.2; 4], true);
        e.learn(1.0, &[0.2; 4], true);
        e
    }

    #[test]
    fn features_taken_over_from_learn_or_value_are_those_of_the_observation() {
        let mut e = after_a_success(4);
        let (s1, s2, s3) = (
            [0.1, 0.7, 0.3, 0.5],
            [0.6, 0.2, 0.9, 0.4],
            [0.8, 0.8, 0.1, 0.3],
        );
        // The act after each of these reuses or recomputes the features; a
        // copy restored from the same state (nothing cached) computes them.
        let fresh = |e: &Expert, obs: &Joints| {
            let mut f = Expert::new(&ExpertParams::default(), stream(4, "e"));
            f.restore(e.state()).unwrap();
            f.act(obs, false)
        };
        e.begin_trial();
        e.act(&s1, true);
        e.learn(0.0, &s2, false);
        let want = fresh(&e, &s2);
        assert_ne!(want, [0.0; 4]);
        assert_eq!(e.act(&s2, false), want, "at the observation learn saw");
        e.learn(0.0, &s3, false);
        let want = fresh(&e, &s1);
        assert_eq!(e.act(&s1, false), want, "at another observation");
        e.value(&s3);
        let want = fresh(&e, &s3);
        assert_eq!(e.act(&s3, false), want, "at the observation value saw");
        e.value(&s2);
        let want = fresh(&e, &s1);
        assert_eq!(e.act(&s1, false), want, "after value at another");
    }

    #[test]
    fn an_expert_saved_between_act_and_learn_learns_as_if_never_saved() {
        let mut e = after_a_success(5);
        e.begin_trial();
        let s1 = [0.1, 0.7, 0.3, 0.5];
        e.act(&s1, true);
        let mut copy = Expert::new(&ExpertParams::default(), stream(9, "other"));
        copy.restore(e.state()).unwrap();
        let s2 = [0.6, 0.2, 0.9, 0.4];
        e.learn(0.5, &s2, false);
        copy.learn(0.5, &s2, false);
        assert_eq!(copy.state(), e.state());
        assert_eq!(copy.act(&s2, true), e.act(&s2, true));
    }

    #[test]
    fn greedy_acting_is_deterministic_and_noise_free() {
        let mut e = Expert::new(&ExpertParams::default(), stream(3, "e"));
        assert_eq!(e.act(&[0.1, 0.2, 0.3, 0.4], false), [0.0; 4]);
    }
}
