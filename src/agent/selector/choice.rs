//! The choice rule every learning selector shares: a softmax over values at
//! temperature τ, mixed with a uniform choice with probability ε.

use crate::rng::Rng;
use rand::Rng as _;

pub fn uniform(n: usize, rng: &mut Rng) -> usize {
    rng.random_range(0..n)
}

/// Probabilities of the softmax over `values` at temperature `tau`.
pub fn softmax(values: &[f64], tau: f64) -> Vec<f64> {
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = values.iter().map(|v| ((v - max) / tau).exp()).collect();
    let sum: f64 = w.iter().sum();
    w.into_iter().map(|x| x / sum).collect()
}

/// Probabilities of the choice [`softmax_epsilon`] draws from: the softmax
/// at temperature `tau`, mixed with the uniform choice with weight ε.
pub fn softmax_epsilon_probabilities(values: &[f64], tau: f64, epsilon: f64) -> Vec<f64> {
    let n = values.len() as f64;
    softmax(values, tau)
        .into_iter()
        .map(|p| epsilon / n + (1.0 - epsilon) * p)
        .collect()
}

/// Draw a goal: uniform with probability ε, else from the softmax.
pub fn softmax_epsilon(values: &[f64], tau: f64, epsilon: f64, rng: &mut Rng) -> usize {
    // Always two draws, so the stream advances the same way whichever branch runs.
    let explore = rng.random::<f64>() < epsilon;
    let u = rng.random::<f64>();
    if explore {
        return ((u * values.len() as f64) as usize).min(values.len() - 1);
    }
    let p = softmax(values, tau);
    let mut acc = 0.0;
    for (i, pi) in p.iter().enumerate() {
        acc += pi;
        if u < acc {
            return i;
        }
    }
    values.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    #[test]
    fn softmax_is_a_distribution_that_prefers_higher_values() {
        let p = softmax(&[0.0, 0.01, 0.02], 0.01);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(p[0] < p[1] && p[1] < p[2]);
        assert!((p[2] / p[1] - std::f64::consts::E).abs() < 1e-9);
        // Ties are broken evenly.
        assert_eq!(softmax(&[0.3, 0.3], 0.01), vec![0.5, 0.5]);
    }

    #[test]
    fn epsilon_one_is_uniform_and_zero_follows_the_softmax() {
        let mut rng = stream(1, "c");
        let mut counts = [0usize; 3];
        for _ in 0..3000 {
            counts[softmax_epsilon(&[10.0, 0.0, 0.0], 0.01, 1.0, &mut rng)] += 1;
        }
        assert!(counts.iter().all(|&c| c > 850), "{counts:?}");
        for _ in 0..100 {
            assert_eq!(softmax_epsilon(&[10.0, 0.0, 0.0], 0.01, 0.0, &mut rng), 0);
        }
    }

    #[test]
    fn the_probabilities_are_those_the_draws_follow() {
        let values = [0.2, 0.0, 0.1];
        let p = softmax_epsilon_probabilities(&values, 0.1, 0.3);
        let soft = softmax(&values, 0.1);
        for (pi, si) in p.iter().zip(&soft) {
            assert!((pi - (0.1 + 0.7 * si)).abs() < 1e-12, "{p:?}");
        }
        let mut rng = stream(2, "c");
        let mut counts = [0usize; 3];
        for _ in 0..20000 {
            counts[softmax_epsilon(&values, 0.1, 0.3, &mut rng)] += 1;
        }
        for (c, pi) in counts.iter().zip(&p) {
            assert!((*c as f64 / 20000.0 - pi).abs() < 0.02, "{counts:?} {p:?}");
        }
    }
}
