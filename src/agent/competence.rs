//! Competence and the intrinsic motivation it gives.
//!
//! The competence of goal g in state s is an exponential moving average of
//! trial outcomes: C[s][g] ← C[s][g] + β (outcome − C[s][g]). The intrinsic
//! reward of a trial is the improvement it made, im = C_after − C_before =
//! β (outcome − C_before): large while a goal is being learned, fading once
//! it is mastered, zero where it keeps failing from zero. GRAIL sees a single
//! state; C-GRAIL and M-GRAIL see the state at trial start.
//!
//! Competence is kept per bit pattern, as in the paper
//! ([`estimate`](super::estimate)). Where the table meets a (state, goal) pair for the first time its
//! competence must start somewhere (`[competence] prior`; a linear model's
//! ):
//! - `zero` (the paper's plain version): at 0. A goal already mastered in
//!   other states then pays a burst of intrinsic reward, β (1 − 0) for its
//!   first success, in every new combination of the other spheres, and a
//!   goal that is impossible in the new state looks exactly like one not yet
//!   tried (both earn 0).
//! - `best`: at the goal's best competence in the states already seen. The
//!   expert's skill does not depend on which other spheres are lit, so a
//!   mastered goal earns nothing new in a new state, and failing where the
//!   goal is impossible shows as a negative improvement.
//!
//! What a trial's intrinsic reward measures (`[competence] progress`):
//! - `step` (the paper): the step im = β (outcome − C_before) the trial
//!   made in its own (state, goal) pair.
//! - `skill` (the default): the progress of the goal's *skill*, pooled over
//!   the states where the goal has lit before: a fast (β) and a slow
//!   (`beta_slow`) average of those outcomes, im = fast − slow. Two
//!   corrections ride on it, both documented options:
//!   - the *noise floor* z (`noise_floor`, default 2): the part of
//!     fast − slow that a goal of steady success rate would show by chance,
//!     z times its stationary spread ([`chance_spread`]), counts as no
//!     progress, so a mastered goal's noise no longer drowns the first
//!     successes of a goal just found;
//!   - the *unlit cost* κ (`unlit_cost`, default 0.1): a failure from a
//!     state where the goal has never lit pays −κ · skill, so a goal mastered
//!     elsewhere that cannot light here looks futile, and one never lit
//!     anywhere costs nothing to explore.
//!
//! `noise_floor = 0` and `unlit_cost = 0` give the skill measure without
//! either correction. A third is *settling* (`settle_above`, default 0.8; 0: off): once the
//! fast average reaches the threshold the slow one follows at the fast
//! rate, so a goal just mastered stops paying sooner.

use super::estimate::{Estimates, View};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// `[competence]` in a scenario file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CompetenceParams {
    /// Rate of the competence moving average (0.1; the fast average of
    /// the skill under `progress = "skill"`).
    pub beta: f64,
    /// Use |im| instead of the signed improvement (the default; `false` is
    /// the paper's plain version). Signed, a goal impossible in a state
    /// (im exactly 0) beats a mastered goal whose noisy im drifts below 0.
    pub absolute: bool,
    /// Where the competence of a (state, goal) met for the first time starts.
    pub prior: Prior,
    /// What a trial's intrinsic reward measures: the step the trial made in
    /// the (state, goal) pair's competence (`step`, the paper), or the
    /// progress of the goal's skill pooled over the states where it has lit
    /// before (`skill`, the default).
    pub progress: Measure,
    /// `progress = "skill"`: rate of the slow average of the skill
    /// (`beta` is the fast one).
    pub beta_slow: f64,
    /// `progress = "skill"`: what a failed trial from a state where the goal
    /// has never lit from pays, as a share of the goal's skill elsewhere (its fast
    /// average): im = −`unlit_cost` · skill, signed whatever `absolute`
    /// says (κ = β is the loss a competence started at that skill would show
    /// after the failure). 0.1 by default; 0: nothing, so the selector
    /// cannot tell a goal impossible here from one not yet learned. With a cost, a
    /// goal whose expert has mastered it elsewhere and that fails here looks
    /// futile, while a goal never lit anywhere (skill 0) costs nothing to
    /// explore.
    pub unlit_cost: f64,
    /// `progress = "skill"`: z. The part of fast − slow within z standard
    /// deviations of what a goal of steady success rate p would show by
    /// chance (p read from the slow average, see [`chance_spread`]) counts
    /// as no progress: im = sign(d) · max(0, |d| − z · sd). 2 by default;
    /// 0: off. In [0, 10]; ignored under `progress = "step"`. Because the
    /// relative temperature divides by the running mean of |im|, the floor
    /// also sharpens the choice, not only the signal (the two were not
    /// measured apart). Without it a mastered goal whose expert succeeds 85 % of the
    /// time pays |fast − slow| ≈ 0.06 a trial for ever, as much as the first
    /// success of a goal just found (β (1 − 0) ≈ 0.09), so the goal that is
    /// actually being learned does not stand out.
    pub noise_floor: f64,
    /// `progress = "skill"`: once a trial leaves the goal's fast average at
    /// or above this skill, the slow average moves at the fast rate β on
    /// that trial instead of `beta_slow`. 0.8 by default; 0: off. A
    /// goal at its expert's ceiling has nothing left to learn, yet its slow
    /// average, which lags the fast one by ~1/`beta_slow` of its trials,
    /// keeps fast − slow large: without settling a goal just mastered pays
    /// for a hundred trials more. Below the threshold nothing changes, so a
    /// slow goal still rising keeps the full signal that a larger
    /// `beta_slow` would cut. The fast average reads training
    /// outcomes, exploration noise included, so a mastered goal's sits at
    /// 0.6–1.0 (experiment 1, trials after 3000: a 0.96–1.0, b, c and d
    /// 0.75–0.87, e and f 0.60–0.82), often under the evaluation's greedy
    /// 0.9. In [0, 1].
    pub settle_above: f64,
}

/// The stationary standard deviation of fast − slow for a goal of steady
/// success rate `p`, the averages' rates `beta` and `beta_slow` (once both
/// averages have forgotten their start): for i.i.d. outcomes of variance
/// p (1 − p), two exponential moving averages of rates a and b have
/// variances p(1 − p) a / (2 − a) and p(1 − p) b / (2 − b), and covariance
/// p(1 − p) a b / (a + b − a b).
pub fn chance_spread(p: f64, beta: f64, beta_slow: f64) -> f64 {
    let (a, b) = (beta, beta_slow);
    let p = p.clamp(0.0, 1.0);
    // Var(fast − slow) per unit of outcome variance p (1 − p).
    let per_unit = a / (2.0 - a) + b / (2.0 - b) - 2.0 * a * b / (a + b - a * b);
    (p * (1.0 - p) * per_unit.max(0.0)).sqrt()
}

/// What the intrinsic reward of a trial measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Measure {
    /// im = C_after − C_before = β (outcome − C_before), per (state, goal),
    /// as in the paper. Its mean is the rise of the success rate per trial
    /// of the pair (about 0.005 for an expert that needs 200 trials), its
    /// noise β·√(p(1−p)) (0.12 at p = 0.8, β = 0.3): |im| mostly measures
    /// the noise, and a table spreads each goal's trials over every pattern
    /// of the other spheres.
    Step,
    /// The expert sees only the arm, so its skill does not depend on which
    /// other spheres are lit; the state only decides whether the goal can
    /// light at all. So: a (state, goal) pair is *achieved* once the goal
    /// has lit from that state, and every trial from an achieved pair (or
    /// that achieves it) moves two averages of the goal's outcomes, a fast
    /// one (rate β) and a slow one (`beta_slow`). im = fast − slow, the
    /// skill gained over the last ~1/β_slow such trials; 0 from a pair
    /// never achieved unless `unlit_cost` charges it (not yet possible, or
    /// impossible: without the cost the selector cannot
    /// tell). A steady goal pays 0 on average however noisy it is, and the
    /// signal pools every trial of the goal instead of one pattern's.
    Skill,
}

/// The starting competence of a (state, goal) pair met for the first time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Prior {
    /// 0, as in the paper.
    Zero,
    /// The goal's highest competence in any state already seen (0 if none).
    Best,
}

impl Default for CompetenceParams {
    fn default() -> Self {
        CompetenceParams {
            beta: 0.1,
            absolute: true,
            prior: Prior::Best,
            progress: Measure::Skill,
            beta_slow: 0.01,
            unlit_cost: 0.1,
            noise_floor: 2.0,
            settle_above: 0.8,
        }
    }
}

impl CompetenceParams {
    /// The first parameter out of its range, by key, with why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if !(self.beta > 0.0 && self.beta <= 1.0) {
            return Err((
                "competence.beta",
                format!("{} must be in (0, 1]", self.beta),
            ));
        }
        if !(self.beta_slow > 0.0 && self.beta_slow < self.beta) {
            return Err((
                "competence.beta_slow",
                format!("{} must be in (0, competence.beta)", self.beta_slow),
            ));
        }
        if !(self.unlit_cost >= 0.0 && self.unlit_cost <= 1.0) {
            return Err((
                "competence.unlit_cost",
                format!("{} must be in [0, 1]", self.unlit_cost),
            ));
        }
        if !(self.noise_floor >= 0.0 && self.noise_floor <= 10.0) {
            return Err((
                "competence.noise_floor",
                format!("{} must be in [0, 10]", self.noise_floor),
            ));
        }
        if !(self.settle_above >= 0.0 && self.settle_above <= 1.0) {
            return Err((
                "competence.settle_above",
                format!("{} must be in [0, 1]", self.settle_above),
            ));
        }
        Ok(())
    }
}

/// The success rate at which a goal counts as learned: the skill at which
/// [`Competence::learned`] says so, and the default of the evaluation's
/// threshold (`evaluation.learned`).
pub const LEARNED_SKILL: f64 = 0.9;

/// What one trial did to competence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    pub before: f64,
    pub after: f64,
    /// The intrinsic reward of the trial.
    pub im: f64,
}

/// C[state][goal]; a table entry not yet measured reads as its prior.
#[derive(Debug, Clone)]
pub struct Competence {
    params: CompetenceParams,
    estimates: Estimates,
    skill: Skill,
}

/// What `progress = "skill"` keeps (empty otherwise).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Skill {
    /// (state key, goal) pairs from which the goal has lit.
    achieved: BTreeSet<(u64, usize)>,
    /// Per goal: the fast and the slow average of its outcomes from achieved pairs.
    fast: Vec<f64>,
    slow: Vec<f64>,
    /// Per goal: whether it has lit from any state (kept whatever the
    /// measure: [`Competence::ever_lit`] reads it for every pair the
    /// novelty bonus prices, so it is kept apart from `achieved`).
    lit: Vec<bool>,
}

impl Skill {
    /// Whether `goal` has lit from the state keyed `key`.
    fn lit_from(&self, key: u64, goal: usize) -> bool {
        self.achieved.contains(&(key, goal))
    }

    /// What a failure of `goal` from `view`, where it has never lit,
    /// costs ([`CompetenceParams::unlit_cost`]).
    fn unlit_cost(&self, params: &CompetenceParams, goal: usize) -> f64 {
        params.unlit_cost * self.fast[goal]
    }

    fn record_success(&mut self, view: &View, goal: usize) {
        self.achieved.insert((view.key, goal));
        self.lit[goal] = true;
    }
}

/// One outcome folded into `goal`'s skill: the fast and the slow average
/// after it, and the gain it shows, sign(d) · max(0, |d| − floor), d the
/// fast average minus the slow one (the slow one at the fast rate once
/// the fast one has reached `settle_above`).
fn skill_step(params: &CompetenceParams, k: &Skill, goal: usize, outcome: f64) -> (f64, f64, f64) {
    let (beta, beta_slow) = (params.beta, params.beta_slow);
    let fast = k.fast[goal] + beta * (outcome - k.fast[goal]);
    let settled = params.settle_above > 0.0 && fast >= params.settle_above;
    let slow_rate = if settled { beta } else { beta_slow };
    let slow = k.slow[goal] + slow_rate * (outcome - k.slow[goal]);
    let d = fast - slow;
    // The steady rate p is read from the slow average; with z = 0 the
    // floor is 0 and sign(d)·|d| is d, bit for bit.
    let floor = params.noise_floor * chance_spread(slow, beta, beta_slow);
    (fast, slow, d.signum() * (d.abs() - floor).max(0.0))
}

/// Everything competence has measured (checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompetenceState {
    estimates: Estimates,
    skill: Skill,
}

impl Competence {
    /// What has been measured so far (for checkpoints).
    pub fn state(&self) -> CompetenceState {
        CompetenceState {
            estimates: self.estimates.clone(),
            skill: self.skill.clone(),
        }
    }

    /// Put back what [`Competence::state`] gave.
    pub fn restore(&mut self, state: CompetenceState) {
        self.estimates = state.estimates;
        self.skill = state.skill;
    }

    pub fn new(params: &CompetenceParams, goals: usize) -> Self {
        Competence {
            params: params.clone(),
            estimates: Estimates::new(goals),
            skill: Skill {
                achieved: BTreeSet::new(),
                fast: vec![0.0; goals],
                slow: vec![0.0; goals],
                lit: vec![false; goals],
            },
        }
    }

    pub fn get(&self, view: &View, goal: usize) -> f64 {
        self.estimates.get(view, goal, self.prior(goal))
    }

    /// Whether `goal` has lit from any state so far.
    pub fn ever_lit(&self, goal: usize) -> bool {
        self.skill.lit[goal]
    }

    /// Whether `goal` has lit from the state whose competence key is `key`.
    pub fn lit_from(&self, key: u64, goal: usize) -> bool {
        self.skill.lit_from(key, goal)
    }

    /// Whether `goal` counts as learned: under `progress = "skill"` its
    /// skill has reached [`LEARNED_SKILL`]; under `step`, which keeps no
    /// skill, once it has lit at all.
    pub fn learned(&self, goal: usize) -> bool {
        match self.params.progress {
            Measure::Skill => self.skill.fast[goal] >= LEARNED_SKILL,
            Measure::Step => self.ever_lit(goal),
        }
    }

    /// The competence a (state, goal) pair not yet measured starts from.
    pub fn prior(&self, goal: usize) -> f64 {
        match self.params.prior {
            Prior::Zero => 0.0,
            Prior::Best => self.estimates.best_entry(goal),
        }
    }

    /// What a trial of `goal` from `view` would pay now, in expectation
    /// over its outcome at the goal's present skill, where the goal is
    /// taken to be able to light (`progress = "skill"` only; `None`
    /// elsewhere, and under `step`). The gain is pooled over the goal's
    /// trials from every state where it lights, so it is as true of a state
    /// visited long ago as of the last one: M-GRAIL's planning reads it.
    pub fn expected_gain(&self, view: &View, goal: usize) -> Option<f64> {
        if self.params.progress != Measure::Skill || !self.skill.lit_from(view.key, goal) {
            return None;
        }
        let paid = |outcome: f64| {
            let (_, _, gain) = skill_step(&self.params, &self.skill, goal, outcome);
            if self.params.absolute {
                gain.abs()
            } else {
                gain
            }
        };
        let p = self.skill.fast[goal];
        Some(p * paid(1.0) + (1.0 - p) * paid(0.0))
    }

    /// Fold one outcome in and return the intrinsic reward it earned.
    pub fn update(&mut self, view: &View, goal: usize, success: bool) -> Progress {
        let outcome = if success { 1.0 } else { 0.0 };
        let prior = self.prior(goal);
        let (before, after) = self
            .estimates
            .nudge(view, goal, self.params.beta, outcome, prior);
        // (the skill's gain, the cost of a futile trial)
        let (gain, cost) = match self.params.progress {
            Measure::Step => (after - before, 0.0),
            Measure::Skill => {
                let can_light = self.skill.lit_from(view.key, goal);
                let k = &mut self.skill;
                if success || can_light {
                    let (fast, slow, gain) = skill_step(&self.params, k, goal, outcome);
                    k.fast[goal] = fast;
                    k.slow[goal] = slow;
                    (gain, 0.0)
                } else {
                    (0.0, k.unlit_cost(&self.params, goal))
                }
            }
        };
        // After the skill has read where the goal could light before this trial.
        if success {
            self.skill.record_success(view, goal);
        }
        Progress {
            before,
            after,
            im: if self.params.absolute {
                gain.abs()
            } else {
                gain
            } - cost,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table key (a table reads only the key).
    fn k(key: u64) -> View {
        View {
            key,
            features: vec![1.0],
        }
    }

    #[test]
    fn a_goal_is_learned_at_skill_0_9_or_under_step_once_it_has_lit() {
        let mut c = skill(1);
        // fast: 0.5, 0.75, 0.875, 0.9375 (β = 0.5).
        for fast in [0.5, 0.75, 0.875] {
            c.update(&k(1), 0, true);
            assert!(!c.learned(0), "skill {fast}");
        }
        c.update(&k(1), 0, true);
        assert!(c.learned(0));
        let mut step = plain(0.5, false, Prior::Zero, 1);
        step.update(&k(1), 0, false);
        assert!(!step.learned(0));
        step.update(&k(1), 0, true);
        assert!(step.learned(0));
    }

    #[test]
    fn ema_and_improvement_arithmetic() {
        let mut c = plain(0.25, false, Prior::Zero, 2);
        let p = c.update(&k(5), 1, true);
        assert_eq!((p.before, p.after, p.im), (0.0, 0.25, 0.25));
        let p = c.update(&k(5), 1, true);
        assert_eq!((p.before, p.after, p.im), (0.25, 0.4375, 0.1875));
        let p = c.update(&k(5), 1, false);
        assert!((p.after - 0.328125).abs() < 1e-15);
        assert!((p.im + 0.109375).abs() < 1e-15);
        // Other keys and goals untouched.
        assert_eq!(c.get(&k(5), 0), 0.0);
        assert_eq!(c.get(&k(6), 1), 0.0);
        // Failing from zero earns nothing.
        assert_eq!(c.update(&k(9), 0, false).im, 0.0);
    }

    /// The per-pair step measure with these settings.
    fn plain(beta: f64, absolute: bool, prior: Prior, goals: usize) -> Competence {
        let params = CompetenceParams {
            beta,
            absolute,
            prior,
            progress: Measure::Step,
            ..Default::default()
        };
        Competence::new(&params, goals)
    }

    /// The skill measure with β = 0.5, β_slow = 0.25, signed, no unlit
    /// cost and no noise floor.
    fn skill(goals: usize) -> Competence {
        let params = CompetenceParams {
            beta: 0.5,
            beta_slow: 0.25,
            absolute: false,
            progress: Measure::Skill,
            unlit_cost: 0.0,
            noise_floor: 0.0,
            settle_above: 0.0,
            ..Default::default()
        };
        Competence::new(&params, goals)
    }

    #[test]
    fn the_skill_measure_pools_a_goals_trials_over_the_states_where_it_has_lit() {
        let mut c = skill(2);
        // Never lit from state 1: failing there moves nothing and pays 0.
        assert_eq!(c.update(&k(1), 0, false).im, 0.0);
        // Lit from state 2: fast 0.5, slow 0.25, im 0.25.
        assert_eq!(c.update(&k(2), 0, true).im, 0.25);
        // State 2 is achieved: a failure there counts (fast 0.25, slow
        // 0.1875, im 0.0625) ...
        assert_eq!(c.update(&k(2), 0, false).im, 0.0625);
        // ... state 1 still is not.
        assert_eq!(c.update(&k(1), 0, false).im, 0.0);
        // A success from state 3 pools with state 2's trials: fast 0.625,
        // slow 0.390625, im 0.234375.
        assert_eq!(c.update(&k(3), 0, true).im, 0.234375);
        // Failing from state 3 now counts: fast 0.3125, slow 0.29296875.
        assert_eq!(c.update(&k(3), 0, false).im, 0.01953125);
        // Another failure: fast 0.15625, slow 0.2197265625, behind: negative.
        assert_eq!(c.update(&k(2), 0, false).im, -0.0634765625);
        // Goal 1 is its own skill.
        assert_eq!(c.update(&k(2), 1, true).im, 0.25);
        // Steady success: the gap closes.
        let mut last = 1.0;
        for _ in 0..60 {
            last = c.update(&k(2), 0, true).im;
        }
        assert!(last.abs() < 1e-6, "{last}");
        // The table of competence per pair is kept as before, for the records.
        assert!(c.get(&k(2), 0) > 0.99 && c.get(&k(1), 0) == 0.0);
    }

    #[test]
    fn the_expected_gain_weighs_both_outcomes_by_the_present_skill() {
        let mut c = skill(1);
        // Never lit from state 2: nothing to expect there yet.
        assert_eq!(c.expected_gain(&k(2), 0), None);
        c.update(&k(2), 0, true); // fast 0.5, slow 0.25
        // A success: fast 0.75, slow 0.4375, gain 0.3125; a failure:
        // fast 0.25, slow 0.1875, gain 0.0625; p = 0.5.
        assert_eq!(c.expected_gain(&k(2), 0), Some(0.1875));
        // The same as the mean of what each outcome pays.
        let paid = |success| c.clone().update(&k(2), 0, success).im;
        assert_eq!(0.5 * paid(true) + 0.5 * paid(false), 0.1875);
        // Not where it has never lit.
        assert_eq!(c.expected_gain(&k(3), 0), None);
        c.update(&k(2), 0, false); // fast 0.25, slow 0.1875
        // A success pays 0.234375, a failure −0.015625; p = 0.25.
        assert_eq!(c.expected_gain(&k(2), 0), Some(0.046875));
        c.params.absolute = true;
        assert_eq!(c.expected_gain(&k(2), 0), Some(0.0703125));
        // The step measure keeps no pooled skill.
        let step = plain(0.5, false, Prior::Zero, 1);
        assert_eq!(step.expected_gain(&k(2), 0), None);
    }

    #[test]
    fn the_chance_spread_is_the_standard_deviation_of_fast_minus_slow() {
        // a = 0.5, b = 0.25: 1/3 + 1/7 − 2 · 0.125 / 0.625 = 8/105.
        let sd = chance_spread(0.25, 0.5, 0.25);
        assert!(
            (sd - (0.1875f64 * 8.0 / 105.0).sqrt()).abs() < 1e-15,
            "{sd}"
        );
        assert_eq!(chance_spread(1.0, 0.5, 0.25), 0.0);
        // Against the spread the two averages show on steady outcomes.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (a, b, p) = (0.1, 0.01, 0.85);
        let (mut fast, mut slow) = (p, p);
        let (mut n, mut sum, mut sum2) = (0.0, 0.0, 0.0);
        for t in 0..400_000 {
            let x = if rng.random::<f64>() < p { 1.0 } else { 0.0 };
            fast += a * (x - fast);
            slow += b * (x - slow);
            if t >= 1000 {
                let d = fast - slow;
                n += 1.0;
                sum += d;
                sum2 += d * d;
            }
        }
        let measured = (sum2 / n - (sum / n) * (sum / n)).sqrt();
        let predicted = chance_spread(p, a, b);
        assert!(
            (measured / predicted - 1.0).abs() < 0.03,
            "{measured} {predicted}"
        );
    }

    #[test]
    fn a_noise_floor_takes_the_chance_spread_off_the_progress() {
        let params = CompetenceParams {
            beta: 0.5,
            beta_slow: 0.25,
            absolute: false,
            progress: Measure::Skill,
            noise_floor: 1.0,
            settle_above: 0.0,
            unlit_cost: 0.0,
            ..Default::default()
        };
        let mut c = Competence::new(&params, 1);
        // Never lit: 0 as before.
        assert_eq!(c.update(&k(1), 0, false).im, 0.0);
        // First success: fast 0.5, slow 0.25, d 0.25; the spread at p = 0.25
        // is √(0.1875 · 8/105) = √(1/70).
        let im = c.update(&k(2), 0, true).im;
        assert!((im - (0.25 - (1.0f64 / 70.0).sqrt())).abs() < 1e-15, "{im}");
        // A failure: fast 0.25, slow 0.1875, d 0.0625 is inside the spread
        // at p = 0.1875 (√(0.15234375 · 8/105) ≈ 0.108): no progress.
        assert_eq!(c.update(&k(2), 0, false).im, 0.0);
        // Many successes, then failures: the loss is signed, less the spread.
        for _ in 0..60 {
            c.update(&k(2), 0, true);
        }
        let (fast, slow) = (c.skill.fast[0], c.skill.slow[0]);
        let im = c.update(&k(2), 0, false).im;
        let (f2, s2) = (fast + 0.5 * (0.0 - fast), slow + 0.25 * (0.0 - slow));
        let expect = (f2 - s2) + chance_spread(s2, 0.5, 0.25);
        assert!(expect < 0.0 && (im - expect).abs() < 1e-15, "{im} {expect}");
        // Off (z = 0) leaves the measure as it was.
        let mut plain = skill(1);
        assert_eq!(plain.update(&k(2), 0, true).im, 0.25);
    }

    #[test]
    fn a_settled_goal_moves_its_slow_average_at_the_fast_rate() {
        let params = |settle_above| CompetenceParams {
            beta: 0.5,
            beta_slow: 0.25,
            absolute: false,
            progress: Measure::Skill,
            noise_floor: 0.0,
            unlit_cost: 0.0,
            settle_above,
            ..Default::default()
        };
        let mut on = Competence::new(&params(0.8), 1);
        let mut off = Competence::new(&params(0.0), 1);
        // fast 0.5 and 0.75, under 0.8: slow 0.25 then 0.4375 in both.
        for im in [0.25, 0.75 - 0.4375] {
            assert_eq!(on.update(&k(1), 0, true).im, im);
            assert_eq!(off.update(&k(1), 0, true).im, im);
        }
        // fast 0.875 >= 0.8: settled, slow 0.4375 + 0.5 (1 − 0.4375) = 0.71875
        // instead of 0.4375 + 0.25 (1 − 0.4375) = 0.578125.
        assert_eq!(on.update(&k(1), 0, true).im, 0.875 - 0.71875);
        assert_eq!(off.update(&k(1), 0, true).im, 0.875 - 0.578125);
        // A failure takes fast back to 0.4375, under the threshold: the slow
        // average moves at β_slow again, 0.71875 · 0.75.
        assert_eq!(on.update(&k(1), 0, false).im, 0.4375 - 0.5390625);
        // What a trial would pay reads the same rule: at fast 0.4375 a
        // success (fast 0.71875) stays under 0.8.
        let gain = on.expected_gain(&k(1), 0).unwrap();
        let (s1, s0) = (0.5390625 + 0.25 * (1.0 - 0.5390625), 0.5390625 * 0.75);
        let expect = 0.4375 * (0.71875 - s1) + 0.5625 * (0.21875 - s0);
        assert!((gain - expect).abs() < 1e-15, "{gain} {expect}");
    }

    /// The skill measure (β 0.5, β_slow 0.25, |im|, no noise floor) with an
    /// unlit cost.
    fn charged(cost: f64, goals: usize) -> Competence {
        let params = CompetenceParams {
            beta: 0.5,
            beta_slow: 0.25,
            absolute: true,
            progress: Measure::Skill,
            unlit_cost: cost,
            noise_floor: 0.0,
            settle_above: 0.0,
            ..Default::default()
        };
        Competence::new(&params, goals)
    }

    #[test]
    fn an_unlit_cost_charges_a_skilled_goal_for_failing_where_it_never_lit() {
        let mut c = charged(0.4, 2);
        // Never lit anywhere: skill 0, so failing costs nothing.
        assert_eq!(c.update(&k(1), 0, false).im, 0.0);
        // Lit from state 2: fast 0.5, slow 0.25, im 0.25 (no cost: a success).
        assert_eq!(c.update(&k(2), 0, true).im, 0.25);
        // Failing from state 1, where it never lit: −0.4 · 0.5, signed
        // although `absolute` is on, and the skill does not move ...
        assert_eq!(c.update(&k(1), 0, false).im, -0.2);
        assert_eq!(c.update(&k(1), 0, false).im, -0.2);
        // ... while a failure where it has lit moves the skill as before:
        // fast 0.25, slow 0.1875, |im| 0.0625.
        assert_eq!(c.update(&k(2), 0, false).im, 0.0625);
        // The cost follows the skill now: −0.4 · 0.25.
        assert_eq!(c.update(&k(1), 0, false).im, -0.1);
        // A first success from state 1 is progress, not a cost: fast 0.625,
        // slow 0.390625.
        assert_eq!(c.update(&k(1), 0, true).im, 0.234375);
        // Goal 1, never lit, costs nothing anywhere.
        assert_eq!(c.update(&k(2), 1, false).im, 0.0);
    }

    #[test]
    fn absolute_variant() {
        let mut c = plain(0.5, true, Prior::Zero, 1);
        c.update(&k(0), 0, true);
        let p = c.update(&k(0), 0, false);
        assert_eq!(p.im, 0.25);
    }

    #[test]
    fn best_prior_starts_a_new_state_from_the_goals_best_competence() {
        let mut c = plain(0.5, false, Prior::Best, 2);
        assert_eq!(c.prior(0), 0.0);
        c.update(&k(1), 0, true); // C[1][0] = 0.5
        c.update(&k(1), 0, true); // 0.75
        c.update(&k(2), 0, true); // a new state starts at 0.75: 0.875
        assert_eq!(c.get(&k(2), 0), 0.875);
        assert_eq!(c.prior(0), 0.875);
        // Goal 1 has no history: it starts at 0 everywhere.
        assert_eq!(c.get(&k(2), 1), 0.0);
        // A failure where the goal is impossible is a loss: 0.5 · (0 − 0.875).
        let p = c.update(&k(3), 0, false);
        assert_eq!((p.before, p.after, p.im), (0.875, 0.4375, -0.4375));
        // The mastered goal's first success in yet another state pays little:
        // 0.5 · (1 − 0.875), not the 0.5 a zero prior would pay.
        assert_eq!(c.update(&k(4), 0, true).im, 0.0625);
    }

    #[test]
    fn mastered_goal_motivation_fades() {
        // The paper's step within 100 successes; the skill measure
        // (fast − slow, β_slow = 0.01) within a few thousand, bare and with
        // the default noise floor and unlit cost.
        let step = plain(0.3, true, Prior::Best, 1);
        let bare = CompetenceParams {
            noise_floor: 0.0,
            settle_above: 0.0,
            unlit_cost: 0.0,
            ..CompetenceParams::default()
        };
        let skill = Competence::new(&bare, 1);
        let default = Competence::new(&CompetenceParams::default(), 1);
        for (mut c, n) in [(step, 100), (skill, 2000), (default, 2000)] {
            let first = c.update(&k(0), 0, true).im;
            let mut last = first;
            for _ in 0..n {
                last = c.update(&k(0), 0, true).im;
            }
            assert!(first > 0.0 && last < first * 1e-3, "{first} {last}");
        }
    }
}
