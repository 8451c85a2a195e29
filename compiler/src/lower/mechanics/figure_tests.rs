//! The figure against forward kinematics derived by hand for a double pendulum in the x–z
//! plane: a turn by q about y takes a body-frame point p to (c p.x + s p.z, p.y, −s p.x + c p.z).

use crate::diag::{Diagnostics, SourceMap};
use crate::lower::ir::FigurePointKind;
use crate::pipeline::{CompileOptions, System, Timings, compile};
use crate::symbolic::eval::{Env, eval};

const PENDULUM: &str = "model P {
    param l1: m = 1 m;
    param l2: m = 0.7 m;
    gravity = [0, 0, -9.81] m/s^2;
    body upper {
        mass = 2 kg;
        com = [0 m, 0 m, -l1 / 2];
        inertia = diag(1, 1, 0) kg*m^2;
        marker elbow = [0 m, 0 m, -l1];
    }
    body lower {
        mass = 1 kg;
        com = [0 m, 0 m, -l2 / 2];
        inertia = diag(1, 1, 0) kg*m^2;
        marker tip = [0 m, 0 m, -l2];
    }
    point_mass bob on lower { mass = 0.5 kg; at = tip; }
    joint shoulder: revolute(world -> upper) { axis = [0, 1, 0]; origin = [0.1, 0, 2] m; init = 0 deg; }
    joint elbow: revolute(upper -> lower) { axis = [0, 1, 0]; origin = [0 m, 0 m, -l1]; init = 0 deg; }
}";

fn system(source: &str) -> System {
    let mut sources = SourceMap::default();
    let root = sources.add("p.emtm", source);
    let mut diags = Diagnostics::default();
    let options = CompileOptions {
        model: None,
        overrides: Vec::new(),
        simplify: true,
        form: None,
    };
    let system = compile(
        &mut sources,
        root,
        &crate::resolve::NoFiles,
        &options,
        &mut diags,
        &mut Timings::default(),
    );
    system.unwrap_or_else(|| panic!("does not compile: {:?}", diags.items))
}

fn turned(q: f64, p: [f64; 3]) -> [f64; 3] {
    let (s, c) = q.sin_cos();
    [c * p[0] + s * p[2], p[1], -s * p[0] + c * p[2]]
}

fn plus(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[test]
fn mechanics_figure_points_follow_hand_derived_forward_kinematics() {
    let s = system(PENDULUM);
    let figure = &s.figure;
    assert_eq!(figure.bodies.len(), 2);
    assert_eq!(figure.bodies[0].name, "upper");
    assert_eq!(figure.bodies[0].parent, None);
    assert_eq!(figure.bodies[1].parent, Some(0));
    assert_eq!(figure.bodies[1].joint, "elbow");
    let names: Vec<&str> = figure.bodies[0]
        .points
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(names, ["joint elbow", "elbow", "com"]);
    assert_eq!(figure.bodies[0].points[0].kind, FigurePointKind::ChildJoint);
    assert_eq!(figure.point_masses.len(), 1);
    assert_eq!(figure.point_masses[0].body, 1);

    let params = s.param_values();
    let (l1, l2) = (1.0, 0.7);
    let shoulder = [0.1, 0.0, 2.0];
    for &(q1, q2) in &[(0.0, 0.0), (0.3, -1.1), (2.5, 0.7), (-3.0, 3.0)] {
        let coords = [q1, q2];
        let env = Env {
            time: 0.0,
            coords: &coords,
            rates: &[0.0, 0.0],
            states: &[],
            params: &params,
        };
        let at = |v: [crate::symbolic::expr::ExprId; 3]| {
            let values = eval(&s.arena, &v, &env);
            [values[0], values[1], values[2]]
        };
        let elbow = plus(shoulder, turned(q1, [0.0, 0.0, -l1]));
        let tip = plus(elbow, turned(q1 + q2, [0.0, 0.0, -l2]));
        let expected = [
            (at(figure.bodies[0].origin), shoulder),
            (at(figure.bodies[0].points[0].position), elbow),
            (at(figure.bodies[0].points[1].position), elbow),
            (
                at(figure.bodies[0].points[2].position),
                plus(shoulder, turned(q1, [0.0, 0.0, -l1 / 2.0])),
            ),
            (at(figure.bodies[1].origin), elbow),
            (at(figure.bodies[1].points[0].position), tip),
            (at(figure.point_masses[0].position), tip),
        ];
        for (index, (got, want)) in expected.iter().enumerate() {
            for k in 0..3 {
                assert!(
                    (got[k] - want[k]).abs() < 1e-12,
                    "point {index} at q = ({q1}, {q2}): {got:?} vs {want:?}"
                );
            }
        }
        // The rotation takes the body's x axis to the turned x axis.
        let r = &figure.bodies[1].rotation;
        let column: Vec<f64> = (0..3)
            .map(|i| eval(&s.arena, &[r[i][0]], &env)[0])
            .collect();
        let want = turned(q1 + q2, [1.0, 0.0, 0.0]);
        for k in 0..3 {
            assert!(
                (column[k] - want[k]).abs() < 1e-12,
                "rotation at q = ({q1}, {q2})"
            );
        }
    }
}

#[test]
fn mechanics_figure_of_a_model_without_bodies_is_empty() {
    let s = system("model D { state x = 1; der(x) = -x / 1 s; }");
    assert!(s.figure.bodies.is_empty());
    assert!(s.figure.point_masses.is_empty());
}
