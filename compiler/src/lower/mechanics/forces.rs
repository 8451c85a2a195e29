//! Force elements: the geometry of two-point elements, spring tensions and actuator forces, and
//! their generalized forces by virtual work, `Q_k = F ∂L/∂q_k`; drives along coordinates;
//! gravity and the elastic potential.

use std::ops::{Div as _, Mul as _};

use crate::ast;
use crate::diag::{Code, Diagnostic};
use crate::lower::Lowerer;
use crate::lower::expr::{PointRef, Target};
use crate::lower::ir::Vec3;
use crate::lower::scope::{DeclId, ScopeId};
use crate::symbolic::diff::{DiffCache, diff};
use crate::symbolic::expr::{ExprId, Func1, Var};
use crate::units::Dimension;

use super::ElementGeometry;

impl<'a> Lowerer<'a> {
    /// Geometry of a spring or actuator, built once.
    pub(crate) fn element_geometry(&mut self, id: DeclId) -> Option<ElementGeometry> {
        self.memoized(
            |l| &mut l.mechanism.element_slots,
            id,
            |l| {
                Diagnostic::new(
                    Code::CyclicDefinition,
                    "an element's end points depend on its own length",
                )
                .primary(l.decl_span(id), "here")
            },
            |l| {
                let decl = l.flat.decl(id);
                let (from, to) = match decl.item {
                    ast::Item::Spring(s) => (&s.from, &s.to),
                    ast::Item::Actuator(a) => (&a.from, &a.to),
                    _ => return None,
                };
                let a = l.point(decl.scope, from);
                let b = l.point(decl.scope, to);
                l.geometry_between(a?, b?)
            },
        )
    }

    fn geometry_between(&mut self, a: PointRef, b: PointRef) -> Option<ElementGeometry> {
        let pa = self.point_position(a)?;
        let pb = self.point_position(b)?;
        let d = [0, 1, 2].map(|i| self.arena.sub(pb[i], pa[i]));
        let sq = self.dot3(&d, &d);
        let length = self.arena.func1(Func1::Sqrt, sq);
        let mut cache = DiffCache::default();
        let n = self.mechanism.coord_index.len() as u32;
        let dl_dq: Vec<ExprId> = (0..n)
            .map(|k| diff(&mut self.arena, length, Var::Coord(k), &mut cache))
            .collect();
        let terms: Vec<ExprId> = dl_dq
            .iter()
            .enumerate()
            .map(|(k, &g)| {
                let qd = self.arena.var(Var::Rate(k as u32));
                self.arena.mul(g, qd)
            })
            .collect();
        let rate = self.arena.sum(terms);
        Some(ElementGeometry {
            length,
            rate,
            dl_dq,
        })
    }

    pub(crate) fn generalized_forces(&mut self, decls: &[DeclId]) -> Option<Vec<ExprId>> {
        let n = self.mechanism.coord_index.len();
        let mut q: Vec<Vec<ExprId>> = vec![Vec::new(); n];
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            match decl.item {
                ast::Item::Spring(s) => {
                    self.check_props(
                        &s.props,
                        &["stiffness", "damping", "free_length", "tension"],
                        "a spring",
                    );
                    let Some(g) = self.element_geometry(id) else {
                        ok = false;
                        continue;
                    };
                    let Some(tension) = self.spring_tension(decl.scope, s, &g) else {
                        ok = false;
                        continue;
                    };
                    for (k, &dl) in g.dl_dq.iter().enumerate() {
                        let f = self.arena.mul(tension, dl);
                        q[k].push(self.arena.neg(f));
                    }
                }
                ast::Item::Actuator(a) => {
                    self.check_props(&a.props, &["force"], "an actuator");
                    let Some(g) = self.element_geometry(id) else {
                        ok = false;
                        continue;
                    };
                    let Some(p) = Self::prop(&a.props, "force") else {
                        self.error(
                            Diagnostic::new(
                                Code::MissingProperty,
                                format!("actuator `{}` has no force", a.name.name),
                            )
                            .primary(
                                a.name.span,
                                "add `force = ...;` (positive pushes the ends apart)",
                            ),
                        );
                        ok = false;
                        continue;
                    };
                    let Some(force) =
                        self.scalar_of(decl.scope, &p.value, Dimension::FORCE, "an actuator force")
                    else {
                        ok = false;
                        continue;
                    };
                    for (k, &dl) in g.dl_dq.iter().enumerate() {
                        q[k].push(self.arena.mul(force, dl));
                    }
                }
                ast::Item::Drive(d) => {
                    let path = ast::Path {
                        segments: vec![d.joint.clone()],
                        span: d.joint.span,
                    };
                    let target = self.resolve_path(decl.scope, &path);
                    let coord = match target {
                        Some(Target::Decl(j)) => self.mechanism.coord_index.get(&j).copied(),
                        _ => None,
                    };
                    let Some(k) = coord else {
                        if target.is_some() {
                            self.error(
                                Diagnostic::new(
                                    Code::TypeMismatch,
                                    format!("`{}` is not a moving joint", d.joint.name),
                                )
                                .primary(
                                    d.joint.span,
                                    "a drive acts along a revolute or prismatic joint",
                                ),
                            );
                        }
                        ok = false;
                        continue;
                    };
                    let dim = if self.mechanism.coord_dims[k as usize] == Dimension::LENGTH {
                        Dimension::FORCE
                    } else {
                        Dimension::FORCE.mul(Dimension::LENGTH)
                    };
                    let what = if dim == Dimension::FORCE {
                        "a drive on a prismatic joint (a force)"
                    } else {
                        "a drive on a revolute joint (a torque)"
                    };
                    let Some(value) = self.scalar_of(decl.scope, &d.value, dim, what) else {
                        ok = false;
                        continue;
                    };
                    q[k as usize].push(value);
                }
                _ => {}
            }
        }
        if !ok {
            return None;
        }
        Some(q.into_iter().map(|terms| self.arena.sum(terms)).collect())
    }

    fn spring_tension(
        &mut self,
        scope: ScopeId,
        s: &ast::Spring,
        g: &ElementGeometry,
    ) -> Option<ExprId> {
        if let Some(p) = Self::prop(&s.props, "tension") {
            if let Some(other) = ["stiffness", "damping", "free_length"]
                .iter()
                .find_map(|n| Self::prop(&s.props, n))
            {
                self.error(
                    Diagnostic::new(
                        Code::ConflictingProperties,
                        "a spring has either `tension` or `stiffness`/`damping`/`free_length`",
                    )
                    .primary(other.name.span, "not used when `tension` is given")
                    .secondary(p.name.span, "tension given here"),
                );
                return None;
            }
            return self.scalar_of(scope, &p.value, Dimension::FORCE, "a spring tension");
        }
        let stiffness_dim = Dimension::FORCE.div(Dimension::LENGTH);
        let damping_dim = Dimension::FORCE.mul(Dimension::TIME).div(Dimension::LENGTH);
        let k = match Self::prop(&s.props, "stiffness") {
            Some(p) => self.scalar_of(scope, &p.value, stiffness_dim, "a spring stiffness")?,
            None => self.arena.zero(),
        };
        let c = match Self::prop(&s.props, "damping") {
            Some(p) => self.scalar_of(scope, &p.value, damping_dim, "a spring damping")?,
            None => self.arena.zero(),
        };
        let l0 = match Self::prop(&s.props, "free_length") {
            Some(p) => self.scalar_of(scope, &p.value, Dimension::LENGTH, "a free length")?,
            None if self.arena.is_const(k, 0.0) => self.arena.zero(),
            None => {
                self.error(
                    Diagnostic::new(
                        Code::MissingProperty,
                        format!(
                            "spring `{}` has a stiffness but no free length",
                            s.name.name
                        ),
                    )
                    .primary(s.name.span, "add `free_length = ...;`"),
                );
                return None;
            }
        };
        let stretch = self.arena.sub(g.length, l0);
        let elastic = self.arena.mul(k, stretch);
        let viscous = self.arena.mul(c, g.rate);
        Some(self.arena.add(elastic, viscous))
    }

    /// ½ k (L − L0)² of the linear springs whose stiffness is a constant.
    pub(crate) fn elastic_potential(&mut self, decls: &[DeclId]) -> Option<ExprId> {
        let mut terms = Vec::new();
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Spring(s) = decl.item else {
                continue;
            };
            if Self::prop(&s.props, "tension").is_some() {
                continue;
            }
            let Some(kp) = Self::prop(&s.props, "stiffness") else {
                continue;
            };
            let g = self.element_geometry(id)?;
            let mut probe = crate::diag::Diagnostics::default();
            std::mem::swap(&mut probe, &mut self.diags);
            let k = self.expr(decl.scope, &kp.value).and_then(|t| t.as_scalar());
            let l0 = Self::prop(&s.props, "free_length")
                .and_then(|p| self.expr(decl.scope, &p.value))
                .and_then(|t| t.as_scalar());
            std::mem::swap(&mut probe, &mut self.diags);
            let (Some(k), Some(l0)) = (k, l0) else {
                continue;
            };
            if self.first_non_param(k).is_some() {
                continue;
            }
            let stretch = self.arena.sub(g.length, l0);
            let sq = self.arena.powi(stretch, 2);
            let half = self.arena.constant(0.5);
            let hk = self.arena.mul(half, k);
            terms.push(self.arena.mul(hk, sq));
        }
        Some(self.arena.sum(terms))
    }

    pub(crate) fn gravity(&mut self, decls: &[DeclId]) -> Option<Vec3> {
        let mut gravity = None;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Gravity(g) = decl.item else {
                continue;
            };
            if decl.scope != crate::lower::scope::ROOT_SCOPE {
                self.error(
                    Diagnostic::new(
                        Code::MisplacedItem,
                        "gravity belongs to the model, not to a component",
                    )
                    .primary(g.span, "declared inside a component"),
                );
                continue;
            }
            if gravity.is_some() {
                self.error(
                    Diagnostic::new(Code::DuplicateDefinition, "gravity is given twice")
                        .primary(g.span, "second definition"),
                );
                continue;
            }
            let accel = Dimension::LENGTH.div(Dimension::TIME.powi(2));
            let value = self.vector_of(decl.scope, &g.value, accel, "gravity")?;
            // A gravity field that changed with the motion would need terms the potential
            // −Σ m g·r does not have.
            if let Some(dependency) = value.iter().find_map(|&c| self.first_non_param(c)) {
                self.error(
                    Diagnostic::new(
                        Code::MovingGeometry,
                        format!("gravity depends on {dependency}"),
                    )
                    .primary(g.value.span, "gravity may use only numbers and parameters"),
                );
                return None;
            }
            gravity = Some(value);
        }
        Some(gravity.unwrap_or_else(|| {
            let z = self.arena.zero();
            [z, z, z]
        }))
    }
}
