//! Milestones for the text log, the wasted-trial rate and the moving mean
//! drawn over competence, derived from the events as they arrive
//! (docs/design.md, "Measuring", defines the first two).
//!
//! Kept apart from the Rerun calls so the rules can be tested on their own.

use std::collections::VecDeque;

/// Watches trials and evaluations and says when something worth a line in
/// the text log happened.
#[derive(Debug, Clone)]
pub struct Milestones {
    goals: Vec<String>,
    learned: f64,
    first_success: Vec<bool>,
    is_learned: Vec<bool>,
    overall_095: bool,
    overall_100: bool,
}

impl Milestones {
    pub fn new(goals: Vec<String>, learned: f64) -> Self {
        let n = goals.len();
        Milestones {
            goals,
            learned,
            first_success: vec![false; n],
            is_learned: vec![false; n],
            overall_095: false,
            overall_100: false,
        }
    }

    /// A training trial ended: its goal's first success is a milestone.
    pub fn trial(&mut self, trial: u64, epoch: u64, goal: usize, success: bool) -> Option<String> {
        if success && !std::mem::replace(&mut self.first_success[goal], true) {
            return Some(format!(
                "first success at goal {} (trial {trial}, epoch {epoch})",
                self.goals[goal]
            ));
        }
        None
    }

    /// An evaluation: goals reaching (or falling back below) the learned
    /// threshold, and overall performance reaching 0.95 and 1.0.
    pub fn evaluation(&mut self, trial: u64, epoch: u64, performance: &[f64]) -> Vec<String> {
        let mut out = Vec::new();
        let tol = 1e-9;
        for (g, &p) in performance.iter().enumerate() {
            let now = p >= self.learned - tol;
            if now != self.is_learned[g] {
                self.is_learned[g] = now;
                let what = if now { "learned" } else { "no longer learned" };
                out.push(format!(
                    "goal {} {what}: performance {p:.2} (trial {trial}, epoch {epoch})",
                    self.goals[g]
                ));
            }
        }
        let overall = performance.iter().sum::<f64>() / performance.len().max(1) as f64;
        if overall >= 0.95 - tol && !std::mem::replace(&mut self.overall_095, true) {
            out.push(format!(
                "overall performance reached 0.95 (trial {trial}, epoch {epoch})"
            ));
        }
        if overall >= 1.0 - tol && !std::mem::replace(&mut self.overall_100, true) {
            out.push(format!(
                "overall performance perfect (trial {trial}, epoch {epoch})"
            ));
        }
        out
    }
}

/// Fraction of wasted trials among the last `window`.
#[derive(Debug, Clone)]
pub struct WastedRate {
    window: usize,
    recent: VecDeque<bool>,
    wasted: usize,
}

impl WastedRate {
    pub fn new(window: usize) -> Self {
        WastedRate {
            window: window.max(1),
            recent: VecDeque::new(),
            wasted: 0,
        }
    }

    /// Fold one trial in; returns the rate over the window so far.
    pub fn push(&mut self, wasted: bool) -> f64 {
        self.recent.push_back(wasted);
        self.wasted += usize::from(wasted);
        if self.recent.len() > self.window && self.recent.pop_front() == Some(true) {
            self.wasted -= 1;
        }
        self.wasted as f64 / self.recent.len() as f64
    }
}

/// The mean of the last values pushed, over a fixed window.
#[derive(Debug, Clone)]
pub struct MovingMean {
    window: usize,
    recent: VecDeque<f64>,
    sum: f64,
}

impl MovingMean {
    pub fn new(window: usize) -> Self {
        MovingMean {
            window: window.max(1),
            recent: VecDeque::new(),
            sum: 0.0,
        }
    }

    /// Fold one value in; returns the mean over the window so far.
    pub fn push(&mut self, value: f64) -> f64 {
        self.recent.push_back(value);
        self.sum += value;
        if self.recent.len() > self.window {
            self.sum -= self.recent.pop_front().unwrap_or(0.0);
        }
        self.sum / self.recent.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn milestones_fire_once_each() {
        let mut m = Milestones::new(vec!["a".into(), "b".into()], 0.9);
        assert!(m.trial(1, 1, 0, false).is_none());
        assert!(m.trial(2, 1, 0, true).unwrap().contains("goal a"));
        assert!(m.trial(3, 1, 0, true).is_none());
        assert!(m.evaluation(40, 10, &[0.5, 0.0]).is_empty());
        let e = m.evaluation(80, 20, &[0.9, 0.0]);
        assert_eq!(e.len(), 1);
        assert!(e[0].contains("goal a learned"), "{e:?}");
        let e = m.evaluation(120, 30, &[1.0, 1.0]);
        assert_eq!(e.len(), 3, "{e:?}");
        assert!(m.evaluation(160, 40, &[1.0, 1.0]).is_empty());
        let e = m.evaluation(200, 50, &[1.0, 0.2]);
        assert!(e[0].contains("goal b no longer learned"), "{e:?}");
    }

    #[test]
    fn wasted_rate_is_a_moving_window() {
        let mut w = WastedRate::new(4);
        assert_eq!(w.push(true), 1.0);
        assert_eq!(w.push(false), 0.5);
        w.push(false);
        assert_eq!(w.push(false), 0.25);
        // The first (wasted) trial leaves the window.
        assert_eq!(w.push(false), 0.0);
        assert_eq!(w.push(true), 0.25);
    }

    #[test]
    fn moving_mean_is_over_the_last_values() {
        let mut m = MovingMean::new(3);
        assert_eq!(m.push(1.0), 1.0);
        assert_eq!(m.push(0.0), 0.5);
        assert_eq!(m.push(0.5), 0.5);
        // The first value leaves the window.
        assert_eq!(m.push(0.0), 0.5 / 3.0);
        assert_eq!(m.push(0.0), 0.5 / 3.0);
        assert_eq!(m.push(0.0), 0.0);
    }
}
