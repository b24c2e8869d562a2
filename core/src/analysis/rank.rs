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
