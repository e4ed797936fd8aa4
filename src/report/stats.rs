//! The few statistics a report needs, on plain slices.

/// Mean of the values; NaN for none.
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Sample standard deviation (n − 1); 0 for fewer than two values.
pub fn std_dev(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let m = mean(v);
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

/// Median (mean of the middle two for an even count); None for none.
pub fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

/// Interquartile mean: the mean of the middle half, ⌊n/4⌋ values cut from
/// each end (`scipy.stats.trim_mean(v, 0.25)`; Agarwal et al., NeurIPS
/// 2021); None for none.
pub fn iqm(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let cut = s.len() / 4;
    Some(mean(&s[cut..s.len() - cut]))
}

/// A percentile bootstrap interval of a statistic of two independent
/// samples: `resamples` times, draw each sample again with replacement and
/// compute `stat`; return the statistic on the data and the 2.5 % and 97.5 %
/// quantiles of the resampled ones. Deterministic: the draws come from a
/// stream of their own.
pub fn bootstrap2(
    x: &[f64],
    y: &[f64],
    resamples: usize,
    stat: impl Fn(&[f64], &[f64]) -> f64,
) -> (f64, f64, f64) {
    use rand::Rng as _;
    let mut rng = crate::rng::stream(0, "report/bootstrap");
    let point = stat(x, y);
    let mut draws: Vec<f64> = (0..resamples)
        .map(|_| {
            let xs: Vec<f64> = (0..x.len())
                .map(|_| x[rng.random_range(0..x.len())])
                .collect();
            let ys: Vec<f64> = (0..y.len())
                .map(|_| y[rng.random_range(0..y.len())])
                .collect();
            stat(&xs, &ys)
        })
        .collect();
    draws.sort_by(f64::total_cmp);
    let q = |p: f64| draws[((p * (draws.len() - 1) as f64).round() as usize).min(draws.len() - 1)];
    (point, q(0.025), q(0.975))
}

/// The exact two-sided sign test: the probability, if either side were
/// equally likely on every pair, of a split at least as uneven as `wins`
/// against `losses` (ties left out before counting). 1 for no pairs.
pub fn sign_test(wins: usize, losses: usize) -> f64 {
    let n = wins + losses;
    let k = wins.max(losses);
    // ln C(n, j) − n ln 2, summed over the tail j = k..=n, in logs so that
    // many pairs do not underflow 0.5ⁿ.
    let ln_fact: Vec<f64> = std::iter::once(0.0)
        .chain((1..=n).scan(0.0, |acc, i| {
            *acc += (i as f64).ln();
            Some(*acc)
        }))
        .collect();
    let tail: f64 = (k..=n)
        .map(|j| (ln_fact[n] - ln_fact[j] - ln_fact[n - j] - n as f64 * 2f64.ln()).exp())
        .sum();
    (2.0 * tail).min(1.0)
}

/// A curve with a band: mean ± one standard deviation, clipped to [lo, hi].
pub fn band(samples: &[f64], lo: f64, hi: f64) -> (f64, f64, f64) {
    let m = mean(samples);
    let s = std_dev(samples);
    (m, (m - s).max(lo), (m + s).min(hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iqm_cuts_a_quarter_from_each_end() {
        // 8 values: 2 cut from each end, the mean of 3, 4, 5, 6.
        assert_eq!(iqm(&[8.0, 1.0, 100.0, 3.0, 4.0, 5.0, 6.0, 2.0]), Some(4.5));
        // 5 values: 1 cut from each end.
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 4.0, 50.0]), Some(3.0));
        // Under 4 values nothing is cut.
        assert_eq!(iqm(&[1.0, 2.0, 6.0]), Some(3.0));
        assert_eq!(iqm(&[]), None);
    }

    #[test]
    fn hand_computed() {
        assert_eq!(mean(&[1.0, 2.0, 6.0]), 3.0);
        assert!((std_dev(&[1.0, 2.0, 6.0]) - 7.0f64.sqrt()).abs() < 1e-12);
        assert_eq!(std_dev(&[4.0]), 0.0);
        assert_eq!(median(&[5.0, 1.0, 3.0]), Some(3.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&[]), None);
        let (m, lo, hi) = band(&[0.0, 1.0], 0.0, 1.0);
        assert_eq!(m, 0.5);
        assert_eq!((lo, hi), (0.0, 1.0));
        // A ratio of medians whose samples do not overlap stays on its side of 1.
        let ratio = |a: &[f64], b: &[f64]| median(a).unwrap() / median(b).unwrap();
        let (r, lo, hi) = bootstrap2(&[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0], 500, ratio);
        assert!((r - 0.1).abs() < 1e-12);
        assert!(
            lo <= r && r <= hi && hi <= 0.3 && lo >= 1.0 / 30.0,
            "{lo} {hi}"
        );
        // Identical samples give a point ratio of 1 inside its interval.
        let (r, lo, hi) = bootstrap2(&[1.0, 5.0], &[1.0, 5.0], 500, ratio);
        assert!(r == 1.0 && lo <= 1.0 && hi >= 1.0);
        // Sign test: 5 of 5 is 2 / 2⁵; 40 of 60 is 0.01349 (Σ C(60, j) for
        // j ≥ 40, over 2⁵⁹); even splits and no pairs give 1.
        assert!((sign_test(5, 0) - 0.0625).abs() < 1e-12);
        assert!((sign_test(0, 5) - 0.0625).abs() < 1e-12);
        assert!((sign_test(40, 20) - 0.013489).abs() < 1e-6);
        assert_eq!(sign_test(3, 3), 1.0);
        assert_eq!(sign_test(0, 0), 1.0);
        assert!(sign_test(2000, 0) >= 0.0 && sign_test(2000, 0) < 1e-300);
        let (_, lo, hi) = band(&[0.4, 0.6], 0.0, 1.0);
        assert!(
            (lo - (0.5 - 0.02f64.sqrt())).abs() < 1e-12
                && (hi - (0.5 + 0.02f64.sqrt())).abs() < 1e-12
        );
    }
}
