//! The mass-carrying elements: bodies (mass, centre of mass, inertia tensor with its physical
//! checks) and point masses, as the Lagrange derivation consumes them.

use emtm_runtime::error::Number;
use std::ops::Mul as _;

use crate::ast;
use crate::diag::{Code, Diagnostic};
use crate::lower::Lowerer;
use crate::lower::expr::{PointRef, Target};
use crate::lower::ir::{self, Mat3, Vec3};
use crate::lower::scope::{DeclId, ScopeId};
use crate::symbolic::eval::{Env, eval_one};
use crate::symbolic::expr::{ExprId, Node, Var};
use crate::units::Dimension;

/// The smallest mass accepted: a mass of a microgram's billionth is no machine part, and far
/// smaller ones (subnormal numbers, below 2.2e-308) give mass matrices whose products with
/// lengths and speeds underflow.
const MIN_MASS: f64 = 1e-15;

impl<'a> Lowerer<'a> {
    /// The bodies and point masses of `decls`. `states` (indexed by state, `None` when they
    /// did not lower) give the initial values at which a mass that depends on states is
    /// checked.
    pub(crate) fn inertials(
        &mut self,
        decls: &[DeclId],
        states: Option<&[ir::StateVar]>,
    ) -> Option<Vec<ir::Inertial>> {
        // Masses and inertias are checked even when the joint tree is broken, so that one
        // error does not hide the others.
        let kin = self.kinematics();
        let initial_states = self.initial_state_values(states);
        let mut out = Vec::new();
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            match decl.item {
                ast::Item::Body(b) => {
                    self.check_props(&b.props, &["mass", "com", "inertia"], "a body");
                    let name = self.qualified_name(id);
                    let mass = self.positive_mass(
                        decl.scope,
                        &b.props,
                        (&name, b.name.span),
                        initial_states.as_deref(),
                    );
                    let com = self.body_com(id);
                    let inertia = self.inertia(decl.scope, b, &name);
                    let (Some(kin), Some(mass), Some(com), Some(inertia)) =
                        (&kin, mass, com, inertia)
                    else {
                        ok = false;
                        continue;
                    };
                    let pose = &kin.bodies[self.mechanism.body_index[&id].0 as usize];
                    let moved = self.mat_vec(&pose.rotation, &com);
                    let com_world = [0, 1, 2].map(|i| self.arena.add(pose.origin[i], moved[i]));
                    out.push(ir::Inertial {
                        name,
                        mass,
                        com_world,
                        inertia_body: inertia,
                        omega_jacobian: pose.omega_jacobian.clone(),
                        rotation: pose.rotation,
                        coord: pose.coord,
                        span: b.name.span,
                    });
                }
                ast::Item::PointMass(pm) => {
                    self.check_props(&pm.props, &["mass", "at"], "a point mass");
                    let name = self.qualified_name(id);
                    let mass = self.positive_mass(
                        decl.scope,
                        &pm.props,
                        (&name, pm.name.span),
                        initial_states.as_deref(),
                    );
                    let at = self.point_mass_position(id, pm);
                    let (true, Some(mass), Some(point)) = (kin.is_some(), mass, at) else {
                        ok = false;
                        continue;
                    };
                    let Some(com_world) = self.point_position(point) else {
                        ok = false;
                        continue;
                    };
                    let z = self.arena.zero();
                    let o = self.arena.one();
                    let n = self.mechanism.coord_index.len();
                    let coord = match (&kin, point) {
                        (Some(kin), PointRef::OnBody { body, .. }) => {
                            kin.bodies[self.mechanism.body_index[&body].0 as usize].coord
                        }
                        _ => None,
                    };
                    out.push(ir::Inertial {
                        name,
                        mass,
                        com_world,
                        inertia_body: [[z; 3]; 3],
                        omega_jacobian: vec![[z; 3]; n],
                        rotation: [[o, z, z], [z, o, z], [z, z, o]],
                        coord,
                        span: pm.name.span,
                    });
                }
                _ => {}
            }
        }
        ok.then_some(out)
    }

    pub(super) fn point_mass_position(
        &mut self,
        id: DeclId,
        pm: &ast::PointMass,
    ) -> Option<PointRef> {
        let scope = self.flat.decl(id).scope;
        let path = ast::Path {
            segments: vec![pm.body.clone()],
            span: pm.body.span,
        };
        let body = match self.resolve_path(scope, &path)? {
            Target::Decl(b) if matches!(self.flat.decl(b).item, ast::Item::Body(_)) => b,
            _ => {
                self.error(
                    Diagnostic::new(
                        Code::TypeMismatch,
                        format!("`{}` is not a body", pm.body.name),
                    )
                    .primary(pm.body.span, "a point mass rides on a body"),
                );
                return None;
            }
        };
        let Some(at) = Self::prop(&pm.props, "at") else {
            let z = self.arena.zero();
            return Some(PointRef::OnBody {
                body,
                local: [z, z, z],
            });
        };
        // `at = tip` names a marker of the carrying body; otherwise it is a body-frame vector.
        if let ast::ExprKind::Path(p) = &at.value.kind
            && p.segments.len() == 1
            && let Some(b) = self.body_item(body)
            && b.markers.iter().any(|m| m.name.name == p.segments[0].name)
        {
            return Some(PointRef::OnBody {
                body,
                local: self.body_point_local(body, &p.segments[0])?,
            });
        }
        let local = self.geometry_of(scope, &at.value, "a point mass position")?;
        Some(PointRef::OnBody { body, local })
    }

    fn body_point_local(&mut self, body: DeclId, marker: &ast::Ident) -> Option<Vec3> {
        let b = self.body_item(body)?;
        let index = b.markers.iter().position(|m| m.name.name == marker.name)?;
        self.marker_position(body, index)
    }

    /// The states' initial values with the parameters' and discrete variables' compiled-in
    /// values, as the mass-matrix check at the initial state uses them; `None` when the states
    /// did not lower (their errors are reported already).
    fn initial_state_values(&self, states: Option<&[ir::StateVar]>) -> Option<Vec<f64>> {
        let env = self.param_env();
        let values = states?
            .iter()
            .map(|s| eval_one(&self.arena, s.initial, &env))
            .collect();
        Some(values)
    }

    /// The first coordinate, rate or `time` that `expr` depends on, in words: what a mass may
    /// not depend on.
    fn first_motion_dependency(&self, expr: ExprId) -> Option<String> {
        self.arena
            .reachable(&[expr])
            .into_iter()
            .find_map(|node| match self.arena.node(node) {
                Node::Var(Var::Time) => Some("`time`".to_string()),
                Node::Var(Var::Coord(k)) => Some(format!("coordinate `{}`", self.coord_name(k))),
                Node::Var(Var::Rate(k)) => {
                    Some(format!("the rate of coordinate `{}`", self.coord_name(k)))
                }
                _ => None,
            })
    }

    /// The mass of a body or point mass: a positive expression of parameters, discrete
    /// variables and first-order states (one that depends on states may start at zero). A mass that depends on states (a soil prism, a
    /// filling bucket) enters `T = ½ q̇ᵀ M(q, x) q̇`, and the derivation adds the momentum the
    /// joining mass brings (none: it joins from rest). A mass that depends on a coordinate, a
    /// rate or time has no such place: `T` would no longer be quadratic in q̇ with `M(q, x)`,
    /// and nothing would say with what velocity the mass joins. The value is checked at the
    /// initial state and modes.
    fn positive_mass(
        &mut self,
        scope: ScopeId,
        props: &[ast::Property],
        (name, span): (&str, crate::diag::Span),
        initial_states: Option<&[f64]>,
    ) -> Option<ExprId> {
        let Some(p) = Self::prop(props, "mass") else {
            self.error(
                Diagnostic::new(Code::MissingProperty, format!("`{name}` has no mass"))
                    .primary(span, "add `mass = ...;`"),
            );
            return None;
        };
        let mass = self.scalar_of(scope, &p.value, Dimension::MASS, "a mass")?;
        if let Some(dependency) = self.first_motion_dependency(mass) {
            self.error(
                Diagnostic::new(Code::InitialNotConstant, format!("the mass of `{name}` changes during the run"))
                    .primary(p.value.span, format!("depends on {dependency}"))
                    .note("a mass may depend on parameters, discrete variables and states: Lagrange's equations are written for T = 1/2 q'^T M(q, x) q', where a mass that changes with a coordinate, a rate or time has no place")
                    .help("make the changing mass a state (`state m: kg = ...; der(m) = ...;`) and use it here"),
            );
            return None;
        }
        let depends_on_states = self
            .arena
            .reachable(&[mass])
            .into_iter()
            .any(|node| matches!(self.arena.node(node), Node::Var(Var::State(_))));
        let at_start = if depends_on_states {
            // Without the states' initial values the errors that stopped them are reported.
            let states = initial_states?;
            let env = Env {
                states,
                ..self.param_env()
            };
            eval_one(&self.arena, mass, &env)
        } else {
            let slot = ir::FoldSlot::Mass(name.to_string());
            self.folded_value(mass, p.value.span, slot)?
        };
        match mass_problem(name, at_start, depends_on_states, p.value.span) {
            Some(problem) => {
                self.error(problem);
                None
            }
            None => Some(mass),
        }
    }

    fn inertia(&mut self, scope: ScopeId, b: &ast::Body, name: &str) -> Option<Mat3> {
        let Some(p) = Self::prop(&b.props, "inertia") else {
            let z = self.arena.zero();
            return Some([[z; 3]; 3]);
        };
        let dim = Dimension::MASS.mul(Dimension::LENGTH.powi(2));
        let t = self.expr(scope, &p.value)?;
        let crate::lower::value::Value::Matrix(m) = t.value else {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "an inertia tensor is a 3×3 matrix")
                    .primary(p.value.span, format!("this is {}", t.shape_name()))
                    .help("write `diag(Ixx, Iyy, Izz)` or `[[..], [..], [..]]`"),
            );
            return None;
        };
        if t.dim != dim && !m.iter().flatten().all(|&c| self.arena.is_const(c, 0.0)) {
            self.wrong_dimension(p.value.span, t.dim, dim, "an inertia tensor");
            return None;
        }
        let mut values = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let Some(v) = self.constant_value(m[i][j]) else {
                    self.error(
                        Diagnostic::new(
                            Code::InitialNotConstant,
                            "an inertia tensor must be known before the run",
                        )
                        .primary(p.value.span, "depends on a coordinate, state or time"),
                    );
                    return None;
                };
                values[i][j] = v;
            }
        }
        if let Err(problem) = check_inertia(&values) {
            self.error(
                Diagnostic::new(Code::InvalidInertia, format!("the inertia tensor of `{name}` {problem}"))
                    .primary(p.value.span, "not a physical inertia tensor")
                    .note("an inertia tensor about the centre of mass is symmetric, has no negative principal moment, and its principal moments satisfy I1 + I2 >= I3"),
            );
            return None;
        }
        Some(m)
    }
}

/// Symmetric, principal moments non-negative and satisfying the triangle inequality.
fn check_inertia(m: &[[f64; 3]; 3]) -> Result<(), String> {
    let scale = m.iter().flatten().fold(0.0_f64, |a, &v| a.max(v.abs()));
    let tol = 1e-9 * scale.max(f64::MIN_POSITIVE);
    for (i, row) in m.iter().enumerate() {
        for (j, &value) in row.iter().enumerate().take(i) {
            if (value - m[j][i]).abs() > tol {
                return Err(format!(
                    "is not symmetric (entry {}{} differs from {}{})",
                    i + 1,
                    j + 1,
                    j + 1,
                    i + 1
                ));
            }
        }
    }
    let mat = nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
    let eig = mat.symmetric_eigenvalues();
    let mut e = [eig[0], eig[1], eig[2]];
    e.sort_by(f64::total_cmp);
    let moment = |value: f64| Number(four_digits(value));
    if e[0] < -tol {
        return Err(format!(
            "is not positive definite (principal moment {} kg*m^2)",
            moment(e[0])
        ));
    }
    if e[0] + e[1] < e[2] - tol {
        return Err(format!(
            "violates the triangle inequality (principal moments {}, {}, {} kg*m^2)",
            moment(e[0]),
            moment(e[1]),
            moment(e[2])
        ));
    }
    Ok(())
}

/// `value` rounded to four significant digits, so that eigenvalue noise (`4.999999999999998`)
/// does not reach a message.
fn four_digits(value: f64) -> f64 {
    format!("{value:.3e}").parse().unwrap_or(value)
}

/// What is wrong with the mass of `name` (`value` at the start, of the expression at `span`):
/// too small, negative or not finite. Lowering checks the declared values; binding other
/// parameter values (`--set`) checks again.
pub(crate) fn mass_problem(
    name: &str,
    value: f64,
    depends_on_states: bool,
    span: crate::diag::Span,
) -> Option<Diagnostic> {
    let initially = if depends_on_states { " initially" } else { "" };
    match value {
        v if v >= MIN_MASS && v.is_finite() => None,
        // A mass that grows may start empty (no soil in front of the blade yet): the
        // carrier keeps `M` positive definite, which the mass-matrix check confirms.
        v if v == 0.0 && depends_on_states => None,
        v if v > 0.0 && v.is_finite() => Some(
            Diagnostic::new(
                Code::NonPositiveMass,
                format!(
                    "the mass of `{name}` is{initially} {} kg, too small to compute with",
                    Number(v)
                ),
            )
            .primary(
                span,
                format!("masses must be at least {} kg", Number(MIN_MASS)),
            )
            .note("products of such a mass with lengths and speeds underflow double precision"),
        ),
        v if v.is_finite() => {
            let rule = if depends_on_states {
                "a mass that changes may start at zero, not below"
            } else {
                "masses must be positive"
            };
            Some(
                Diagnostic::new(
                    Code::NonPositiveMass,
                    format!("the mass of `{name}` is{initially} {} kg", Number(v)),
                )
                .primary(span, rule),
            )
        }
        v => Some(
            Diagnostic::new(
                Code::NonFiniteValue,
                format!("the mass of `{name}` is{initially} {v}"),
            )
            .primary(span, "this is not a finite number"),
        ),
    }
}
