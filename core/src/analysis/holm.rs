//! Holm's step-down adjustment of a family of p-values: sort them, multiply the
//! i-th smallest (0-based) by m − i, carry the running maximum up, cap at 1. It
//! controls the family-wise error rate with no assumption about dependence.
//!
//! ```
//! use pathlab_core::analysis::holm::holm;
//! assert_eq!(holm(&[0.01, 0.04, 0.03]), [0.03, 0.06, 0.06]);
//! ```

/// The Holm-adjusted p-values, in the input's order. A NaN stays NaN and
/// counts in the family size (it is never "significant").
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        let q = if p[i].is_nan() {
            f64::NAN
        } else {
            running = running.max((p[i] * (m - rank) as f64).min(1.0));
            running
        };
        adjusted[i] = q;
    }
    adjusted
}

#[cfg(test)]
mod tests {
    use super::holm;

    #[test]
    fn holm_steps_down_like_r_p_adjust() {
        // R: p.adjust(c(0.01, 0.02, 0.03, 0.04, 0.05), "holm")
        let adjusted = holm(&[0.01, 0.02, 0.03, 0.04, 0.05]);
        let expected = [0.05, 0.08, 0.09, 0.09, 0.09];
        for (a, e) in adjusted.iter().zip(expected) {
            assert!((a - e).abs() < 1e-12, "{adjusted:?}");
        }
        assert_eq!(holm(&[]), Vec::<f64>::new());
        assert_eq!(holm(&[0.7, 0.9]), [1.0, 1.0]);
        let with_nan = holm(&[f64::NAN, 0.01]);
        assert!(with_nan[0].is_nan() && with_nan[1] == 0.02);
    }
}
