//! Hoisting parameter-only subexpressions out of the per-evaluation code.
//!
//! Parameters are runtime inputs, so `m_boom * l^2` or `sqrt(a·a)` of a parameter-dependent
//! axis would otherwise be recomputed at every right-hand-side evaluation. The largest
//! subexpressions that depend on parameters alone become extra parameter slots: a prelude
//! computes them once per parameter set (`Model::prepare_into`), and the evaluation code
//! reads them like parameters.

use crate::symbolic::expr::{Arena, ExprId, Node, Var};

/// The rewritten roots and, for each new slot `n_params + k`, the expression it holds.
pub struct Hoisted {
    pub roots: Vec<ExprId>,
    /// `prelude[k]` is a parameter-only expression (in the same arena) for slot `n_params + k`.
    pub prelude: Vec<ExprId>,
}

/// Replace the maximal parameter-only subexpressions (other than constants and parameters
/// themselves) under `roots` by parameter slots numbered from `n_params`.
pub fn hoist_parameters(arena: &mut Arena, roots: &[ExprId], n_params: u32) -> Hoisted {
    let order = arena.reachable(roots);
    let size = arena.len();
    let mut param_only = vec![false; size];
    for &id in &order {
        param_only[id.index()] = match arena.node(id) {
            Node::Const(_) | Node::Var(Var::Param(_)) => true,
            Node::Var(_) => false,
            _ => arena.children(id).iter().all(|c| param_only[c.index()]),
        };
    }
    // A parameter-only node is hoisted when something that is not parameter-only uses it, or
    // when it is itself a root.
    let mut hoist = vec![false; size];
    for &id in &order {
        if param_only[id.index()] {
            continue;
        }
        for c in arena.children(id).iter() {
            hoist[c.index()] = param_only[c.index()] && is_computed(arena, c);
        }
    }
    for &r in roots {
        if param_only[r.index()] && is_computed(arena, r) {
            hoist[r.index()] = true;
        }
    }
    let mut prelude = Vec::new();
    let mut mapped: Vec<Option<ExprId>> = vec![None; size];
    for &id in &order {
        let new_id = if hoist[id.index()] {
            let slot = n_params + prelude.len() as u32;
            prelude.push(id);
            arena.var(Var::Param(slot))
        } else if param_only[id.index()] && !is_computed(arena, id) {
            id
        } else if param_only[id.index()] {
            // Only reachable through a hoisted node: never read by the rewritten roots.
            continue;
        } else {
            rebuild(arena, id, &mapped)
        };
        mapped[id.index()] = Some(new_id);
    }
    let roots = roots
        .iter()
        .map(|r| mapped[r.index()].expect("invariant: every root is mapped"))
        .collect();
    Hoisted { roots, prelude }
}

/// A node that costs work to evaluate (not a leaf).
fn is_computed(arena: &Arena, id: ExprId) -> bool {
    !matches!(arena.node(id), Node::Const(_) | Node::Var(_))
}

/// The node `id` with its children replaced by their images, through the folding
/// constructors.
fn rebuild(arena: &mut Arena, id: ExprId, mapped: &[Option<ExprId>]) -> ExprId {
    let m = |c: ExprId| mapped[c.index()].expect("invariant: children are mapped before parents");
    match arena.node(id) {
        Node::Const(_) | Node::Var(_) => id,
        Node::Add(a, b) => arena.add(m(a), m(b)),
        Node::Mul(a, b) => arena.mul(m(a), m(b)),
        Node::Neg(a) => arena.neg(m(a)),
        Node::Div(a, b) => arena.div(m(a), m(b)),
        Node::Powi(a, n) => arena.powi(m(a), n),
        Node::Func1(f, a) => arena.func1(f, m(a)),
        Node::Func2(f, a, b) => arena.func2(f, m(a), m(b)),
        Node::Cmp(op, a, b) => arena.cmp(op, m(a), m(b)),
        Node::Select(c, a, b) => arena.select(m(c), m(a), m(b)),
        Node::Table(t, a) => arena.table(t, m(a)),
        Node::TableSlope(t, a) => arena.table_slope(t, m(a)),
    }
}
