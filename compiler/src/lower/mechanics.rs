//! The mechanism: bodies, the joint tree, kinematics as expressions of the coordinates, force
//! elements and their generalized forces by virtual work, and the mass-carrying elements the
//! Lagrange derivation needs.
//!
//! Frames: every body has a frame whose origin is the point of its parent joint; at zero
//! coordinates the body frame is the parent frame translated to the joint origin. A revolute
//! joint rotates the child about `axis` (in the parent frame) by q; a prismatic joint moves it
//! along `axis` by q. Positions are world-frame expressions; angular velocities are kept in the
//! body frame, where the inertia tensor is constant.

use crate::ast;
use crate::diag::Diagnostic;
use crate::lower::expr::{PointRef, Target};
use crate::lower::ir::{self, Mat3, Vec3};
use crate::lower::scope::{DeclId, ScopeId};
use crate::lower::{Lowerer, Slot};
use crate::symbolic::diff::{DiffCache, diff};
use crate::symbolic::expr::{ExprId, Func1, Var};
use std::ops::{Div as _, Mul as _};

use crate::units::Dimension;

/// World pose and body-frame angular-velocity Jacobian of every body.
#[derive(Clone, Debug)]
pub(crate) struct Kinematics {
    pub bodies: Vec<BodyPose>,
}

#[derive(Clone, Debug)]
pub(crate) struct BodyPose {
    /// Rotation body → world.
    pub rotation: Mat3,
    /// World position of the body frame origin.
    pub origin: Vec3,
    /// `ω_body = Σ_k omega_jacobian[k] q̇_k`.
    pub omega_jacobian: Vec<Vec3>,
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
}

impl<'a> Lowerer<'a> {
    pub(super) fn collect_world_markers(&mut self) {
        for i in 0..self.flat.decls.len() {
            let decl = self.flat.decl(DeclId(i as u32));
            let ast::Item::World(block) = decl.item else {
                continue;
            };
            for m in &block.markers {
                let Some(p) = self.vector_of(
                    decl.scope,
                    &m.position,
                    Dimension::LENGTH,
                    "a marker position",
                ) else {
                    continue;
                };
                let key = (decl.scope, m.name.name.clone());
                if let Some((_, first)) = self.world_markers.get(&key) {
                    let first = *first;
                    self.error(
                        Diagnostic::error(
                            "duplicate-definition",
                            format!("world marker `{}` is defined twice", m.name.name),
                        )
                        .primary(m.name.span, "defined again here")
                        .secondary(first, "first defined here"),
                    );
                    continue;
                }
                self.world_markers.insert(key, (p, m.name.span));
            }
        }
    }

    pub(super) fn world_marker(
        &self,
        scope: ScopeId,
        name: &str,
    ) -> Option<(Vec3, crate::diag::Span)> {
        self.world_markers.get(&(scope, name.to_string())).copied()
    }

    fn body_item(&self, body: DeclId) -> Option<&'a ast::Body> {
        match self.flat.decl(body).item {
            ast::Item::Body(b) => Some(b),
            _ => None,
        }
    }

    fn prop<'p>(props: &'p [ast::Property], name: &str) -> Option<&'p ast::Property> {
        props.iter().find(|p| p.name.name == name)
    }

    fn check_props(&mut self, props: &[ast::Property], known: &[&str], block: &str) {
        let mut seen: Vec<&ast::Property> = Vec::new();
        for p in props {
            if !known.contains(&p.name.name.as_str()) {
                self.unknown_property(&p.name, &p.name.name, known, block);
            } else if let Some(first) = seen.iter().find(|q| q.name.name == p.name.name) {
                self.error(
                    Diagnostic::error(
                        "duplicate-definition",
                        format!("`{}` is given twice", p.name.name),
                    )
                    .primary(p.name.span, "given again here")
                    .secondary(first.name.span, "first given here"),
                );
            }
            seen.push(p);
        }
    }

    pub(super) fn body_com(&mut self, body: DeclId) -> Option<Vec3> {
        let b = self.body_item(body)?;
        let scope = self.flat.decl(body).scope;
        match Self::prop(&b.props, "com") {
            Some(p) => self.vector_of(scope, &p.value, Dimension::LENGTH, "a centre of mass"),
            None => {
                let z = self.arena.zero();
                Some([z, z, z])
            }
        }
    }

    /// Build (once) the pose of every body.
    pub(super) fn kinematics(&mut self) -> Option<Kinematics> {
        match &self.mechanics {
            Some(Slot::Done(k)) => return k.clone(),
            Some(Slot::InProgress) => {
                self.error(Diagnostic::error(
                    "cyclic-definition",
                    "the mechanism's geometry depends on a position it defines (a `pos()` or `length()` inside a body, marker or joint origin)",
                ));
                return None;
            }
            None => {}
        }
        self.mechanics = Some(Slot::InProgress);
        let k = self.build_kinematics();
        self.mechanics = Some(Slot::Done(k.clone()));
        k
    }

    fn build_kinematics(&mut self) -> Option<Kinematics> {
        let joints = self.joints()?;
        let n_bodies = self.body_decls.len();
        // The joint that carries each body.
        let mut carrier: Vec<Option<usize>> = vec![None; n_bodies];
        let mut ok = true;
        for (ji, j) in joints.iter().enumerate() {
            let ast::Item::Joint(ast_joint) = self.flat.decl(j.decl).item else {
                continue;
            };
            let Some(child) = self.joint_child(j.decl, ast_joint) else {
                ok = false;
                continue;
            };
            let bi = self.body_index[&child].0 as usize;
            if let Some(other) = carrier[bi] {
                let ast::Item::Joint(first) = self.flat.decl(joints[other].decl).item else {
                    continue;
                };
                self.error(
                    Diagnostic::error("closed-loop", format!("body `{}` is the child of two joints", ast_joint.child.name))
                        .primary(ast_joint.child.span, "second parent joint")
                        .secondary(first.child.span, "first parent joint")
                        .note("bodies form a tree rooted at `world`; closed kinematic loops are not supported"),
                );
                ok = false;
                continue;
            }
            carrier[bi] = Some(ji);
        }
        if !ok {
            // A joint that failed to resolve would make its bodies look unconnected.
            return None;
        }
        // Every body must reach the world through its parents without a cycle.
        let mut reported = vec![false; n_bodies];
        for start in 0..n_bodies {
            let mut path = vec![start];
            let mut current = start;
            loop {
                let Some(ji) = carrier[current] else {
                    if !reported[current] {
                        reported[current] = true;
                        let b = self.body_item(self.body_decls[current])?;
                        self.error(
                            Diagnostic::error(
                                "unconnected-body",
                                format!("body `{}` has no joint path to `world`", b.name.name),
                            )
                            .primary(b.name.span, "no joint has this body as its child")
                            .help(format!(
                                "connect it, e.g. `joint j: revolute(world -> {}) {{ ... }}`",
                                b.name.name
                            )),
                        );
                    }
                    ok = false;
                    break;
                };
                match joints[ji].parent {
                    None => break,
                    Some(parent) => {
                        let pi = self.body_index[&parent].0 as usize;
                        if let Some(pos) = path.iter().position(|&b| b == pi) {
                            if !path[pos..].iter().any(|&b| reported[b]) {
                                let cycle: Vec<usize> = path[pos..].to_vec();
                                for &b in &cycle {
                                    reported[b] = true;
                                }
                                let mut names: Vec<String> = cycle
                                    .iter()
                                    .filter_map(|&b| {
                                        self.body_item(self.body_decls[b])
                                            .map(|x| x.name.name.clone())
                                    })
                                    .collect();
                                // Name the cycle as it closes: a -> b -> a.
                                names.reverse();
                                if let Some(first) = names.first().cloned() {
                                    names.push(first);
                                }
                                let ast::Item::Joint(jj) = self.flat.decl(joints[ji].decl).item
                                else {
                                    break;
                                };
                                self.error(
                                    Diagnostic::error(
                                        "joint-cycle",
                                        format!("joints form a cycle: {}", names.join(" -> ")),
                                    )
                                    .primary(jj.span, "this joint closes the cycle")
                                    .note("bodies form a tree rooted at `world`"),
                                );
                            }
                            ok = false;
                            break;
                        }
                        path.push(pi);
                        current = pi;
                    }
                }
            }
        }
        if !ok {
            return None;
        }
        // Poses in tree order: a body after its parent.
        let n_coords = self.coord_index.len();
        let mut poses: Vec<Option<BodyPose>> = vec![None; n_bodies];
        let mut remaining: Vec<usize> = (0..n_bodies).collect();
        while !remaining.is_empty() {
            let before = remaining.len();
            let mut next = Vec::new();
            for bi in remaining {
                let ji = carrier[bi]
                    .expect("invariant: every body has a carrier joint after the checks");
                let j = joints[ji].clone();
                let parent_pose = match j.parent {
                    None => Some(self.world_pose(n_coords)),
                    Some(p) => poses[self.body_index[&p].0 as usize].clone(),
                };
                match parent_pose {
                    Some(pp) => poses[bi] = Some(self.child_pose(&pp, &j)),
                    None => next.push(bi),
                }
            }
            remaining = next;
            if remaining.len() == before {
                return None;
            }
        }
        Some(Kinematics {
            bodies: poses.into_iter().collect::<Option<Vec<_>>>()?,
        })
    }

    fn world_pose(&mut self, n_coords: usize) -> BodyPose {
        let z = self.arena.zero();
        let o = self.arena.one();
        BodyPose {
            rotation: [[o, z, z], [z, o, z], [z, z, o]],
            origin: [z, z, z],
            omega_jacobian: vec![[z, z, z]; n_coords],
            tail: None,
        }
    }

    fn child_pose(&mut self, parent: &BodyPose, joint: &JointInfo) -> BodyPose {
        let z = self.arena.zero();
        let coord = self.coord_index.get(&joint.decl).copied();
        // Joint rotation (parent frame → child frame) and translation in the parent frame.
        let (local_rotation, offset) = match (joint.kind, coord) {
            (ast::JointKind::Revolute, Some(k)) => {
                let q = self.coord_var(k);
                (self.axis_rotation(&joint.axis, q), joint.origin)
            }
            (ast::JointKind::Prismatic, Some(k)) => {
                let q = self.coord_var(k);
                let shift = joint.axis.map(|a| self.arena.mul(a, q));
                let o = self.arena.one();
                let mut offset = joint.origin;
                for i in 0..3 {
                    offset[i] = self.arena.add(offset[i], shift[i]);
                }
                ([[o, z, z], [z, o, z], [z, z, o]], offset)
            }
            _ => {
                let o = self.arena.one();
                ([[o, z, z], [z, o, z], [z, z, o]], joint.origin)
            }
        };
        let moved = self.mat_vec(&parent.rotation, &offset);
        let mut origin = [z; 3];
        for i in 0..3 {
            origin[i] = self.arena.add(parent.origin[i], moved[i]);
        }
        let constant_axis = match joint.axis.map(|c| self.arena.as_const(c)) {
            [Some(x), Some(y), Some(w)] => Some([x, y, w]),
            _ => None,
        };
        match (joint.kind, coord, constant_axis) {
            (ast::JointKind::Revolute, Some(k), Some(axis)) => {
                let q = self.coord_var(k);
                let run = match &parent.tail {
                    Some(run) if run.axis == axis => {
                        let angle = self.arena.add(run.angle, q);
                        let mut coords = run.coords.clone();
                        coords.push(k);
                        AxisRun {
                            base_rotation: run.base_rotation,
                            omega_base: run.omega_base.clone(),
                            axis,
                            angle,
                            coords,
                        }
                    }
                    _ => AxisRun {
                        base_rotation: parent.rotation,
                        omega_base: parent.omega_jacobian.clone(),
                        axis,
                        angle: q,
                        coords: vec![k],
                    },
                };
                let run_rotation = self.axis_rotation(&joint.axis, run.angle);
                let rotation = self.matmul(&run.base_rotation, &run_rotation);
                // ω_body = Rot(axis, angle)ᵀ ω_base; each joint of the run turns about the axis,
                // which its own rotation leaves unchanged.
                let rt = transpose(&run_rotation);
                let mut omega_jacobian: Vec<Vec3> = run
                    .omega_base
                    .iter()
                    .map(|col| self.mat_vec(&rt, col))
                    .collect();
                for &c in &run.coords {
                    omega_jacobian[c as usize] = joint.axis;
                }
                BodyPose {
                    rotation,
                    origin,
                    omega_jacobian,
                    tail: Some(run),
                }
            }
            (ast::JointKind::Revolute, Some(k), None) => {
                let rotation = self.matmul(&parent.rotation, &local_rotation);
                let rt = transpose(&local_rotation);
                let mut omega_jacobian: Vec<Vec3> = parent
                    .omega_jacobian
                    .iter()
                    .map(|col| self.mat_vec(&rt, col))
                    .collect();
                omega_jacobian[k as usize] = joint.axis;
                BodyPose {
                    rotation,
                    origin,
                    omega_jacobian,
                    tail: None,
                }
            }
            // Prismatic and fixed joints translate only: the orientation (and a run of
            // revolute joints) carries through.
            _ => BodyPose {
                rotation: parent.rotation,
                origin,
                omega_jacobian: parent.omega_jacobian.clone(),
                tail: parent.tail.clone(),
            },
        }
    }

    /// Rodrigues' formula: R = cos q · I + sin q · [a]× + (1 − cos q) · a aᵀ for a unit axis a.
    fn axis_rotation(&mut self, a: &Vec3, q: ExprId) -> Mat3 {
        let c = self.arena.func1(Func1::Cos, q);
        let s = self.arena.func1(Func1::Sin, q);
        let one = self.arena.one();
        let v = self.arena.sub(one, c);
        let mut r = [[ExprId(0); 3]; 3];
        let cross = [
            [None, Some((2, -1.0)), Some((1, 1.0))],
            [Some((2, 1.0)), None, Some((0, -1.0))],
            [Some((1, -1.0)), Some((0, 1.0)), None],
        ];
        for i in 0..3 {
            for j in 0..3 {
                let aa = self.arena.mul(a[i], a[j]);
                let mut term = self.arena.mul(v, aa);
                if i == j {
                    term = self.arena.add(term, c);
                }
                if let Some((k, sign)) = cross[i][j] {
                    let sign = self.arena.constant(sign);
                    let sa = self.arena.mul(sign, a[k]);
                    let ss = self.arena.mul(s, sa);
                    term = self.arena.add(term, ss);
                }
                r[i][j] = term;
            }
        }
        r
    }

    fn matmul(&mut self, a: &Mat3, b: &Mat3) -> Mat3 {
        let mut out = [[ExprId(0); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let col = [b[0][j], b[1][j], b[2][j]];
                out[i][j] = self.dot3(&a[i], &col);
            }
        }
        out
    }

    fn joint_child(&mut self, id: DeclId, joint: &ast::Joint) -> Option<DeclId> {
        let scope = self.flat.decl(id).scope;
        let path = ast::Path {
            segments: vec![joint.child.clone()],
            span: joint.child.span,
        };
        match self.resolve_path(scope, &path)? {
            Target::Decl(b) if matches!(self.flat.decl(b).item, ast::Item::Body(_)) => Some(b),
            Target::World => {
                self.error(
                    Diagnostic::error("type-mismatch", "the world cannot be a joint's child")
                        .primary(
                            joint.child.span,
                            "write `parent -> child` with the world first",
                        ),
                );
                None
            }
            _ => {
                self.error(
                    Diagnostic::error(
                        "type-mismatch",
                        format!("`{}` is not a body", joint.child.name),
                    )
                    .primary(joint.child.span, "a joint's child must be a body"),
                );
                None
            }
        }
    }

    fn joint_parent(&mut self, id: DeclId, joint: &ast::Joint) -> Option<Option<DeclId>> {
        let scope = self.flat.decl(id).scope;
        let path = ast::Path {
            segments: vec![joint.parent.clone()],
            span: joint.parent.span,
        };
        match self.resolve_path(scope, &path)? {
            Target::World => Some(None),
            Target::Decl(b) if matches!(self.flat.decl(b).item, ast::Item::Body(_)) => {
                Some(Some(b))
            }
            _ => {
                self.error(
                    Diagnostic::error(
                        "type-mismatch",
                        format!("`{}` is not a body", joint.parent.name),
                    )
                    .primary(
                        joint.parent.span,
                        "a joint's parent must be `world` or a body",
                    ),
                );
                None
            }
        }
    }

    fn joints(&mut self) -> Option<Vec<JointInfo>> {
        let mut joints = Vec::new();
        let mut ok = true;
        for i in 0..self.flat.decls.len() {
            let id = DeclId(i as u32);
            let decl = self.flat.decl(id);
            let ast::Item::Joint(j) = decl.item else {
                continue;
            };
            let known: &[&str] = match j.kind {
                ast::JointKind::Fixed => &["origin"],
                ast::JointKind::Revolute | ast::JointKind::Prismatic => {
                    &["axis", "origin", "init", "rate"]
                }
            };
            self.check_props(&j.props, known, &format!("a {} joint", kind_word(j.kind)));
            let parent = self.joint_parent(id, j);
            let origin = match Self::prop(&j.props, "origin") {
                Some(p) => {
                    self.vector_of(decl.scope, &p.value, Dimension::LENGTH, "a joint origin")
                }
                None => {
                    let z = self.arena.zero();
                    Some([z, z, z])
                }
            };
            let axis = match j.kind {
                ast::JointKind::Fixed => {
                    let z = self.arena.zero();
                    Some([z, z, z])
                }
                _ => self.joint_axis(decl.scope, j),
            };
            match (parent, origin, axis) {
                (Some(parent), Some(origin), Some(axis)) => joints.push(JointInfo {
                    decl: id,
                    kind: j.kind,
                    parent,
                    axis,
                    origin,
                }),
                _ => ok = false,
            }
        }
        ok.then_some(joints)
    }

    fn joint_axis(&mut self, scope: ScopeId, j: &ast::Joint) -> Option<Vec3> {
        let Some(p) = Self::prop(&j.props, "axis") else {
            self.error(
                Diagnostic::error(
                    "missing-property",
                    format!("joint `{}` has no axis", j.name.name),
                )
                .primary(
                    j.name.span,
                    format!("a {} joint needs `axis = [x, y, z];`", kind_word(j.kind)),
                ),
            );
            return None;
        };
        let axis = self.vector_of(scope, &p.value, Dimension::DIMENSIONLESS, "a joint axis")?;
        let values: Option<Vec<f64>> = axis.iter().map(|&c| self.constant_value(c)).collect();
        let Some(values) = values else {
            self.error(
                Diagnostic::error(
                    "initial-not-constant",
                    "a joint axis must be known before the run",
                )
                .primary(p.value.span, "depends on a coordinate, state or time"),
            );
            return None;
        };
        let norm = values.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm.is_nan() || norm <= 1e-12 || !norm.is_finite() {
            self.error(
                Diagnostic::error(
                    "zero-axis",
                    format!("joint `{}` has a zero axis", j.name.name),
                )
                .primary(p.value.span, "this vector has no direction"),
            );
            return None;
        }
        // Constant axes are normalized numerically so that principal axes stay exact zeros and
        // ones; parameter-dependent axes are normalized symbolically.
        if axis.iter().all(|&c| self.arena.as_const(c).is_some()) {
            return Some([0, 1, 2].map(|i| self.arena.constant(values[i] / norm)));
        }
        let sq = self.dot3(&axis, &axis);
        let n = self.arena.func1(Func1::Sqrt, sq);
        Some(axis.map(|c| self.arena.div(c, n)))
    }

    /// World position of a point.
    pub(super) fn point_position(&mut self, point: PointRef) -> Option<Vec3> {
        match point {
            PointRef::World(p) => Some(p),
            PointRef::OnBody { body, local } => {
                let kin = self.kinematics()?;
                let pose = &kin.bodies[self.body_index[&body].0 as usize];
                let moved = self.mat_vec(&pose.rotation, &local);
                Some([0, 1, 2].map(|i| self.arena.add(pose.origin[i], moved[i])))
            }
        }
    }

    /// Total time derivative of an expression of the coordinates: Σ ∂e/∂q_k q̇_k.
    pub(super) fn time_derivative(&mut self, e: ExprId, cache: &mut DiffCache) -> ExprId {
        let n = self.coord_index.len() as u32;
        let mut terms = Vec::new();
        for k in 0..n {
            let d = diff(&mut self.arena, e, Var::Coord(k), cache);
            let qd = self.arena.var(Var::Rate(k));
            terms.push(self.arena.mul(d, qd));
        }
        self.arena.sum(terms)
    }

    pub(super) fn point_velocity(&mut self, point: PointRef) -> Option<Vec3> {
        let p = self.point_position(point)?;
        let mut cache = DiffCache::default();
        Some(p.map(|c| self.time_derivative(c, &mut cache)))
    }

    /// Geometry of a spring or actuator, built once.
    pub(super) fn element_geometry(&mut self, id: DeclId) -> Option<ElementGeometry> {
        match self.element_slots.get(&id) {
            Some(Slot::Done(g)) => return g.clone(),
            Some(Slot::InProgress) => {
                let span = self.decl_span(id);
                self.error(
                    Diagnostic::error(
                        "cyclic-definition",
                        "an element's end points depend on its own length",
                    )
                    .primary(span, "here"),
                );
                return None;
            }
            None => {}
        }
        self.element_slots.insert(id, Slot::InProgress);
        let decl = self.flat.decl(id);
        let (from, to) = match decl.item {
            ast::Item::Spring(s) => (&s.from, &s.to),
            ast::Item::Actuator(a) => (&a.from, &a.to),
            _ => return None,
        };
        let a = self.point(decl.scope, from);
        let b = self.point(decl.scope, to);
        let geometry = match (a, b) {
            (Some(a), Some(b)) => self.geometry_between(a, b),
            _ => None,
        };
        self.element_slots.insert(id, Slot::Done(geometry.clone()));
        geometry
    }

    fn geometry_between(&mut self, a: PointRef, b: PointRef) -> Option<ElementGeometry> {
        let pa = self.point_position(a)?;
        let pb = self.point_position(b)?;
        let d = [0, 1, 2].map(|i| self.arena.sub(pb[i], pa[i]));
        let sq = self.dot3(&d, &d);
        let length = self.arena.func1(Func1::Sqrt, sq);
        let mut cache = DiffCache::default();
        let n = self.coord_index.len() as u32;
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

    pub(super) fn coords(&mut self, decls: &[DeclId]) -> Option<Vec<ir::Coord>> {
        let mut coords: Vec<Option<ir::Coord>> = vec![None; self.coord_index.len()];
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Joint(j) = decl.item else {
                continue;
            };
            let Some(&k) = self.coord_index.get(&id) else {
                continue;
            };
            let name = self.qualified_name(id);
            let dim = self.coord_dims[k as usize];
            let initial = match Self::prop(&j.props, "init") {
                Some(p) => self
                    .scalar_of(
                        decl.scope,
                        &p.value,
                        dim,
                        &format!("the initial value of `{name}`"),
                    )
                    .and_then(|e| self.initial_id(e, &p.value, &name)),
                None => {
                    self.error(
                        Diagnostic::error(
                            "missing-initial",
                            format!("coordinate `{name}` has no initial value"),
                        )
                        .primary(j.name.span, "declared here")
                        .help(format!(
                            "add `init = 0 {};` to the joint",
                            if dim == Dimension::LENGTH { "m" } else { "deg" }
                        )),
                    );
                    None
                }
            };
            let rate_dim = dim.div(Dimension::TIME);
            let initial_rate = match Self::prop(&j.props, "rate") {
                Some(p) => self
                    .scalar_of(
                        decl.scope,
                        &p.value,
                        rate_dim,
                        &format!("the initial rate of `{name}`"),
                    )
                    .and_then(|e| self.initial_id(e, &p.value, &name)),
                None => Some(self.arena.zero()),
            };
            match (initial, initial_rate) {
                (Some(initial), Some(initial_rate)) => {
                    coords[k as usize] = Some(ir::Coord {
                        name,
                        dim,
                        initial,
                        initial_rate,
                        span: j.name.span,
                    })
                }
                _ => ok = false,
            }
        }
        if !ok {
            return None;
        }
        coords.into_iter().collect()
    }

    fn initial_id(&mut self, e: ExprId, expr: &ast::Expr, name: &str) -> Option<ExprId> {
        let t = crate::lower::value::Typed::scalar(e, Dimension::DIMENSIONLESS);
        self.initial_scalar(t, expr, name)
    }

    pub(super) fn generalized_forces(&mut self, decls: &[DeclId]) -> Option<Vec<ExprId>> {
        let n = self.coord_index.len();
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
                            Diagnostic::error(
                                "missing-property",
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
                        Some(Target::Decl(j)) => self.coord_index.get(&j).copied(),
                        _ => None,
                    };
                    let Some(k) = coord else {
                        if target.is_some() {
                            self.error(
                                Diagnostic::error(
                                    "type-mismatch",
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
                    let dim = if self.coord_dims[k as usize] == Dimension::LENGTH {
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
                    Diagnostic::error(
                        "conflicting-properties",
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
                    Diagnostic::error(
                        "missing-property",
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
    pub(super) fn elastic_potential(&mut self, decls: &[DeclId]) -> Option<ExprId> {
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

    pub(super) fn gravity(&mut self, decls: &[DeclId]) -> Option<Vec3> {
        let mut gravity = None;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Gravity(g) = decl.item else {
                continue;
            };
            if decl.scope != crate::lower::scope::ROOT_SCOPE {
                self.error(
                    Diagnostic::error(
                        "misplaced-item",
                        "gravity belongs to the model, not to a component",
                    )
                    .primary(g.span, "declared inside a component"),
                );
                continue;
            }
            if gravity.is_some() {
                self.error(
                    Diagnostic::error("duplicate-definition", "gravity is given twice")
                        .primary(g.span, "second definition"),
                );
                continue;
            }
            let accel = Dimension::LENGTH.div(Dimension::TIME.powi(2));
            gravity = Some(self.vector_of(decl.scope, &g.value, accel, "gravity")?);
        }
        Some(gravity.unwrap_or_else(|| {
            let z = self.arena.zero();
            [z, z, z]
        }))
    }

    pub(super) fn inertials(&mut self, decls: &[DeclId]) -> Option<Vec<ir::Inertial>> {
        let kin = self.kinematics()?;
        let mut out = Vec::new();
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            match decl.item {
                ast::Item::Body(b) => {
                    self.check_props(&b.props, &["mass", "com", "inertia"], "a body");
                    let pose = &kin.bodies[self.body_index[&id].0 as usize];
                    let name = self.qualified_name(id);
                    let mass = self.positive_mass(decl.scope, &b.props, &name, b.name.span);
                    let com = self.body_com(id);
                    let inertia = self.inertia(decl.scope, b, &name);
                    let (Some(mass), Some(com), Some(inertia)) = (mass, com, inertia) else {
                        ok = false;
                        continue;
                    };
                    let moved = self.mat_vec(&pose.rotation, &com);
                    let com_world = [0, 1, 2].map(|i| self.arena.add(pose.origin[i], moved[i]));
                    out.push(ir::Inertial {
                        name,
                        mass,
                        com_world,
                        inertia_body: inertia,
                        omega_jacobian: pose.omega_jacobian.clone(),
                        span: b.name.span,
                    });
                }
                ast::Item::PointMass(pm) => {
                    self.check_props(&pm.props, &["mass", "at"], "a point mass");
                    let name = self.qualified_name(id);
                    let mass = self.positive_mass(decl.scope, &pm.props, &name, pm.name.span);
                    let at = self.point_mass_position(id, pm);
                    let (Some(mass), Some(point)) = (mass, at) else {
                        ok = false;
                        continue;
                    };
                    let Some(com_world) = self.point_position(point) else {
                        ok = false;
                        continue;
                    };
                    let z = self.arena.zero();
                    let n = self.coord_index.len();
                    out.push(ir::Inertial {
                        name,
                        mass,
                        com_world,
                        inertia_body: [[z; 3]; 3],
                        omega_jacobian: vec![[z; 3]; n],
                        span: pm.name.span,
                    });
                }
                _ => {}
            }
        }
        ok.then_some(out)
    }

    fn point_mass_position(&mut self, id: DeclId, pm: &ast::PointMass) -> Option<PointRef> {
        let scope = self.flat.decl(id).scope;
        let path = ast::Path {
            segments: vec![pm.body.clone()],
            span: pm.body.span,
        };
        let body = match self.resolve_path(scope, &path)? {
            Target::Decl(b) if matches!(self.flat.decl(b).item, ast::Item::Body(_)) => b,
            _ => {
                self.error(
                    Diagnostic::error("type-mismatch", format!("`{}` is not a body", pm.body.name))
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
        let local = self.vector_of(scope, &at.value, Dimension::LENGTH, "a point mass position")?;
        Some(PointRef::OnBody { body, local })
    }

    fn body_point_local(&mut self, body: DeclId, marker: &ast::Ident) -> Option<Vec3> {
        let b = self.body_item(body)?;
        let m = b.markers.iter().find(|m| m.name.name == marker.name)?;
        let scope = self.flat.decl(body).scope;
        self.vector_of(scope, &m.position, Dimension::LENGTH, "a marker position")
    }

    fn positive_mass(
        &mut self,
        scope: ScopeId,
        props: &[ast::Property],
        name: &str,
        span: crate::diag::Span,
    ) -> Option<ExprId> {
        let Some(p) = Self::prop(props, "mass") else {
            self.error(
                Diagnostic::error("missing-property", format!("`{name}` has no mass"))
                    .primary(span, "add `mass = ...;`"),
            );
            return None;
        };
        let mass = self.scalar_of(scope, &p.value, Dimension::MASS, "a mass")?;
        match self.constant_value(mass) {
            Some(v) if v > 0.0 && v.is_finite() => Some(mass),
            Some(v) => {
                self.error(
                    Diagnostic::error(
                        "non-positive-mass",
                        format!("the mass of `{name}` is {v} kg"),
                    )
                    .primary(p.value.span, "masses must be positive"),
                );
                None
            }
            None => {
                self.error(
                    Diagnostic::error("initial-not-constant", format!("the mass of `{name}` changes during the run"))
                        .primary(p.value.span, "depends on a coordinate, state or time")
                        .note("variable masses (a soil prism, a filling bucket) are modelled with states and forces"),
                );
                None
            }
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
                Diagnostic::error("type-mismatch", "an inertia tensor is a 3×3 matrix")
                    .primary(p.value.span, format!("this is {}", t.shape_name()))
                    .help("write `diag(Ixx, Iyy, Izz)` or `[[..], [..], [..]]`"),
            );
            return None;
        };
        if t.dim != dim && !m.iter().flatten().all(|&c| self.arena.is_const(c, 0.0)) {
            self.error(
                Diagnostic::error("unit-mismatch", "an inertia tensor has the wrong dimension")
                    .primary(
                        p.value.span,
                        format!("this has dimension {}", t.dim.describe()),
                    )
                    .note(format!("expected {}", dim.describe())),
            );
            return None;
        }
        let mut values = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let Some(v) = self.constant_value(m[i][j]) else {
                    self.error(
                        Diagnostic::error(
                            "initial-not-constant",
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
                Diagnostic::error("invalid-inertia", format!("the inertia tensor of `{name}` {problem}"))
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
    if e[0] < -tol {
        return Err(format!(
            "is not positive definite (principal moment {:.4e} kg*m^2)",
            e[0]
        ));
    }
    if e[0] + e[1] < e[2] - tol {
        return Err(format!(
            "violates the triangle inequality (principal moments {:.4e}, {:.4e}, {:.4e} kg*m^2)",
            e[0], e[1], e[2]
        ));
    }
    Ok(())
}

fn transpose(m: &Mat3) -> Mat3 {
    let mut t = *m;
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = m[j][i];
        }
    }
    t
}

fn kind_word(kind: ast::JointKind) -> &'static str {
    match kind {
        ast::JointKind::Revolute => "revolute",
        ast::JointKind::Prismatic => "prismatic",
        ast::JointKind::Fixed => "fixed",
    }
}
