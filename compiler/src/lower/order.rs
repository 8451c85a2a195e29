//! The order in which definitions are lowered when they form long chains.
//!
//! Parameters, lets and outputs are lowered on demand: lowering `let a = b + 1` lowers `b`
//! first, from inside `a`. That recursion is as deep as the longest chain of definitions, so
//! `let l0 = l1 + x; let l1 = l2 + x; …` thousands long would exhaust the stack, and so would
//! a cycle thousands long before it is noticed. This pass reads the names each definition's
//! expression uses (without lowering anything), and
//!
//! - reports each cycle longer than [`MAX_ON_DEMAND_DEPTH`] itself, marking its members as
//!   failed, so that lowering never enters it;
//! - when some chain is longer than [`MAX_ON_DEMAND_DEPTH`], gives the order (dependencies
//!   first) in which the driver lowers definitions, so that every on-demand lowering finds what
//!   it needs already done.
//!
//! Models whose chains are all short are lowered exactly as before: in declaration order.

use crate::ast::{self, ExprKind};
use crate::diag::{Code, Diagnostic};
use crate::lower::Lowerer;
use crate::lower::scope::{DeclId, ScopeId};

/// The longest chain of definitions lowered by plain recursion.
const MAX_ON_DEMAND_DEPTH: usize = 64;

/// What [`Lowerer::plan_definitions`] found: when some chain is long, every parameter, let
/// and output, dependencies first, in two parts: the parameters with what they depend on
/// (lowered first, since masses and inertias are checked with their values), and the rest.
#[derive(Default)]
pub(super) struct DefinitionPlan {
    pub for_params: Vec<DeclId>,
    pub rest: Vec<DeclId>,
}

/// The definitions one definition's expressions name, in the order they are written.
struct Graph {
    /// Definitions (params, lets, outputs), by position.
    nodes: Vec<DeclId>,
    edges: Vec<Vec<u32>>,
}

impl<'a> Lowerer<'a> {
    /// Find long chains and long cycles of definitions; report and close the long cycles.
    pub(super) fn plan_definitions(&mut self) -> DefinitionPlan {
        let graph = self.definition_graph();
        let components = strongly_connected(&graph.edges);
        // Height of each definition: the longest chain of definitions below it, itself
        // included. Components come dependencies first, so every successor outside the
        // component already has its height.
        let mut height = vec![0usize; graph.nodes.len()];
        let mut longest = 0;
        for component in &components {
            let below = component
                .iter()
                .flat_map(|&node| graph.edges[node as usize].iter())
                .filter(|&&next| height[next as usize] > 0)
                .map(|&next| height[next as usize])
                .max()
                .unwrap_or(0);
            let own = below + component.len();
            for &node in component {
                height[node as usize] = own;
            }
            longest = longest.max(own);
            let is_cycle = component.len() > 1 || {
                let node = component[0];
                graph.edges[node as usize].contains(&node)
            };
            if is_cycle && component.len() > MAX_ON_DEMAND_DEPTH {
                self.close_long_cycle(&graph, component);
            }
        }
        if longest <= MAX_ON_DEMAND_DEPTH {
            return DefinitionPlan::default();
        }
        // What the parameters need: everything reachable from one.
        let mut needed = vec![false; graph.nodes.len()];
        let mut stack: Vec<u32> = (0..graph.nodes.len() as u32)
            .filter(|&node| {
                matches!(
                    self.flat.decl(graph.nodes[node as usize]).item,
                    ast::Item::Param(_)
                )
            })
            .collect();
        while let Some(node) = stack.pop() {
            if !std::mem::replace(&mut needed[node as usize], true) {
                stack.extend(&graph.edges[node as usize]);
            }
        }
        let mut order: Vec<u32> = (0..graph.nodes.len() as u32).collect();
        order.sort_by_key(|&node| height[node as usize]);
        let (for_params, rest): (Vec<u32>, Vec<u32>) =
            order.into_iter().partition(|&node| needed[node as usize]);
        let decls = |nodes: Vec<u32>| nodes.into_iter().map(|n| graph.nodes[n as usize]).collect();
        DefinitionPlan {
            for_params: decls(for_params),
            rest: decls(rest),
        }
    }

    /// Lower one definition on demand (the driver calls this in the planned order).
    pub(super) fn lower_definition(&mut self, id: DeclId) {
        match self.flat.decl(id).item {
            ast::Item::Param(_) => {
                self.param(id);
            }
            ast::Item::Let(_) | ast::Item::Output(_) => {
                self.let_value(id);
            }
            _ => {}
        }
    }

    /// A cycle of many definitions, reported at its first declaration; every member fails
    /// quietly, as the members of a short cycle do after its report.
    fn close_long_cycle(&mut self, graph: &Graph, component: &[u32]) {
        let mut members: Vec<DeclId> = component
            .iter()
            .map(|&node| graph.nodes[node as usize])
            .collect();
        members.sort_by_key(|id| id.0);
        let first = members[0];
        let name = self.qualified_name(first);
        let span = self.decl_span(first);
        let message = match self.flat.decl(first).item {
            ast::Item::Param(_) => format!("parameter `{name}` depends on itself"),
            _ => format!("`{name}` depends on itself"),
        };
        self.cycle_error(
            Diagnostic::new(Code::CyclicDefinition, message)
                .primary(span, "its value refers back to it")
                .note(format!(
                    "through a cycle of {} definitions, among them `{}`",
                    members.len(),
                    self.qualified_name(members[1])
                )),
        );
        for id in members {
            match self.flat.decl(id).item {
                ast::Item::Param(_) => {
                    self.values.param_slots.finish(id, None);
                }
                _ => {
                    self.values.let_slots.finish(id, None);
                }
            }
        }
    }

    /// Which definitions each definition names, resolved as lowering resolves names (instances
    /// entered with a dot), without lowering anything.
    fn definition_graph(&self) -> Graph {
        let mut nodes = Vec::new();
        let mut position = vec![u32::MAX; self.flat.decls.len()];
        for (index, decl) in self.flat.decls.iter().enumerate() {
            if matches!(
                decl.item,
                ast::Item::Param(_) | ast::Item::Let(_) | ast::Item::Output(_)
            ) {
                position[index] = nodes.len() as u32;
                nodes.push(DeclId(index as u32));
            }
        }
        let edges = nodes
            .iter()
            .map(|&id| {
                let decl = self.flat.decl(id);
                let mut roots: Vec<&ast::Expr> = Vec::new();
                match decl.item {
                    ast::Item::Param(p) => {
                        roots.extend(p.value.as_ref());
                        roots.extend(p.random.as_ref().map(|r| &r.distribution));
                    }
                    ast::Item::Let(l) => roots.push(&l.value),
                    ast::Item::Output(o) => roots.push(&o.value),
                    _ => {}
                }
                let mut next = Vec::new();
                for_each_path(&roots, |path| {
                    if let Some(target) = self.named_definition(decl.scope, path) {
                        let at = position[target.0 as usize];
                        if at != u32::MAX {
                            next.push(at);
                        }
                    }
                });
                next
            })
            .collect();
        Graph { nodes, edges }
    }

    /// The declaration a dotted name written in `scope` starts with, entering instances, as
    /// the check bound it.
    fn named_definition(&self, scope: ScopeId, path: &ast::Path) -> Option<DeclId> {
        self.bound_prefix(scope, &path.segments).map(|(id, _)| id)
    }
}

/// Calls `visit` for every name in the expressions, walking them with an explicit stack.
fn for_each_path<'e>(roots: &[&'e ast::Expr], mut visit: impl FnMut(&'e ast::Path)) {
    // Reversed, so that names are visited in the order they are written.
    let mut stack: Vec<&'e ast::Expr> = roots.iter().rev().copied().collect();
    while let Some(expr) = stack.pop() {
        let mut children: Vec<&'e ast::Expr> = Vec::new();
        match &expr.kind {
            ExprKind::Number { .. } | ExprKind::Time | ExprKind::Bool(_) => {}
            ExprKind::Path(path) => visit(path),
            ExprKind::Vector { elements, .. } => children.extend(elements),
            ExprKind::Unary { operand, .. } => children.push(operand),
            ExprKind::Binary { lhs, rhs, .. } => children.extend([&**lhs, &**rhs]),
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => children.extend([&**cond, &**then, &**otherwise]),
            ExprKind::Call { args, .. } => children.extend(args),
            ExprKind::Field { base, .. } => children.push(base),
            ExprKind::Match { scrutinee, arms } => {
                children.push(scrutinee);
                children.extend(arms.iter().map(|arm| &arm.value));
            }
        }
        stack.extend(children.into_iter().rev());
    }
}

/// Tarjan's strongly connected components without recursion. Components come out in reverse
/// topological order: every component after all those it has edges into.
fn strongly_connected(edges: &[Vec<u32>]) -> Vec<Vec<u32>> {
    const UNSEEN: u32 = u32::MAX;
    let n = edges.len();
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut components = Vec::new();
    let mut next_index = 0u32;
    // The depth-first path: (node, how many of its edges are done).
    let mut path: Vec<(u32, usize)> = Vec::new();
    for start in 0..n as u32 {
        if index[start as usize] != UNSEEN {
            continue;
        }
        path.push((start, 0));
        index[start as usize] = next_index;
        low[start as usize] = next_index;
        next_index += 1;
        stack.push(start);
        on_stack[start as usize] = true;
        while let Some(&mut (node, ref mut done)) = path.last_mut() {
            let v = node as usize;
            if let Some(&w) = edges[v].get(*done) {
                *done += 1;
                let w_index = index[w as usize];
                if w_index == UNSEEN {
                    index[w as usize] = next_index;
                    low[w as usize] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack[w as usize] = true;
                    path.push((w, 0));
                } else if on_stack[w as usize] {
                    low[v] = low[v].min(w_index);
                }
                continue;
            }
            path.pop();
            if let Some(&(parent, _)) = path.last() {
                low[parent as usize] = low[parent as usize].min(low[v]);
            }
            if low[v] == index[v] {
                let mut component = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w as usize] = false;
                    component.push(w);
                    if w == node {
                        break;
                    }
                }
                components.push(component);
            }
        }
    }
    components
}

#[cfg(test)]
mod tests {
    use super::strongly_connected;

    #[test]
    fn components_come_dependencies_first() {
        // 0 -> 1 -> 2 -> 1, 3 -> 0
        let edges = vec![vec![1], vec![2], vec![1], vec![0]];
        let components = strongly_connected(&edges);
        let mut sorted: Vec<Vec<u32>> = components
            .iter()
            .map(|c| {
                let mut c = c.clone();
                c.sort_unstable();
                c
            })
            .collect();
        assert_eq!(sorted.remove(0), vec![1, 2]);
        assert_eq!(sorted, vec![vec![0], vec![3]]);
    }

    #[test]
    fn a_long_chain_needs_no_recursion() {
        let n = 200_000u32;
        let edges: Vec<Vec<u32>> = (0..n)
            .map(|i| if i + 1 < n { vec![i + 1] } else { vec![0] })
            .collect();
        let components = strongly_connected(&edges);
        assert_eq!(components.len(), 1);
        assert_eq!(components[0].len(), n as usize);
    }
}
