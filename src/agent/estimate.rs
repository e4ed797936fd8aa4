//! Estimates per (state, goal): the table shared by competence and by the
//! selectors' values.
//!
//! As in the paper, one number is kept per (state, goal), the state being
//! the whole bit pattern of context features and spheres at trial start.
//! A view of a state carries its key (the bit pattern, for the table) and
//! its bits as numbers (what the novelty bonus counts per feature). A blind
//! view (GRAIL) sees a single state.

use crate::world::WorldState;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A world state as an estimate sees it: its key and its features, the
/// constant 1 first, then one 0/1 per context feature and sphere.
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

/// One estimate per (state, goal); an entry not yet measured reads as the
/// caller's `unmeasured` value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimates {
    goals: usize,
    table: BTreeMap<u64, Vec<Option<f64>>>,
}

impl Estimates {
    pub fn new(goals: usize) -> Self {
        Estimates {
            goals,
            table: BTreeMap::new(),
        }
    }

    /// The table's entry at `view`, if it has one.
    fn entry(&self, view: &View, goal: usize) -> Option<f64> {
        self.table.get(&view.key).and_then(|row| row[goal])
    }

    /// The estimate at `view`, `unmeasured` where the table has no entry yet.
    pub fn get(&self, view: &View, goal: usize, unmeasured: f64) -> f64 {
        self.entry(view, goal).unwrap_or(unmeasured)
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

    /// The highest estimate among the entries measured for `goal` (0 if none).
    pub fn best_entry(&self, goal: usize) -> f64 {
        self.table
            .values()
            .filter_map(|row| row[goal])
            .fold(0.0, f64::max)
    }

    /// Move the estimate at `view` a fraction `rate` of the way to `target`;
    /// `from` is where an unmeasured entry starts. Returns (before, after).
    pub fn nudge(
        &mut self,
        view: &View,
        goal: usize,
        rate: f64,
        target: f64,
        from: f64,
    ) -> (f64, f64) {
        let before = self.get(view, goal, from);
        let after = before + rate * (target - before);
        let goals = self.goals;
        self.table
            .entry(view.key)
            .or_insert_with(|| vec![None; goals])[goal] = Some(after);
        (before, after)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(on: &[bool]) -> View {
        View::of_spheres(on)
    }

    #[test]
    fn a_table_keeps_states_apart() {
        let mut e = Estimates::new(2);
        let (s, t) = (view(&[true, false]), view(&[true, true]));
        assert_eq!(e.nudge(&s, 1, 0.5, 1.0, 0.25), (0.25, 0.625));
        assert_eq!(e.entry(&t, 1), None);
        assert_eq!(e.get(&t, 1, 0.0), 0.0);
        assert_eq!(e.best_entry(1), 0.625);
        assert_eq!(e.row(&s, 0.0), vec![0.0, 0.625]);
        assert_eq!(e.max(&s, 0.0), 0.625);
    }

    #[test]
    fn a_blind_view_is_one_state() {
        let a = View::of(
            &WorldState {
                context: vec![true],
                on: vec![true, false],
            },
            false,
        );
        assert_eq!(a.features, vec![1.0]);
        let mut e = Estimates::new(1);
        e.nudge(&a, 0, 0.25, 1.0, 0.0);
        e.nudge(&a, 0, 0.25, 1.0, 0.0);
        assert!((e.get(&a, 0, 0.0) - 0.4375).abs() < 1e-12);
    }
}
