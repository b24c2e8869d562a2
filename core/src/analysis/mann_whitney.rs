//! The Mann-Whitney U test (two-sided), as scipy.stats.mannwhitneyu computes it
//! with its defaults: exact when one sample has at most 8 values (and the other
//! at most [`EXACT_MAX`]) and nothing is tied, else the normal approximation with
//! the tie correction and a continuity correction of 0.5.
//!
//! Degenerate input: a sample with no value is [`StatsError::TooFewSamples`];
//! when every value is equal the variance is zero and p = 1 (no evidence).
//!
//! ```
//! use pathlab_core::analysis::mann_whitney::mann_whitney;
//! let r = mann_whitney(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
//! assert_eq!(r.u, 0.0);
//! assert!((r.p - 0.1).abs() < 1e-12); // 2 of the 20 orderings are as extreme
//! ```

use super::rank::{average_ranks, normal_sf};
use super::StatsError;
use serde::Serialize;

/// The largest sample for the exact p (with the other at most 8 values); past
/// it the normal approximation (scipy would still be exact, at a cost that
/// grows with the square of the sample).
pub const EXACT_MAX: usize = 200;

/// A Mann-Whitney test's result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MannWhitney {
    /// U of the first sample: pairs (a, b) with a > b, ties counting one half.
    pub u: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// Whether p is exact (else the normal approximation).
    pub exact: bool,
}

fn check(which: &'static str, x: &[f64]) -> Result<(), StatsError> {
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite { which, index });
    }
    if x.is_empty() {
        return Err(StatsError::TooFewSamples {
            which,
            n: 0,
            needed: 1,
        });
    }
    Ok(())
}

/// Two-sided Mann-Whitney U test of `a` against `b`.
pub fn mann_whitney(a: &[f64], b: &[f64]) -> Result<MannWhitney, StatsError> {
    check("a", a)?;
    check("b", b)?;
    let (n1, n2) = (a.len(), b.len());
    let all: Vec<f64> = a.iter().chain(b).copied().collect();
    let (ranks, ties) = average_ranks(&all);
    let r1: f64 = ranks[..n1].iter().sum();
    let u1 = r1 - (n1 * (n1 + 1)) as f64 / 2.0;
    let u2 = (n1 * n2) as f64 - u1;
    let u = u1.max(u2);
    let exact = n1.min(n2) <= 8 && n1.max(n2) <= EXACT_MAX && ties == 0.0;
    let p = if exact {
        2.0 * exact_sf(n1, n2, u.round() as usize)
    } else {
        let (f1, f2) = (n1 as f64, n2 as f64);
        let n = f1 + f2;
        let var = f1 * f2 / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)));
        if var <= 0.0 {
            1.0
        } else {
            2.0 * normal_sf((u - f1 * f2 / 2.0 - 0.5) / var.sqrt())
        }
    };
    Ok(MannWhitney {
        u: u1,
        p: p.clamp(0.0, 1.0),
        exact,
    })
}

/// P(U ≥ k) under the null, for samples of n1 and n2 values without ties: the
/// share of the C(n1+n2, n1) orderings whose U is at least k. The largest value
/// belongs to the first sample with probability m / (m + n), and then beats all n
/// of the other, so P_{m,n}(u) = m/(m+n) P_{m−1,n}(u−n) + n/(m+n) P_{m,n−1}(u);
/// built up over n with every m ≤ the smaller sample kept (U's distribution is
/// the same with the samples swapped).
fn exact_sf(n1: usize, n2: usize, k: usize) -> f64 {
    let (small, large) = (n1.min(n2), n1.max(n2));
    let max_u = small * large;
    if k == 0 {
        return 1.0;
    }
    if k > max_u {
        return 0.0;
    }
    // prev[m][u] = P_{m, n-1}(u); with n = 0, U is 0 for every m.
    let mut prev: Vec<Vec<f64>> = (0..=small)
        .map(|_| {
            let mut d = vec![0.0; max_u + 1];
            d[0] = 1.0;
            d
        })
        .collect();
    for n in 1..=large {
        let mut cur: Vec<Vec<f64>> = vec![vec![0.0; max_u + 1]; small + 1];
        cur[0][0] = 1.0;
        for m in 1..=small {
            let pa = m as f64 / (m + n) as f64;
            for u in 0..=m * n {
                let from_a = if u >= n { cur[m - 1][u - n] } else { 0.0 };
                cur[m][u] = pa * from_a + (1.0 - pa) * prev[m][u];
            }
        }
        prev = cur;
    }
    prev[small][k..].iter().sum()
}
