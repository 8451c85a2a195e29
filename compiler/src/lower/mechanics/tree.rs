//! The joint tree: checking that bodies form a tree rooted at `world`, the pose of every body
//! as expressions of the coordinates, and the coordinates with their initial values.

use std::ops::Div as _;

use crate::ast;
use crate::diag::{Code, Diagnostic};
use crate::lower::Lowerer;
use crate::lower::expr::Target;
use crate::lower::ir::{self, Mat3, Vec3};
use crate::lower::scope::{DeclId, ScopeId};
use crate::symbolic::expr::{ExprId, Func1};
use crate::units::Dimension;

use super::{AxisRun, BodyPose, JointInfo, Kinematics, kind_word, transpose};

impl<'a> Lowerer<'a> {
    /// Build (once) the pose of every body.
    pub(crate) fn kinematics(&mut self) -> Option<std::rc::Rc<Kinematics>> {
        self.memoized(
            |l| &mut l.mechanism.kinematics,
            (),
            |_| {
                Diagnostic::new(
                    Code::CyclicDefinition,
                    "the mechanism's geometry depends on a position it defines (a `pos()` or `length()` inside a body, marker or joint origin)",
                )
            },
            |l| l.build_kinematics().map(std::rc::Rc::new),
        )
    }

    fn build_kinematics(&mut self) -> Option<Kinematics> {
        let joints = self.joints()?;
        let n_bodies = self.mechanism.body_decls.len();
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
            let bi = self.mechanism.body_index[&child].0 as usize;
            if let Some(other) = carrier[bi] {
                let ast::Item::Joint(first) = self.flat.decl(joints[other].decl).item else {
                    continue;
                };
                self.error(
                    Diagnostic::new(Code::ClosedLoop, format!("body `{}` is the child of two joints", ast_joint.child.name))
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
                        let b = self.body_item(self.mechanism.body_decls[current])?;
                        self.error(
                            Diagnostic::new(
                                Code::UnconnectedBody,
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
                        let pi = self.mechanism.body_index[&parent].0 as usize;
                        if let Some(pos) = path.iter().position(|&b| b == pi) {
                            if !path[pos..].iter().any(|&b| reported[b]) {
                                let cycle: Vec<usize> = path[pos..].to_vec();
                                for &b in &cycle {
                                    reported[b] = true;
                                }
                                let mut names: Vec<String> = cycle
                                    .iter()
                                    .filter_map(|&b| {
                                        self.body_item(self.mechanism.body_decls[b])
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
                                    Diagnostic::new(
                                        Code::JointCycle,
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
        let n_coords = self.mechanism.coord_index.len();
        let mut poses: Vec<Option<BodyPose>> = vec![None; n_bodies];
        let mut axes: Vec<Option<ir::JointAxis>> = vec![None; n_coords];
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
                    Some(p) => poses[self.mechanism.body_index[&p].0 as usize].clone(),
                };
                match parent_pose {
                    Some(pp) => {
                        let mut pose = self.child_pose(&pp, &j);
                        pose.coord = pp.coord;
                        if let Some(&k) = self.mechanism.coord_index.get(&j.decl) {
                            pose.coord = Some(k);
                            axes[k as usize] = Some(self.joint_axis_in_world(&pp, &pose, &j));
                        }
                        poses[bi] = Some(pose);
                    }
                    None => next.push(bi),
                }
            }
            remaining = next;
            if remaining.len() == before {
                return None;
            }
        }
        let carriers = carrier
            .iter()
            .map(|ji| {
                let j = &joints[ji.expect("invariant: every body has a carrier joint")];
                (
                    j.parent.map(|p| self.mechanism.body_index[&p].0 as usize),
                    j.decl,
                )
            })
            .collect();
        Some(Kinematics {
            bodies: poses.into_iter().collect::<Option<Vec<_>>>()?,
            axes,
            carriers,
        })
    }

    /// The world-frame axis of the joint that carries `child` from `parent`: a revolute
    /// joint turns about its axis (given in the parent frame, which its own rotation leaves
    /// unchanged) through the child's origin; a prismatic joint slides along it.
    fn joint_axis_in_world(
        &mut self,
        parent: &BodyPose,
        child: &BodyPose,
        joint: &JointInfo,
    ) -> ir::JointAxis {
        let span = match self.flat.decl(joint.decl).item {
            ast::Item::Joint(j) => j.name.span,
            _ => crate::diag::Span::default(),
        };
        ir::JointAxis {
            revolute: joint.kind == ast::JointKind::Revolute,
            axis: self.mat_vec(&parent.rotation, &joint.axis),
            point: child.origin,
            parent: parent.coord,
            span,
        }
    }

    fn world_pose(&mut self, n_coords: usize) -> BodyPose {
        let z = self.arena.zero();
        let o = self.arena.one();
        BodyPose {
            rotation: [[o, z, z], [z, o, z], [z, z, o]],
            origin: [z, z, z],
            omega_jacobian: vec![[z, z, z]; n_coords],
            coord: None,
            tail: None,
        }
    }

    fn child_pose(&mut self, parent: &BodyPose, joint: &JointInfo) -> BodyPose {
        let z = self.arena.zero();
        let coord = self.mechanism.coord_index.get(&joint.decl).copied();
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
        if let Some(orientation) = joint.orientation {
            return self.general_child_pose(
                parent,
                joint,
                coord,
                origin,
                local_rotation,
                Some(&orientation),
            );
        }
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
                    coord: None,
                    tail: Some(run),
                }
            }
            // A parameter-dependent axis: no run, the general frame update.
            (ast::JointKind::Revolute, Some(_), None) => {
                self.general_child_pose(parent, joint, coord, origin, local_rotation, None)
            }
            // Prismatic and fixed joints translate only: the orientation (and a run of
            // revolute joints) carries through.
            _ => BodyPose {
                rotation: parent.rotation,
                origin,
                omega_jacobian: parent.omega_jacobian.clone(),
                coord: None,
                tail: parent.tail.clone(),
            },
        }
    }

    /// The general frame update, for a joint that does not continue a run about one axis: the
    /// joint motion, then the fixed `orientation` R0 if any, `R_child = R_parent · R_joint(q) ·
    /// R0`, so `ω_child = (R_joint R0)ᵀ ω_parent + R0ᵀ a q̇` for a revolute joint about `a`.
    fn general_child_pose(
        &mut self,
        parent: &BodyPose,
        joint: &JointInfo,
        coord: Option<u32>,
        origin: Vec3,
        joint_rotation: Mat3,
        orientation: Option<&Mat3>,
    ) -> BodyPose {
        let local_rotation = match orientation {
            Some(r0) => self.matmul(&joint_rotation, r0),
            None => joint_rotation,
        };
        let rotation = self.matmul(&parent.rotation, &local_rotation);
        let rt = transpose(&local_rotation);
        let mut omega_jacobian: Vec<Vec3> = parent
            .omega_jacobian
            .iter()
            .map(|col| self.mat_vec(&rt, col))
            .collect();
        if let (ast::JointKind::Revolute, Some(k)) = (joint.kind, coord) {
            omega_jacobian[k as usize] = match orientation {
                Some(r0) => self.mat_vec(&transpose(r0), &joint.axis),
                None => joint.axis,
            };
        }
        BodyPose {
            rotation,
            origin,
            omega_jacobian,
            coord: None,
            tail: None,
        }
    }

    /// Rodrigues' formula: R = cos q · I + sin q · [a]× + (1 − cos q) · a aᵀ for a unit axis a.
    pub(crate) fn axis_rotation(&mut self, a: &Vec3, q: ExprId) -> Mat3 {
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
                    Diagnostic::new(Code::TypeMismatch, "the world cannot be a joint's child")
                        .primary(
                            joint.child.span,
                            "write `parent -> child` with the world first",
                        ),
                );
                None
            }
            _ => {
                self.error(
                    Diagnostic::new(
                        Code::TypeMismatch,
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
                    Diagnostic::new(
                        Code::TypeMismatch,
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
                ast::JointKind::Fixed => &["origin", "orientation"],
                ast::JointKind::Revolute | ast::JointKind::Prismatic => &[
                    "axis",
                    "origin",
                    "orientation",
                    "init",
                    "rate",
                    "atol",
                    "rate_atol",
                ],
            };
            self.check_props(&j.props, known, &format!("a {} joint", kind_word(j.kind)));
            let parent = self.joint_parent(id, j);
            let origin = match Self::prop(&j.props, "origin") {
                Some(p) => self.geometry_of(
                    decl.scope,
                    &p.value,
                    &format!("the origin of joint `{}`", j.name.name),
                ),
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
            let orientation = match Self::prop(&j.props, "orientation") {
                Some(p) => self.in_frame_geometry("a joint orientation", |this| {
                    this.joint_orientation(decl.scope, p, &j.name.name)
                }),
                None => Some(None),
            };
            match (parent, origin, axis, orientation) {
                (Some(parent), Some(origin), Some(axis), Some(orientation)) => {
                    joints.push(JointInfo {
                        decl: id,
                        kind: j.kind,
                        parent,
                        axis,
                        origin,
                        orientation,
                    })
                }
                _ => ok = false,
            }
        }
        ok.then_some(joints)
    }

    /// A joint's `orientation`: a constant proper rotation matrix (`rot(axis, angle)` and
    /// products of them). The identity counts as none, so that the frame can continue a run of
    /// joints about one axis.
    fn joint_orientation(
        &mut self,
        scope: ScopeId,
        p: &ast::Property,
        joint: &str,
    ) -> Option<Option<Mat3>> {
        let t = self.expr(scope, &p.value)?;
        let crate::lower::value::Value::Matrix(m) = t.value else {
            self.error(
                Diagnostic::new(
                    Code::TypeMismatch,
                    "an orientation is a 3×3 rotation matrix",
                )
                .primary(p.value.span, format!("this is {}", t.shape_name()))
                .help("write `rot([0, 1, 0], 30 deg)`, or a product of such rotations"),
            );
            return None;
        };
        if t.dim != Dimension::DIMENSIONLESS {
            self.error(
                Diagnostic::new(Code::UnitMismatch, "an orientation is dimensionless").primary(
                    p.value.span,
                    format!("this has dimension {}", t.dim.describe()),
                ),
            );
            return None;
        }
        // The orientation is checked for a rotation once, so it cannot follow a mode.
        if let Some(discrete) = m.iter().flatten().find_map(|&c| self.first_discrete(c)) {
            self.error(
                Diagnostic::new(
                    Code::MovingGeometry,
                    format!("the orientation of joint `{joint}` depends on {discrete}"),
                )
                .primary(
                    p.value.span,
                    "orientations may use only numbers and parameters",
                ),
            );
            return None;
        }
        let mut values = [[0.0; 3]; 3];
        for i in 0..3 {
            for k in 0..3 {
                let Some(v) = self.constant_value(m[i][k]) else {
                    self.error(
                        Diagnostic::new(
                            Code::MovingGeometry,
                            format!("the orientation of joint `{joint}` changes during the run"),
                        )
                        .primary(
                            p.value.span,
                            "orientations may use only numbers and parameters",
                        ),
                    );
                    return None;
                };
                values[i][k] = v;
            }
        }
        // Orthonormal with determinant +1, to rounding.
        let mut worst = 0.0_f64;
        for i in 0..3 {
            for k in 0..3 {
                let dot: f64 = (0..3).map(|r| values[r][i] * values[r][k]).sum();
                worst = worst.max((dot - if i == k { 1.0 } else { 0.0 }).abs());
            }
        }
        let det = values[0][0] * (values[1][1] * values[2][2] - values[1][2] * values[2][1])
            - values[0][1] * (values[1][0] * values[2][2] - values[1][2] * values[2][0])
            + values[0][2] * (values[1][0] * values[2][1] - values[1][1] * values[2][0]);
        // Written so that NaN (a zero `rot` axis) fails too.
        if !(worst <= 1e-9 && det > 0.0) {
            self.error(
                Diagnostic::new(
                    Code::InvalidOrientation,
                    format!("the orientation of joint `{joint}` is not a rotation"),
                )
                .primary(
                    p.value.span,
                    if det.is_nan() || worst.is_nan() {
                        "it has no defined value (a zero axis?)".to_string()
                    } else if det <= 0.0 {
                        "its determinant is not +1 (a reflection)".to_string()
                    } else {
                        format!("its columns are not orthonormal (off by {worst:.2e})")
                    },
                )
                .help("build it from `rot(axis, angle)`"),
            );
            return None;
        }
        let identity = (0..3)
            .all(|i| (0..3).all(|k| self.arena.is_const(m[i][k], if i == k { 1.0 } else { 0.0 })));
        Some((!identity).then_some(m))
    }

    fn joint_axis(&mut self, scope: ScopeId, j: &ast::Joint) -> Option<Vec3> {
        let Some(p) = Self::prop(&j.props, "axis") else {
            self.error(
                Diagnostic::new(
                    Code::MissingProperty,
                    format!("joint `{}` has no axis", j.name.name),
                )
                .primary(
                    j.name.span,
                    format!("a {} joint needs `axis = [x, y, z];`", kind_word(j.kind)),
                ),
            );
            return None;
        };
        let axis = self.in_frame_geometry("a joint axis", |this| {
            this.vector_of(scope, &p.value, Dimension::DIMENSIONLESS, "a joint axis")
        })?;
        // The axis is normalized and checked once, so it cannot follow a mode.
        if let Some(discrete) = axis.iter().find_map(|&c| self.first_discrete(c)) {
            self.error(
                Diagnostic::new(
                    Code::MovingGeometry,
                    format!("the axis of joint `{}` depends on {discrete}", j.name.name),
                )
                .primary(p.value.span, "an axis may use only numbers and parameters")
                .help("select between joints, or switch forces by the mode instead"),
            );
            return None;
        }
        let values: Option<Vec<f64>> = axis.iter().map(|&c| self.constant_value(c)).collect();
        let Some(values) = values else {
            self.error(
                Diagnostic::new(
                    Code::InitialNotConstant,
                    "a joint axis must be known before the run",
                )
                .primary(p.value.span, "depends on a coordinate, state or time"),
            );
            return None;
        };
        let norm = values.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm.is_nan() || norm <= 1e-12 || !norm.is_finite() {
            self.error(
                Diagnostic::new(
                    Code::ZeroAxis,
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

    pub(crate) fn coords(&mut self, decls: &[DeclId]) -> Option<Vec<ir::Coord>> {
        let mut coords: Vec<Option<ir::Coord>> = vec![None; self.mechanism.coord_index.len()];
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Joint(j) = decl.item else {
                continue;
            };
            let Some(&k) = self.mechanism.coord_index.get(&id) else {
                continue;
            };
            let name = self.qualified_name(id);
            let dim = self.mechanism.coord_dims[k as usize];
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
                        Diagnostic::new(
                            Code::MissingInitial,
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
                    .and_then(|e| self.initial_id(e, &p.value, &format!("der({name})"))),
                None => Some(self.arena.zero()),
            };
            let owner = format!("coordinate `{name}`");
            let atol = self.absolute_tolerance(
                decl.scope,
                &j.props,
                "atol",
                dim,
                &owner,
                ir::FoldSlot::CoordAtol(k),
            );
            let rate_atol = self.absolute_tolerance(
                decl.scope,
                &j.props,
                "rate_atol",
                rate_dim,
                &owner,
                ir::FoldSlot::CoordRateAtol(k),
            );
            match (initial, initial_rate) {
                (Some(initial), Some(initial_rate)) => {
                    coords[k as usize] = Some(ir::Coord {
                        name,
                        dim,
                        initial,
                        initial_rate,
                        atol,
                        rate_atol,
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
}
