//! Confidence intervals: Wilson's score interval for a success rate, and seeded
//! percentile bootstrap intervals for a median and for a difference of means.
//!
//! ```
//! use pathlab_core::analysis::interval::wilson;
//! let (lo, hi) = wilson(18, 20).unwrap();
//! // scipy.stats.binomtest(18, 20).proportion_ci(method="wilson")
//! assert!((lo - 0.698_966_354_77).abs() < 1e-10 && (hi - 0.972_133_518_79).abs() < 1e-10);
//! ```

use super::StatsError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// z of a two-sided 95% interval (the standard normal's 97.5% quantile).
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson's 95% score interval for `successes` of `trials` (no continuity
/// correction). Zero trials: [`StatsError::TooFewSamples`].
pub fn wilson(successes: u64, trials: u64) -> Result<(f64, f64), StatsError> {
    if trials == 0 {
        return Err(StatsError::TooFewSamples {
            which: "trials",
            n: 0,
            needed: 1,
        });
    }
    let n = trials as f64;
    let p = successes.min(trials) as f64 / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let center = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Ok(((center - half).max(0.0), (center + half).min(1.0)))
}

/// Resamples for the bootstrap intervals.
pub const RESAMPLES: usize = 2000;

/// The `q` quantile of sorted values, interpolating linearly between order
/// statistics (numpy's default, R's type 7).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The median (the mean of the two middle values for an even count), by
/// selection rather than a full sort: the bootstrap takes thousands.
fn median(x: &mut [f64]) -> f64 {
    let n = x.len();
    let (_, &mut hi, _) = x.select_nth_unstable_by(n / 2, f64::total_cmp);
    if n % 2 == 1 {
        hi
    } else {
        // The lower middle is the largest of the lower half.
        let lo = x[..n / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lo + hi)
    }
}

fn percentile_interval(mut stats: Vec<f64>) -> (f64, f64) {
    stats.sort_by(f64::total_cmp);
    (quantile(&stats, 0.025), quantile(&stats, 0.975))
}

fn check(which: &'static str, x: &[f64], needed: usize) -> Result<(), StatsError> {
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite { which, index });
    }
    if x.len() < needed {
        return Err(StatsError::TooFewSamples {
            which,
            n: x.len(),
            needed,
        });
    }
    Ok(())
}

/// A 95% percentile bootstrap interval for the median of `x` ([`RESAMPLES`]
/// resamples drawn from `seed`). One value gives that value twice.
pub fn median_ci95(x: &[f64], seed: u64) -> Result<(f64, f64), StatsError> {
    check("x", x, 1)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut resample = vec![0.0; x.len()];
    let stats = (0..RESAMPLES)
        .map(|_| {
            for v in resample.iter_mut() {
                *v = x[rng.random_range(0..x.len())];
            }
            median(&mut resample)
        })
        .collect();
    Ok(percentile_interval(stats))
}

/// A 95% percentile bootstrap interval for the mean of `x` ([`RESAMPLES`]
/// resamples drawn from `seed`). One value gives that value twice.
pub fn mean_ci95(x: &[f64], seed: u64) -> Result<(f64, f64), StatsError> {
    check("x", x, 1)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let stats = (0..RESAMPLES)
        .map(|_| {
            (0..x.len())
                .map(|_| x[rng.random_range(0..x.len())])
                .sum::<f64>()
                / x.len() as f64
        })
        .collect();
    Ok(percentile_interval(stats))
}

/// A 95% percentile bootstrap interval for mean(a) − mean(b), each sample
/// resampled on its own ([`RESAMPLES`] times, from `seed`).
pub fn mean_diff_ci95(a: &[f64], b: &[f64], seed: u64) -> Result<(f64, f64), StatsError> {
    check("a", a, 1)?;
    check("b", b, 1)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mean_of = |x: &[f64], rng: &mut ChaCha8Rng| {
        (0..x.len())
            .map(|_| x[rng.random_range(0..x.len())])
            .sum::<f64>()
            / x.len() as f64
    };
    let stats = (0..RESAMPLES)
        .map(|_| {
            let ma = mean_of(a, &mut rng);
            ma - mean_of(b, &mut rng)
        })
        .collect();
    Ok(percentile_interval(stats))
}

/// A 95% percentile bootstrap interval for Spearman's correlation of paired
/// samples, resampling the pairs ([`RESAMPLES`] times, from `seed`); resamples
/// whose correlation is undefined (a constant sample) are left out. `None`
/// when fewer than two pairs or no resample has a correlation.
pub fn spearman_ci95(x: &[f64], y: &[f64], seed: u64) -> Option<(f64, f64)> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut rx, mut ry) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    let stats: Vec<f64> = (0..RESAMPLES)
        .filter_map(|_| {
            for k in 0..x.len() {
                let i = rng.random_range(0..x.len());
                rx[k] = x[i];
                ry[k] = y[i];
            }
            super::rank::spearman(&rx, &ry)
        })
        .collect();
    (!stats.is_empty()).then(|| percentile_interval(stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn bootstrap_intervals_are_seeded_and_cover_about_95_percent() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let normal = Normal::new(10.0, 2.0).unwrap();
        let (mut median_hits, mut diff_hits) = (0, 0);
        let trials = 300;
        for t in 0..trials {
            let a: Vec<f64> = (0..40).map(|_| normal.sample(&mut rng)).collect();
            let b: Vec<f64> = (0..40).map(|_| normal.sample(&mut rng) - 1.0).collect();
            let (lo, hi) = median_ci95(&a, t).unwrap();
            assert_eq!(
                median_ci95(&a, t).unwrap(),
                (lo, hi),
                "same seed, same interval"
            );
            median_hits += usize::from(lo <= 10.0 && 10.0 <= hi);
            let (lo, hi) = mean_diff_ci95(&a, &b, t).unwrap();
            diff_hits += usize::from(lo <= 1.0 && 1.0 <= hi);
        }
        // A percentile interval from 40 values runs a little short of 95%;
        // 300 trials have a binomial sd of about 1.3 points.
        for (what, hits) in [("median", median_hits), ("mean difference", diff_hits)] {
            let rate = hits as f64 / trials as f64;
            assert!((0.88..=0.99).contains(&rate), "{what}: {rate}");
        }
    }

    #[test]
    fn the_median_by_selection_is_the_sorted_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for n in 1..40 {
            let x: Vec<f64> = (0..n)
                .map(|_| (rng.random::<f64>() * 10.0).round())
                .collect();
            let mut sorted = x.clone();
            sorted.sort_by(f64::total_cmp);
            let expect = 0.5 * (sorted[(n - 1) / 2] + sorted[n / 2]);
            assert_eq!(median(&mut x.clone()), expect, "{x:?}");
        }
    }

    #[test]
    fn degenerate_input_gives_documented_values() {
        assert_eq!(median_ci95(&[3.0], 1).unwrap(), (3.0, 3.0));
        assert_eq!(median_ci95(&[2.0; 5], 1).unwrap(), (2.0, 2.0));
        assert!(median_ci95(&[], 1).is_err());
        assert!(median_ci95(&[f64::NAN], 1).is_err());
        assert!(wilson(0, 0).is_err());
        let (lo, hi) = wilson(0, 10).unwrap();
        assert!(lo == 0.0 && hi > 0.0 && hi < 0.35);
    }
}
