//! Average ranks with ties, shared by the rank tests.

/// The 1-based ranks of `x` (ties get the average of the ranks they span) and
/// the tie term Σ(t³ − t) over groups of t equal values.
///
/// ```
/// let (r, ties) = pathlab_core::analysis::rank::average_ranks(&[3.0, 1.0, 3.0, 2.0]);
/// assert_eq!(r, [3.5, 1.0, 3.5, 2.0]);
/// assert_eq!(ties, 6.0); // one pair: 2³ − 2
/// ```
pub fn average_ranks(x: &[f64]) -> (Vec<f64>, f64) {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&i, &j| x[i].total_cmp(&x[j]));
    let mut ranks = vec![0.0; x.len()];
    let mut ties = 0.0;
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && x[order[end]] == x[order[start]] {
            end += 1;
        }
        // Positions start..end (0-based) hold ranks start+1..=end.
        let rank = (start + 1 + end) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        let t = (end - start) as f64;
        ties += t * t * t - t;
        start = end;
    }
    (ranks, ties)
}

/// Standard normal upper tail P(Z > z).
pub(crate) fn normal_sf(z: f64) -> f64 {
    // erfc keeps precision far into the tail, where 1 - cdf would not.
    0.5 * statrs::function::erf::erfc(z / std::f64::consts::SQRT_2)
}

/// Spearman's rank correlation of paired samples: Pearson's correlation of
/// their average ranks (ties share a rank), as `scipy.stats.spearmanr`.
/// `None` with fewer than two pairs, unequal lengths, or a sample that is
/// constant (its ranks have no spread).
///
/// ```
/// use pathlab_core::analysis::rank::spearman;
/// let x = [0.9, 1.0, 0.6, 1.0, 0.8, 0.3, 1.0, 0.7];
/// let y = [1.0, 0.9, 0.5, 1.0, 0.9, 0.0, 0.8, 0.9];
/// // scipy.stats.spearmanr(x, y).statistic
/// assert!((spearman(&x, &y).unwrap() - 0.603_785_526_511_953_3).abs() < 1e-12);
/// assert_eq!(spearman(&x, &[1.0; 8]), None);
/// ```
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let (rx, _) = average_ranks(x);
    let (ry, _) = average_ranks(y);
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}
