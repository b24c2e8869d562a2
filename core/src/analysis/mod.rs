//! Statistics over run results: Pareto fronts and the paper's "best" rule
//! ([`pareto`]), two-sided t-tests ([`ttest`]), and what comparisons of
//! randomised algorithms use beyond them (docs/statistics.md): the rank tests
//! ([`mann_whitney`], [`wilcoxon`]), Fisher's exact test on success counts
//! ([`fisher`]), Holm's adjustment over a family ([`holm`]), effect sizes
//! ([`effect`]) and confidence intervals ([`interval`]). Each follows
//! scipy.stats's definition, and `core/tests/it/stats_scipy.rs` holds it to scipy.

pub mod effect;
pub mod fisher;
pub mod holm;
pub mod interval;
pub mod mann_whitney;
pub mod pareto;
pub mod rank;
pub mod ttest;
pub mod wilcoxon;

/// Why a statistic could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// A sample holds NaN or an infinity.
    #[error("{which}[{index}] must be a finite number")]
    NonFinite {
        /// Which input (`a`, `b`, `solutions`).
        which: &'static str,
        /// Position of the bad value.
        index: usize,
    },
    /// A sample is too small for the test.
    #[error("{which} has {n} values; the test needs at least {needed}")]
    TooFewSamples {
        /// Which input.
        which: &'static str,
        /// Its size.
        n: usize,
        /// The minimum.
        needed: usize,
    },
    /// Paired samples of different lengths.
    #[error("paired samples must have equal lengths, got {0} and {1}")]
    LengthMismatch(usize, usize),
    /// Both samples (or all differences) are constant but the means differ: t is
    /// infinite and no p-value is meaningful.
    #[error("zero variance with different means ({mean_a} vs {mean_b}): t is infinite")]
    ZeroVariance {
        /// Mean of the first sample (or of the differences).
        mean_a: f64,
        /// Mean of the second sample (0 for paired differences).
        mean_b: f64,
    },
}
