//! The solve of `M q̈ = f` generated into the compiled code trusts its result only when the
//! runtime's checks pass, and otherwise hands over to the runtime's own factorization, so a
//! singular mass matrix or a NaN force is reported exactly as before: same error, same place.

use crate::common;

use common::{config, model, system};
use emtm_compiler::compiled::Backend;
use emtm_runtime::error::{RhsError, SolveError};
use emtm_runtime::model::Model;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid};

/// Two joints turn an arm about one axis; the hub between them has inertia `i_hub`, so M is
/// singular exactly when `i_hub = 0`, along "first forward, second back".
const TWO_JOINTS_ONE_AXIS: &str = r#"
model TwoJointsOneAxis {
    param i_hub: kg*m^2 = 1 kg*m^2;
    body hub { mass = 1 kg; com = [0, 0, 0] m; inertia = diag(i_hub, i_hub, i_hub); }
    body arm { mass = 2 kg; com = [1, 0, 0] m; inertia = diag(0.1, 0.1, 0.1) kg*m^2; }
    joint first: revolute(world -> hub) { axis = [0, 0, 1]; init = 0; }
    joint second: revolute(hub -> arm) { axis = [0, 0, 1]; init = 0; }
}
"#;

#[test]
fn a_mass_matrix_singular_for_the_run_parameters_is_reported_with_its_direction() {
    for backend in [Backend::Jit, Backend::Interpreter] {
        let compiled = model(&system(TWO_JOINTS_ONE_AXIS), backend);
        assert!(compiled.has_solved_dynamics());
        let mut p = compiled.default_inputs().params().to_vec();
        p[0] = 0.0;
        let cfg = config(1e-8, 1e-10, OutputGrid::Interval(0.1));
        let solution = RunPlan::new(&compiled, 1.0, cfg)
            .with_params(&p)
            .simulate(&mut Dopri5::new());
        let Some(SolveError::Rhs {
            error:
                error @ RhsError::SingularMass {
                    time,
                    pivot_index,
                    weakest,
                    ..
                },
            ..
        }) = solution.failure
        else {
            panic!(
                "{backend:?}: expected SingularMass, got {:?}",
                solution.failure
            );
        };
        assert_eq!((time, pivot_index), (0.0, 1));
        // M = I_arm [[1, 1], [1, 1]] with I_arm = 2 kg·1 m² + 0.1 kg·m²: null vector (1, −1)/√2.
        let components: Vec<(usize, f64)> = weakest.iter().collect();
        assert_eq!(components.len(), 2, "{components:?}");
        for ((index, value), (expected_index, expected_value)) in components
            .iter()
            .zip([(0, 0.5_f64.sqrt()), (1, -(0.5_f64.sqrt()))])
        {
            assert_eq!(*index, expected_index);
            assert!((value - expected_value).abs() < 1e-6, "{components:?}");
        }
        let message = error.describe(&compiled.y_names());
        assert!(
            message.contains("the direction 0.71·first − 0.71·second carries (almost) no inertia"),
            "{message}"
        );
    }
}

/// A drive torque that turns NaN at t = 0.5 s, as a model bug surfacing mid-run would.
const NAN_TORQUE: &str = r#"
model NanTorque {
    body rod { mass = 1 kg; com = [0.5, 0, 0] m; inertia = diag(0.01, 0.1, 0.1) kg*m^2; }
    joint swing: revolute(world -> rod) { axis = [0, 0, 1]; init = 0; }
    drive push on swing = sqrt(0.5 - time / 1 s) * 1 N*m;
}
"#;

#[test]
fn a_nan_force_is_blamed_on_the_acceleration_it_makes() {
    for backend in [Backend::Jit, Backend::Interpreter] {
        let compiled = model(&system(NAN_TORQUE), backend);
        assert!(compiled.has_solved_dynamics());
        let cfg = config(1e-8, 1e-10, OutputGrid::Interval(0.1));
        let solution = RunPlan::new(&compiled, 1.0, cfg).simulate(&mut Dopri5::new());
        let Some(SolveError::Rhs {
            error: RhsError::NonFinite { time, index, value },
            ..
        }) = solution.failure
        else {
            panic!(
                "{backend:?}: expected NonFinite, got {:?}",
                solution.failure
            );
        };
        // y = [swing, der(swing)]: the NaN is in the derivative of der(swing).
        assert_eq!(index, 1);
        assert!(value.is_nan());
        assert!((time - 0.5).abs() <= 1e-9, "failure at t = {time}");
        // The grid points before the failure were all kept: 0.0, 0.1, …, 0.5 at most.
        assert!(
            solution.n_samples() >= 5,
            "{} samples",
            solution.n_samples()
        );
    }
}
