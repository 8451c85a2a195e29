//! What `emtm view` draws: the poses of the bodies and the world positions of the points each
//! body's link reaches, the end points of springs and actuators and the world markers, taken
//! from the kinematics the derivation uses. Built only after
//! lowering succeeded, from declarations already checked, so it reports nothing.

use crate::ast;
use crate::lower::Lowerer;
use crate::lower::ir::{self, FigurePoint, FigurePointKind, Vec3};
use crate::lower::scope::DeclId;

impl<'a> Lowerer<'a> {
    /// The figure of the mechanism; `inertials` give the point masses' masses and positions.
    pub(crate) fn figure(
        &mut self,
        decls: &[DeclId],
        inertials: &[ir::Inertial],
    ) -> Option<ir::Figure> {
        let kin = self.kinematics()?;
        let mut bodies = Vec::with_capacity(self.mechanism.body_decls.len());
        for (index, &body) in self.mechanism.body_decls.clone().iter().enumerate() {
            let b = self.body_item(body)?;
            let pose = &kin.bodies[index];
            let (parent, joint) = kin.carriers[index];
            let mut points = Vec::new();
            for (child, &(child_parent, child_joint)) in kin.carriers.iter().enumerate() {
                if child_parent == Some(index) {
                    points.push(FigurePoint {
                        name: format!("joint {}", self.qualified_name(child_joint)),
                        kind: FigurePointKind::ChildJoint,
                        position: kin.bodies[child].origin,
                    });
                }
            }
            for (marker, m) in b.markers.iter().enumerate() {
                let local = self.marker_position(body, marker)?;
                points.push(FigurePoint {
                    name: m.name.name.clone(),
                    kind: FigurePointKind::Marker,
                    position: self.body_point_world(pose.rotation, pose.origin, &local),
                });
            }
            let com = self.body_com(body)?;
            points.push(FigurePoint {
                name: "com".to_string(),
                kind: FigurePointKind::CentreOfMass,
                position: self.body_point_world(pose.rotation, pose.origin, &com),
            });
            bodies.push(ir::BodyFigure {
                name: self.qualified_name(body),
                joint: self.qualified_name(joint),
                parent,
                rotation: pose.rotation,
                origin: pose.origin,
                points,
            });
        }
        let mut point_masses = Vec::new();
        for &id in decls {
            let ast::Item::PointMass(pm) = self.flat.decl(id).item else {
                continue;
            };
            let name = self.qualified_name(id);
            let inertial = inertials.iter().find(|i| i.name == name)?;
            let crate::lower::expr::PointRef::OnBody { body, .. } =
                self.point_mass_position(id, pm)?
            else {
                continue;
            };
            point_masses.push(ir::PointMassFigure {
                name,
                body: self.mechanism.body_index[&body].0 as usize,
                position: inertial.com_world,
                mass: inertial.mass,
            });
        }
        let mut elements = Vec::new();
        let mut world_markers = Vec::new();
        for &id in decls {
            let decl = self.flat.decl(id);
            let (kind, from, to) = match decl.item {
                ast::Item::Spring(s) => (ir::ElementKind::Spring, &s.from, &s.to),
                ast::Item::Actuator(a) => (ir::ElementKind::Actuator, &a.from, &a.to),
                ast::Item::World(block) => {
                    for m in &block.markers {
                        if let Some(Some(position)) = self.world_marker(decl.scope, &m.name.name) {
                            world_markers.push(ir::WorldMarkerFigure {
                                name: self.flat.qualified(decl.scope, &m.name.name),
                                position,
                            });
                        }
                    }
                    continue;
                }
                _ => continue,
            };
            let scope = decl.scope;
            let a = self.point(scope, from)?;
            let b = self.point(scope, to)?;
            elements.push(ir::ElementFigure {
                name: self.qualified_name(id),
                kind,
                from: self.point_position(a)?,
                to: self.point_position(b)?,
            });
        }
        Some(ir::Figure {
            bodies,
            point_masses,
            elements,
            world_markers,
        })
    }

    fn body_point_world(&mut self, rotation: ir::Mat3, origin: Vec3, local: &Vec3) -> Vec3 {
        let moved = self.mat_vec(&rotation, local);
        [0, 1, 2].map(|i| self.arena.add(origin[i], moved[i]))
    }
}
