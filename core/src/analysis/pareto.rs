//! Pareto fronts with a sense per objective, and the paper's choice of the best
//! solution.
//!
//! A solution dominates another when it is no worse in every objective and strictly
//! better in at least one. The front is every solution no other dominates; equal
//! solutions do not dominate each other, so duplicates are all kept (each is a
//! distinct run, and dropping one would hide that it happened twice).
//!
//! ```
//! use pathlab_core::analysis::pareto::{best_paper, pareto_front, PAPER_SENSES};
//!
//! // [length, smoothness, safety]
//! let runs = [[14.0, 0.1, 0.9], [13.5, 0.2, 0.8], [14.5, 0.3, 0.7], [13.5, 0.2, 0.8]];
//! let front = pareto_front(&runs, PAPER_SENSES).unwrap();
//! assert_eq!(front, vec![0, 1, 3]);
//! assert_eq!(best_paper(&runs, &front), Some(0));
//! ```

use super::StatsError;
use std::cmp::Ordering;

/// Whether an objective is minimised or maximised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    /// Smaller is better.
    Min,
    /// Larger is better.
    Max,
}

/// The paper's objectives `[length, smoothness, safety]`.
pub const PAPER_SENSES: [Sense; 3] = [Sense::Min, Sense::Min, Sense::Max];

/// Compares one objective value: `Less` when `a` is better than `b`.
fn better(sense: Sense, a: f64, b: f64) -> Ordering {
    match sense {
        Sense::Min => a.total_cmp(&b),
        Sense::Max => b.total_cmp(&a),
    }
}

/// Whether `a` dominates `b`.
pub fn dominates<const N: usize>(a: &[f64; N], b: &[f64; N], senses: [Sense; N]) -> bool {
    let mut strictly = false;
    for k in 0..N {
        match better(senses[k], a[k], b[k]) {
            Ordering::Greater => return false,
            Ordering::Less => strictly = true,
            Ordering::Equal => {}
        }
    }
    strictly
}

/// Indices of the non-dominated solutions, in input order.
pub fn pareto_front<const N: usize>(
    solutions: &[[f64; N]],
    senses: [Sense; N],
) -> Result<Vec<usize>, StatsError> {
    for (i, s) in solutions.iter().enumerate() {
        if s.iter().any(|v| !v.is_finite()) {
            return Err(StatsError::NonFinite {
                which: "solutions",
                index: i,
            });
        }
    }
    Ok((0..solutions.len())
        .filter(|&i| {
            !solutions
                .iter()
                .any(|o| dominates(o, &solutions[i], senses))
        })
        .collect())
}

/// The paper's best solution among `front` (indices into `solutions`, which are
/// `[length, smoothness, safety]`): the largest safety; ties go to the shorter
/// length, then the smaller smoothness, then the lower index.
pub fn best_paper(solutions: &[[f64; 3]], front: &[usize]) -> Option<usize> {
    front.iter().copied().min_by(|&i, &j| {
        let (a, b) = (&solutions[i], &solutions[j]);
        b[2].total_cmp(&a[2])
            .then(a[0].total_cmp(&b[0]))
            .then(a[1].total_cmp(&b[1]))
            .then(i.cmp(&j))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn senses_matter_and_duplicates_stay() {
        let s = [[1.0, 5.0], [2.0, 4.0], [2.0, 4.0], [3.0, 6.0]];
        assert_eq!(
            pareto_front(&s, [Sense::Min, Sense::Min]).unwrap(),
            vec![0, 1, 2]
        );
        assert_eq!(pareto_front(&s, [Sense::Max, Sense::Max]).unwrap(), vec![3]);
        assert!(pareto_front(&[[f64::NAN, 1.0]], [Sense::Min, Sense::Min]).is_err());
        assert_eq!(
            pareto_front::<2>(&[], [Sense::Min, Sense::Min]).unwrap(),
            Vec::<usize>::new()
        );
    }

    #[test]
    fn best_rule_breaks_ties() {
        let s = [
            [14.0, 0.2, 1.0],
            [13.0, 0.3, 1.0],
            [13.0, 0.1, 1.0],
            [12.0, 0.0, 0.5],
        ];
        let front = pareto_front(&s, PAPER_SENSES).unwrap();
        assert_eq!(front, vec![2, 3]);
        assert_eq!(best_paper(&s, &front), Some(2));
        assert_eq!(best_paper(&s, &[0, 1]), Some(1));
        assert_eq!(best_paper(&s, &[]), None);
    }

    fn solutions() -> impl Strategy<Value = Vec<[f64; 3]>> {
        // Few distinct values, so that ties and duplicates are common.
        prop::collection::vec(prop::array::uniform3((0u8..6).prop_map(f64::from)), 0..40)
    }

    proptest! {
        #[test]
        fn front_is_exactly_the_non_dominated_set(s in solutions()) {
            let front = pareto_front(&s, PAPER_SENSES).unwrap();
            for &i in &front {
                for o in &s {
                    prop_assert!(!dominates(o, &s[i], PAPER_SENSES));
                }
            }
            for i in (0..s.len()).filter(|i| !front.contains(i)) {
                prop_assert!(front.iter().any(|&m| dominates(&s[m], &s[i], PAPER_SENSES)));
            }
            if let Some(b) = best_paper(&s, &front) {
                prop_assert!(front.iter().all(|&m| s[m][2] <= s[b][2]));
            }
        }
    }
}
