//! Effect sizes: Vargha-Delaney A12 and Cliff's delta (how often one planner's
//! value beats the other's), and Hedges' g (the standardised mean difference,
//! corrected for small samples).
//!
//! ```
//! use pathlab_core::analysis::effect::{a12, cliffs_delta};
//! // Every a above every b.
//! assert_eq!(a12(&[3.0, 4.0], &[1.0, 2.0]).unwrap(), 1.0);
//! assert_eq!(cliffs_delta(&[1.0, 2.0], &[1.0, 2.0]).unwrap(), 0.0);
//! ```

use super::mann_whitney::mann_whitney;
use super::ttest::mean_var;
use super::StatsError;
use statrs::function::gamma::ln_gamma;

/// A12: P(a > b) + P(a = b) / 2 over all pairs, 0 to 1 (0.5: no effect).
/// It is Mann-Whitney's U of `a` over n_a n_b.
pub fn a12(a: &[f64], b: &[f64]) -> Result<f64, StatsError> {
    let u = mann_whitney(a, b)?.u;
    Ok(u / (a.len() * b.len()) as f64)
}

/// Cliff's delta = 2 A12 − 1, −1 to 1 (0: no effect).
pub fn cliffs_delta(a: &[f64], b: &[f64]) -> Result<f64, StatsError> {
    Ok(2.0 * a12(a, b)? - 1.0)
}

/// Hedges' g: (mean a − mean b) / pooled sd, times the exact small-sample
/// correction J(df) = Γ(df/2) / (√(df/2) Γ((df−1)/2)), df = n_a + n_b − 2.
/// Needs 2 values per sample; when the pooled sd is zero, g is 0 if the means
/// are equal and [`StatsError::ZeroVariance`] otherwise.
pub fn hedges_g(a: &[f64], b: &[f64]) -> Result<f64, StatsError> {
    for (which, x) in [("a", a), ("b", b)] {
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(StatsError::NonFinite { which, index });
        }
        if x.len() < 2 {
            return Err(StatsError::TooFewSamples {
                which,
                n: x.len(),
                needed: 2,
            });
        }
    }
    let (ma, va) = mean_var(a);
    let (mb, vb) = mean_var(b);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let df = na + nb - 2.0;
    let pooled = (((na - 1.0) * va + (nb - 1.0) * vb) / df).sqrt();
    if pooled == 0.0 {
        return if ma == mb {
            Ok(0.0)
        } else {
            Err(StatsError::ZeroVariance {
                mean_a: ma,
                mean_b: mb,
            })
        };
    }
    let j = (ln_gamma(df / 2.0) - ln_gamma((df - 1.0) / 2.0)).exp() / (df / 2.0).sqrt();
    Ok(j * (ma - mb) / pooled)
}
