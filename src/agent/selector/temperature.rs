//! The softmax temperature: fixed, as in the paper, or relative to the size
//! of the intrinsic rewards seen so far.
//!
//! Intrinsic rewards shrink by orders of magnitude as goals are mastered, so
//! a fixed τ that is greedy early is uniform late. Under `relative` the
//! temperature is τ · S, S an exponential moving average (the values' rate
//! α) of |im| over every trial, and the choice keeps its sharpness.

use super::parameters::{SelectorParams, Temperature};

/// The running size S of intrinsic rewards.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Scale(pub f64);

impl Scale {
    /// S += α (|im| − S), after every trial.
    pub fn observe(&mut self, params: &SelectorParams, im: f64) {
        self.0 += params.alpha * (im.abs() - self.0);
    }

    /// The temperature in force now.
    pub fn temperature(&self, params: &SelectorParams) -> f64 {
        match params.temperature {
            Temperature::Fixed => params.tau,
            // Before any intrinsic reward every value is 0: any scale gives uniform.
            Temperature::Relative => params.tau * self.0.max(1e-12),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_temperature_follows_the_size_of_intrinsic_rewards() {
        let p = SelectorParams {
            alpha: 0.5,
            tau: 0.5,
            ..Default::default()
        };
        let mut s = Scale::default();
        assert_eq!(s.temperature(&p), 0.5 * 1e-12);
        s.observe(&p, -0.2);
        assert!((s.0 - 0.1).abs() < 1e-15);
        assert!((s.temperature(&p) - 0.05).abs() < 1e-15);
        let fixed = SelectorParams {
            temperature: Temperature::Fixed,
            ..p
        };
        assert_eq!(s.temperature(&fixed), 0.5);
    }
}
