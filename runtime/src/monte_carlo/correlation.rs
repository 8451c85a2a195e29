//! Correlated standard normal factors: `z ← L z` with `L` the Cholesky factor of the
//! correlation matrix `R = L Lᵀ`, so that independent standard normals become standard
//! normals with correlation matrix `R`.
//!
//! A model declares the correlations pairwise (`correlation a, b = 0.6;`), between normal or
//! lognormal parameters; the Monte-Carlo loop draws one independent standard normal per
//! factor, applies `L`, and maps each through
//! [`Distribution::from_standard_normal`](crate::monte_carlo::distribution::Distribution::from_standard_normal)
//! (for a lognormal law the correlation is then that of the logarithms).
//!
//! A correlation of exactly ±1 is rejected: it makes `R` singular (two factors that are one),
//! and the model is better written with one parameter in terms of the other. The matrix must
//! be positive definite, checked by the factorisation itself: the first leading minor whose
//! pivot (the variance a factor keeps once the factors before it are accounted for) is not
//! above [`MIN_CONDITIONAL_VARIANCE`] is named in the error, with the factors whose
//! correlations contradict each other.

use std::collections::BTreeMap;
use std::fmt;

/// The smallest variance that a factor may keep once the earlier factors are accounted for
/// (a Cholesky pivot).
///
/// Exactly singular matrices come out of the factorisation with pivots of rounding size,
/// about 1e-16 either side of zero; requiring 1e-12 rejects them all, while a valid matrix is
/// only rejected if some correlation is within about 5e-13 of ±1 (or the equivalent for
/// several factors), which no model means.
pub const MIN_CONDITIONAL_VARIANCE: f64 = 1e-12;

/// Turns independent standard normals into correlated ones (the Cholesky factor of a
/// validated correlation matrix).
#[derive(Clone, Debug, PartialEq)]
pub struct CorrelatedNormals {
    n_factors: usize,
    /// The lower-triangular factor by rows, packed: row `i` holds `L[i][0..=i]` from index
    /// `i (i + 1) / 2`.
    lower: Vec<f64>,
}

/// Why a set of correlations does not make a valid correlation matrix, or why `apply` got the
/// wrong input. Factors are numbered from 0.
#[derive(Clone, Debug, PartialEq)]
pub enum CorrelationError {
    /// A pair names a factor that does not exist.
    FactorOutOfRange {
        /// The factor.
        factor: usize,
        /// The number of factors.
        n_factors: usize,
    },
    /// A pair correlates a factor with itself.
    SelfCorrelation {
        /// The factor.
        factor: usize,
    },
    /// A correlation is NaN, or not strictly between -1 and 1 (±1 included: see the module
    /// documentation).
    ValueOutOfRange {
        /// The first factor of the pair.
        first: usize,
        /// The second factor of the pair.
        second: usize,
        /// The correlation.
        value: f64,
    },
    /// The same pair is given twice with different correlations.
    Conflicting {
        /// The first factor of the pair.
        first: usize,
        /// The second factor of the pair.
        second: usize,
        /// The correlation given first.
        value: f64,
        /// The other correlation.
        other: f64,
    },
    /// The matrix is not positive definite: the first leading minor that is not.
    NotPositiveDefinite {
        /// The size of the leading minor (factors `0..minor_size`).
        minor_size: usize,
        /// The factors of that minor whose correlations contradict each other: the last
        /// factor of the minor and those linked to it through correlations among the factors
        /// of the minor, in increasing order.
        factors: Vec<usize>,
        /// The variance the last factor of the minor would keep once the factors before it are
        /// accounted for (<= [`MIN_CONDITIONAL_VARIANCE`]).
        conditional_variance: f64,
    },
    /// `apply` got a vector of the wrong length.
    LengthMismatch {
        /// The number of factors.
        n_factors: usize,
        /// The length given.
        length: usize,
    },
}

impl fmt::Display for CorrelationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::FactorOutOfRange { factor, n_factors } => write!(
                f,
                "there is no factor {factor}: the factors are numbered 0 to {}",
                n_factors.saturating_sub(1)
            ),
            Self::SelfCorrelation { factor } => write!(
                f,
                "factor {factor} is correlated with itself: a correlation is between two factors"
            ),
            Self::ValueOutOfRange {
                first,
                second,
                value,
            } => {
                if value.abs() == 1.0 {
                    write!(
                        f,
                        "the correlation of factors {first} and {second} must be strictly between \
                         -1 and 1 (got {value}: perfectly correlated factors are one, so write \
                         one parameter in terms of the other)"
                    )
                } else {
                    write!(
                        f,
                        "the correlation of factors {first} and {second} must be strictly between \
                         -1 and 1 (got {value})"
                    )
                }
            }
            Self::Conflicting {
                first,
                second,
                value,
                other,
            } => write!(
                f,
                "the correlation of factors {first} and {second} is given twice, as {value} and \
                 as {other}"
            ),
            Self::NotPositiveDefinite {
                minor_size,
                factors,
                conditional_variance,
            } => {
                let last = minor_size.saturating_sub(1);
                write!(
                    f,
                    "the correlation matrix is not positive definite: the correlations among \
                     factors {} contradict each other (in the leading {minor_size}×{minor_size} \
                     minor, factor {last} would keep a variance of {conditional_variance:.3e} \
                     once its correlations with the factors before it are accounted for, and it \
                     must keep more than {MIN_CONDITIONAL_VARIANCE:e}); weaken some of them",
                    list(factors)
                )
            }
            Self::LengthMismatch { n_factors, length } => write!(
                f,
                "expected one standard normal per factor, {n_factors}, got {length}"
            ),
        }
    }
}

impl std::error::Error for CorrelationError {}

/// "0, 1 and 2".
fn list(factors: &[usize]) -> String {
    match factors {
        [] => String::new(),
        [only] => only.to_string(),
        [init @ .., last] => {
            let init: Vec<String> = init.iter().map(ToString::to_string).collect();
            format!("{} and {last}", init.join(", "))
        }
    }
}

impl CorrelatedNormals {
    /// The factorisation for `n_factors` factors with the correlations `(i, j, rho)` (pairs not
    /// given are uncorrelated). Checks that every pair names two different existing factors,
    /// that every `rho` is strictly between -1 and 1, that no pair is given twice with
    /// different values (in either order), and that the matrix is positive definite.
    pub fn new(n_factors: usize, pairs: &[(usize, usize, f64)]) -> Result<Self, CorrelationError> {
        // Keyed by (larger, smaller) index: the entry of the lower triangle.
        let mut entries: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        for &(first, second, value) in pairs {
            for factor in [first, second] {
                if factor >= n_factors {
                    return Err(CorrelationError::FactorOutOfRange { factor, n_factors });
                }
            }
            if first == second {
                return Err(CorrelationError::SelfCorrelation { factor: first });
            }
            if value.is_nan() || value.abs() >= 1.0 {
                return Err(CorrelationError::ValueOutOfRange {
                    first,
                    second,
                    value,
                });
            }
            let key = (first.max(second), first.min(second));
            match entries.get(&key) {
                Some(&earlier) if earlier != value => {
                    return Err(CorrelationError::Conflicting {
                        first,
                        second,
                        value: earlier,
                        other: value,
                    });
                }
                _ => {
                    entries.insert(key, value);
                }
            }
        }
        let correlation = |i: usize, j: usize| -> f64 {
            if i == j {
                1.0
            } else {
                entries.get(&(i.max(j), i.min(j))).copied().unwrap_or(0.0)
            }
        };
        // Cholesky–Banachiewicz, row by row: L[i][j] = (R[i][j] - Σ_{k<j} L[i][k] L[j][k]) / L[j][j],
        // L[i][i] = sqrt(R[i][i] - Σ_{k<i} L[i][k]²).
        let mut lower = vec![0.0; n_factors * (n_factors + 1) / 2];
        for i in 0..n_factors {
            let row_i = i * (i + 1) / 2;
            for j in 0..i {
                let row_j = j * (j + 1) / 2;
                let dot: f64 = (0..j).map(|k| lower[row_i + k] * lower[row_j + k]).sum();
                lower[row_i + j] = (correlation(i, j) - dot) / lower[row_j + j];
            }
            let squares: f64 = (0..i).map(|k| lower[row_i + k] * lower[row_i + k]).sum();
            let pivot = 1.0 - squares;
            if pivot.is_nan() || pivot <= MIN_CONDITIONAL_VARIANCE {
                return Err(CorrelationError::NotPositiveDefinite {
                    minor_size: i + 1,
                    factors: linked_factors(i, &entries),
                    conditional_variance: pivot,
                });
            }
            lower[row_i + i] = libm::sqrt(pivot);
        }
        Ok(Self { n_factors, lower })
    }

    /// The number of factors.
    pub fn n_factors(&self) -> usize {
        self.n_factors
    }

    /// The entry `L[i][j]` of the Cholesky factor (0 above the diagonal and outside the
    /// matrix).
    pub fn cholesky_entry(&self, i: usize, j: usize) -> f64 {
        if j > i || i >= self.n_factors {
            return 0.0;
        }
        self.lower[i * (i + 1) / 2 + j]
    }

    /// Turns `z`, independent standard normals, one per factor, into correlated ones in place,
    /// `z ← L z`, without allocating. Uncorrelated factors keep their bits (`L` has a 1 on
    /// their diagonal and zeros in their row).
    pub fn apply(&self, z: &mut [f64]) -> Result<(), CorrelationError> {
        if z.len() != self.n_factors {
            return Err(CorrelationError::LengthMismatch {
                n_factors: self.n_factors,
                length: z.len(),
            });
        }
        // From the last row up: row i reads z[0..=i], which rows below i have not yet
        // overwritten.
        for i in (0..self.n_factors).rev() {
            let row = &self.lower[i * (i + 1) / 2..=i * (i + 1) / 2 + i];
            let mut value = 0.0;
            for (entry, zj) in row.iter().zip(z.iter()) {
                if *entry != 0.0 {
                    value += entry * zj;
                }
            }
            z[i] = value;
        }
        Ok(())
    }
}

/// `last` and the factors linked to it through correlations among factors `0..=last`: the
/// block of the leading minor that holds the failing pivot (the minor is block diagonal over
/// such groups, and the other blocks were factorised already).
fn linked_factors(last: usize, entries: &BTreeMap<(usize, usize), f64>) -> Vec<usize> {
    let mut linked = vec![false; last + 1];
    linked[last] = true;
    let mut frontier = vec![last];
    while let Some(factor) = frontier.pop() {
        for (&(i, j), &value) in entries {
            if value == 0.0 || i > last {
                continue;
            }
            for (a, b) in [(i, j), (j, i)] {
                if a == factor && !linked[b] {
                    linked[b] = true;
                    frontier.push(b);
                }
            }
        }
    }
    (0..=last).filter(|&k| linked[k]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_factor_reproduces_the_matrix() {
        let pairs = [(0, 1, 0.5), (2, 0, -0.3), (1, 2, 0.2), (3, 1, 0.7)];
        let normals = CorrelatedNormals::new(4, &pairs).expect("a valid matrix");
        let mut expected = [[0.0; 4]; 4];
        for (i, row) in expected.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        for (i, j, rho) in pairs {
            expected[i][j] = rho;
            expected[j][i] = rho;
        }
        for (i, row) in expected.iter().enumerate() {
            for (j, wanted) in row.iter().enumerate() {
                let product: f64 = (0..4)
                    .map(|k| normals.cholesky_entry(i, k) * normals.cholesky_entry(j, k))
                    .sum();
                assert!((product - wanted).abs() < 1e-15, "R[{i}][{j}] = {product}");
            }
        }
    }

    #[test]
    fn the_failing_block_excludes_unrelated_factors() {
        // Factor 1 is unrelated; 0, 2, 3 contradict each other.
        let pairs = [(0, 2, 0.9), (2, 3, 0.9), (0, 3, -0.9)];
        let error = CorrelatedNormals::new(4, &pairs).expect_err("not positive definite");
        let CorrelationError::NotPositiveDefinite {
            minor_size,
            factors,
            ..
        } = error
        else {
            panic!("wrong error {error:?}");
        };
        assert_eq!(minor_size, 4);
        assert_eq!(factors, [0, 2, 3]);
    }
}
