//! Goal selectors: which goal to practise next.
//!
//! Every selector values the goals in the current world state and the shared
//! choice rule ([`choice`]) turns values into a goal. After the trial the
//! selector's competence table yields the intrinsic reward, and the selector
//! learns its values from it.
//!
//! | selector | key of competence and values | value update |
//! |---|---|---|
//! | `random` | one key | none: uniform choice |
//! | `grail` | one key | V[g] += α (im − V[g]) |
//! | `c-grail` | state at trial start | V[s][g] += α (im − V[s][g]) |
//! | `m-grail` | state at trial start | Q[s][g] += α (im + γ max Q[s'] − Q[s][g]) |

pub mod bandit;
pub mod choice;
pub mod mgrail;
pub mod plan;
pub mod random;

use super::competence::{Competence, CompetenceParams, CompetenceState, Progress};
use super::estimate::{Estimates, Model, Source, View};
use crate::rng::{Rng, RngState};
use crate::world::WorldState;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// `[selector]` in a scenario file: every selector's hyperparameters.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SelectorParams {
    /// Learning rate of values.
    pub alpha: f64,
    /// Softmax temperature: relative to the size of intrinsic rewards by
    /// default (`temperature`); the paper's plain version is
    /// `temperature = "fixed"` with τ = 0.01.
    pub tau: f64,
    /// Probability of a uniform choice instead of the softmax.
    pub epsilon: f64,
    /// M-GRAIL: discount from one trial to the next within an epoch.
    pub gamma: f64,
    /// How `tau` is read: as a fixed temperature, or relative to the typical
    /// size of intrinsic rewards so far.
    pub temperature: Temperature,
    /// M-GRAIL: what a trial that left the world as it was (the goal failed
    /// and nothing lit) bootstraps from.
    pub standstill: Standstill,
    /// How values generalise across states: `table` (the paper) or
    /// `linear` (see [`estimate`](super::estimate)).
    pub model: Model,
    /// A count bonus κ / √n added to the intrinsic reward the values learn
    /// from, n as `novelty_of` counts (0.1 by default; 0 is the paper: a
    /// goal not yet tried and an impossible one both start at 0, so the end
    /// of a chain stays unvalued until its first success, and under the
    /// noise floor a goal never lit pays what a mastered one does).
    pub novelty: f64,
    /// What the novelty bonus counts (`unachieved` by default: trials of the
    /// goal from this exact state, only while the goal has never lit).
    pub novelty_of: NoveltyOf,
    /// M-GRAIL: values also see the trial's position in its epoch, which
    /// makes the choice a finite-horizon MDP: a trial spent on a goal that
    /// cannot succeed then costs one of the epoch's remaining trials instead
    /// of being worth γ times the best goal. Off (the paper) by default.
    pub epoch_clock: bool,
    /// M-GRAIL: how far its values look ahead (`infinite` by default, the
    /// paper's discounted Q; `epoch`: one value per number of trials left
    /// in the epoch, all learned from every trial).
    pub horizon: Horizon,
    /// M-GRAIL: sweeps of its values through a model of what each (state,
    /// goal) it has tried paid and where it led, after every trial (Dyna;
    /// see [`plan`]). 0 (the paper): values move only along the trials
    /// actually made.
    pub planning: usize,
    /// M-GRAIL's planning: what a sweep takes as a trial's reward (`now`
    /// by default since session 25: what the selector's own measures say
    /// the pair would pay today, pairs never tried included; `recent`: the
    /// pair's recent mean, session 24; see [`plan`]).
    pub plan_reward: plan::PlanReward,
}

/// The most sweeps [`SelectorParams::planning`] takes per trial.
pub const MAX_PLANNING: usize = 100;

/// How far M-GRAIL's values look ahead ([`SelectorParams::horizon`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Horizon {
    /// One Q[s][g] for every trial of the epoch, discounted by γ (the
    /// paper): the value of setting up a chain is the same on the epoch's
    /// last trial as on its first.
    Infinite,
    /// Q_h[s][g] for h = 1 … trials per epoch, h the trials left including
    /// this one: Q_1 learns the intrinsic reward alone, Q_h bootstraps from
    /// γ max Q_(h−1)[s′], every horizon from every trial (fixed-horizon TD),
    /// and the choice reads the horizon the epoch has left. A goal that only
    /// opens the way to another is worth nothing on the last trial.
    Epoch,
}

/// What [`SelectorParams::novelty`] counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoveltyOf {
    /// n = trials of this goal from this exact state.
    Pair,
    /// n = visits of the state the trial led to (the next trial's start in
    /// the same epoch; a trial that closes its epoch earns none). A
    /// selector that looks ahead then seeks rarely seen sphere patterns,
    /// such as the precondition of a goal never yet achieved.
    NextState,
    /// n = trials of this goal from this exact state, counted only while the
    /// goal has never lit from any state: a selector that looks ahead then
    /// seeks the patterns where a goal not yet achieved has been tried least
    /// (the end of a chain, before its first success), and the bonus ends
    /// with that success, leaving the goals already achieved to the
    /// intrinsic reward alone.
    Unachieved,
    /// As `unachieved`, but the bonus lasts until the goal is learned (its
    /// skill, the fast average of its outcomes where it has lit, reaches
    /// [`LEARNED_SKILL`](super::competence::LEARNED_SKILL)) instead of ending at its first success: a goal
    /// found but not yet mastered, such as the end of a chain after its
    /// first success, keeps drawing practice where it has been tried least
    /// while the noise floor still hides its early progress. Under
    /// `progress = "step"`, which keeps no skill, it is `unachieved`.
    Unlearned,
    /// As `unachieved`, but n is the fewest earlier trials of the goal with
    /// any one bit of the state as it is now (that sphere or context
    /// feature on, or off): a goal not yet achieved is worth trying where
    /// some feature has rarely been seen with it, such as a with f lit,
    /// however the other spheres happen to be. A blind selector (GRAIL)
    /// sees no bits and counts the goal's trials.
    Feature,
    /// As `unachieved` until the goal's first success; after it, the bonus
    /// goes on only in the exact states from which the goal has lit, until
    /// the goal is learned (as `unlearned` reads it): a goal just found
    /// keeps drawing practice where it can light, and a selector that looks
    /// ahead can walk back to those states, while the noise floor still
    /// hides its early progress. Under `progress = "step"` it is
    /// `unachieved`.
    Found,
}

/// M-GRAIL's bootstrap after a trial that changed nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Standstill {
    /// γ · max Q[s′] with s′ = s, as in plain Q-learning (the paper): a
    /// futile trial is worth γ times the best goal of the state it wasted,
    /// and a goal that leaves the state as it was (one already lit, or one
    /// that fails) is worth up to im / (1 − γ) through its own state.
    Bootstrap,
    /// No bootstrap: a trial that changed nothing is valued by its own
    /// intrinsic reward only, as if it had closed the epoch. Epochs are a
    /// few trials long, so a trial spent without progress is a trial lost
    /// (the default since session 20: docs/ablations.md, "Ablations 9
    /// and 10").
    Terminal,
}

/// How the softmax temperature is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Temperature {
    /// τ itself, as in the paper: the same τ is greedy while intrinsic
    /// rewards are large and uniform once they are small.
    Fixed,
    /// τ · S, S an exponential moving average (rate α) of |im| over every
    /// trial so far: the choice keeps the same sharpness as intrinsic
    /// rewards shrink by orders of magnitude.
    Relative,
    /// τ · (max − min of the values on offer): the choice depends only on
    /// how the goals rank against each other in this state. M-GRAIL's
    /// values all carry the bootstrap γ · max Q[s′], so an impossible goal
    /// (which leaves the state as it was) is worth γ times the best one and
    /// a fixed or reward-scaled temperature barely tells them apart. Equal
    /// values give a uniform choice.
    Spread,
}

impl Default for SelectorParams {
    fn default() -> Self {
        SelectorParams {
            alpha: 0.3,
            tau: 0.5,
            epsilon: 0.1,
            gamma: 0.9,
            temperature: Temperature::Relative,
            standstill: Standstill::Terminal,
            model: Model::Table,
            novelty: 0.1,
            novelty_of: NoveltyOf::Feature,
            epoch_clock: false,
            horizon: Horizon::Infinite,
            planning: 10,
            plan_reward: plan::PlanReward::Now,
        }
    }
}

impl SelectorParams {
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err((
                "selector.alpha",
                format!("{} must be in (0, 1]", self.alpha),
            ));
        }
        if !(self.tau > 0.0 && self.tau.is_finite()) {
            return Err((
                "selector.tau",
                format!("{} must be a positive number", self.tau),
            ));
        }
        if !(0.0..=1.0).contains(&self.epsilon) {
            return Err((
                "selector.epsilon",
                format!("{} must be in [0, 1]", self.epsilon),
            ));
        }
        if !(self.novelty >= 0.0 && self.novelty.is_finite()) {
            return Err((
                "selector.novelty",
                format!("{} must be zero or positive", self.novelty),
            ));
        }
        if !(0.0..1.0).contains(&self.gamma) {
            return Err((
                "selector.gamma",
                format!("{} must be in [0, 1)", self.gamma),
            ));
        }
        if self.planning > MAX_PLANNING {
            return Err((
                "selector.planning",
                format!("{} sweeps per trial: at most {MAX_PLANNING}", self.planning),
            ));
        }
        if self.planning > 0 && self.horizon == Horizon::Epoch {
            return Err((
                "selector.planning",
                "plans over one discounted Q: it cannot be combined with horizon = \"epoch\""
                    .into(),
            ));
        }
        Ok(())
    }
}

/// The selectors grail knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SelectorKind {
    #[serde(rename = "random")]
    Random,
    #[serde(rename = "grail")]
    Grail,
    #[serde(rename = "c-grail")]
    CGrail,
    #[serde(rename = "m-grail")]
    MGrail,
}

impl SelectorKind {
    pub const ALL: [SelectorKind; 4] = [
        SelectorKind::Random,
        SelectorKind::Grail,
        SelectorKind::CGrail,
        SelectorKind::MGrail,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SelectorKind::Random => "random",
            SelectorKind::Grail => "grail",
            SelectorKind::CGrail => "c-grail",
            SelectorKind::MGrail => "m-grail",
        }
    }
}

impl fmt::Display for SelectorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SelectorKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SelectorKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = SelectorKind::ALL.iter().map(|k| k.name()).collect();
                format!(
                    "unknown selector `{s}` (expected one of {})",
                    names.join(", ")
                )
            })
    }
}

/// What distinguishes one selector from another: how it keys states and how
/// it learns values from intrinsic reward.
pub trait ValueLearner: Send {
    /// Whether competence and values see the world state (else one state).
    fn contextual(&self) -> bool;
    /// Value of every goal in the state seen as `view`.
    fn values(&self, view: &View) -> Vec<f64>;
    /// Learn from the intrinsic reward of practising `goal` in `view`;
    /// `next` is the state the next trial of the same epoch starts from, or
    /// `None` when the epoch ended (terminal).
    fn learn(&mut self, view: &View, goal: usize, im: f64, next: Option<&View>);
    /// [`learn`](Self::learn), told also what planning reads: which part
    /// of the reward `(im, bonus)` was the novelty bonus, and the
    /// selector's reading of what a trial would pay now. Only M-GRAIL's
    /// planning uses them.
    fn learn_with(
        &mut self,
        view: &View,
        goal: usize,
        (im, bonus): (f64, f64),
        next: Option<&View>,
        now: &dyn plan::RewardNow,
    ) {
        let _ = (bonus, now);
        self.learn(view, goal, im, next);
    }
    /// The run's epochs have `trials` trials (M-GRAIL's horizon reads it).
    fn epochs_of(&mut self, _trials: usize) {}
    /// The values learned so far, if this learner keeps any (checkpoints).
    fn table(&self) -> Option<&ValueTable>;
    fn table_mut(&mut self) -> Option<&mut ValueTable>;
    /// The model planning sweeps through, if this learner keeps one (checkpoints).
    fn plan(&self) -> Option<&plan::WorldModel> {
        None
    }
    fn plan_mut(&mut self) -> Option<&mut plan::WorldModel> {
        None
    }
}

/// Values per (state, goal), 0 where not yet learned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValueTable {
    estimates: Estimates,
}

impl ValueTable {
    pub fn new(model: Model, goals: usize) -> Self {
        ValueTable {
            estimates: Estimates::new(model, goals),
        }
    }

    pub fn row(&self, view: &View) -> Vec<f64> {
        self.estimates.row(view, 0.0)
    }

    pub fn max(&self, view: &View) -> f64 {
        self.estimates.max(view, 0.0)
    }

    pub fn get(&self, view: &View, goal: usize) -> f64 {
        self.estimates.get(view, goal, 0.0)
    }

    /// V[s][g] += rate (target − V[s][g]).
    pub fn nudge(&mut self, view: &View, goal: usize, rate: f64, target: f64) {
        self.estimates.nudge(view, goal, rate, target, 0.0);
    }

    /// The same for a target of M-GRAIL's planning, not of a trial (see
    /// [`Source::Plan`]).
    pub fn nudge_planned(&mut self, view: &View, goal: usize, rate: f64, target: f64) {
        self.estimates
            .nudge_from(Source::Plan, view, goal, (rate, target, 0.0));
    }
}

/// What the selector's own measures say a trial would pay now, for
/// M-GRAIL's planning ([`plan::PlanReward::Now`]): from a pair where the
/// goal lights, the expected gain of its pooled skill; elsewhere the pair's
/// recent mean without the bonus (0 for a pair never tried); plus the
/// novelty bonus the pair's next trial would earn.
struct Outlook<'a> {
    /// How many features a view has before the epoch clock, if any,
    /// appends its own: competence reads the state without them.
    bits: usize,
    params: &'a SelectorParams,
    competence: &'a Competence,
    practised: &'a BTreeMap<(u64, Option<usize>), u32>,
    tried_with: &'a BTreeMap<(usize, usize, bool), u32>,
}

impl Outlook<'_> {
    /// The trials of `goal` the novelty bonus has counted so far for
    /// `view` (`None` where the bonus does not apply, and under
    /// `next_state`, which counts the next state instead): per (state,
    /// goal), or the fewest with any one bit as in `view` (`feature`).
    fn counted(&self, view: &View, goal: usize) -> Option<u32> {
        let c = self.competence;
        let pair = || {
            self.practised
                .get(&(view.key, Some(goal)))
                .copied()
                .unwrap_or(0)
        };
        match self.params.novelty_of {
            NoveltyOf::Pair => Some(pair()),
            NoveltyOf::NextState => None,
            NoveltyOf::Unachieved => (!c.ever_lit(goal)).then(pair),
            NoveltyOf::Unlearned => (!c.learned(goal)).then(pair),
            NoveltyOf::Found => {
                let open =
                    !c.ever_lit(goal) || (!c.learned(goal) && c.lit_from(view.state_key(), goal));
                open.then(pair)
            }
            NoveltyOf::Feature => (!c.ever_lit(goal)).then(|| {
                view.features[..self.bits]
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| {
                        self.tried_with
                            .get(&(goal, i, x > 0.5))
                            .copied()
                            .unwrap_or(0)
                    })
                    .min()
                    .unwrap_or(0)
            }),
        }
    }

    /// The bonus the next trial of `goal` from `view` would earn if it
    /// failed (a first success would end the bonus, so near it this is an
    /// upper bound). Under `next_state` the bonus is the next state's, not
    /// the pair's: the pair's recent mean bonus stands in for it.
    fn bonus(&self, view: &View, goal: usize, recent: Option<plan::Recent>) -> f64 {
        if self.params.novelty == 0.0 {
            return 0.0;
        }
        if self.params.novelty_of == NoveltyOf::NextState {
            return recent.map_or(0.0, |r| r.bonus);
        }
        self.counted(view, goal)
            .map_or(0.0, |n| self.params.novelty / f64::from(n + 1).sqrt())
    }
}

impl plan::RewardNow for Outlook<'_> {
    fn reward_now(&self, view: &View, goal: usize, recent: Option<plan::Recent>) -> f64 {
        let gain = if view.features.len() == self.bits {
            self.competence.expected_gain(view, goal)
        } else {
            // Under the epoch clock: the state alone, as competence keys it.
            self.competence
                .expected_gain(&view.unclocked(self.bits), goal)
        };
        let plain = recent.map(|r| r.plain);
        gain.or(plain).unwrap_or(0.0) + self.bonus(view, goal, recent)
    }
}

/// A goal chosen, with the values it was chosen from.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    pub goal: usize,
    pub values: Vec<f64>,
}

/// What a selector has learned and where its random stream stands: enough
/// to go on exactly where it was (checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelectorState {
    kind: SelectorKind,
    competence: CompetenceState,
    values: Option<ValueTable>,
    plan: Option<plan::WorldModel>,
    rng: RngState,
    scale: f64,
    practised: Vec<((u64, Option<usize>), u32)>,
    tried_with: Vec<((usize, usize, bool), u32)>,
    trials: usize,
}

/// The goal selector: competence, intrinsic motivation and goal choice.
pub struct GoalSelector {
    pub kind: SelectorKind,
    params: SelectorParams,
    competence: Competence,
    learner: Box<dyn ValueLearner>,
    rng: Rng,
    /// EMA of |im| over every trial (the scale of [`Temperature::Relative`]).
    scale: f64,
    /// What the novelty bonus counts: trials per (state key, Some(goal)),
    /// or visits per next state key (None), as `novelty_of` says.
    practised: BTreeMap<(u64, Option<usize>), u32>,
    /// `novelty_of = "feature"`: trials per (goal, feature, value), while
    /// the goal has never lit (feature 0 is the constant, always on).
    tried_with: BTreeMap<(usize, usize, bool), u32>,
    /// Trials fed back so far, and per epoch (the epoch clock).
    trials: usize,
    trials_per_epoch: usize,
}

impl GoalSelector {
    pub fn new(
        kind: SelectorKind,
        params: &SelectorParams,
        competence: &CompetenceParams,
        goals: usize,
        rng: Rng,
    ) -> Self {
        let learner: Box<dyn ValueLearner> = match kind {
            SelectorKind::Random => Box::new(random::Random::new(goals)),
            SelectorKind::Grail => Box::new(bandit::Bandit::new(params, goals, false)),
            SelectorKind::CGrail => Box::new(bandit::Bandit::new(params, goals, true)),
            SelectorKind::MGrail => Box::new(mgrail::MGrail::new(params, goals)),
        };
        GoalSelector {
            kind,
            params: params.clone(),
            competence: Competence::new(competence, goals),
            learner,
            rng,
            scale: 0.0,
            practised: BTreeMap::new(),
            tried_with: BTreeMap::new(),
            trials: 0,
            trials_per_epoch: 1,
        }
    }

    /// The run's epochs have `n` trials (what the epoch clock counts).
    pub fn with_epochs_of(mut self, n: usize) -> Self {
        self.trials_per_epoch = n.max(1);
        self.learner.epochs_of(self.trials_per_epoch);
        self
    }

    pub fn state(&self) -> SelectorState {
        SelectorState {
            kind: self.kind,
            competence: self.competence.state(),
            values: self.learner.table().cloned(),
            plan: self.learner.plan().cloned(),
            rng: RngState::of(&self.rng),
            scale: self.scale,
            practised: self.practised.iter().map(|(k, n)| (*k, *n)).collect(),
            tried_with: self.tried_with.iter().map(|(k, n)| (*k, *n)).collect(),
            trials: self.trials,
        }
    }

    /// Go on from `state`; refused if it belongs to another kind of selector.
    pub fn restore(&mut self, state: SelectorState) -> Result<(), String> {
        if state.kind != self.kind {
            return Err(format!(
                "the saved selector is {}, this run's is {}",
                state.kind, self.kind
            ));
        }
        // Both shapes are checked before anything moves, so a refused
        // state leaves the selector as it was.
        if self.learner.table().is_some() != state.values.is_some() {
            return Err("the saved selector's values do not fit this selector".into());
        }
        if self.learner.plan().is_some() != state.plan.is_some() {
            return Err("the saved selector's planning model does not fit this selector".into());
        }
        if let (Some(t), Some(v)) = (self.learner.table_mut(), state.values) {
            *t = v;
        }
        if let (Some(m), Some(saved)) = (self.learner.plan_mut(), state.plan) {
            *m = saved;
        }
        self.competence.restore(state.competence);
        self.rng = state.rng.rng();
        self.scale = state.scale;
        self.practised = state.practised.into_iter().collect();
        self.tried_with = state.tried_with.into_iter().collect();
        self.trials = state.trials;
        Ok(())
    }

    /// The softmax temperature in force now, for the values on offer.
    pub fn temperature(&self, values: &[f64]) -> f64 {
        match self.params.temperature {
            Temperature::Fixed => self.params.tau,
            // Before any intrinsic reward every value is 0: any scale gives uniform.
            Temperature::Relative => self.params.tau * self.scale.max(1e-12),
            Temperature::Spread => {
                let (lo, hi) = values
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                        (lo.min(v), hi.max(v))
                    });
                // All equal: any positive temperature gives the uniform choice.
                self.params.tau * (hi - lo).max(1e-12)
            }
        }
    }

    /// Choose the goal to practise from `state`.
    pub fn choose(&mut self, state: &WorldState) -> Choice {
        let values = self.values(state);
        let goal = match self.kind {
            SelectorKind::Random => choice::uniform(values.len(), &mut self.rng),
            _ => choice::softmax_epsilon(
                &values,
                self.temperature(&values),
                self.params.epsilon,
                &mut self.rng,
            ),
        };
        Choice { goal, values }
    }

    /// The probability of choosing each goal from `state` now (what
    /// [`GoalSelector::choose`] draws from, without drawing).
    pub fn choice_probabilities(&self, state: &WorldState) -> Vec<f64> {
        let values = self.values(state);
        if self.kind == SelectorKind::Random {
            return vec![1.0 / values.len() as f64; values.len()];
        }
        choice::softmax_epsilon_probabilities(
            &values,
            self.temperature(&values),
            self.params.epsilon,
        )
    }

    /// The outcome of practising `goal` from `state`; `next` as in [`ValueLearner::learn`].
    pub fn feedback(
        &mut self,
        state: &WorldState,
        goal: usize,
        success: bool,
        next: Option<&WorldState>,
    ) -> Progress {
        let view = self.view(state);
        let progress = self.competence.update(&view, goal, success);
        self.scale += self.params.alpha * (progress.im.abs() - self.scale);
        // The state's own features: the clock, if any, appends after them.
        let bits = view.features.len();
        // Under the epoch horizon M-GRAIL learns every horizon from this
        // trial and keys them itself: it takes the views unclocked.
        let (view, next) = if self.horizon_of_epoch() {
            (view, next.map(|s| self.view(s)))
        } else {
            (self.clocked(view, 0), next.map(|s| self.value_view(s, 1)))
        };
        self.trials += 1;
        let mut bonus = 0.0;
        if self.params.novelty > 0.0 {
            let n = if self.params.novelty_of == NoveltyOf::NextState {
                next.as_ref().map(|s| self.count((s.key, None)))
            } else {
                // The bonus's count with this trial in it, then the trial
                // counted: the same reading planning makes of the next one.
                let n = self.outlook(bits).counted(&view, goal).map(|n| n + 1);
                if n.is_some() {
                    self.count_trial(&view, goal, bits);
                }
                n
            };
            if let Some(n) = n {
                bonus = self.params.novelty / f64::from(n).sqrt();
            }
        }
        let im = progress.im + bonus;
        // Not `self.outlook`: the learner is borrowed beside it.
        let outlook = Outlook {
            bits,
            params: &self.params,
            competence: &self.competence,
            practised: &self.practised,
            tried_with: &self.tried_with,
        };
        self.learner
            .learn_with(&view, goal, (im, bonus), next.as_ref(), &outlook);
        progress
    }

    /// Count this trial of `goal` from `view` for the novelty bonus: per
    /// bit of the state (`feature`), else per (state, goal).
    fn count_trial(&mut self, view: &View, goal: usize, bits: usize) {
        if self.params.novelty_of == NoveltyOf::Feature {
            for (i, &x) in view.features[..bits].iter().enumerate() {
                *self.tried_with.entry((goal, i, x > 0.5)).or_insert(0) += 1;
            }
        } else {
            self.count((view.key, Some(goal)));
        }
    }

    /// What the selector's measures say now, for the novelty bonus and
    /// planning (`bits`: the state's features before any clock).
    fn outlook(&self, bits: usize) -> Outlook<'_> {
        Outlook {
            bits,
            params: &self.params,
            competence: &self.competence,
            practised: &self.practised,
            tried_with: &self.tried_with,
        }
    }

    /// Count one more trial under `key` for the novelty bonus.
    fn count(&mut self, key: (u64, Option<usize>)) -> u32 {
        let n = self.practised.entry(key).or_insert(0);
        *n += 1;
        *n
    }

    /// How competence sees `state`.
    fn view(&self, state: &WorldState) -> View {
        View::of(state, self.learner.contextual())
    }

    /// How values see `state`, `ahead` trials after the current one: with
    /// the epoch clock (M-GRAIL), the trial's position in its epoch too.
    fn value_view(&self, state: &WorldState, ahead: usize) -> View {
        self.clocked(self.view(state), ahead)
    }

    /// `view` as values see it, `ahead` trials after the current one.
    fn clocked(&self, view: View, ahead: usize) -> View {
        let n = self.trials_per_epoch;
        let position = (self.trials + ahead) % n;
        if self.horizon_of_epoch() {
            mgrail::horizon_view(&view, n - position, n)
        } else if self.params.epoch_clock && self.kind == SelectorKind::MGrail {
            view.clocked(position, n)
        } else {
            view
        }
    }

    /// Whether values are M-GRAIL's, one per number of trials left.
    fn horizon_of_epoch(&self) -> bool {
        self.params.horizon == Horizon::Epoch && self.kind == SelectorKind::MGrail
    }

    /// The selector's competence estimate for `goal` in `state`.
    pub fn competence(&self, state: &WorldState, goal: usize) -> f64 {
        self.competence.get(&self.view(state), goal)
    }

    pub fn values(&self, state: &WorldState) -> Vec<f64> {
        self.learner.values(&self.value_view(state, 0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::competence::{Measure, Prior};

    #[test]
    fn a_saved_state_whose_planning_model_does_not_fit_is_refused_untouched() {
        let competence = step_from_zero();
        let planned = SelectorParams {
            planning: 1,
            ..Default::default()
        };
        let plain = SelectorParams {
            planning: 0,
            ..Default::default()
        };
        let mut s = two_goals(SelectorKind::MGrail, &planned, &competence);
        s.feedback(&spheres(&[false, false]), 0, true, None);
        let saved = s.state();
        let mut other = two_goals(SelectorKind::MGrail, &plain, &competence);
        let before = other.state();
        let e = other.restore(saved).unwrap_err();
        assert!(e.contains("planning model"), "{e}");
        assert_eq!(other.state(), before);
    }

    #[test]
    fn kinds_round_trip_through_their_names() {
        for k in SelectorKind::ALL {
            assert_eq!(k.name().parse::<SelectorKind>().unwrap(), k);
        }
        let e = "q-grail".parse::<SelectorKind>().unwrap_err();
        assert!(e.contains("q-grail") && e.contains("m-grail"), "{e}");
    }

    #[test]
    fn bad_params_name_their_key() {
        let p = SelectorParams {
            tau: 0.0,
            ..Default::default()
        };
        assert_eq!(p.check().unwrap_err().0, "selector.tau");
        let p = SelectorParams {
            gamma: 1.0,
            ..Default::default()
        };
        assert_eq!(p.check().unwrap_err().0, "selector.gamma");
        let p = SelectorParams {
            planning: MAX_PLANNING + 1,
            ..Default::default()
        };
        assert_eq!(p.check().unwrap_err().0, "selector.planning");
        let p = SelectorParams {
            planning: 1,
            horizon: Horizon::Epoch,
            ..Default::default()
        };
        let (key, why) = p.check().unwrap_err();
        assert!(
            key == "selector.planning" && why.contains("horizon"),
            "{why}"
        );
    }

    #[test]
    fn with_the_epoch_clock_m_grail_values_each_position_in_an_epoch_apart() {
        let state = spheres(&[false, false]);
        let competence = step_from_zero();
        for clock in [false, true] {
            let params = SelectorParams {
                planning: 0,
                novelty: 0.0,
                alpha: 0.5,
                epoch_clock: clock,
                ..Default::default()
            };
            let mut s = two_goals(SelectorKind::MGrail, &params, &competence).with_epochs_of(2);
            // Trial 0 (first of its epoch): im = 0.5, Q = 0.5 · 0.5 = 0.25.
            s.feedback(&state, 0, true, None);
            // Trial 1 (second): the clock reads another position.
            let second = if clock {
                vec![0.0, 0.0]
            } else {
                vec![0.25, 0.0]
            };
            assert_eq!(s.values(&state), second, "clock {clock}");
            s.feedback(&state, 1, false, None);
            // Trial 2 (first of the next epoch) reads trial 0's position again.
            assert_eq!(s.values(&state), vec![0.25, 0.0], "clock {clock}");
        }
    }

    #[test]
    fn under_the_epoch_horizon_m_grail_chooses_by_the_trials_left() {
        let (s0, s1) = (spheres(&[false, false]), spheres(&[true, false]));
        let competence = step_from_zero();
        let params = SelectorParams {
            planning: 0,
            novelty: 0.0,
            alpha: 0.5,
            gamma: 0.9,
            horizon: Horizon::Epoch,
            ..Default::default()
        };
        let mut s = two_goals(SelectorKind::MGrail, &params, &competence).with_epochs_of(2);
        // Trial 0: goal 1 lights from s1 (im 0.5): every Q_h[s1][1] = 0.25.
        let im1 = s.feedback(&s1, 1, true, None).im;
        assert_eq!(im1, 0.5);
        // Trial 1: goal 0 lights and leads to s1: Q_1[s0][0] = 0.5 · im0,
        // Q_2[s0][0] = 0.5 · (im0 + 0.9 · 0.25). (A run would pass `None`
        // at an epoch's last trial; `Some` here lets Q_2 bootstrap, and
        // which value the choice then reads is what is tested.)
        let im0 = s.feedback(&s0, 0, true, Some(&s1)).im;
        // Trial 2 opens an epoch of two: the choice reads Q_2.
        let two_left = s.values(&s0)[0];
        assert!((two_left - 0.5 * (im0 + 0.9 * 0.25)).abs() < 1e-12);
        s.feedback(&s1, 1, true, None);
        // Trial 3, the epoch's last: Q_1, which no bootstrap reaches.
        assert!((s.values(&s0)[0] - 0.5 * im0).abs() < 1e-12);
        // The plain M-GRAIL reads one Q at every trial.
        let plain = SelectorParams {
            horizon: Horizon::Infinite,
            ..params
        };
        let mut p = two_goals(SelectorKind::MGrail, &plain, &competence).with_epochs_of(2);
        p.feedback(&s1, 1, true, None);
        assert_eq!(p.feedback(&s0, 0, true, Some(&s1)).im, im0);
        let first = p.values(&s0)[0];
        assert!((first - 0.5 * (im0 + 0.9 * 0.25)).abs() < 1e-12);
        p.feedback(&s1, 1, true, None);
        assert_eq!(p.values(&s0)[0], first);
    }

    /// C-GRAIL with α = 0.5 and a novelty bonus κ = 0.4 counted as `of`.
    fn c_grail_with_bonus(of: NoveltyOf, competence: &CompetenceParams) -> GoalSelector {
        let params = SelectorParams {
            alpha: 0.5,
            novelty: 0.4,
            novelty_of: of,
            ..Default::default()
        };
        two_goals(SelectorKind::CGrail, &params, competence)
    }

    /// A world state of spheres alone.
    fn spheres(on: &[bool]) -> WorldState {
        WorldState {
            context: vec![],
            on: on.to_vec(),
        }
    }

    /// The paper's step measure, β = 0.5, from a zero prior.
    fn step_from_zero() -> CompetenceParams {
        CompetenceParams {
            beta: 0.5,
            prior: Prior::Zero,
            progress: Measure::Step,
            ..Default::default()
        }
    }

    /// The skill measure with β = 0.5, β_slow = 0.25, signed, no unlit
    /// cost and no noise floor.
    fn bare_skill() -> CompetenceParams {
        CompetenceParams {
            beta: 0.5,
            beta_slow: 0.25,
            absolute: false,
            progress: Measure::Skill,
            unlit_cost: 0.0,
            noise_floor: 0.0,
            settle_above: 0.0,
            ..Default::default()
        }
    }

    /// A selector of `kind` over two goals on the tests' stream.
    fn two_goals(
        kind: SelectorKind,
        params: &SelectorParams,
        competence: &CompetenceParams,
    ) -> GoalSelector {
        GoalSelector::new(kind, params, competence, 2, crate::rng::stream(1, "s"))
    }

    /// A selector with a novelty bonus κ = 0.4 counted as `of`, α = 0.5,
    /// over the paper's plain competence (signed step, β = 0.5, zero prior).
    fn with_novelty(kind: SelectorKind, of: NoveltyOf) -> GoalSelector {
        let competence = CompetenceParams {
            beta: 0.5,
            absolute: false,
            prior: Prior::Zero,
            progress: Measure::Step,
            ..Default::default()
        };
        let params = SelectorParams {
            alpha: 0.5,
            novelty: 0.4,
            novelty_of: of,
            ..Default::default()
        };
        two_goals(kind, &params, &competence)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn planning_now_offers_each_goal_at_the_bonus_its_next_trial_would_earn() {
        let s0 = spheres(&[false, false]);
        let competence = bare_skill();
        // Under the epoch clock too: the bonus counts the state's own bits,
        // not the clock's.
        let settings = [
            (plan::PlanReward::Recent, false),
            (plan::PlanReward::Now, false),
            (plan::PlanReward::Now, true),
        ];
        for (reward, clock) in settings {
            let params = SelectorParams {
                alpha: 0.5,
                planning: 1,
                novelty: 0.1,
                novelty_of: NoveltyOf::Feature,
                plan_reward: reward,
                epoch_clock: clock,
                ..Default::default()
            };
            let mut s = two_goals(SelectorKind::MGrail, &params, &competence).with_epochs_of(1);
            // Goal 0 fails, never lit: no gain, a bonus 0.1 / √1 (every bit
            // seen once with it), so the trial's own update gives 0.05.
            s.feedback(&s0, 0, false, None);
            let v = s.values(&s0);
            match reward {
                // The sweep moves it towards the remembered 0.1: 0.075;
                // goal 1, never tried, stays at 0.
                plan::PlanReward::Recent => {
                    assert!(close(v[0], 0.075) && v[1] == 0.0, "{v:?}")
                }
                // Towards what its next trial would pay, 0.1 / √2; goal 1
                // is offered at its first trial's bonus, 0.5 · 0.1.
                plan::PlanReward::Now => {
                    let next = 0.05 + 0.5 * (0.1 / 2f64.sqrt() - 0.05);
                    assert!(close(v[0], next) && close(v[1], 0.05), "{v:?}")
                }
            }
        }
    }

    #[test]
    fn choice_probabilities_mix_the_softmax_with_a_uniform_choice() {
        let state = spheres(&[false, false]);
        let params = SelectorParams {
            alpha: 0.5,
            epsilon: 0.2,
            temperature: Temperature::Fixed,
            tau: 1.0,
            novelty: 0.0,
            ..Default::default()
        };
        let mut s = two_goals(SelectorKind::CGrail, &params, &step_from_zero());
        assert_eq!(s.choice_probabilities(&state), vec![0.5, 0.5]);
        // Goal 0 lights: im 0.5, V = 0.25; P(0) = 0.1 + 0.8 e^0.25 / (e^0.25 + 1).
        s.feedback(&state, 0, true, None);
        let p = s.choice_probabilities(&state);
        let e = 0.25f64.exp();
        assert!(
            close(p[0], 0.1 + 0.8 * e / (e + 1.0)) && close(p[0] + p[1], 1.0),
            "{p:?}"
        );
        let random = two_goals(SelectorKind::Random, &params, &step_from_zero());
        assert_eq!(random.choice_probabilities(&state), vec![0.5, 0.5]);
    }

    #[test]
    fn planning_now_keeps_a_next_state_bonus_beside_the_expected_gain() {
        let (s0, s1) = (spheres(&[false, false]), spheres(&[true, false]));
        let params = SelectorParams {
            alpha: 0.5,
            planning: 1,
            novelty: 0.1,
            novelty_of: NoveltyOf::NextState,
            ..Default::default()
        };
        let mut s = two_goals(SelectorKind::MGrail, &params, &bare_skill());
        // Goal 0 lights from s0 and leads to s1, seen once: im 0.25 and a
        // bonus 0.1, so the trial's own update gives 0.175. The sweep reads
        // the expected gain now, 0.1875, plus the pair's recent bonus, 0.1
        // (the bonus is the next state's, so no count of the pair can give
        // it): 0.175 + 0.5 · (0.2875 − 0.175) = 0.23125.
        s.feedback(&s0, 0, true, Some(&s1));
        let v = s.values(&s0);
        assert!(close(v[0], 0.23125), "{v:?}");
    }

    #[test]
    fn planning_now_reads_the_expected_gain_of_the_state_under_the_epoch_clock_too() {
        let s0 = spheres(&[false, false]);
        let competence = bare_skill();
        for clock in [false, true] {
            let params = SelectorParams {
                alpha: 0.5,
                planning: 1,
                novelty: 0.0,
                epoch_clock: clock,
                ..Default::default()
            };
            let mut s = two_goals(SelectorKind::MGrail, &params, &competence).with_epochs_of(1);
            // Goal 0 lights from s0: fast 0.5, slow 0.25, im 0.25, so the
            // trial's own update gives 0.125. The sweep reads the expected
            // gain now, 0.5 · 0.3125 + 0.5 · 0.0625 = 0.1875 (a success
            // would pay 0.3125, a failure 0.0625): 0.15625. (Read from the
            // clocked key, s0 would look never lit and the sweep would
            // take the recent 0.25 instead: 0.1875.)
            s.feedback(&s0, 0, true, None);
            let v = s.values(&s0);
            assert!(close(v[0], 0.15625) && v[1] == 0.0, "clock {clock}: {v:?}");
        }
    }

    #[test]
    fn a_bonus_for_goals_never_achieved_ends_with_their_first_success() {
        let state = WorldState {
            context: vec![],
            on: vec![false, false],
        };
        for of in [NoveltyOf::Unachieved, NoveltyOf::Pair] {
            let mut s = with_novelty(SelectorKind::CGrail, of);
            // Goal 1 fails twice, never lit: bonuses 0.4 and 0.4 / √2.
            s.feedback(&state, 1, false, None);
            assert!(close(s.values(&state)[1], 0.2));
            s.feedback(&state, 1, false, None);
            let v1 = 0.2 + 0.5 * (0.4 / 2f64.sqrt() - 0.2);
            assert!(close(s.values(&state)[1], v1));
            // Goal 0 lights at once: im = 0.5, and a bonus only per pair.
            s.feedback(&state, 0, true, None);
            let v0 = match of {
                NoveltyOf::Unachieved => 0.25,
                _ => 0.5 * (0.5 + 0.4),
            };
            assert!(close(s.values(&state)[0], v0), "{of:?}");
            // Goal 1's first success ends its bonus: im = 0.5 alone.
            s.feedback(&state, 1, true, None);
            if of == NoveltyOf::Unachieved {
                let v = v1 + 0.5 * (0.5 - v1);
                assert!(close(s.values(&state)[1], v));
                // Failing it now: im = 0.5 (0 − 0.5) = −0.25, no bonus.
                s.feedback(&state, 1, false, None);
                assert!(close(s.values(&state)[1], v + 0.5 * (-0.25 - v)));
            }
        }
    }

    #[test]
    fn an_unlearned_bonus_lasts_until_the_goals_skill_reaches_0_9() {
        let state = WorldState {
            context: vec![],
            on: vec![false, false],
        };
        // The skill measure with β = 0.5, β_slow = 0.25, no cost or floor.
        let competence = bare_skill();
        for of in [
            NoveltyOf::Unlearned,
            NoveltyOf::Found,
            NoveltyOf::Unachieved,
        ] {
            let mut s = c_grail_with_bonus(of, &competence);
            // A failure before any success: im 0, bonus 0.4 either way.
            s.feedback(&state, 1, false, None);
            let mut v = 0.5 * 0.4;
            assert!(close(s.values(&state)[1], v), "{of:?}");
            // Four successes: fast 0.5, 0.75, 0.875, 0.9375; slow 0.25,
            // 0.4375, 0.578125, 0.68359375; im = fast − slow. The bonus
            // (n = 2, 3, 4) goes on while fast < 0.9 under `unlearned`
            // and ends at the first success under `unachieved`.
            let (mut fast, mut slow) = (0.0, 0.0);
            for n in 2..=5 {
                s.feedback(&state, 1, true, None);
                fast += 0.5 * (1.0 - fast);
                slow += 0.25 * (1.0 - slow);
                // `found` is `unlearned` here: every success is from `state`.
                let bonus = if of != NoveltyOf::Unachieved && fast < 0.9 {
                    0.4 / f64::from(n).sqrt()
                } else {
                    0.0
                };
                v += 0.5 * (fast - slow + bonus - v);
                assert!(close(s.values(&state)[1], v), "{of:?}, trial {n}");
            }
            assert!(close(fast, 0.9375), "learned at the fourth success");
        }
    }

    #[test]
    fn a_found_bonus_follows_a_goal_only_to_the_states_it_lit_from() {
        let (lit, other) = (spheres(&[true, false]), spheres(&[false, false]));
        let competence = bare_skill();
        for (of, elsewhere) in [
            // After goal 1's first success (from `lit`), a failure from
            // `other` (im 0: it has never lit there) earns the bonus 0.4 / √1
            // under `unlearned` only.
            (NoveltyOf::Found, 0.0),
            (NoveltyOf::Unlearned, 0.4),
            (NoveltyOf::Unachieved, 0.0),
        ] {
            let mut s = c_grail_with_bonus(of, &competence);
            // First success from `lit`: fast 0.5, slow 0.25, im 0.25; the
            // bonus (n = 1) goes on under `found` and `unlearned`.
            s.feedback(&lit, 1, true, None);
            let bonus = if of == NoveltyOf::Unachieved {
                0.0
            } else {
                0.4
            };
            let v = 0.5 * (0.25 + bonus);
            assert!(close(s.values(&lit)[1], v), "{of:?}");
            s.feedback(&other, 1, false, None);
            assert!(close(s.values(&other)[1], 0.5 * elsewhere), "{of:?}");
            // Back at `lit`, a failure: fast 0.25, slow 0.1875, im 0.0625;
            // the bonus (n = 2) still goes on there under `found`.
            s.feedback(&lit, 1, false, None);
            let bonus = if of == NoveltyOf::Unachieved {
                0.0
            } else {
                0.4 / 2f64.sqrt()
            };
            assert!(
                close(s.values(&lit)[1], v + 0.5 * (0.0625 + bonus - v)),
                "{of:?}"
            );
        }
    }

    #[test]
    fn a_feature_bonus_counts_a_goals_trials_with_each_bit_of_the_state() {
        let st = |a: bool, b: bool| WorldState {
            context: vec![],
            on: vec![a, b],
        };
        for of in [NoveltyOf::Feature, NoveltyOf::Unachieved] {
            let mut s = with_novelty(SelectorKind::CGrail, of);
            // Goal 1, never lit, fails with sphere 0 lit, then with sphere 1
            // lit: each time some bit is new to it, bonus 0.4.
            s.feedback(&st(true, false), 1, false, None);
            s.feedback(&st(false, true), 1, false, None);
            assert!(close(s.values(&st(false, true))[1], 0.2));
            // Both lit: a new pattern, but each of its bits has been seen
            // once with goal 1, so n = 2 counting features, 1 counting pairs.
            s.feedback(&st(true, true), 1, false, None);
            let v = match of {
                NoveltyOf::Feature => 0.5 * 0.4 / 2f64.sqrt(),
                _ => 0.2,
            };
            assert!(close(s.values(&st(true, true))[1], v), "{of:?}");
            // Its first success ends the bonus: im = 0.5 alone.
            s.feedback(&st(true, true), 1, true, None);
            assert!(close(s.values(&st(true, true))[1], v + 0.5 * (0.5 - v)));
            s.feedback(&st(true, false), 1, false, None);
            assert!(close(s.values(&st(true, false))[1], 0.1));
        }
        // A blind selector counts the goal's trials: 0.4, then 0.4 / √2.
        let mut g = with_novelty(SelectorKind::Grail, NoveltyOf::Feature);
        g.feedback(&st(true, false), 0, false, None);
        g.feedback(&st(false, true), 0, false, None);
        assert!(close(
            g.values(&st(true, true))[0],
            0.2 + 0.5 * (0.4 / 2f64.sqrt() - 0.2)
        ));
    }

    #[test]
    fn relative_temperature_follows_the_size_of_intrinsic_rewards() {
        use crate::rng::stream;
        let params = SelectorParams {
            alpha: 0.5,
            tau: 0.2,
            temperature: Temperature::Relative,
            ..Default::default()
        };
        let competence = CompetenceParams {
            beta: 0.5,
            progress: Measure::Step,
            ..Default::default()
        };
        let mut s = two_goals(SelectorKind::Grail, &params, &competence);
        let state = WorldState {
            context: vec![],
            on: vec![false, false],
        };
        assert_eq!(s.temperature(&[]), 0.2 * 1e-12);
        // im = 0.5 · (1 − 0) = 0.5: S = 0.5 · 0.5 = 0.25, τ · S = 0.05.
        s.feedback(&state, 0, true, None);
        assert!((s.temperature(&[]) - 0.05).abs() < 1e-15);
        // im = 0.5 · (0 − 0.5) = −0.25: S = 0.25 + 0.5 · (0.25 − 0.25) = 0.25.
        s.feedback(&state, 0, false, None);
        assert!((s.temperature(&[]) - 0.05).abs() < 1e-15);
        // The fixed rule ignores it.
        let fixed = SelectorParams {
            temperature: Temperature::Fixed,
            tau: 0.01,
            ..Default::default()
        };
        let mut f = two_goals(SelectorKind::Grail, &fixed, &competence);
        f.feedback(&state, 0, true, None);
        assert_eq!(f.temperature(&[0.0, 5.0]), 0.01);
        // The spread rule reads the values on offer: τ · (max − min).
        let spread = SelectorParams {
            temperature: Temperature::Spread,
            tau: 0.25,
            ..Default::default()
        };
        let p = GoalSelector::new(
            SelectorKind::MGrail,
            &spread,
            &competence,
            3,
            stream(1, "s"),
        );
        assert_eq!(p.temperature(&[0.2, -0.2, 0.6]), 0.2);
        assert_eq!(p.temperature(&[0.3, 0.3, 0.3]), 0.25 * 1e-12);
    }

    #[test]
    fn bandit_values_are_symmetric_in_alpha_and_beta() {
        // With the signed improvement, V = EMA_α(ΔC) and C = EMA_β(outcome):
        // V is the change of EMA_α(EMA_β(outcome)), and the two linear
        // filters commute. Swapping selector.alpha and competence.beta leaves
        // a bandit's values (and so its choices) unchanged. M-GRAIL's
        // bootstrap breaks the symmetry (here from the trial's own state,
        // so with `standstill = "bootstrap"`: the default takes none there).
        use crate::rng::stream;
        use rand::Rng as _;
        let make = |alpha: f64, beta: f64, kind| {
            GoalSelector::new(
                kind,
                &SelectorParams {
                    alpha,
                    novelty: 0.0,
                    standstill: Standstill::Bootstrap,
                    ..Default::default()
                },
                &CompetenceParams {
                    beta,
                    absolute: false,
                    prior: Prior::Zero,
                    model: Model::Table,
                    progress: Measure::Step,
                    ..Default::default()
                },
                3,
                stream(1, "s"),
            )
        };
        let mut outcomes = stream(2, "outcomes");
        let state = WorldState {
            context: vec![true],
            on: vec![false, false, false],
        };
        for kind in [SelectorKind::Grail, SelectorKind::CGrail] {
            let (mut a, mut b) = (make(0.3, 0.1, kind), make(0.1, 0.3, kind));
            for t in 0..300 {
                let goal = t % 3;
                let success = outcomes.random::<f64>() < 0.2 + 0.2 * goal as f64;
                a.feedback(&state, goal, success, None);
                b.feedback(&state, goal, success, None);
                for (x, y) in a.values(&state).iter().zip(b.values(&state)) {
                    assert!((x - y).abs() < 1e-12, "{kind}: {x} vs {y}");
                }
            }
        }
        let (mut a, mut b) = (
            make(0.3, 0.1, SelectorKind::MGrail),
            make(0.1, 0.3, SelectorKind::MGrail),
        );
        for goal in [0, 1, 2, 0, 1, 2] {
            a.feedback(&state, goal, true, Some(&state));
            b.feedback(&state, goal, true, Some(&state));
        }
        assert!((a.values(&state)[0] - b.values(&state)[0]).abs() > 1e-6);
    }
}
