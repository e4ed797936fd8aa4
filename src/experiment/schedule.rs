//! The run's clock: trials, epochs, and when to evaluate.
//!
//! Shared by the headless runner and the actors so that both agree on
//! exactly when an epoch starts, which trial is the last of its epoch
//! (terminal for M-GRAIL) and when an evaluation is due.

use super::config::Experiment;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    pub trials: usize,
    pub trials_per_epoch: usize,
    pub eval_every: usize,
}

impl Schedule {
    pub fn of(x: &Experiment) -> Self {
        Schedule {
            trials: x.file.protocol.trials,
            trials_per_epoch: x.file.protocol.trials_per_epoch,
            eval_every: x.file.evaluation.every,
        }
    }

    /// Does trial `t` (0-based) open a new epoch?
    pub fn opens_epoch(&self, t: usize) -> bool {
        t.is_multiple_of(self.trials_per_epoch)
    }

    /// 1-based epoch of trial `t` (0-based).
    pub fn epoch_of(&self, t: usize) -> usize {
        t / self.trials_per_epoch + 1
    }

    /// Is trial `t` (0-based) the last of its epoch or of the run?
    pub fn closes_epoch(&self, t: usize) -> bool {
        (t + 1).is_multiple_of(self.trials_per_epoch) || t + 1 == self.trials
    }

    /// Is an evaluation due once `done` trials are complete?
    pub fn eval_due(&self, done: usize) -> bool {
        done == 0 || done.is_multiple_of(self.eval_every) || done == self.trials
    }

    pub fn epochs(&self) -> usize {
        self.trials.div_ceil(self.trials_per_epoch)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epochs_of_four() {
        let s = Schedule {
            trials: 10,
            trials_per_epoch: 4,
            eval_every: 3,
        };
        let opens: Vec<_> = (0..10).filter(|&t| s.opens_epoch(t)).collect();
        let closes: Vec<_> = (0..10).filter(|&t| s.closes_epoch(t)).collect();
        assert_eq!(opens, vec![0, 4, 8]);
        assert_eq!(closes, vec![3, 7, 9]);
        assert_eq!(s.epoch_of(7), 2);
        assert_eq!(s.epochs(), 3);
        let evals: Vec<_> = (0..=10).filter(|&d| s.eval_due(d)).collect();
        assert_eq!(evals, vec![0, 3, 6, 9, 10]);
    }
}
