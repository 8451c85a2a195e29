//! Checks the hand-written Cholesky against nalgebra's LU solve (a different algorithm) and
//! against matrices whose singularity is known by construction.

use super::spectrum::spectrum;
use super::{RELATIVE_PIVOT_THRESHOLD, cholesky_in_place, cholesky_solve_in_place};

/// Deterministic values in [-1, 1) from a linear congruential generator, so the test needs no
/// random-number crate and always sees the same matrices.
fn pseudo_random_values(seed: u64, count: usize) -> Vec<f64> {
    let mut state = seed;
    (0..count)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 11) as f64) / ((1_u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

/// `B Bᵀ + n I`: symmetric positive definite with condition number of order n.
fn spd_matrix(n: usize, seed: u64) -> Vec<f64> {
    let b = pseudo_random_values(seed, n * n);
    let mut matrix = vec![0.0; n * n];
    for row_idx in 0..n {
        for col_idx in 0..n {
            let mut value = 0.0;
            for k in 0..n {
                value += b[row_idx * n + k] * b[col_idx * n + k];
            }
            matrix[row_idx * n + col_idx] = value + if row_idx == col_idx { n as f64 } else { 0.0 };
        }
    }
    matrix
}

#[test]
fn solve_matches_nalgebra_lu_for_sizes_up_to_fifty() {
    for n in [1, 2, 3, 7, 20, 50] {
        let matrix = spd_matrix(n, n as u64);
        let rhs = pseudo_random_values(1000 + n as u64, n);

        let reference = nalgebra::DMatrix::from_row_slice(n, n, &matrix)
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(&rhs))
            .expect("invariant: B Bᵀ + n I is invertible");

        let mut factor = matrix.clone();
        cholesky_in_place(&mut factor, n).expect("invariant: B Bᵀ + n I is positive definite");
        let mut solution = rhs.clone();
        cholesky_solve_in_place(&factor, n, &mut solution);

        // Condition numbers here are below 10, so both solutions agree to a few hundred ulps.
        for (row_idx, value) in solution.iter().enumerate() {
            let difference = (value - reference[row_idx]).abs();
            assert!(
                difference <= 1e-13 * reference.amax().max(1.0),
                "n = {n}, row {row_idx}: {value} vs {}",
                reference[row_idx]
            );
        }
    }
}

#[test]
fn factor_reproduces_the_lower_triangle() {
    let n = 9;
    let matrix = spd_matrix(n, 42);
    let mut factor = matrix.clone();
    cholesky_in_place(&mut factor, n).expect("invariant: B Bᵀ + n I is positive definite");
    // The diagonal holds 1 / L_jj.
    let l = |row_idx: usize, col_idx: usize| {
        let value = factor[row_idx * n + col_idx];
        if row_idx == col_idx {
            1.0 / value
        } else {
            value
        }
    };
    for row_idx in 0..n {
        for col_idx in 0..=row_idx {
            let product: f64 = (0..=col_idx).map(|k| l(row_idx, k) * l(col_idx, k)).sum();
            let difference = (product - matrix[row_idx * n + col_idx]).abs();
            assert!(
                difference <= 1e-13 * n as f64,
                "entry ({row_idx}, {col_idx})"
            );
        }
    }
}

#[test]
fn rank_deficient_matrix_fails_at_the_dependent_row() {
    // Row 2 is row 0 + row 1 (and likewise for columns), so the third pivot is zero in exact
    // arithmetic and a few ulps after rounding.
    let matrix = [2.0, 1.0, 3.0, 1.0, 2.0, 3.0, 3.0, 3.0, 6.0];
    let mut factor = matrix;
    let failure = cholesky_in_place(&mut factor, 3).expect_err("matrix is singular");
    assert_eq!(failure.pivot_index, 2);
    assert!(failure.pivot.abs() <= 1e-14, "pivot {}", failure.pivot);
    assert_eq!(failure.threshold, RELATIVE_PIVOT_THRESHOLD * 6.0);
}

#[test]
fn negative_definite_and_nan_entries_fail() {
    let mut negative = [1.0, 0.0, 0.0, -1.0];
    let failure = cholesky_in_place(&mut negative, 2).expect_err("matrix is indefinite");
    assert_eq!(failure.pivot_index, 1);
    assert_eq!(failure.pivot, -1.0);

    let mut with_nan = [1.0, 0.0, f64::NAN, 1.0];
    let failure = cholesky_in_place(&mut with_nan, 2).expect_err("matrix holds NaN");
    assert_eq!(failure.pivot_index, 1);
    assert!(failure.pivot.is_nan());
}

#[test]
fn badly_scaled_but_regular_matrix_is_accepted() {
    // diag(1e6, 1e-6) · S · diag(1e6, 1e-6) for a well-conditioned S: a threshold relative to
    // the largest diagonal entry would reject the second pivot, ours must not.
    let scale = [1e6, 1e-6];
    let well_conditioned = [2.0, 1.0, 1.0, 2.0];
    let mut matrix = [0.0; 4];
    for row_idx in 0..2 {
        for col_idx in 0..2 {
            matrix[row_idx * 2 + col_idx] =
                scale[row_idx] * well_conditioned[row_idx * 2 + col_idx] * scale[col_idx];
        }
    }
    let mut factor = matrix;
    cholesky_in_place(&mut factor, 2).expect("scaled SPD matrix is positive definite");
    // D S D x = D S z has the solution x = D⁻¹ z; Cholesky's rounding errors are invariant
    // under diagonal scaling, so x comes out to full relative precision.
    let z = [1.0, 2.0];
    let mut solution = [
        scale[0] * (well_conditioned[0] * z[0] + well_conditioned[1] * z[1]),
        scale[1] * (well_conditioned[2] * z[0] + well_conditioned[3] * z[1]),
    ];
    cholesky_solve_in_place(&factor, 2, &mut solution);
    for idx in 0..2 {
        let expected = z[idx] / scale[idx];
        let relative_error = ((solution[idx] - expected) / expected).abs();
        assert!(
            relative_error <= 1e-14,
            "x{idx} = {} vs {expected}",
            solution[idx]
        );
    }
}

/// faer's eigenvalues against nalgebra's (a different implementation of the symmetric QR
/// algorithm), and the weakest direction against `M v = λ_min v`.
#[test]
fn spectrum_agrees_with_nalgebra_and_its_own_eigen_equation() {
    for n in [1, 2, 3, 7, 12] {
        let matrix = spd_matrix(n, 11 + n as u64);
        let analysis = spectrum(&matrix, n).expect("a finite symmetric matrix");
        let reference = nalgebra::DMatrix::from_row_slice(n, n, &matrix).symmetric_eigen();
        let mut expected: Vec<f64> = reference.eigenvalues.iter().copied().collect();
        expected.sort_by(f64::total_cmp);
        for (found, expected) in analysis.eigenvalues.iter().zip(&expected) {
            assert!(
                (found - expected).abs() <= 1e-12 * expected.abs().max(1.0),
                "n = {n}: {found} vs {expected}"
            );
        }
        let v = &analysis.weakest_direction;
        let smallest = analysis.eigenvalues[0];
        for row_idx in 0..n {
            let mv: f64 = (0..n).map(|k| matrix[row_idx * n + k] * v[k]).sum();
            assert!((mv - smallest * v[row_idx]).abs() <= 1e-12 * n as f64);
        }
        let norm: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() <= 1e-13);
        let largest = expected[n - 1];
        assert!((analysis.condition_number() - largest / expected[0]).abs() <= 1e-10 * largest);
    }
}

/// Two equal masses on one line, one riding the other: `M = m [[2, 1], [1, 1]]` has no null
/// direction, but `[[1, 1], [1, 1]]` (the same mass reached by two coordinates) is singular
/// along `(1, −1)/√2`.
#[test]
fn spectrum_names_the_combination_without_inertia() {
    let analysis = spectrum(&[1.0, 1.0, 1.0, 1.0], 2).expect("finite");
    assert!(analysis.eigenvalues[0].abs() < 1e-15);
    assert_eq!(analysis.condition_number(), f64::INFINITY);
    let components = analysis.weakest_components();
    let names = ["a", "b"];
    assert_eq!(
        components.describe(|index| names[index].to_string()),
        "0.71·a − 0.71·b"
    );
    // Components below 5 % of the largest are left out.
    let analysis = spectrum(&[1.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 1e-20], 3).expect("finite");
    let components: Vec<(usize, f64)> = analysis.weakest_components().iter().collect();
    assert_eq!(components, [(2, 1.0)]);
    assert!(spectrum(&[1.0, f64::NAN, f64::NAN, 1.0], 2).is_none());
}
