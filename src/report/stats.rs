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
        let (_, lo, hi) = band(&[0.4, 0.6], 0.0, 1.0);
        assert!(
            (lo - (0.5 - 0.02f64.sqrt())).abs() < 1e-12
                && (hi - (0.5 + 0.02f64.sqrt())).abs() < 1e-12
        );
    }
}
