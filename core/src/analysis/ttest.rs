//! Two-sided t-tests: Student's pooled-variance test (Excel `T.TEST` type 2),
//! Welch's unequal-variance test (type 3) and the paired test (type 1).
//!
//! Defined edge cases, so that no NaN leaks out:
//! * fewer than 2 values in a sample (pooled: fewer than 3 in total) →
//!   [`StatsError::TooFewSamples`];
//! * zero variance with equal means → t = 0, p = 1 (no evidence of a difference);
//!   zero variance with different means → [`StatsError::ZeroVariance`];
//! * Welch with one constant sample uses the other's variance alone (df is then
//!   n - 1 of the varying sample, which is what the formula gives);
//! * paired samples of different lengths → [`StatsError::LengthMismatch`].
//!
//! ```
//! use pathlab_core::analysis::ttest::student;
//! let r = student(&[1.0, 2.0, 3.0], &[2.0, 3.0, 4.0]).unwrap();
//! assert!((r.t + 1.224744871).abs() < 1e-9 && r.df == 4.0);
//! ```

use super::StatsError;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A t-test's result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TTest {
    /// The t statistic (sign: a − b).
    pub t: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// Mean of `a`.
    pub mean_a: f64,
    /// Mean of `b`.
    pub mean_b: f64,
    /// Sample standard deviation of `a` (n − 1 denominator).
    pub sd_a: f64,
    /// Sample standard deviation of `b`.
    pub sd_b: f64,
}

fn check(which: &'static str, x: &[f64]) -> Result<(), StatsError> {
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
    Ok(())
}

/// (mean, sample variance) of at least 2 values.
pub(crate) fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var)
}

/// Two-sided p-value of `t` with `df` degrees of freedom.
fn two_sided_p(t: f64, df: f64) -> f64 {
    let dist = StudentsT::new(0.0, 1.0, df).expect("df > 0 and finite by construction");
    (2.0 * dist.sf(t.abs())).min(1.0)
}

/// t = diff / se, with the documented zero-variance rules.
fn finish(diff: f64, se: f64, df: f64, a: (f64, f64), b: (f64, f64)) -> Result<TTest, StatsError> {
    let (t, p) = if se > 0.0 {
        let t = diff / se;
        (t, two_sided_p(t, df))
    } else if diff == 0.0 {
        (0.0, 1.0)
    } else {
        return Err(StatsError::ZeroVariance {
            mean_a: a.0,
            mean_b: b.0,
        });
    };
    Ok(TTest {
        t,
        df,
        p,
        mean_a: a.0,
        mean_b: b.0,
        sd_a: a.1.sqrt(),
        sd_b: b.1.sqrt(),
    })
}

/// Student's two-sample t-test with pooled variance.
pub fn student(a: &[f64], b: &[f64]) -> Result<TTest, StatsError> {
    check("a", a)?;
    check("b", b)?;
    let (ma, va) = mean_var(a);
    let (mb, vb) = mean_var(b);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let df = na + nb - 2.0;
    let pooled = ((na - 1.0) * va + (nb - 1.0) * vb) / df;
    let se = (pooled * (1.0 / na + 1.0 / nb)).sqrt();
    finish(ma - mb, se, df, (ma, va), (mb, vb))
}

/// Welch's two-sample t-test (unequal variances, Welch–Satterthwaite df).
pub fn welch(a: &[f64], b: &[f64]) -> Result<TTest, StatsError> {
    check("a", a)?;
    check("b", b)?;
    let (ma, va) = mean_var(a);
    let (mb, vb) = mean_var(b);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (qa, qb) = (va / na, vb / nb);
    let se2 = qa + qb;
    let df = if se2 > 0.0 {
        se2 * se2 / (qa * qa / (na - 1.0) + qb * qb / (nb - 1.0))
    } else {
        na + nb - 2.0
    };
    finish(ma - mb, se2.sqrt(), df, (ma, va), (mb, vb))
}

/// The paired t-test on `a[i] − b[i]`.
pub fn paired(a: &[f64], b: &[f64]) -> Result<TTest, StatsError> {
    if a.len() != b.len() {
        return Err(StatsError::LengthMismatch(a.len(), b.len()));
    }
    check("a", a)?;
    check("b", b)?;
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (md, vd) = mean_var(&d);
    let n = d.len() as f64;
    let (ma, va) = mean_var(a);
    let (mb, vb) = mean_var(b);
    let se = (vd / n).sqrt();
    finish(md, se, n - 1.0, (ma, va), (mb, vb)).map_err(|e| match e {
        StatsError::ZeroVariance { .. } => StatsError::ZeroVariance {
            mean_a: md,
            mean_b: 0.0,
        },
        other => other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// R's `sleep` data (docs/statistics.md); the expected values are R's and scipy's.
    const A: [f64; 10] = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0];
    const B: [f64; 10] = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4];

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() < tol, "{a} vs {b}");
    }

    #[test]
    fn reproduces_r_on_the_sleep_data() {
        let s = student(&A, &B).unwrap();
        close(s.t, -1.860813, 1e-6);
        close(s.df, 18.0, 1e-12);
        close(s.p, 0.0791867, 1e-6);
        let w = welch(&A, &B).unwrap();
        close(w.t, -1.860813, 1e-6);
        close(w.df, 17.776474, 1e-6);
        close(w.p, 0.0793941, 1e-6);
        let p = paired(&A, &B).unwrap();
        close(p.t, -4.062128, 1e-6);
        close(p.df, 9.0, 1e-12);
        close(p.p, 0.00283289, 1e-6);
        close(s.mean_a, 0.75, 1e-12);
        close(s.mean_b, 2.33, 1e-12);
        close(s.sd_a, 1.789010, 1e-6);
        close(s.sd_b, 2.002249, 1e-6);
    }

    #[test]
    fn edge_cases_are_defined() {
        let c = [1.0, 1.0, 1.0];
        for f in [student, welch, paired] {
            let r = f(&c, &c).unwrap();
            assert_eq!((r.t, r.p), (0.0, 1.0));
            assert!(matches!(
                f(&c, &[2.0, 2.0, 2.0]),
                Err(StatsError::ZeroVariance { .. })
            ));
            assert!(matches!(
                f(&[1.0], &[1.0]),
                Err(StatsError::TooFewSamples { n: 1, .. })
            ));
            assert!(matches!(
                f(&[1.0, f64::NAN], &[1.0, 2.0]),
                Err(StatsError::NonFinite { index: 1, .. })
            ));
        }
        assert_eq!(
            paired(&[1.0, 2.0], &[1.0, 2.0, 3.0]),
            Err(StatsError::LengthMismatch(2, 3))
        );
        // One constant sample: Welch still gives a finite answer.
        let w = welch(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).unwrap();
        assert!(w.p.is_finite() && (w.df - 2.0).abs() < 1e-12);
    }
}
