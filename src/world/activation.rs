//! Activation rules: when a touched sphere lights up.
//!
//! A precondition is a conjunction of literals over context features and
//! spheres (`"c"`, `"!cf"`). A touched sphere lights up when its precondition
//! holds at that moment, and stays on until the epoch ends.

use serde::{Deserialize, Serialize};

/// What a literal talks about: a context feature or a sphere, by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Atom {
    Context(usize),
    Sphere(usize),
}

/// An atom, possibly negated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Literal {
    pub atom: Atom,
    pub negated: bool,
}

impl Literal {
    pub fn holds(&self, context: &[bool], on: &[bool]) -> bool {
        let value = match self.atom {
            Atom::Context(i) => context[i],
            Atom::Sphere(i) => on[i],
        };
        value != self.negated
    }
}

/// A conjunction of literals; the empty conjunction always holds.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Precondition(pub Vec<Literal>);

impl Precondition {
    pub fn holds(&self, context: &[bool], on: &[bool]) -> bool {
        self.0.iter().all(|l| l.holds(context, on))
    }

    /// The smallest world state in which this precondition holds: the literals
    /// it names set as it needs them, everything else off. `None` when the
    /// precondition contradicts itself (`x` and `!x`).
    pub fn witness(&self, contexts: usize, spheres: usize) -> Option<(Vec<bool>, Vec<bool>)> {
        let mut context = vec![false; contexts];
        let mut on = vec![false; spheres];
        for l in &self.0 {
            match l.atom {
                Atom::Context(i) => context[i] = !l.negated,
                Atom::Sphere(i) => on[i] = !l.negated,
            }
        }
        self.holds(&context, &on).then_some((context, on))
    }
}

/// Spheres touched during one control step, and which of them light up.
///
/// Touches are resolved in sphere order against the state before the step, so
/// the outcome of a step does not depend on the order rapier reports contacts.
pub fn apply_touches(
    preconditions: &[Precondition],
    context: &[bool],
    on: &mut [bool],
    touched: &[bool],
    lit: &mut Vec<usize>,
) {
    lit.clear();
    for (i, pre) in preconditions.iter().enumerate() {
        if touched[i] && pre.holds(context, on) {
            lit.push(i);
        }
    }
    for &i in lit.iter() {
        on[i] = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lit(atom: Atom, negated: bool) -> Literal {
        Literal { atom, negated }
    }

    #[test]
    fn conjunction_and_negation() {
        let p = Precondition(vec![
            lit(Atom::Context(0), true),
            lit(Atom::Sphere(1), false),
        ]);
        assert!(p.holds(&[false], &[false, true]));
        assert!(!p.holds(&[true], &[false, true]));
        assert!(!p.holds(&[false], &[false, false]));
        assert!(Precondition::default().holds(&[], &[]));
    }

    #[test]
    fn witness_sets_only_what_is_needed() {
        let p = Precondition(vec![
            lit(Atom::Context(1), false),
            lit(Atom::Sphere(2), false),
        ]);
        let (c, s) = p.witness(2, 3).unwrap();
        assert_eq!(c, vec![false, true]);
        assert_eq!(s, vec![false, false, true]);
        let contradiction = Precondition(vec![
            lit(Atom::Sphere(0), false),
            lit(Atom::Sphere(0), true),
        ]);
        assert!(contradiction.witness(0, 1).is_none());
    }

    #[test]
    fn touches_use_the_state_before_the_step() {
        // b needs a. Touching a and b in the same step lights a only.
        let pre = vec![
            Precondition::default(),
            Precondition(vec![lit(Atom::Sphere(0), false)]),
        ];
        let mut on = vec![false, false];
        let mut lit_now = Vec::new();
        apply_touches(&pre, &[], &mut on, &[true, true], &mut lit_now);
        assert_eq!(lit_now, vec![0]);
        assert_eq!(on, vec![true, false]);
        apply_touches(&pre, &[], &mut on, &[false, true], &mut lit_now);
        assert_eq!(lit_now, vec![1]);
        assert_eq!(on, vec![true, true]);
    }
}
