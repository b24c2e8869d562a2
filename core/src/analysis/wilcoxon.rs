//! The Wilcoxon signed-rank test for paired samples (two-sided), as
//! scipy.stats.wilcoxon computes it with `zero_method="wilcox"` (zero differences
//! dropped) and no continuity correction: exact when at most 50 differences remain
//! and none tie, else the normal approximation with the tie correction.
//!
//! Degenerate input: samples of different lengths are
//! [`StatsError::LengthMismatch`]; when every difference is zero nothing is left
//! to rank and the test is [`StatsError::TooFewSamples`] (`nonzero differences`).
//!
//! ```
//! use pathlab_core::analysis::wilcoxon::wilcoxon;
//! let r = wilcoxon(&[1.0, 2.0, 3.0, 4.0], &[2.0, 4.0, 6.0, 8.0]).unwrap();
//! assert_eq!(r.w, 0.0);
//! assert!((r.p - 0.125).abs() < 1e-12); // all four signs alike: 2 of 16
//! ```

use super::rank::{average_ranks, normal_sf};
use super::StatsError;
use serde::Serialize;

/// A signed-rank test's result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Wilcoxon {
    /// The smaller of the positive and the negative rank sums.
    pub w: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// Differences ranked (the non-zero ones).
    pub n: usize,
    /// Whether p is exact (else the normal approximation).
    pub exact: bool,
}

/// Most differences for the exact distribution.
pub const EXACT_MAX: usize = 50;

/// Two-sided signed-rank test of the differences `a[i] − b[i]`.
pub fn wilcoxon(a: &[f64], b: &[f64]) -> Result<Wilcoxon, StatsError> {
    if a.len() != b.len() {
        return Err(StatsError::LengthMismatch(a.len(), b.len()));
    }
    for (which, x) in [("a", a), ("b", b)] {
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(StatsError::NonFinite { which, index });
        }
    }
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(x, y)| x - y)
        .filter(|d| *d != 0.0)
        .collect();
    let n = d.len();
    if n == 0 {
        return Err(StatsError::TooFewSamples {
            which: "nonzero differences",
            n: 0,
            needed: 1,
        });
    }
    let abs: Vec<f64> = d.iter().map(|v| v.abs()).collect();
    let (ranks, ties) = average_ranks(&abs);
    let r_plus: f64 = d
        .iter()
        .zip(&ranks)
        .filter(|(v, _)| **v > 0.0)
        .map(|(_, r)| r)
        .sum();
    let total = (n * (n + 1)) as f64 / 2.0;
    let r_minus = total - r_plus;
    let exact = n <= EXACT_MAX && ties == 0.0;
    let p = if exact {
        let dist = signed_rank_distribution(n);
        let k = r_plus.round() as usize;
        let below: f64 = dist[..=k].iter().sum();
        let above: f64 = dist[k..].iter().sum();
        2.0 * below.min(above)
    } else {
        let nf = n as f64;
        let var = (nf * (nf + 1.0) * (2.0 * nf + 1.0) - ties / 2.0) / 24.0;
        if var <= 0.0 {
            1.0
        } else {
            let z = (r_plus - total / 2.0) / var.sqrt();
            2.0 * normal_sf(z.abs())
        }
    };
    Ok(Wilcoxon {
        w: r_plus.min(r_minus),
        p: p.clamp(0.0, 1.0),
        n,
        exact,
    })
}

/// P(W⁺ = k), k = 0..=n(n+1)/2, when each rank 1..=n is positive with
/// probability one half.
fn signed_rank_distribution(n: usize) -> Vec<f64> {
    let max = n * (n + 1) / 2;
    let mut dist = vec![0.0; max + 1];
    dist[0] = 1.0;
    let mut reach = 0;
    for rank in 1..=n {
        reach += rank;
        for k in (0..=reach).rev() {
            let with = if k >= rank { dist[k - rank] } else { 0.0 };
            dist[k] = 0.5 * (dist[k] + with);
        }
    }
    dist
}
