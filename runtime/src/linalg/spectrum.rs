//! Eigen-analysis of a mass matrix, for messages and debugging output (never the inner loop).
//!
//! A failed Cholesky pivot names one coordinate, but a mass matrix is usually singular along a
//! *combination* of coordinates (two prismatic joints along the same line move the same mass
//! in opposite directions). The eigenvector of the smallest eigenvalue is that combination.

use faer::{Mat, Side};

/// How many coordinates of the weakest direction a message names, largest first.
pub const NAMED_COMPONENTS: usize = 3;

/// A component of the weakest direction below this fraction of its largest one is left out of
/// messages: it is rounding, or a coordinate that hardly takes part.
const NEGLIGIBLE_COMPONENT: f64 = 0.05;

/// Eigenvalues of a symmetric matrix and the direction of its smallest one.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// Ascending.
    pub eigenvalues: Vec<f64>,
    /// Unit eigenvector of the smallest eigenvalue, its largest component made positive.
    pub weakest_direction: Vec<f64>,
}

impl Spectrum {
    /// `λ_max / λ_min` (infinite when `λ_min <= 0`).
    pub fn condition_number(&self) -> f64 {
        match (self.eigenvalues.first(), self.eigenvalues.last()) {
            (Some(&smallest), Some(&largest)) if smallest > 0.0 => largest / smallest,
            _ => f64::INFINITY,
        }
    }

    /// The coordinates taking part in the weakest direction, largest component first: at most
    /// [`NAMED_COMPONENTS`], none below 5 % of the largest.
    pub fn weakest_components(&self) -> WeakestComponents {
        let mut order: Vec<usize> = (0..self.weakest_direction.len()).collect();
        order.sort_by(|&a, &b| {
            let (a, b) = (
                self.weakest_direction[a].abs(),
                self.weakest_direction[b].abs(),
            );
            b.total_cmp(&a)
        });
        let largest = order
            .first()
            .map_or(0.0, |&index| self.weakest_direction[index].abs());
        let mut components = WeakestComponents::default();
        for &index in order.iter().take(NAMED_COMPONENTS) {
            let value = self.weakest_direction[index];
            if value.abs() < NEGLIGIBLE_COMPONENT * largest {
                break;
            }
            // Mass matrices have far fewer than 2³² rows.
            components.entries[components.len()] = (index as u32, value as f32);
            components.len += 1;
        }
        components
    }
}

/// A few `(coordinate index, component)` pairs of the weakest direction, without allocating
/// and in little space, so errors carrying them stay small and `Copy` (components are for
/// messages with two decimals: single precision is plenty).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WeakestComponents {
    entries: [(u32, f32); NAMED_COMPONENTS],
    len: u8,
}

impl WeakestComponents {
    /// `(coordinate index, component)`, largest component first.
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.entries[..usize::from(self.len)]
            .iter()
            .map(|&(index, value)| (index as usize, f64::from(value)))
    }

    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `0.71·lift − 0.71·fold`, with `name` giving each coordinate's name.
    pub fn describe(&self, name: impl Fn(usize) -> String) -> String {
        let mut text = String::new();
        for (position, (index, value)) in self.iter().enumerate() {
            let sign = if value < 0.0 { '−' } else { '+' };
            if position > 0 {
                text.push(' ');
                text.push(sign);
                text.push(' ');
            } else if value < 0.0 {
                text.push(sign);
            }
            text.push_str(&format!("{:.2}·{}", value.abs(), name(index)));
        }
        text
    }
}

/// The spectrum of the symmetric row-major `n × n` matrix `matrix` (only its lower triangle is
/// read), or `None` when it holds a non-finite entry or the eigen-solver does not converge.
pub fn spectrum(matrix: &[f64], n: usize) -> Option<Spectrum> {
    debug_assert_eq!(matrix.len(), n * n);
    if n == 0 || matrix.iter().any(|value| !value.is_finite()) {
        return None;
    }
    let lower = Mat::<f64>::from_fn(n, n, |row_idx, col_idx| {
        matrix[row_idx.max(col_idx) * n + row_idx.min(col_idx)]
    });
    let eigen = lower.self_adjoint_eigen(Side::Lower).ok()?;
    let eigenvalues: Vec<f64> = (0..n).map(|k| eigen.S()[k]).collect();
    let mut weakest_direction: Vec<f64> = (0..n).map(|row_idx| eigen.U()[(row_idx, 0)]).collect();
    // An eigenvector's sign is arbitrary; fix it so messages do not flip between runs. Of
    // equally large components the first counts, as in `weakest_components`.
    let largest = weakest_direction
        .iter()
        .copied()
        .fold(0.0_f64, |best, value| {
            if value.abs() > best.abs() {
                value
            } else {
                best
            }
        });
    if largest < 0.0 {
        weakest_direction
            .iter_mut()
            .for_each(|value| *value = -*value);
    }
    Some(Spectrum {
        eigenvalues,
        weakest_direction,
    })
}
