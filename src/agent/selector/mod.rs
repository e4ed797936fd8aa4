//! Goal selectors: which goal to practise next.
//!
//! Every selector values the goals in the current world state and the shared
//! choice rule ([`choice`]) turns values into a goal, at the temperature
//! [`temperature`] sets. After the trial the selector's competence
//! ([`crate::agent::competence`]) yields the intrinsic reward, the
//! [`novelty`] bonus is added to it, and the selector learns its values
//! ([`values`]) from the sum.
//!
//! | selector | key of competence and values | value update |
//! |---|---|---|
//! | `random` | one key | none: uniform choice |
//! | `grail` | one key | V[g] += α (im − V[g]), then [`plan`]ning sweeps with γ 0 ([`bandit`]) |
//! | `c-grail` | state at trial start | V[s][g] += α (im − V[s][g]), then [`plan`]ning sweeps with γ 0 ([`bandit`]) |
//! | `m-grail` | state at trial start | Q[s][g] += α (im + γ max Q[s'] − Q[s][g]), then [`plan`]ning sweeps ([`mgrail`]) |
//!
//! The parameters are in [`parameters`].

pub mod bandit;
pub mod choice;
pub mod mgrail;
pub mod novelty;
pub mod parameters;
pub mod plan;
pub mod random;
pub mod temperature;
pub mod values;

pub use parameters::{MAX_PLANNING, SelectorKind, SelectorParams, Standstill, Temperature};
pub use values::{ValueLearner, ValueTable};

use super::competence::{Competence, CompetenceParams, CompetenceState, Progress};
use super::estimate::View;
use crate::rng::{Rng, RngState};
use crate::world::WorldState;
use novelty::Novelty;
use serde::{Deserialize, Serialize};
use temperature::Scale;

/// What the selector's own measures say a trial would pay now, for
/// planning: from a pair where the goal lights, the expected gain
/// of its pooled skill; elsewhere the pair's recent mean without the bonus
/// (0 for a pair never tried); plus the novelty bonus the pair's next trial
/// would earn.
struct Outlook<'a> {
    /// κ of the novelty bonus.
    kappa: f64,
    competence: &'a Competence,
    novelty: &'a Novelty,
}

impl plan::RewardNow for Outlook<'_> {
    fn reward_now(&self, view: &View, goal: usize, recent: Option<f64>) -> f64 {
        let gain = self.competence.expected_gain(view, goal);
        gain.or(recent).unwrap_or(0.0)
            + self
                .novelty
                .next_bonus(self.kappa, self.competence, view, goal)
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
    tried_with: Vec<((usize, usize, bool), u32)>,
}

/// The goal selector: competence, intrinsic motivation and goal choice.
pub struct GoalSelector {
    pub kind: SelectorKind,
    params: SelectorParams,
    competence: Competence,
    learner: Box<dyn ValueLearner>,
    rng: Rng,
    /// The running size of |im| (the relative temperature's scale).
    scale: Scale,
    novelty: Novelty,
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
            SelectorKind::Grail => Box::new(bandit::new(params, goals, false)),
            SelectorKind::CGrail => Box::new(bandit::new(params, goals, true)),
            SelectorKind::MGrail => Box::new(mgrail::MGrail::new(params, goals)),
        };
        GoalSelector {
            kind,
            params: params.clone(),
            competence: Competence::new(competence, goals),
            learner,
            rng,
            scale: Scale::default(),
            novelty: Novelty::default(),
        }
    }

    pub fn state(&self) -> SelectorState {
        SelectorState {
            kind: self.kind,
            competence: self.competence.state(),
            values: self.learner.table().cloned(),
            plan: self.learner.plan().cloned(),
            rng: RngState::of(&self.rng),
            scale: self.scale.0,
            tried_with: self.novelty.counts(),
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
        self.scale = Scale(state.scale);
        self.novelty = Novelty::from_counts(state.tried_with);
        Ok(())
    }

    /// The softmax temperature in force now.
    pub fn temperature(&self) -> f64 {
        self.scale.temperature(&self.params)
    }

    /// Choose the goal to practise from `state`.
    pub fn choose(&mut self, state: &WorldState) -> Choice {
        let values = self.values(state);
        let goal = match self.kind {
            SelectorKind::Random => choice::uniform(values.len(), &mut self.rng),
            _ => choice::softmax_epsilon(
                &values,
                self.temperature(),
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
        choice::softmax_epsilon_probabilities(&values, self.temperature(), self.params.epsilon)
    }

    /// The outcome of practising `goal` from `state`; `next` is the state the
    /// next trial of the same epoch starts from, `None` when the epoch ended.
    pub fn feedback(
        &mut self,
        state: &WorldState,
        goal: usize,
        success: bool,
        next: Option<&WorldState>,
    ) -> Progress {
        let view = self.view(state);
        let progress = self.competence.update(&view, goal, success);
        self.scale.observe(&self.params, progress.im);
        let next = next.map(|s| self.view(s));
        let bonus = self
            .novelty
            .trial_bonus(self.params.novelty, &self.competence, &view, goal);
        let outlook = Outlook {
            kappa: self.params.novelty,
            competence: &self.competence,
            novelty: &self.novelty,
        };
        self.learner.learn(
            &view,
            goal,
            (progress.im + bonus, bonus),
            next.as_ref(),
            &outlook,
        );
        progress
    }

    /// How competence and values see `state`.
    fn view(&self, state: &WorldState) -> View {
        View::of(state, self.learner.contextual())
    }

    /// The selector's competence estimate for `goal` in `state`.
    pub fn competence(&self, state: &WorldState, goal: usize) -> f64 {
        self.competence.get(&self.view(state), goal)
    }

    pub fn values(&self, state: &WorldState) -> Vec<f64> {
        self.learner.values(&self.view(state))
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

    /// A selector with a novelty bonus κ = 0.4, α = 0.5, no planning, over the paper's
    /// plain competence (signed step, β = 0.5, zero prior).
    fn with_novelty(kind: SelectorKind) -> GoalSelector {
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
            planning: 0,
            ..Default::default()
        };
        two_goals(kind, &params, &competence)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn planning_offers_each_goal_at_the_bonus_its_next_trial_would_earn() {
        let s0 = spheres(&[false, false]);
        let params = SelectorParams {
            alpha: 0.5,
            planning: 1,
            novelty: 0.1,
            ..Default::default()
        };
        let mut s = two_goals(SelectorKind::MGrail, &params, &bare_skill());
        // Goal 0 fails, never lit: no gain, a bonus 0.1 / √1 (every bit
        // seen once with it), so the trial's own update gives 0.05. The
        // sweep moves it towards what its next trial would pay, 0.1 / √2;
        // goal 1, never tried, is offered at its first trial's bonus,
        // 0.5 · 0.1.
        s.feedback(&s0, 0, false, None);
        let v = s.values(&s0);
        let next = 0.05 + 0.5 * (0.1 / 2f64.sqrt() - 0.05);
        assert!(close(v[0], next) && close(v[1], 0.05), "{v:?}");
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
            planning: 0,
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
    fn planning_reads_the_expected_gain_where_the_goal_lights() {
        let s0 = spheres(&[false, false]);
        let params = SelectorParams {
            alpha: 0.5,
            planning: 1,
            novelty: 0.0,
            ..Default::default()
        };
        let mut s = two_goals(SelectorKind::MGrail, &params, &bare_skill());
        // Goal 0 lights from s0: fast 0.5, slow 0.25, im 0.25, so the
        // trial's own update gives 0.125. The sweep reads the expected
        // gain now, 0.5 · 0.3125 + 0.5 · 0.0625 = 0.1875 (a success would
        // pay 0.3125, a failure 0.0625): 0.15625.
        s.feedback(&s0, 0, true, None);
        let v = s.values(&s0);
        assert!(close(v[0], 0.15625) && v[1] == 0.0, "{v:?}");
    }

    #[test]
    fn a_feature_bonus_counts_a_goals_trials_with_each_bit_of_the_state() {
        let st = |a: bool, b: bool| WorldState {
            context: vec![],
            on: vec![a, b],
        };
        {
            let mut s = with_novelty(SelectorKind::CGrail);
            // Goal 1, never lit, fails with sphere 0 lit, then with sphere 1
            // lit: each time some bit is new to it, bonus 0.4.
            s.feedback(&st(true, false), 1, false, None);
            s.feedback(&st(false, true), 1, false, None);
            assert!(close(s.values(&st(false, true))[1], 0.2));
            // Both lit: a new pattern, but each of its bits has been seen
            // once with goal 1, so n = 2 (a count per exact state would say 1).
            s.feedback(&st(true, true), 1, false, None);
            let v = 0.5 * 0.4 / 2f64.sqrt();
            assert!(close(s.values(&st(true, true))[1], v));
            // Its first success ends the bonus: im = 0.5 alone.
            s.feedback(&st(true, true), 1, true, None);
            assert!(close(s.values(&st(true, true))[1], v + 0.5 * (0.5 - v)));
            s.feedback(&st(true, false), 1, false, None);
            assert!(close(s.values(&st(true, false))[1], 0.1));
        }
        // A blind selector counts the goal's trials: 0.4, then 0.4 / √2.
        let mut g = with_novelty(SelectorKind::Grail);
        g.feedback(&st(true, false), 0, false, None);
        g.feedback(&st(false, true), 0, false, None);
        assert!(close(
            g.values(&st(true, true))[0],
            0.2 + 0.5 * (0.4 / 2f64.sqrt() - 0.2)
        ));
    }

    #[test]
    fn relative_temperature_follows_the_size_of_intrinsic_rewards() {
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
        assert_eq!(s.temperature(), 0.2 * 1e-12);
        // im = 0.5 · (1 − 0) = 0.5: S = 0.5 · 0.5 = 0.25, τ · S = 0.05.
        s.feedback(&state, 0, true, None);
        assert!((s.temperature() - 0.05).abs() < 1e-15);
        // im = 0.5 · (0 − 0.5) = −0.25: S = 0.25 + 0.5 · (0.25 − 0.25) = 0.25.
        s.feedback(&state, 0, false, None);
        assert!((s.temperature() - 0.05).abs() < 1e-15);
        // The fixed rule ignores it.
        let fixed = SelectorParams {
            temperature: Temperature::Fixed,
            tau: 0.01,
            ..Default::default()
        };
        let mut f = two_goals(SelectorKind::Grail, &fixed, &competence);
        f.feedback(&state, 0, true, None);
        assert_eq!(f.temperature(), 0.01);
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
                    planning: 0,
                    ..Default::default()
                },
                &CompetenceParams {
                    beta,
                    absolute: false,
                    prior: Prior::Zero,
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
