//! The mechanism: bodies, the joint tree, kinematics as expressions of the coordinates, force
//! elements and their generalized forces by virtual work, and the mass-carrying elements the
//! Lagrange derivation needs.
//!
//! Frames: every body has a frame whose origin is the point of its parent joint; at zero
//! coordinates the body frame is the parent frame translated to the joint origin and turned by
//! the joint's `orientation` (none by default). A revolute joint rotates the child about `axis`
//! (in the parent frame) by q; a prismatic joint moves it along `axis` by q. Positions are world-frame expressions; angular velocities are kept in the
//! body frame, where the inertia tensor is constant.

mod figure;
#[cfg(test)]
mod figure_tests;
mod forces;
mod inertia;
mod tree;

pub(crate) use inertia::mass_problem;

use crate::ast;
use crate::diag::{Code, Diagnostic};
use crate::lower::Lowerer;
use crate::lower::expr::PointRef;
use crate::lower::ir::{Mat3, Vec3};
use crate::lower::scope::{DeclId, ScopeId};
use crate::symbolic::diff::{DiffCache, diff};
use crate::symbolic::expr::{ExprId, Var};

use crate::units::Dimension;

/// World pose and body-frame angular-velocity Jacobian of every body.
#[derive(Clone, Debug)]
pub(crate) struct Kinematics {
    pub bodies: Vec<BodyPose>,
    /// The joint axis of each coordinate (`None` only if its joint carries no body).
    pub axes: Vec<Option<crate::lower::ir::JointAxis>>,
    /// The parent body of each body (`None`: the world) and the joint that carries it.
    pub carriers: Vec<(Option<usize>, DeclId)>,
}

#[derive(Clone, Debug)]
pub(crate) struct BodyPose {
    /// Rotation body → world.
    pub rotation: Mat3,
    /// World position of the body frame origin.
    pub origin: Vec3,
    /// `ω_body = Σ_k omega_jacobian[k] q̇_k`.
    pub omega_jacobian: Vec<Vec3>,
    /// The coordinate of the nearest joint that moves the body (`None`: fixed to the world).
    pub coord: Option<u32>,
    /// The run of revolute joints about one constant axis that ends at this body.
    tail: Option<AxisRun>,
}

/// Consecutive revolute joints about the same constant axis rotate by the sum of their angles:
/// keeping `rotation = base_rotation · Rot(axis, q1 + q2 + …)` lets the derivation see
/// `cos(q1 + q2)` instead of products of cosines, which simplifies far better (a boom and a jib
/// both about y, the links of a planar arm).
#[derive(Clone, Debug)]
struct AxisRun {
    base_rotation: Mat3,
    /// Angular-velocity Jacobian columns in the frame before the run.
    omega_base: Vec<Vec3>,
    axis: [f64; 3],
    angle: ExprId,
    /// Coordinates of the joints in the run: their columns are the axis itself.
    coords: Vec<u32>,
}

/// Length of a two-point element, its rate, and ∂L/∂q.
#[derive(Clone, Debug)]
pub(crate) struct ElementGeometry {
    pub length: ExprId,
    pub rate: ExprId,
    pub dl_dq: Vec<ExprId>,
}

/// One joint after checking.
#[derive(Clone, Debug)]
struct JointInfo {
    decl: DeclId,
    kind: ast::JointKind,
    parent: Option<DeclId>,
    axis: Vec3,
    origin: Vec3,
    /// Rotation of the child frame relative to the parent at zero coordinate (`None`: none).
    orientation: Option<Mat3>,
}

impl<'a> Lowerer<'a> {
    pub(crate) fn collect_world_markers(&mut self) {
        for i in 0..self.flat.decls.len() {
            let decl = self.flat.decl(DeclId(i as u32));
            let ast::Item::World(block) = decl.item else {
                continue;
            };
            for m in &block.markers {
                if m.name.name == "origin" {
                    self.error(
                        Diagnostic::new(
                            Code::ReservedName,
                            "a world marker cannot be named `origin`",
                        )
                        .primary(m.name.span, "`world.origin` is the world frame's origin"),
                    );
                    continue;
                }
                let p = self.geometry_of(
                    decl.scope,
                    &m.position,
                    &format!("world marker `{}`", m.name.name),
                );
                let key = (decl.scope, m.name.name.clone());
                if let Some((_, first)) = self.mechanism.world_markers.get(&key) {
                    let first = *first;
                    self.error(Diagnostic::duplicate(
                        &format!("world marker `{}`", m.name.name),
                        m.name.span,
                        first,
                    ));
                    continue;
                }
                self.mechanism.world_markers.insert(key, (p, m.name.span));
            }
        }
    }

    /// Check every body marker once, used or not: its position, that its name is unique on
    /// its body, and that it does not shadow the implicit `origin` and `com`.
    pub(crate) fn check_body_markers(&mut self) {
        for body in self.mechanism.body_decls.clone() {
            let Some(b) = self.body_item(body) else {
                continue;
            };
            for (index, m) in b.markers.iter().enumerate() {
                if matches!(m.name.name.as_str(), "origin" | "com") {
                    self.error(
                        Diagnostic::new(
                            Code::ReservedName,
                            format!("a marker cannot be named `{}`", m.name.name),
                        )
                        .primary(m.name.span, "every body already has this point")
                        .note("`origin` is the body frame's origin and `com` its centre of mass"),
                    );
                } else if let Some(first) = b.markers[..index]
                    .iter()
                    .find(|f| f.name.name == m.name.name)
                {
                    self.error(Diagnostic::duplicate(
                        &format!("marker `{}` of `{}`", m.name.name, b.name.name),
                        m.name.span,
                        first.name.span,
                    ));
                }
                self.marker_position(body, index);
            }
        }
    }

    /// A world marker: `None` if there is no such marker, `Some(None)` if it exists but its
    /// position was already reported as wrong.
    pub(crate) fn world_marker(&self, scope: ScopeId, name: &str) -> Option<Option<Vec3>> {
        self.mechanism
            .world_markers
            .get(&(scope, name.to_string()))
            .map(|(p, _)| *p)
    }

    /// The body-frame position of marker `index` of `body`, checked (and reported) once.
    pub(crate) fn marker_position(&mut self, body: DeclId, index: usize) -> Option<Vec3> {
        let b = self.body_item(body)?;
        let m = &b.markers[index];
        self.memoized(
            |l| &mut l.mechanism.marker_positions,
            (body, index),
            |_| {
                Diagnostic::new(
                    Code::CyclicDefinition,
                    format!("marker `{}` depends on itself", m.name.name),
                )
                .primary(m.name.span, "its position refers back to it")
            },
            |l| {
                let scope = l.flat.decl(body).scope;
                l.geometry_of(scope, &m.position, &format!("marker `{}`", m.name.name))
            },
        )
    }

    pub(crate) fn body_item(&self, body: DeclId) -> Option<&'a ast::Body> {
        match self.flat.decl(body).item {
            ast::Item::Body(b) => Some(b),
            _ => None,
        }
    }

    pub(crate) fn prop<'p>(props: &'p [ast::Property], name: &str) -> Option<&'p ast::Property> {
        props.iter().find(|p| p.name.name == name)
    }

    pub(crate) fn check_props(&mut self, props: &[ast::Property], known: &[&str], block: &str) {
        let mut seen: Vec<&ast::Property> = Vec::new();
        for p in props {
            if !known.contains(&p.name.name.as_str()) {
                self.unknown_property(&p.name, &p.name.name, known, block);
            } else if let Some(first) = seen.iter().find(|q| q.name.name == p.name.name) {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateDefinition,
                        format!("`{}` is given twice", p.name.name),
                    )
                    .primary(p.name.span, "given again here")
                    .secondary(first.name.span, "first given here"),
                );
            }
            seen.push(p);
        }
    }

    /// A position fixed in its frame: a centre of mass, a marker, a joint origin. The derivation
    /// takes every position to depend on the coordinates only (T = ½ q̇ᵀ M(q) q̇), so geometry
    /// that moved with time or a state would silently lose its velocity terms: it is refused.
    pub(crate) fn geometry_of(
        &mut self,
        scope: ScopeId,
        expr: &ast::Expr,
        what: &str,
    ) -> Option<Vec3> {
        let v = self.in_frame_geometry(what, |this| {
            this.vector_of(scope, expr, Dimension::LENGTH, what)
        })?;
        if let Some(dependency) = v.iter().find_map(|&c| self.first_non_param(c)) {
            self.error(
                Diagnostic::new(Code::MovingGeometry, format!("{what} depends on {dependency}"))
                    .primary(expr.span, "positions inside a frame may use only numbers and parameters")
                    .help("move things with joints: a prismatic or revolute joint whose coordinate a drive or a force moves"),
            );
            return None;
        }
        Some(v)
    }

    pub(crate) fn body_com(&mut self, body: DeclId) -> Option<Vec3> {
        let b = self.body_item(body)?;
        let scope = self.flat.decl(body).scope;
        match Self::prop(&b.props, "com") {
            Some(p) => self.geometry_of(
                scope,
                &p.value,
                &format!("the centre of mass of `{}`", b.name.name),
            ),
            None => {
                let z = self.arena.zero();
                Some([z, z, z])
            }
        }
    }

    /// World position of a point.
    pub(crate) fn point_position(&mut self, point: PointRef) -> Option<Vec3> {
        match point {
            PointRef::World(p) => Some(p),
            PointRef::OnBody { body, local } => {
                let kin = self.kinematics()?;
                let pose = &kin.bodies[self.mechanism.body_index[&body].0 as usize];
                let moved = self.mat_vec(&pose.rotation, &local);
                Some([0, 1, 2].map(|i| self.arena.add(pose.origin[i], moved[i])))
            }
        }
    }

    /// Total time derivative of an expression of the coordinates: Σ ∂e/∂q_k q̇_k.
    pub(crate) fn time_derivative(&mut self, e: ExprId, cache: &mut DiffCache) -> ExprId {
        let n = self.mechanism.coord_index.len() as u32;
        let mut terms = Vec::new();
        for k in 0..n {
            let d = diff(&mut self.arena, e, Var::Coord(k), cache);
            let qd = self.arena.var(Var::Rate(k));
            terms.push(self.arena.mul(d, qd));
        }
        self.arena.sum(terms)
    }

    pub(crate) fn point_velocity(&mut self, point: PointRef) -> Option<Vec3> {
        let p = self.point_position(point)?;
        let mut cache = DiffCache::default();
        Some(p.map(|c| self.time_derivative(c, &mut cache)))
    }
}

pub(crate) fn transpose(m: &Mat3) -> Mat3 {
    let mut t = *m;
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = m[j][i];
        }
    }
    t
}

pub(crate) fn kind_word(kind: ast::JointKind) -> &'static str {
    match kind {
        ast::JointKind::Revolute => "revolute",
        ast::JointKind::Prismatic => "prismatic",
        ast::JointKind::Fixed => "fixed",
    }
}
