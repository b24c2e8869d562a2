//! Fisher's exact test on a 2×2 table of success counts (two-sided), as
//! scipy.stats.fisher_exact: the p-value is the probability, under the
//! hypergeometric null with the table's margins, of every table at most as likely
//! as the one observed (likelihoods within a relative 1e-7 count as equal, R's
//! rule, so that mathematically equal tables are not split by rounding).
//!
//! Degenerate input: a table with an empty row or column gives p = 1.
//!
//! ```
//! use pathlab_core::analysis::fisher::fisher_exact;
//! // 20 of 20 reached the goal against 14 of 20.
//! let p = fisher_exact([[20, 0], [14, 6]]);
//! assert!((p - 0.020_196_020_196).abs() < 1e-12); // scipy.stats.fisher_exact
//! ```

use statrs::function::factorial::ln_binomial;

/// Two-sided p of `[[a, b], [c, d]]` (rows: the two groups; columns: successes,
/// failures).
pub fn fisher_exact(table: [[u64; 2]; 2]) -> f64 {
    let [[a, b], [c, d]] = table;
    let (row1, row2) = (a + b, c + d);
    let (col1, col2) = (a + c, b + d);
    if row1 == 0 || row2 == 0 || col1 == 0 || col2 == 0 {
        return 1.0;
    }
    let n = row1 + row2;
    // P(X = x): x successes in the first row, col1 successes in all.
    let ln_total = ln_binomial(n, col1);
    let pmf = |x: u64| (ln_binomial(row1, x) + ln_binomial(row2, col1 - x) - ln_total).exp();
    let lo = col1.saturating_sub(row2);
    let hi = col1.min(row1);
    let observed = pmf(a);
    let limit = observed * (1.0 + 1e-7);
    let p: f64 = (lo..=hi).map(pmf).filter(|&q| q <= limit).sum();
    p.min(1.0)
}
