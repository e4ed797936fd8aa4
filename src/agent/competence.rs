//! Competence and the intrinsic motivation it gives.
//!
//! The competence of goal g in state s is an exponential moving average of
//! trial outcomes: C[s][g] ← C[s][g] + β (outcome − C[s][g]). The intrinsic
//! reward of a trial is the improvement it made, im = C_after − C_before =
//! β (outcome − C_before): large while a goal is being learned, fading once
//! it is mastered, zero where it keeps failing from zero. GRAIL sees a single
//! state; C-GRAIL and M-GRAIL see the state at trial start.
//!
//! How the states share what is learned (`[competence] model`, see
//! [`estimate`](super::estimate)): `table` keeps one average per bit pattern
//! (the paper); `linear` predicts competence from the state's bits, so that
//! an expert's skill measured with some spheres lit carries over to every
//! pattern that shares the bits that matter.
//!
//! Where a table meets a (state, goal) pair for the first time its
//! competence must start somewhere (`[competence] prior`; a linear model's
//! prior is its own generalisation):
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
//! either correction (the default before both, records unchanged).
//! A third is *settling* (`settle_above`, default 0.8; 0: off): once the
//! fast average reaches the threshold the slow one follows at the fast
//! rate, so a goal just mastered stops paying sooner.

use super::estimate::{Estimates, Model, View};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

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
    /// Where the competence of a (state, goal) met for the first time starts
    /// (table model only).
    pub prior: Prior,
    /// How competence generalises across states: `table` (the paper) or `linear`.
    pub model: Model,
    /// What a trial's intrinsic reward measures: the step the trial made in
    /// the (state, goal) pair's competence (`step`, the paper), or the
    /// progress of the goal's skill pooled over the states where it has lit
    /// before (`skill`, the default).
    pub progress: Measure,
    /// `progress = "skill"`: rate of the slow average of the skill
    /// (`beta` is the fast one).
    pub beta_slow: f64,
    /// `progress = "skill"`: where a goal counts as able to light.
    pub achieved: Achieved,
    /// `progress = "skill"`: what a failed trial from a state where the goal
    /// cannot light (under `achieved`: with `pair`, a state it has never lit
    /// from) pays, as a share of the goal's skill elsewhere (its fast
    /// average): im = −`unlit_cost` · skill, signed whatever `absolute`
    /// says (κ = β is the loss a competence started at that skill would show
    /// after the failure). 0.1 by default; 0: nothing, so the selector
    /// cannot tell a goal impossible here from one not yet learned. With a cost, a
    /// goal whose expert has mastered it elsewhere and that fails here looks
    /// futile, while a goal never lit anywhere (skill 0) costs nothing to
    /// explore. With `achieved = "conjunction"` a state outside the learned
    /// conjunction is charged even if the goal lit from it once (a short-cut).
    pub unlit_cost: f64,
    /// `unlit_cost`: how many successes the goal's skill should have
    /// produced by now from a state where it cannot light (the sum of the
    /// skill over the failed trials there that `unlit_where` would charge)
    /// before those failures cost. 0: from the first failure. With more, a
    /// goal tried in a pattern never seen is not charged for the odd failure
    /// of an expert still learning; one that keeps failing there with a
    /// skilled expert is.
    pub unlit_after: f64,
    /// `unlit_cost`: which states a goal that has never lit there is charged
    /// in: all of them (`pair`), or only those that break its learned
    /// precondition (`precondition`).
    pub unlit_where: UnlitWhere,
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
    /// that trial instead of `beta_slow`. 0.8 by default (since session 27,
    /// docs/ablations.md, "Ablation 19"); 0: off (the default before). A
    /// goal at its expert's ceiling has nothing left to learn, yet its slow
    /// average, which lags the fast one by ~1/`beta_slow` of its trials,
    /// keeps fast − slow large: without settling a goal just mastered pays
    /// for a hundred trials more. Below the threshold nothing changes, so a
    /// slow goal still rising keeps the full signal that a larger
    /// `beta_slow` would cut (Ablation 18). The fast average reads training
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

/// Where [`CompetenceParams::unlit_cost`] charges a failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnlitWhere {
    /// Every state the goal has never lit from, sphere patterns never seen
    /// included (where a chain's goal may well light).
    Pair,
    /// Only a state that breaks a bit held at the start of at least 90 % of
    /// the goal's successes, once it has lit [`PRECONDITION_SUPPORT`] times:
    /// a goal is charged where what it has needed so far is missing (a with
    /// f off, a context's impossible goal), not in a new pattern that has it.
    Precondition,
}

/// Successes of a goal before `unlit_where = "precondition"` trusts the
/// bits they had in common.
pub const PRECONDITION_SUPPORT: u32 = 10;

/// `progress = "skill"`: the states from which a goal's trials count
/// towards its skill.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Achieved {
    /// The exact states (bit patterns) from which the goal has lit.
    Pair,
    /// Every state that has the bits common to the states from which the
    /// goal has lit: a bit (a sphere or context feature, on or off) that held
    /// at the start of at least 90 % of the goal's successes is taken as part
    /// of its precondition, a conjunction learned from its successes alone
    /// (the most specific one that fits, tolerant of the rare short-cut).
    /// Once a has lit from c and f lit, a is worth practising with f lit
    /// whatever b, d and e are.
    Conjunction,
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
    /// As its first outcome suggests: `best` after a success (the skill
    /// carried over), 0 after a failure (the goal is likely impossible here),
    /// so that neither earns a burst of intrinsic reward. Read before any
    /// outcome, the pair is 0.
    Outcome,
}

impl Default for CompetenceParams {
    fn default() -> Self {
        CompetenceParams {
            beta: 0.1,
            absolute: true,
            prior: Prior::Best,
            model: Model::Table,
            progress: Measure::Skill,
            beta_slow: 0.01,
            achieved: Achieved::Pair,
            unlit_cost: 0.1,
            unlit_after: 0.0,
            unlit_where: UnlitWhere::Pair,
            noise_floor: 2.0,
            settle_above: 0.8,
        }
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
    /// Per goal: its successes (kept whatever the measure:
    /// [`Competence::ever_lit`] reads them), and per (feature, value) how
    /// many of them started with that feature at that value
    /// (`achieved = "conjunction"`).
    successes: Vec<u32>,
    lit_with: Vec<BTreeMap<(usize, bool), u32>>,
    /// (state key, goal) pairs where the goal has never lit: the successes
    /// its skill should have produced there so far (kept only under
    /// `unlit_after`).
    expected: BTreeMap<(u64, usize), f64>,
}

/// A view's literals: (feature, value) for every feature after the constant.
fn literals(view: &View) -> impl Iterator<Item = (usize, bool)> + '_ {
    view.features
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, &x)| (i, x > 0.5))
}

impl Skill {
    /// Whether `goal` has lit from the state keyed `key`.
    fn lit_from(&self, key: u64, goal: usize) -> bool {
        self.achieved.contains(&(key, goal))
    }

    /// Whether `goal` is taken to be able to light from `view`.
    fn can_light(&self, how: Achieved, view: &View, goal: usize) -> bool {
        match how {
            Achieved::Pair => self.lit_from(view.key, goal),
            Achieved::Conjunction => {
                let n = self.successes[goal];
                n > 0
                    && self.lit_with[goal].iter().all(|(&(i, v), &k)| {
                        f64::from(k) < 0.9 * f64::from(n)
                            || view.features.get(i).is_some_and(|&x| (x > 0.5) == v)
                    })
            }
        }
    }

    /// What a failure of `goal` from `view`, where it is not taken to be
    /// able to light, costs ([`CompetenceParams::unlit_cost`]).
    fn unlit_cost(&mut self, params: &CompetenceParams, view: &View, goal: usize) -> f64 {
        let charged = params.unlit_cost > 0.0
            && match params.unlit_where {
                UnlitWhere::Pair => true,
                UnlitWhere::Precondition => {
                    self.successes[goal] >= PRECONDITION_SUPPORT
                        && !self.can_light(Achieved::Conjunction, view, goal)
                }
            };
        if !charged {
            return 0.0;
        }
        let skill = self.fast[goal];
        // Without a wait the sums are never read, so none are kept.
        if params.unlit_after > 0.0 {
            let expected = self.expected.entry((view.key, goal)).or_insert(0.0);
            *expected += skill;
            if *expected < params.unlit_after {
                return 0.0;
            }
        }
        params.unlit_cost * skill
    }

    fn record_success(&mut self, view: &View, goal: usize) {
        self.achieved.insert((view.key, goal));
        self.expected.remove(&(view.key, goal));
        self.successes[goal] += 1;
        for l in literals(view) {
            *self.lit_with[goal].entry(l).or_insert(0) += 1;
        }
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
            estimates: Estimates::new(params.model, goals),
            skill: Skill {
                achieved: BTreeSet::new(),
                fast: vec![0.0; goals],
                slow: vec![0.0; goals],
                successes: vec![0; goals],
                lit_with: vec![BTreeMap::new(); goals],
                expected: BTreeMap::new(),
            },
        }
    }

    pub fn get(&self, view: &View, goal: usize) -> f64 {
        self.estimates.get(view, goal, self.prior(goal))
    }

    /// Whether `goal` has lit from any state so far.
    pub fn ever_lit(&self, goal: usize) -> bool {
        self.skill.successes[goal] > 0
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
            Prior::Zero | Prior::Outcome => 0.0,
            Prior::Best => self.estimates.best_entry(goal),
        }
    }

    /// Where an unmeasured pair starts, given the outcome about to be folded in.
    fn prior_for(&self, goal: usize, success: bool) -> f64 {
        match self.params.prior {
            Prior::Outcome if success => self.estimates.best_entry(goal),
            _ => self.prior(goal),
        }
    }

    /// What a trial of `goal` from `view` would pay now, in expectation
    /// over its outcome at the goal's present skill, where the goal is
    /// taken to be able to light (`progress = "skill"` only; `None`
    /// elsewhere, and under `step`). The gain is pooled over the goal's
    /// trials from every state where it lights, so it is as true of a state
    /// visited long ago as of the last one: M-GRAIL's planning reads it
    /// (`selector.plan_reward = "now"`).
    pub fn expected_gain(&self, view: &View, goal: usize) -> Option<f64> {
        if self.params.progress != Measure::Skill
            || !self.skill.can_light(self.params.achieved, view, goal)
        {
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
        let prior = self.prior_for(goal, success);
        let (before, after) = self
            .estimates
            .nudge(view, goal, self.params.beta, outcome, prior);
        // (the skill's gain, the cost of a futile trial)
        let (gain, cost) = match self.params.progress {
            Measure::Step => (after - before, 0.0),
            Measure::Skill => {
                let can_light = self.skill.can_light(self.params.achieved, view, goal);
                let k = &mut self.skill;
                if success || can_light {
                    let (fast, slow, gain) = skill_step(&self.params, k, goal, outcome);
                    k.fast[goal] = fast;
                    k.slow[goal] = slow;
                    (gain, 0.0)
                } else {
                    (0.0, k.unlit_cost(&self.params, view, goal))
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
        let mut c = skill(Achieved::Pair, 1);
        // fast: 0.5, 0.75, 0.875, 0.9375 (β = 0.5).
        for fast in [0.5, 0.75, 0.875] {
            c.update(&k(1), 0, true);
            assert!(!c.learned(0), "skill {fast}");
        }
        c.update(&k(1), 0, true);
        assert!(c.learned(0));
        let mut step = plain(0.5, false, Prior::Zero, Model::Table, 1);
        step.update(&k(1), 0, false);
        assert!(!step.learned(0));
        step.update(&k(1), 0, true);
        assert!(step.learned(0));
    }

    #[test]
    fn ema_and_improvement_arithmetic() {
        let mut c = plain(0.25, false, Prior::Zero, Model::Table, 2);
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

    #[test]
    fn an_outcome_prior_starts_a_pair_at_the_best_after_a_success_and_at_0_after_a_failure() {
        let mut c = plain(0.25, true, Prior::Outcome, Model::Table, 1);
        // Goal 0 learned to 0.4375 in state 1 (from 0, two successes).
        c.update(&k(1), 0, true);
        c.update(&k(1), 0, true);
        assert_eq!(c.get(&k(2), 0), 0.0, "unmeasured reads 0");
        // A success in a new state starts from 0.4375: im = 0.25 (1 - 0.4375).
        let p = c.update(&k(2), 0, true);
        assert_eq!((p.before, p.im), (0.4375, 0.140625));
        // A failure in a new state starts from 0: no reward.
        let p = c.update(&k(3), 0, false);
        assert_eq!((p.before, p.after, p.im), (0.0, 0.0, 0.0));
    }

    /// The per-pair step measure with these settings.
    fn plain(beta: f64, absolute: bool, prior: Prior, model: Model, goals: usize) -> Competence {
        let params = CompetenceParams {
            beta,
            absolute,
            prior,
            model,
            progress: Measure::Step,
            ..Default::default()
        };
        Competence::new(&params, goals)
    }

    /// The skill measure with β = 0.5, β_slow = 0.25, signed, no unlit
    /// cost and no noise floor.
    fn skill(achieved: Achieved, goals: usize) -> Competence {
        let params = CompetenceParams {
            beta: 0.5,
            beta_slow: 0.25,
            absolute: false,
            progress: Measure::Skill,
            achieved,
            unlit_cost: 0.0,
            noise_floor: 0.0,
            settle_above: 0.0,
            ..Default::default()
        };
        Competence::new(&params, goals)
    }

    #[test]
    fn the_skill_measure_pools_a_goals_trials_over_the_states_where_it_has_lit() {
        let mut c = skill(Achieved::Pair, 2);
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
        let mut c = skill(Achieved::Pair, 1);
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
        let step = plain(0.5, false, Prior::Zero, Model::Table, 1);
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
        let mut plain = skill(Achieved::Pair, 1);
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
    fn charged(cost: f64, after: f64, place: UnlitWhere, goals: usize) -> Competence {
        let params = CompetenceParams {
            beta: 0.5,
            beta_slow: 0.25,
            absolute: true,
            progress: Measure::Skill,
            unlit_cost: cost,
            unlit_after: after,
            unlit_where: place,
            noise_floor: 0.0,
            settle_above: 0.0,
            ..Default::default()
        };
        Competence::new(&params, goals)
    }

    #[test]
    fn an_unlit_cost_charges_a_skilled_goal_for_failing_where_it_never_lit() {
        let mut c = charged(0.4, 0.0, UnlitWhere::Pair, 2);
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
    fn an_unlit_cost_can_wait_for_the_successes_the_skill_should_have_produced() {
        let mut c = charged(0.5, 1.0, UnlitWhere::Pair, 1);
        // Lit from state 2 twice: fast 0.75, slow 0.4375.
        c.update(&k(2), 0, true);
        c.update(&k(2), 0, true);
        // State 1: the first failure should have given 0.75 successes, not
        // yet 1: free. The second brings 1.5: −0.5 · 0.75.
        assert_eq!(c.update(&k(1), 0, false).im, 0.0);
        assert_eq!(c.update(&k(1), 0, false).im, -0.375);
        // What a state has counted is saved: restored, state 1 is charged
        // again, where a fresh count would be free.
        let mut restored = charged(0.5, 1.0, UnlitWhere::Pair, 1);
        restored.restore(c.state());
        assert_eq!(restored.update(&k(1), 0, false).im, -0.375);
        // Each state counts its own: state 3 starts again from 0.
        assert_eq!(c.update(&k(3), 0, false).im, 0.0);
        // Once a state has lit, it is achieved and its failures move the
        // skill instead (fast 0.875 → 0.4375, slow 0.578125 → 0.43359375).
        c.update(&k(3), 0, true);
        let im = c.update(&k(3), 0, false).im;
        assert!((im - 0.00390625).abs() < 1e-15, "{im}");
    }

    #[test]
    fn a_precondition_cost_charges_only_where_what_the_goal_needed_is_missing() {
        let v = |bits: [bool; 4]| View::of_spheres(&bits);
        let (t, f) = (true, false);
        // Successes always with sphere 0 on and sphere 3 off; spheres 1 and
        // 2 never both on, each on in about a third of them.
        let lit = |i: u32| v([t, i % 3 == 1, i % 3 == 2, f]);
        let mut c = charged(0.5, 0.0, UnlitWhere::Precondition, 1);
        for i in 0..PRECONDITION_SUPPORT - 1 {
            c.update(&lit(i), 0, true);
        }
        // Too few successes to trust what they had in common: free.
        assert_eq!(c.update(&v([f, f, f, f]), 0, false).im, 0.0);
        c.update(&lit(PRECONDITION_SUPPORT - 1), 0, true);
        // Ten now, skill fast = 1 − 2⁻¹⁰ (β 0.5 from 0; the failure above
        // moved nothing). Sphere 0 off, or sphere 3 on, breaks the
        // precondition: charged −0.5 · skill.
        let cost = -0.5 * (1.0 - 0.5f64.powi(10));
        assert_eq!(c.update(&v([f, f, f, f]), 0, false).im, cost);
        assert_eq!(c.update(&v([t, t, t, t]), 0, false).im, cost);
        // Spheres 1 and 2 both on, never lit from, but what the goal needed
        // is there: free.
        assert_eq!(c.update(&v([t, t, t, f]), 0, false).im, 0.0);
        // Under `pair` that pattern is charged, having never lit.
        let mut e = charged(0.5, 0.0, UnlitWhere::Pair, 1);
        e.update(&lit(0), 0, true);
        assert_eq!(e.update(&v([t, t, t, f]), 0, false).im, -0.25);
    }

    #[test]
    fn a_conjunction_learned_from_successes_says_where_a_goal_can_light() {
        let v = |bits: [bool; 4]| View::of_spheres(&bits);
        let (t, f) = (true, false);
        for how in [Achieved::Conjunction, Achieved::Pair] {
            let mut c = skill(how, 1);
            assert_eq!(c.update(&v([f, f, f, f]), 0, false).im, 0.0);
            // Lit with sphere 0 on and sphere 3 off, twice, the others
            // either way: fast 0.5 then 0.75, slow 0.25 then 0.4375.
            assert_eq!(c.update(&v([t, t, f, f]), 0, true).im, 0.25);
            assert_eq!(c.update(&v([t, f, t, f]), 0, true).im, 0.3125);
            // A pattern never seen that has both bits: counts as a chance to
            // light under the conjunction (fast 0.375, slow 0.328125) ...
            let im = c.update(&v([t, t, t, f]), 0, false).im;
            match how {
                Achieved::Conjunction => assert_eq!(im, 0.046875),
                Achieved::Pair => assert_eq!(im, 0.0),
            }
            // ... one without sphere 0 does not.
            assert_eq!(c.update(&v([f, t, t, f]), 0, false).im, 0.0);
        }
        // One success in twelve with sphere 3 on (a short-cut, say) leaves
        // "sphere 3 off" in the conjunction (it held in more than 90 %), so
        // that very pattern does not count, though the goal lit from it once.
        let mut c = Competence::new(
            &CompetenceParams {
                progress: Measure::Skill,
                achieved: Achieved::Conjunction,
                unlit_cost: 0.0,
                noise_floor: 0.0,
                settle_above: 0.0,
                ..Default::default()
            },
            1,
        );
        for _ in 0..11 {
            c.update(&v([t, t, f, f]), 0, true);
        }
        c.update(&v([t, t, f, t]), 0, true);
        assert_eq!(c.update(&v([t, t, f, t]), 0, false).im, 0.0);
        assert!(c.update(&v([t, t, f, f]), 0, false).im != 0.0);
    }

    #[test]
    fn absolute_variant() {
        let mut c = plain(0.5, true, Prior::Zero, Model::Table, 1);
        c.update(&k(0), 0, true);
        let p = c.update(&k(0), 0, false);
        assert_eq!(p.im, 0.25);
    }

    #[test]
    fn best_prior_starts_a_new_state_from_the_goals_best_competence() {
        let mut c = plain(0.5, false, Prior::Best, Model::Table, 2);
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
    fn a_linear_model_carries_skill_across_the_bits_that_do_not_matter() {
        let view = View::of_spheres;
        let mut c = plain(0.5, false, Prior::Best, Model::Linear, 1);
        // The goal needs sphere 0; spheres 1 and 2 do not matter. Train it in
        // two patterns only, succeeding with sphere 0 on and failing with it off.
        for _ in 0..300 {
            c.update(&view(&[true, true, false]), 0, true);
            c.update(&view(&[true, false, false]), 0, true);
            c.update(&view(&[false, false, false]), 0, false);
            c.update(&view(&[false, true, false]), 0, false);
        }
        // A pattern never seen: sphere 2 lit. Its first success earns
        // little and its first failure where the goal is impossible nothing
        // like the table's burst from a fresh entry.
        let fresh = view(&[true, false, true]);
        assert!(c.get(&fresh, 0) > 0.5, "{}", c.get(&fresh, 0));
        let p = c.update(&fresh, 0, true);
        assert!(p.im.abs() < 0.5 * 0.5, "{p:?}");
        let impossible = view(&[false, true, true]);
        assert!(c.get(&impossible, 0) < 0.5, "{}", c.get(&impossible, 0));
        // The first step moves the estimate at the state trained by β of the way.
        let mut d = plain(0.5, false, Prior::Zero, Model::Linear, 1);
        let p = d.update(&view(&[true, false, false]), 0, true);
        assert!((p.after - 0.5).abs() < 1e-12 && (p.im - 0.5).abs() < 1e-12);
    }

    #[test]
    fn mastered_goal_motivation_fades() {
        // The paper's step within 100 successes; the skill measure
        // (fast − slow, β_slow = 0.01) within a few thousand, bare and with
        // the default noise floor and unlit cost.
        let step = plain(0.3, true, Prior::Best, Model::Table, 1);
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
