//! Estimates per (state, goal): the shape shared by competence and by the
//! selectors' values.
//!
//! The paper keeps one number per (state, goal), the state being the whole
//! bit pattern of context features and spheres at trial start
//! ([`Model::Table`]). With six spheres that is up to 64 separate entries per
//! goal, and what is learned in one pattern says nothing about the next: a
//! goal that needs sphere f must be relearned in each of the 32 patterns of
//! the other five spheres, and a selector that found it worth practising with
//! f and d lit does not know it is just as good with f and b lit.
//!
//! [`Model::Linear`] estimates instead `w_g · x(s)`, with
//! `x(s) = (1, context bits, sphere bits)`, and moves it by normalised
//! least mean squares: `w_g += r (target − w_g · x) x / |x|²`. At the state
//! trained the estimate moves exactly as the table's entry would, a fraction
//! `r` of the way to the target; every state sharing its features moves with
//! it. A goal that needs f learns a weight on f's bit. The blind key of GRAIL
//! (`x = (1)`) makes both models the same single number per goal.
//!
//! [`Model::Fallback`] keeps both: the table's entry where the state has one,
//! the linear estimate where it has none, and a new entry starts from that
//! estimate instead of from nothing. Both learn from every nudge, except
//! those of [`Source::Plan`] (M-GRAIL's planning sweeps): those move only
//! the table, so the shared weights learn from real trials alone.

use crate::world::WorldState;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How estimates generalise across world states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// One entry per state bit pattern, as in the paper.
    Table,
    /// Linear in (1, context bits, sphere bits).
    Linear,
    /// The table where it has an entry, else the linear estimate (selector
    /// values only).
    Fallback,
}

/// The most positions in an epoch [`View::clocked`] keeps apart (1–255 in
/// the key's top 8 bits; 0 there is a view without the clock).
pub const CLOCK_PHASES: usize = 255;

/// Where the target of a nudge comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A trial the selector made.
    Trial,
    /// The selector's own model of its trials (M-GRAIL's planning).
    Plan,
}

/// A world state as an estimate sees it: its key (for tables) and its
/// features (for linear estimates). A blind view (GRAIL) sees one state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct View {
    pub key: u64,
    pub features: Vec<f64>,
}

impl View {
    pub fn of(state: &WorldState, contextual: bool) -> View {
        if !contextual {
            return View {
                key: 0,
                features: vec![1.0],
            };
        }
        let bit = |b: &bool| if *b { 1.0 } else { 0.0 };
        let mut features = Vec::with_capacity(1 + state.context.len() + state.on.len());
        features.push(1.0);
        features.extend(state.context.iter().chain(&state.on).map(bit));
        View {
            key: state.key(),
            features,
        }
    }

    /// This view with the epoch clock: the trial's position `phase` among
    /// the `of` trials of an epoch, in the key's top 8 bits (world states
    /// have fewer than 56 bits) and as a one-hot tail of the features.
    /// Positions from [`CLOCK_PHASES`] on would share keys; the scenario
    /// check refuses such epochs.
    pub fn clocked(&self, phase: usize, of: usize) -> View {
        let mut features = self.features.clone();
        features.extend((0..of).map(|i| if i == phase { 1.0 } else { 0.0 }));
        View {
            key: self.state_key() | ((phase as u64 % CLOCK_PHASES as u64 + 1) << 56),
            features,
        }
    }

    /// This view without the epoch clock: the world state's key and its
    /// first `bits` features, the ones [`View::clocked`] appended after.
    pub fn unclocked(&self, bits: usize) -> View {
        View {
            key: self.state_key(),
            features: self.features[..bits.min(self.features.len())].to_vec(),
        }
    }

    /// The key of the world state alone, without the epoch clock.
    pub fn state_key(&self) -> u64 {
        self.key & ((1 << 56) - 1)
    }

    /// A contextual view of sphere bits alone (tests build states with it).
    #[cfg(test)]
    pub fn of_spheres(on: &[bool]) -> View {
        View::of(
            &WorldState {
                context: vec![],
                on: on.to_vec(),
            },
            true,
        )
    }
}

/// One estimate per goal over world states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimates {
    model: Model,
    goals: usize,
    table: BTreeMap<u64, Vec<Option<f64>>>,
    /// Linear weights per goal, sized at the first view.
    weights: Vec<Vec<f64>>,
}

impl Estimates {
    pub fn new(model: Model, goals: usize) -> Self {
        Estimates {
            model,
            goals,
            table: BTreeMap::new(),
            weights: Vec::new(),
        }
    }

    /// The estimate at `view`, or `None` where a table has no entry yet (a
    /// linear estimate always has one: its generalisation, 0 at the start).
    fn measured(&self, view: &View, goal: usize) -> Option<f64> {
        match self.model {
            Model::Table => self.entry(view, goal),
            Model::Linear => Some(self.linear(view, goal)),
            Model::Fallback => Some(
                self.entry(view, goal)
                    .unwrap_or_else(|| self.linear(view, goal)),
            ),
        }
    }

    /// The table's entry at `view`, if it has one.
    fn entry(&self, view: &View, goal: usize) -> Option<f64> {
        self.table.get(&view.key).and_then(|row| row[goal])
    }

    /// The linear estimate at `view`: w_g · x(s), 0 before any nudge.
    fn linear(&self, view: &View, goal: usize) -> f64 {
        self.weights
            .get(goal)
            .map_or(0.0, |w| dot(w, &view.features))
    }

    /// The estimate at `view`, `unmeasured` where a table has no entry yet.
    pub fn get(&self, view: &View, goal: usize, unmeasured: f64) -> f64 {
        self.measured(view, goal).unwrap_or(unmeasured)
    }

    /// The highest goal's estimate at `view`, without building the row
    /// (M-GRAIL's bootstrap reads it for every outcome of every sweep).
    pub fn max(&self, view: &View, unmeasured: f64) -> f64 {
        (0..self.goals)
            .map(|g| self.get(view, g, unmeasured))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Every goal's estimate at `view`.
    pub fn row(&self, view: &View, unmeasured: f64) -> Vec<f64> {
        (0..self.goals)
            .map(|g| self.get(view, g, unmeasured))
            .collect()
    }

    /// The highest estimate among the table entries measured for `goal`
    /// (0 if none; a linear estimate has no entries and gives 0).
    pub fn best_entry(&self, goal: usize) -> f64 {
        self.table
            .values()
            .filter_map(|row| row[goal])
            .fold(0.0, f64::max)
    }

    /// Move the estimate at `view` a fraction `rate` of the way to `target`;
    /// `from` is where an unmeasured table entry starts (under
    /// [`Model::Fallback`], the linear estimate). Returns (before, after).
    pub fn nudge(
        &mut self,
        view: &View,
        goal: usize,
        rate: f64,
        target: f64,
        from: f64,
    ) -> (f64, f64) {
        self.nudge_from(Source::Trial, view, goal, (rate, target, from))
    }

    /// [`nudge`](Self::nudge) with where the target comes from: under
    /// [`Model::Fallback`] a target of [`Source::Plan`] moves only the
    /// table; the other models move alike from either source.
    pub fn nudge_from(
        &mut self,
        source: Source,
        view: &View,
        goal: usize,
        (rate, target, from): (f64, f64, f64),
    ) -> (f64, f64) {
        let before = self.get(view, goal, from);
        if matches!(self.model, Model::Table | Model::Fallback) {
            let goals = self.goals;
            self.table
                .entry(view.key)
                .or_insert_with(|| vec![None; goals])[goal] =
                Some(before + rate * (target - before));
        }
        if self.model == Model::Linear || (self.model == Model::Fallback && source == Source::Trial)
        {
            // The weights move from their own estimate: `before` under
            // linear; under fallback it may differ from the table's entry.
            let own = match self.model {
                Model::Linear => before,
                _ => self.linear(view, goal),
            };
            let step = rate * (target - own);
            let n = view.features.len();
            if self.weights.is_empty() {
                self.weights = vec![vec![0.0; n]; self.goals];
            }
            let norm2: f64 = view.features.iter().map(|x| x * x).sum();
            for (w, x) in self.weights[goal].iter_mut().zip(&view.features) {
                *w += step * x / norm2;
            }
        }
        (before, self.get(view, goal, from))
    }
}

fn dot(w: &[f64], x: &[f64]) -> f64 {
    w.iter().zip(x).map(|(a, b)| a * b).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(on: &[bool]) -> View {
        View::of_spheres(on)
    }

    #[test]
    fn a_table_keeps_states_apart() {
        let mut e = Estimates::new(Model::Table, 2);
        let (s, t) = (view(&[true, false]), view(&[true, true]));
        assert_eq!(e.nudge(&s, 1, 0.5, 1.0, 0.25), (0.25, 0.625));
        assert_eq!(e.measured(&t, 1), None);
        assert_eq!(e.get(&t, 1, 0.0), 0.0);
        assert_eq!(e.best_entry(1), 0.625);
        assert_eq!(e.row(&s, 0.0), vec![0.0, 0.625]);
    }

    #[test]
    fn a_linear_estimate_moves_like_the_table_where_trained_and_generalises() {
        let mut e = Estimates::new(Model::Linear, 2);
        let s = view(&[true, false]); // x = (1, 1, 0), |x|² = 2
        let (before, after) = e.nudge(&s, 1, 0.5, 1.0, 0.3);
        // Unmeasured is ignored: a linear estimate starts at w · x = 0.
        assert_eq!(before, 0.0);
        assert!((after - 0.5).abs() < 1e-12);
        // w = 0.5 · (1, 1, 0) / 2 = (0.25, 0.25, 0): a state sharing the
        // first sphere gets 0.5, one with only the second lit 0.25.
        assert!((e.get(&view(&[true, true]), 1, 0.0) - 0.5).abs() < 1e-12);
        assert!((e.get(&view(&[false, true]), 1, 0.0) - 0.25).abs() < 1e-12);
        assert_eq!(e.get(&s, 0, 0.0), 0.0);
        // Repeated targets: 1 with the first sphere on, 0 with it off.
        let off = view(&[false, false]);
        for _ in 0..200 {
            e.nudge(&s, 1, 0.3, 1.0, 0.0);
            e.nudge(&off, 1, 0.3, 0.0, 0.0);
        }
        assert!((e.get(&view(&[true, true]), 1, 0.0) - 1.0).abs() < 1e-6);
        assert!(e.get(&view(&[false, true]), 1, 0.0).abs() < 1e-6);
    }

    #[test]
    fn a_fallback_reads_the_table_where_it_has_an_entry_and_the_weights_elsewhere() {
        let mut e = Estimates::new(Model::Fallback, 2);
        let s = view(&[true, false]); // x = (1, 1, 0), |x|² = 2
        // A real trial: the entry starts from the linear estimate (0, not
        // `from`) and moves half way, 0.5; the weights move the same step,
        // w = 0.5 · (1, 1, 0) / 2.
        assert_eq!(e.nudge(&s, 1, 0.5, 1.0, 0.3), (0.0, 0.5));
        // A state never measured reads the weights: 0.25 + 0.25 with the
        // first sphere lit, 0.25 with only the second.
        let t = view(&[true, true]);
        assert!((e.get(&t, 1, 0.0) - 0.5).abs() < 1e-12);
        assert!((e.get(&view(&[false, true]), 1, 0.0) - 0.25).abs() < 1e-12);
        // An imagined nudge moves the table only: the entry at s goes to
        // 0.5 + 0.5 · (0 − 0.5) = 0.25; the weights (and so t) stay.
        let planned = |e: &mut Estimates, target, from| {
            e.nudge_from(Source::Plan, &s, 1, (0.5, target, from))
        };
        assert_eq!(planned(&mut e, 0.0, 0.0), (0.5, 0.25));
        assert!((e.get(&t, 1, 0.0) - 0.5).abs() < 1e-12);
        // A real nudge at s again: the entry from its own 0.25 to 0.625;
        // the weights from their own 0.5 at s to 0.75 (w · x moves by
        // 0.25: w = (0.375, 0.375, 0)), so t reads 0.75.
        assert_eq!(e.nudge(&s, 1, 0.5, 1.0, 0.0), (0.25, 0.625));
        assert!((e.get(&t, 1, 0.0) - 0.75).abs() < 1e-12);
        // A first real nudge at t starts its entry from that 0.75.
        assert_eq!(e.nudge(&t, 1, 0.5, 0.0, 0.0), (0.75, 0.375));
        // The other models: an imagined nudge is a nudge.
        for model in [Model::Table, Model::Linear] {
            let (mut a, mut b) = (Estimates::new(model, 1), Estimates::new(model, 1));
            for (target, from) in [(1.0, 0.2), (0.4, 0.0)] {
                a.nudge(&s, 0, 0.5, target, from);
                b.nudge_from(Source::Plan, &s, 0, (0.5, target, from));
            }
            assert_eq!(a, b, "{model:?}");
        }
    }

    #[test]
    fn the_epoch_clock_comes_off_as_it_went_on() {
        let state = view(&[true, false]);
        let clocked = state.clocked(2, 4);
        assert_ne!(clocked.key, state.key);
        assert_eq!(clocked.features.len(), state.features.len() + 4);
        assert_eq!(clocked.state_key(), state.key);
        assert_eq!(clocked.unclocked(state.features.len()), state);
    }

    #[test]
    fn a_blind_view_is_one_state_for_both_models() {
        let a = View::of(
            &WorldState {
                context: vec![true],
                on: vec![true, false],
            },
            false,
        );
        assert_eq!(a.features, vec![1.0]);
        for model in [Model::Table, Model::Linear, Model::Fallback] {
            let mut e = Estimates::new(model, 1);
            e.nudge(&a, 0, 0.25, 1.0, 0.0);
            e.nudge(&a, 0, 0.25, 1.0, 0.0);
            assert!((e.get(&a, 0, 0.0) - 0.4375).abs() < 1e-12, "{model:?}");
        }
    }
}
