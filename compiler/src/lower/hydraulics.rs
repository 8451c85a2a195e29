//! Hydraulic circuits: nodes (lumped oil volumes) and the volume flows between them.
//!
//! A compressible node is a pressure state whose equation is generated, never written: from
//! the continuity of the oil in a volume `V` of bulk modulus `K`,
//!
//! ```text
//! der(p) = K / V · (Σ flows into the node − Σ flows out of it − dV/dt)
//! ```
//!
//! where `dV/dt` is the volume's total time derivative along the motion: through the joint
//! coordinates (`∂V/∂q_k · q̇_k`, a cylinder chamber growing with its stroke), through the
//! first-order states (`∂V/∂x · ẋ`, with `ẋ` the state's own equation) and through `time`. It
//! is derived symbolically, so a library component only says what its chamber's volume is.
//!
//! A node of given pressure (a tank, the ambient, an ideal pressure source) has no state: its
//! pressure is an expression and flows into it vanish. Every flow of the model, in whichever
//! instance it is declared, is summed into the nodes at its two ends; ports of components are
//! `node` parameters, which name a node of the instantiating scope.

use crate::ast;
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::Lowerer;
use crate::lower::expr::Target;
use crate::lower::ir;
use crate::lower::scope::{DeclId, ScopeId};
use crate::lower::value::Typed;
use crate::symbolic::diff::{DirectionalCache, directional};
use crate::symbolic::expr::{ExprId, Node, Var};
use crate::units::Dimension;

/// The properties of a compressible node, all required.
const COMPRESSIBLE: [&str; 3] = ["volume", "bulk_modulus", "init"];
/// Every property a node may have (`atol`: a compressible node's, for its pressure state).
const NODE_PROPERTIES: [&str; 5] = ["volume", "bulk_modulus", "init", "pressure", "atol"];

/// Which kind of node a declaration is, from the properties it gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NodeForm {
    /// An oil volume whose pressure is a state.
    Compressible,
    /// A node whose pressure is given by an expression.
    GivenPressure,
}

/// A node is of given pressure when it gives `pressure` and none of the compressible
/// properties; anything else is compressible (and checked as such), so that its numbering as
/// a state does not depend on whether its properties are complete.
pub(crate) fn node_form(node: &ast::Node) -> NodeForm {
    let gives = |name: &str| node.props.iter().any(|p| p.name.name == name);
    if gives("pressure") && !COMPRESSIBLE.iter().any(|name| gives(name)) {
        NodeForm::GivenPressure
    } else {
        NodeForm::Compressible
    }
}

/// One flow after checking: the nodes it leaves and enters and its rate (m³/s).
struct FlowTerm {
    from: DeclId,
    to: DeclId,
    rate: ExprId,
}

impl<'a> Lowerer<'a> {
    /// The value of a node's name: its pressure (a state for a compressible node).
    pub(super) fn node_value(&mut self, id: DeclId) -> Option<Typed> {
        let ast::Item::Node(node) = self.flat.decl(id).item else {
            return None;
        };
        if node_form(node) == NodeForm::Compressible {
            let k = self.states.state_index[&id];
            let v = self.arena.var(Var::State(k));
            return Some(Typed::scalar(v, Dimension::PRESSURE));
        }
        let pressure = node.props.iter().find(|p| p.name.name == "pressure")?;
        let what = format!("the pressure of node `{}`", self.qualified_name(id));
        self.named_scalar(id, &pressure.value, Dimension::PRESSURE, &what)
    }

    /// The value of a flow's name: its volume flow rate, positive from its first node to its
    /// second.
    pub(super) fn flow_value(&mut self, id: DeclId) -> Option<Typed> {
        let ast::Item::Flow(flow) = self.flat.decl(id).item else {
            return None;
        };
        let what = format!("flow `{}`", self.qualified_name(id));
        self.named_scalar(id, &flow.value, Dimension::FLOW, &what)
    }

    /// A named scalar of a fixed dimension, lowered once; a definition that refers back to
    /// itself is a cycle, as for `let`s.
    fn named_scalar(
        &mut self,
        id: DeclId,
        expr: &ast::Expr,
        dim: Dimension,
        what: &str,
    ) -> Option<Typed> {
        self.memoized(
            |l| &mut l.values.let_slots,
            id,
            |l| {
                Diagnostic::new(Code::CyclicDefinition, format!("{what} depends on itself"))
                    .primary(l.decl_span(id), "its value refers back to it")
            },
            |l| {
                let scope = l.flat.decl(id).scope;
                l.scalar_of(scope, expr, dim, what)
                    .map(|e| Typed::scalar(e, dim))
            },
        )
    }

    /// The node a flow endpoint names: a node of this scope, an instance's node, or a `node`
    /// parameter.
    fn flow_endpoint(&mut self, scope: ScopeId, path: &ast::Path) -> Option<DeclId> {
        match self.resolve_path(scope, path)? {
            Target::Decl(id) if matches!(self.flat.decl(id).item, ast::Item::Node(_)) => Some(id),
            target => {
                let what = match target {
                    Target::Decl(id) => crate::lower::expr::item_kind_name(self.flat.decl(id).item),
                    Target::Point(_) => "a point",
                    Target::World => "the world frame",
                    Target::Value(_) => "a value",
                };
                self.error(
                    Diagnostic::new(
                        Code::TypeMismatch,
                        format!("`{}` is not a node", path.dotted()),
                    )
                    .primary(path.span, format!("this is {what}; a flow runs between two nodes"))
                    .help("name a `node` of this model or component, an instance's node (`lift.cap`) or a `node` parameter"),
                );
                None
            }
        }
    }

    /// Every flow with its checked endpoints and rate; `None` if any is wrong.
    fn flow_terms(&mut self, decls: &[DeclId]) -> Option<Vec<FlowTerm>> {
        let mut terms = Vec::new();
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Flow(flow) = decl.item else {
                continue;
            };
            let from = self.flow_endpoint(decl.scope, &flow.from);
            let to = self.flow_endpoint(decl.scope, &flow.to);
            let rate = self.flow_value(id).and_then(|t| t.as_scalar());
            let (Some(from), Some(to), Some(rate)) = (from, to, rate) else {
                ok = false;
                continue;
            };
            if from == to {
                let node = self.qualified_name(from);
                self.error(
                    Diagnostic::new(
                        Code::InvalidNode,
                        format!(
                            "flow `{}` leaves and enters the same node `{node}`",
                            self.qualified_name(id)
                        ),
                    )
                    .primary(flow.to.span, "the same node as the start")
                    .secondary(flow.from.span, "the flow starts here")
                    .note("a flow runs from one node into another"),
                );
                ok = false;
                continue;
            }
            terms.push(FlowTerm { from, to, rate });
        }
        ok.then_some(terms)
    }

    /// The pressure states of the compressible nodes, written into their slots of `states`
    /// (which already hold the declared states, whose equations `dV/dt` may need). Nodes of
    /// given pressure are checked too. Returns whether everything was right.
    pub(super) fn node_states(
        &mut self,
        decls: &[DeclId],
        states: &mut [Option<ir::StateVar>],
    ) -> bool {
        let flows = self.flow_terms(decls);
        let mut ok = flows.is_some();
        let flows = flows.unwrap_or_default();
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Node(node) = decl.item else {
                continue;
            };
            if !self.node_properties(id, node) {
                ok = false;
                continue;
            }
            if node_form(node) == NodeForm::GivenPressure {
                ok &= self.node_value(id).is_some();
                continue;
            }
            match self.node_state(id, decl.scope, node, &flows, states) {
                Some(state) => states[self.states.state_index[&id] as usize] = Some(state),
                None => ok = false,
            }
        }
        ok
    }

    /// Unknown, repeated, conflicting and missing properties of a node.
    fn node_properties(&mut self, id: DeclId, node: &ast::Node) -> bool {
        let errors_before = self.diags.error_count();
        self.check_props(&node.props, &NODE_PROPERTIES, "a node");
        let name = self.qualified_name(id);
        let pressure = Self::prop(&node.props, "pressure");
        let compressible = node
            .props
            .iter()
            .find(|p| COMPRESSIBLE.contains(&p.name.name.as_str()));
        match (pressure, compressible) {
            (Some(pressure), Some(other)) => self.error(
                Diagnostic::new(
                    Code::ConflictingProperties,
                    format!(
                        "node `{name}` has either a given `pressure` or `volume`, `bulk_modulus` and `init`"
                    ),
                )
                .primary(pressure.name.span, "a node of given pressure")
                .secondary(other.name.span, "a property of a compressible node")
                .help("keep `pressure` for a tank or a pressure source, or the other three for an oil volume"),
            ),
            (Some(pressure), None) => {
                if let Some(atol) = Self::prop(&node.props, "atol") {
                    self.error(
                        Diagnostic::new(
                            Code::ConflictingProperties,
                            format!("node `{name}` has a given `pressure`, which has no tolerance"),
                        )
                        .primary(atol.name.span, "an absolute tolerance")
                        .secondary(pressure.name.span, "the pressure is given, not integrated")
                        .help("`atol` belongs to a compressible node, whose pressure is a state"),
                    );
                }
            }
            (None, _) => {
                let missing: Vec<&str> = COMPRESSIBLE
                    .into_iter()
                    .filter(|p| Self::prop(&node.props, p).is_none())
                    .collect();
                if !missing.is_empty() {
                    let list: Vec<String> = missing.iter().map(|p| format!("`{p}`")).collect();
                    self.error(
                        Diagnostic::new(
                            Code::MissingProperty,
                            format!("node `{name}` is missing {}", join_and(&list)),
                        )
                        .primary(
                            node.name.span,
                            if missing.len() == 1 {
                                "declared without it"
                            } else {
                                "declared without them"
                            },
                        )
                        .help("a compressible node needs `volume`, `bulk_modulus` and `init`; a node of given pressure needs only `pressure`"),
                    );
                }
            }
        }
        self.diags.error_count() == errors_before
    }

    /// A compressible node's pressure state and its generated equation.
    fn node_state(
        &mut self,
        id: DeclId,
        scope: ScopeId,
        node: &ast::Node,
        flows: &[FlowTerm],
        states: &[Option<ir::StateVar>],
    ) -> Option<ir::StateVar> {
        let name = self.qualified_name(id);
        let required = |property: &str| Self::prop(&node.props, property).map(|p| &p.value);
        let (volume_expr, modulus_expr, init_expr) = (
            required("volume")?,
            required("bulk_modulus")?,
            required("init")?,
        );
        let volume = self.scalar_of(
            scope,
            volume_expr,
            Dimension::VOLUME,
            &format!("the volume of node `{name}`"),
        );
        let modulus = self.scalar_of(
            scope,
            modulus_expr,
            Dimension::PRESSURE,
            &format!("the bulk modulus of node `{name}`"),
        );
        let initial = self
            .scalar_of(
                scope,
                init_expr,
                Dimension::PRESSURE,
                &format!("the initial pressure of node `{name}`"),
            )
            .and_then(|e| {
                self.initial_scalar(Typed::scalar(e, Dimension::PRESSURE), init_expr, &name)
            });
        let (volume, modulus, initial) = (volume?, modulus?, initial?);
        self.positive_if_constant(
            volume,
            volume_expr.span,
            &format!("the volume of node `{name}`"),
        )?;
        self.positive_if_constant(
            modulus,
            modulus_expr.span,
            &format!("the bulk modulus of node `{name}`"),
        )?;
        let volume_rate = self.volume_rate(volume, volume_expr.span, &name, states)?;
        let inflow = self
            .arena
            .sum(flows.iter().filter(|f| f.to == id).map(|f| f.rate));
        let outflow = self
            .arena
            .sum(flows.iter().filter(|f| f.from == id).map(|f| f.rate));
        let through = self.arena.sub(inflow, outflow);
        let net = self.arena.sub(through, volume_rate);
        let stiffness = self.arena.div(modulus, volume);
        let rate = self.arena.mul(stiffness, net);
        let atol = self.absolute_tolerance(
            scope,
            &node.props,
            "atol",
            Dimension::PRESSURE,
            &format!("node `{name}`"),
            ir::FoldSlot::StateAtol(self.states.state_index[&id]),
        );
        Some(ir::StateVar {
            name,
            dim: Dimension::PRESSURE,
            initial,
            rate,
            atol,
            span: node.name.span,
        })
    }

    /// `dV/dt` along the motion: `Σ ∂V/∂q_k q̇_k + Σ ∂V/∂x_j ẋ_j + ∂V/∂t`, with `ẋ_j` the
    /// declared states' equations. A volume that depends on a joint rate would need the
    /// accelerations, and one that depends on a node's pressure (directly or through a flow)
    /// would make that pressure's rate depend on itself: both are refused.
    fn volume_rate(
        &mut self,
        volume: ExprId,
        span: Span,
        name: &str,
        states: &[Option<ir::StateVar>],
    ) -> Option<ExprId> {
        let mut refused = None;
        for leaf in self.arena.reachable(&[volume]) {
            match self.arena.node(leaf) {
                Node::Var(Var::Rate(k)) => {
                    refused = Some(format!("the rate of coordinate `{}`", self.coord_name(k)));
                }
                Node::Var(Var::State(k)) if self.is_node_state(k) => {
                    refused = Some(format!("the pressure of node `{}`", self.state_name(k)));
                }
                _ => {}
            }
            if refused.is_some() {
                break;
            }
        }
        if let Some(dependency) = refused {
            self.error(
                Diagnostic::new(
                    Code::InvalidNode,
                    format!("the volume of node `{name}` depends on {dependency}"),
                )
                .primary(span, "its rate of change could not be computed")
                .note("a node's volume may use parameters, joint coordinates, declared states and `time`: its rate of change enters the node's pressure equation"),
            );
            return None;
        }
        let rates: Vec<Option<ExprId>> =
            states.iter().map(|s| s.as_ref().map(|s| s.rate)).collect();
        let seed = |arena: &mut crate::symbolic::expr::Arena, var: Var| match var {
            Var::Coord(k) => Some(arena.var(Var::Rate(k))),
            Var::State(k) => rates.get(k as usize).copied().flatten(),
            Var::Time => Some(arena.one()),
            // Parameters and discrete values are constant between events.
            Var::Param(_) | Var::Rate(_) => None,
        };
        Some(directional(
            &mut self.arena,
            volume,
            &seed,
            &mut DirectionalCache::default(),
        ))
    }

    /// Whether state `k` is a compressible node's pressure.
    fn is_node_state(&self, k: u32) -> bool {
        self.states.state_index.iter().any(|(decl, &index)| {
            index == k && matches!(self.flat.decl(*decl).item, ast::Item::Node(_))
        })
    }

    /// A volume or a bulk modulus known before the run must be positive.
    /// One that depends on parameters is checked again when other values are bound to them.
    fn positive_if_constant(&mut self, e: ExprId, span: Span, what: &str) -> Option<()> {
        let slot = ir::FoldSlot::NodePositive(what.to_string());
        match self.folded_value(e, span, slot) {
            Some(v) => match node_value_problem(what, v, span) {
                Some(problem) => {
                    self.error(problem);
                    None
                }
                None => Some(()),
            },
            None => Some(()),
        }
    }
}

/// The diagnostic for a node's volume or bulk modulus (`what`) of `value` at `span`, if it is
/// not positive.
pub(crate) fn node_value_problem(what: &str, value: f64, span: Span) -> Option<Diagnostic> {
    (value.is_nan() || value <= 0.0).then(|| {
        Diagnostic::new(Code::InvalidNode, format!("{what} must be positive"))
            .primary(span, format!("this is {value} in SI units"))
    })
}

/// `a`, `a and b`, `a, b and c`.
fn join_and(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [only] => only.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}
