//! Algebraic simplification beyond the constructors.
//!
//! The equations the Lagrange derivation produces are long sums of products of sines, cosines,
//! rates and parameters, full of like terms and `sin² + cos²` pairs that the folding
//! constructors cannot see because they only look one node deep. [`simplify`] rewrites whole
//! sums and products at once:
//!
//! 1. Sums, differences, negations, products, quotients and integer powers are flattened into a
//!    polynomial-like `Poly`: a constant plus terms `coeff · Π baseᵉ`, where the bases are
//!    already simplified non-arithmetic nodes (variables, function calls, selects, ...) or sums
//!    that cannot be distributed (a sum times a non-constant stays a product of two factors).
//! 2. Like factors merge (`x^a x^b = x^(a+b)`, so `x · x⁻¹ = 1`), like terms merge
//!    (`c₁ m + c₂ m = (c₁+c₂) m`), and `k sin²u · m + k cos²u · m` becomes `k m`.
//! 3. The sum is rebuilt with the constructors in a canonical order, pulling a factor shared by
//!    several terms out in front (`a x + a y = a (x + y)`) and a common numeric factor out of
//!    the whole sum when that saves multiplications.
//!
//! Real-arithmetic identities are applied as such: `x / x` becomes 1 even though it is NaN at
//! `x = 0`, and `x - x` becomes 0 even when `x` is infinite. Rounding differs from the
//! unsimplified expression by a few ulps of the terms involved.
//!
//! Termination and cost: one pass visits each reachable node once in id (topological) order and
//! memoizes by id; a sum is flattened into its parent only when the parent is its single user,
//! so long chains cost linear time and shared sums are never copied into every user. Factoring
//! removes at least one term per round and runs a bounded number of rounds. Passes repeat until
//! the roots stop changing (at most `MAX_PASSES`), which is what makes `simplify` idempotent,
//! and the result is only accepted when it has no more reachable nodes than the input.
//!
//! Measured (release build, 2 shared cores): the loader-crane example, 972 → 355 nodes in about
//! 0.7 ms; a random 4155-node DAG, 4155 → 3222 nodes in about 3.5 ms (three passes of 1.8, 0.9
//! and 0.85 ms).

use rustc_hash::{FxHashMap, FxHashSet};

use super::expr::{Arena, ExprId, Func1, Func2, Node, eval_powi};

/// Passes after which simplification gives up if the roots still change. Typically the second
/// pass still finds something (sums that were shared before the first pass no longer are) and
/// the third confirms the fixed point.
const MAX_PASSES: usize = 4;

/// Rounds of common-factor extraction per sum: bounds the cost on huge flat sums.
const MAX_FACTOR_ROUNDS: usize = 32;

/// Rewrite roots into simpler equivalent expressions (real-arithmetic identities), returning new
/// roots in the same arena.
pub fn simplify(arena: &mut Arena, roots: &[ExprId]) -> Vec<ExprId> {
    let original_count = arena.count(roots);
    let mut current = roots.to_vec();
    let mut converged = false;
    for _ in 0..MAX_PASSES {
        let Some(next) = Pass::run(arena, &current) else {
            // Abandoned: `current` is the last complete pass, and a pass over it gives up again.
            converged = true;
            break;
        };
        if next == current {
            converged = true;
            break;
        }
        current = next;
    }
    // Only a fixed point may be returned: anything else would change again when simplified
    // again. The input itself is one, because simplifying it repeats this same computation.
    if !converged || arena.count(&current) > original_count {
        return roots.to_vec();
    }
    current
}

/// Like [`simplify`], but returns the smallest result of any complete pass even when the passes
/// have not reached a fixed point (and the input when no pass made it smaller). Not idempotent,
/// which code generation does not need; what it needs is the smallest code.
pub fn simplify_smallest(arena: &mut Arena, roots: &[ExprId]) -> Vec<ExprId> {
    let mut best_count = arena.count(roots);
    let mut best = roots.to_vec();
    let mut current = roots.to_vec();
    for _ in 0..MAX_PASSES {
        let Some(next) = Pass::run(arena, &current) else {
            break;
        };
        if next == current {
            break;
        }
        let count = arena.count(&next);
        if count < best_count {
            best_count = count;
            best = next.clone();
        }
        current = next;
    }
    best
}

/// `(base, exponent)` pairs of a product.
type Factors = Vec<(ExprId, i32)>;

/// `coeff · Π baseᵉ` with factors sorted by base, distinct bases and nonzero exponents (once
/// normalized).
#[derive(Clone, Debug, PartialEq)]
struct Term {
    coeff: f64,
    factors: Factors,
}

/// `constant + Σ terms`.
#[derive(Clone, Debug, Default, PartialEq)]
struct Poly {
    constant: f64,
    terms: Vec<Term>,
}

impl Poly {
    fn constant(value: f64) -> Poly {
        Poly {
            constant: value,
            terms: Vec::new(),
        }
    }

    fn from_term(term: Term) -> Poly {
        Poly {
            constant: 0.0,
            terms: vec![term],
        }
    }

    fn is_constant(&self) -> bool {
        self.terms.is_empty()
    }

    /// Whether this is a single term without a constant, i.e. a product.
    fn is_monomial(&self) -> bool {
        self.constant == 0.0 && self.terms.len() == 1
    }

    /// Number of summands, counting the constant when it is nonzero.
    fn n_parts(&self) -> usize {
        self.terms.len() + usize::from(self.constant != 0.0)
    }
}

/// What one pass knows about an original node.
#[derive(Clone, Debug, Default)]
enum Value {
    /// Not reached yet, or a single-use polynomial already handed to its user.
    #[default]
    Pending,
    /// A non-arithmetic node: its simplified id.
    Atom(ExprId),
    /// An arithmetic node, flattened.
    Poly(Poly),
    /// A shared arithmetic node with several summands: users see it as one factor, so that its
    /// terms are not copied into each of them.
    Shared(Term),
}

struct Pass<'a> {
    arena: &'a mut Arena,
    /// Original node id → position in the per-node vectors below.
    dense_index: Vec<u32>,
    values: Vec<Value>,
    /// Simplified id of an arithmetic node once it has been built.
    built: Vec<Option<ExprId>>,
    /// Remaining users of each node (the last user may take its polynomial instead of copying).
    uses_left: Vec<u32>,
    shared: Vec<bool>,
    /// The primitive polynomial of every sum [`Pass::atomize`] built, by its id.
    atomized: FxHashMap<ExprId, Poly>,
    /// A coefficient overflowed or an exponent left `i32`: the pass is abandoned, because such
    /// folding would hide the place that produced the non-finite value.
    poisoned: bool,
}

impl<'a> Pass<'a> {
    /// One rewrite of everything reachable from `roots`; `None` when the pass was abandoned.
    fn run(arena: &'a mut Arena, roots: &[ExprId]) -> Option<Vec<ExprId>> {
        let order = arena.reachable(roots);
        // Per-node state is indexed densely by position in `order`: the arena is usually several
        // times larger than what the roots reach.
        let mut dense_index = vec![u32::MAX; arena.len()];
        for (position, &id) in order.iter().enumerate() {
            dense_index[id.index()] = position as u32;
        }
        let mut uses = vec![0u32; order.len()];
        for &id in &order {
            for child in arena.children(id).iter() {
                uses[dense_index[child.index()] as usize] += 1;
            }
        }
        for root in roots {
            uses[dense_index[root.index()] as usize] += 1;
        }
        let mut pass = Pass {
            arena,
            dense_index,
            values: vec![Value::Pending; order.len()],
            built: vec![None; order.len()],
            shared: uses.iter().map(|&n| n > 1).collect(),
            uses_left: uses,
            atomized: FxHashMap::default(),
            poisoned: false,
        };
        for &id in &order {
            pass.visit(id);
        }
        let new_roots: Vec<ExprId> = roots.iter().map(|&root| pass.child_atom(root)).collect();
        (!pass.poisoned).then_some(new_roots)
    }

    /// Position of a reachable original node in the per-node state.
    fn slot(&self, id: ExprId) -> usize {
        self.dense_index[id.index()] as usize
    }

    fn visit(&mut self, id: ExprId) {
        let node = self.arena.node(id);
        let value = match node {
            Node::Const(bits) => Value::Poly(Poly::constant(f64::from_bits(bits))),
            Node::Var(_) => Value::Atom(id),
            Node::Add(a, b) => {
                let (pa, pb) = (self.child_poly(a), self.child_poly(b));
                Value::Poly(self.poly_add(pa, pb))
            }
            Node::Neg(a) => {
                let pa = self.child_poly(a);
                Value::Poly(self.poly_scale(pa, -1.0))
            }
            Node::Mul(a, b) => {
                let (pa, pb) = (self.child_poly(a), self.child_poly(b));
                Value::Poly(self.poly_mul(pa, pb))
            }
            Node::Div(a, b) => {
                let (pa, pb) = (self.child_poly(a), self.child_poly(b));
                let inverse = self.poly_powi(pb, -1);
                Value::Poly(self.poly_mul(pa, inverse))
            }
            Node::Powi(a, n) => {
                let pa = self.child_poly(a);
                Value::Poly(self.poly_powi(pa, n))
            }
            Node::Func1(f, a) => {
                let x = self.child_atom(a);
                Value::Atom(self.arena.func1(f, x))
            }
            Node::Func2(Func2::Pow, a, b) => {
                let y = self.child_atom(b);
                match self.arena.as_const(y) {
                    // An integer exponent is an integer power, which the constructor would make
                    // of it anyway; flattening it here lets its base join the product.
                    Some(e) if e.fract() == 0.0 && e.abs() <= 64.0 => {
                        let pa = self.child_poly(a);
                        Value::Poly(self.poly_powi(pa, e as i32))
                    }
                    _ => {
                        let x = self.child_atom(a);
                        Value::Atom(self.arena.pow(x, y))
                    }
                }
            }
            Node::Func2(f, a, b) => {
                let (x, y) = (self.child_atom(a), self.child_atom(b));
                Value::Atom(match f {
                    Func2::Pow => self.arena.pow(x, y),
                    Func2::Atan2 | Func2::Min | Func2::Max => self.arena.func2(f, x, y),
                })
            }
            Node::Cmp(op, a, b) => {
                let (x, y) = (self.child_atom(a), self.child_atom(b));
                Value::Atom(self.arena.cmp(op, x, y))
            }
            Node::Select(cond, then, otherwise) => {
                let c = self.child_atom(cond);
                let t = self.child_atom(then);
                let e = self.child_atom(otherwise);
                Value::Atom(self.arena.select(c, t, e))
            }
            Node::Table(table, x) => {
                let x = self.child_atom(x);
                Value::Atom(self.arena.table(table, x))
            }
            Node::TableSlope(table, x) => {
                let x = self.child_atom(x);
                Value::Atom(self.arena.table_slope(table, x))
            }
        };
        let idx = self.slot(id);
        self.values[idx] = match value {
            Value::Poly(mut poly) if self.shared[idx] => {
                // Shared polynomials are normalized once here rather than by every user.
                self.collect(&mut poly);
                if poly.n_parts() > 1 {
                    Value::Shared(self.atomize(poly))
                } else {
                    Value::Poly(poly)
                }
            }
            other => other,
        };
    }

    /// The flattened form of a child, for an arithmetic parent.
    fn child_poly(&mut self, child: ExprId) -> Poly {
        let idx = self.slot(child);
        self.uses_left[idx] = self.uses_left[idx].saturating_sub(1);
        match &self.values[idx] {
            Value::Atom(id) => {
                let id = *id;
                self.poly_of_built(id)
            }
            Value::Shared(term) => Poly::from_term(term.clone()),
            Value::Poly(poly) if self.uses_left[idx] > 0 => poly.clone(),
            Value::Poly(_) => match std::mem::take(&mut self.values[idx]) {
                Value::Poly(poly) => poly,
                _ => self.poly_of_built(child),
            },
            // Only reachable if a node were visited out of order; the original node is a
            // correct (if unsimplified) stand-in.
            Value::Pending => Poly::from_term(atom_term(child)),
        }
    }

    /// The simplified id of a child, for a non-arithmetic parent or a root.
    fn child_atom(&mut self, child: ExprId) -> ExprId {
        let idx = self.slot(child);
        self.uses_left[idx] = self.uses_left[idx].saturating_sub(1);
        if let Some(id) = self.built[idx] {
            return id;
        }
        let id = match &self.values[idx] {
            Value::Atom(id) => return *id,
            Value::Shared(term) => {
                let term = term.clone();
                self.build_term(&term)
            }
            Value::Poly(poly) => {
                let mut poly = if self.uses_left[idx] > 0 {
                    poly.clone()
                } else {
                    match std::mem::take(&mut self.values[idx]) {
                        Value::Poly(poly) => poly,
                        _ => Poly::from_term(atom_term(child)),
                    }
                };
                self.collect(&mut poly);
                self.build_sum(poly)
            }
            Value::Pending => child,
        };
        self.built[idx] = Some(id);
        id
    }

    /// Flattened form of a node that is already simplified: only the shallow negations and
    /// constant factors the constructors put on top of a rebuilt node are looked through.
    fn poly_of_built(&mut self, id: ExprId) -> Poly {
        match self.arena.node(id) {
            Node::Const(bits) => Poly::constant(f64::from_bits(bits)),
            Node::Neg(inner) => {
                let inner = self.poly_of_built(inner);
                self.poly_scale(inner, -1.0)
            }
            Node::Mul(c, inner) if self.arena.as_const(c).is_some() => {
                let value = self.arena.as_const(c).unwrap_or(1.0);
                let inner = self.poly_of_built(inner);
                self.poly_scale(inner, value)
            }
            _ => Poly::from_term(atom_term(id)),
        }
    }

    fn checked(&mut self, value: f64) -> f64 {
        if !value.is_finite() {
            self.poisoned = true;
        }
        value
    }

    fn poly_add(&mut self, a: Poly, b: Poly) -> Poly {
        // Extending the longer list keeps long chains of additions linear.
        let (mut long, short) = if a.terms.len() >= b.terms.len() {
            (a, b)
        } else {
            (b, a)
        };
        long.constant = self.checked(long.constant + short.constant);
        long.terms.extend(short.terms);
        long
    }

    fn poly_scale(&mut self, mut poly: Poly, factor: f64) -> Poly {
        if factor == 0.0 {
            return Poly::constant(0.0);
        }
        poly.constant = self.checked(poly.constant * factor);
        for term in &mut poly.terms {
            term.coeff = self.checked(term.coeff * factor);
        }
        poly
    }

    /// Division by a number that divides every coefficient exactly (see [`content`]).
    fn poly_divide(&mut self, mut poly: Poly, divisor: f64) -> Poly {
        poly.constant = self.checked(poly.constant / divisor);
        for term in &mut poly.terms {
            term.coeff = self.checked(term.coeff / divisor);
        }
        poly
    }

    fn poly_mul(&mut self, a: Poly, b: Poly) -> Poly {
        if a.is_constant() {
            return self.poly_scale(b, a.constant);
        }
        if b.is_constant() {
            return self.poly_scale(a, b.constant);
        }
        let ta = self.as_factor_term(a);
        let tb = self.as_factor_term(b);
        let mut factors = ta.factors;
        factors.extend(tb.factors);
        let coeff = self.checked(ta.coeff * tb.coeff);
        Poly::from_term(Term { coeff, factors })
    }

    fn poly_powi(&mut self, poly: Poly, n: i32) -> Poly {
        if n == 0 {
            return Poly::constant(1.0);
        }
        if poly.is_constant() {
            let value = poly.constant;
            let folded = eval_powi(value, n);
            if folded.is_finite() && (n > 0 || is_power_of_two(value)) {
                return Poly::constant(folded);
            }
            // 1/3 is not exact: keep the constant as a factor, as the constructors do.
            let base = self.arena.constant(value);
            return Poly::from_term(Term {
                coeff: 1.0,
                factors: vec![(base, n)],
            });
        }
        let term = self.as_factor_term(poly);
        let mut factors = Vec::with_capacity(term.factors.len() + 1);
        for (base, e) in term.factors {
            let Some(exponent) = e.checked_mul(n) else {
                self.poisoned = true;
                return Poly::from_term(Term {
                    coeff: 1.0,
                    factors,
                });
            };
            factors.push((base, exponent));
        }
        let folded = eval_powi(term.coeff, n);
        let coeff = if folded.is_finite() && (n > 0 || is_power_of_two(term.coeff)) {
            folded
        } else {
            let base = self.arena.constant(term.coeff);
            factors.push((base, n));
            1.0
        };
        Poly::from_term(Term { coeff, factors })
    }

    /// A polynomial as one product: itself if it is one, else a single factor holding the
    /// rebuilt sum.
    fn as_factor_term(&mut self, mut poly: Poly) -> Term {
        if poly.is_monomial()
            && let Some(term) = poly.terms.pop()
        {
            return term;
        }
        self.collect(&mut poly);
        if poly.is_monomial()
            && let Some(term) = poly.terms.pop()
        {
            return term;
        }
        if poly.is_constant() {
            return Term {
                coeff: poly.constant,
                factors: Vec::new(),
            };
        }
        self.atomize(poly)
    }

    /// A collected sum of several parts as `k · S`, where `S` is the rebuilt sum with its
    /// numeric content divided out, so that equal sums up to a factor become the same base.
    fn atomize(&mut self, poly: Poly) -> Term {
        let content = content(&poly);
        let mut primitive = if content == 1.0 {
            poly
        } else {
            self.poly_divide(poly, content)
        };
        self.factor_common(&mut primitive.terms);
        // A sum that factors into one product is that product, not a base holding it.
        if primitive.constant == 0.0
            && primitive.terms.len() == 1
            && let Some(mut term) = primitive.terms.pop()
        {
            term.coeff = self.checked(term.coeff * content);
            return term;
        }
        let id = self.build_factored_sum(primitive.clone());
        self.atomized.entry(id).or_insert(primitive);
        Term {
            coeff: content,
            factors: vec![(id, 1)],
        }
    }

    /// Normalize factors, merge like terms, fold constants and apply `sin² + cos² = 1`.
    fn collect(&mut self, poly: &mut Poly) {
        loop {
            let mut terms = std::mem::take(&mut poly.terms);
            let mut expansions: Vec<(f64, ExprId)> = Vec::new();
            for term in &mut terms {
                let n_factors = term.factors.len();
                self.normalize_term(term);
                // k S⁻¹ S² = k S: a sum that is left alone in a product after cancellation is
                // distributed, as it would be had it been written `k S` in the first place.
                if let [(base, 1)] = term.factors[..]
                    && n_factors > 1
                    && self.atomized.contains_key(&base)
                {
                    expansions.push((term.coeff, base));
                    term.coeff = 0.0;
                }
            }
            self.expand_cancelling_sums(&mut terms, &mut expansions);
            for (coeff, base) in expansions {
                if let Some(sum) = self.atomized.get(&base).cloned() {
                    let scaled = self.poly_scale(sum, coeff);
                    poly.constant += scaled.constant;
                    terms.extend(scaled.terms);
                }
            }
            terms.retain(|term| {
                if term.factors.is_empty() {
                    poly.constant += term.coeff;
                    false
                } else {
                    term.coeff != 0.0
                }
            });
            poly.constant = self.checked(poly.constant);
            terms.sort_by(|x, y| x.factors.cmp(&y.factors));
            let mut overflow = false;
            // `dedup_by` hands over (later, kept): like terms add into the one kept.
            terms.dedup_by(|later, kept| {
                if later.factors != kept.factors {
                    return false;
                }
                kept.coeff += later.coeff;
                overflow |= !kept.coeff.is_finite();
                true
            });
            self.poisoned |= overflow;
            terms.retain(|term| term.coeff != 0.0);
            poly.terms = terms;
            if !self.apply_pythagoras(poly) {
                return;
            }
        }
    }

    /// `k S` for a shared sum `S` stays one term unless one of the terms of `S` also occurs
    /// among `terms`: then it is distributed, so that `x - (x + y)` becomes `-y` even when
    /// `x + y` is used elsewhere.
    fn expand_cancelling_sums(&self, terms: &mut [Term], expansions: &mut Vec<(f64, ExprId)>) {
        let is_sum_term = |term: &Term| matches!(term.factors[..], [(base, 1)] if self.atomized.contains_key(&base));
        if !terms.iter().any(is_sum_term) {
            return;
        }
        let present: FxHashSet<&[(ExprId, i32)]> = terms
            .iter()
            .filter(|term| term.coeff != 0.0 && !is_sum_term(term))
            .map(|term| term.factors.as_slice())
            .collect();
        let mut chosen = Vec::new();
        for (term_idx, term) in terms.iter().enumerate() {
            if term.coeff == 0.0 || !is_sum_term(term) {
                continue;
            }
            let base = term.factors[0].0;
            let cancels = self.atomized.get(&base).is_some_and(|sum| {
                sum.terms
                    .iter()
                    .any(|inner| present.contains(inner.factors.as_slice()))
            });
            if cancels {
                chosen.push((term_idx, term.coeff, base));
            }
        }
        for (term_idx, coeff, base) in chosen {
            expansions.push((coeff, base));
            terms[term_idx].coeff = 0.0;
        }
    }

    /// Sort and merge the factors of a term and fold its constant factors, in place (this runs
    /// for every term of every sum, so it does not allocate).
    fn normalize_term(&mut self, term: &mut Term) {
        let factors = &mut term.factors;
        factors.sort_unstable_by_key(|&(base, _)| base);
        let mut n_kept = 0;
        for read in 0..factors.len() {
            let (base, e) = factors[read];
            if n_kept > 0 && factors[n_kept - 1].0 == base {
                match factors[n_kept - 1].1.checked_add(e) {
                    Some(sum) => factors[n_kept - 1].1 = sum,
                    None => self.poisoned = true,
                }
            } else {
                factors[n_kept] = (base, e);
                n_kept += 1;
            }
        }
        factors.truncate(n_kept);
        let mut coeff = term.coeff;
        // Constant divisors that cannot be folded exactly are gathered into one, `x / 15` rather
        // than `x / 3 / 5`, which is also what the constructors make of the rebuilt product.
        let mut divisor = 1.0;
        let arena = &*self.arena;
        factors.retain(|&(base, e)| {
            if e == 0 {
                return false;
            }
            let Some(value) = arena.as_const(base) else {
                return true;
            };
            let folded = coeff * eval_powi(value, e);
            if (e > 0 || is_power_of_two(value)) && folded.is_finite() {
                coeff = folded;
                return false;
            }
            let power = eval_powi(value, -e);
            if e < 0 && (divisor * power).is_finite() {
                divisor *= power;
                false
            } else {
                true
            }
        });
        if divisor != 1.0 {
            let divisor_id = self.arena.constant(divisor);
            term.factors.push((divisor_id, -1));
            term.factors.sort_unstable_by_key(|&(base, _)| base);
        }
        term.coeff = coeff;
    }

    /// Replace each pair `k sin²u · m`, `k cos²u · m` by `k m`; whether anything changed.
    fn apply_pythagoras(&mut self, poly: &mut Poly) -> bool {
        let square_of = |arena: &Arena, factor: (ExprId, i32), func: Func1| -> Option<ExprId> {
            match (arena.node(factor.0), factor.1) {
                (Node::Func1(f, argument), 2) if f == func => Some(argument),
                _ => None,
            }
        };
        let has_sine_square = poly.terms.iter().any(|term| {
            term.factors
                .iter()
                .any(|&factor| square_of(self.arena, factor, Func1::Sin).is_some())
        });
        if !has_sine_square {
            return false;
        }
        // (argument, other factors, coefficient bits) of every cos² term.
        let mut cosine_terms: FxHashMap<(ExprId, Factors, u64), usize> = FxHashMap::default();
        for (term_idx, term) in poly.terms.iter().enumerate() {
            for (factor_idx, &factor) in term.factors.iter().enumerate() {
                if let Some(argument) = square_of(self.arena, factor, Func1::Cos) {
                    let rest = without(&term.factors, factor_idx);
                    cosine_terms
                        .entry((argument, rest, term.coeff.to_bits()))
                        .or_insert(term_idx);
                }
            }
        }
        let mut used = vec![false; poly.terms.len()];
        let mut replacements: Vec<Term> = Vec::new();
        for (term_idx, term) in poly.terms.iter().enumerate() {
            for (factor_idx, &factor) in term.factors.iter().enumerate() {
                let Some(argument) = square_of(self.arena, factor, Func1::Sin) else {
                    continue;
                };
                let rest = without(&term.factors, factor_idx);
                let key = (argument, rest, term.coeff.to_bits());
                if let Some(&partner) = cosine_terms.get(&key)
                    && !used[term_idx]
                    && !used[partner]
                    && partner != term_idx
                {
                    used[term_idx] = true;
                    used[partner] = true;
                    replacements.push(Term {
                        coeff: term.coeff,
                        factors: key.1,
                    });
                    break;
                }
            }
        }
        if replacements.is_empty() {
            return false;
        }
        let mut kept: Vec<Term> = std::mem::take(&mut poly.terms)
            .into_iter()
            .zip(used)
            .filter(|(_, used)| !used)
            .map(|(term, _)| term)
            .collect();
        kept.extend(replacements);
        poly.terms = kept;
        true
    }

    /// Rebuild a collected polynomial with the constructors, factoring shared factors out.
    fn build_sum(&mut self, mut poly: Poly) -> ExprId {
        self.factor_common(&mut poly.terms);
        self.build_factored_sum(poly)
    }

    /// [`Pass::build_sum`] after common factors have been pulled out.
    fn build_factored_sum(&mut self, poly: Poly) -> ExprId {
        let content = content(&poly);
        if content != 1.0 && content != -1.0 {
            let n_scaled = |poly: &Poly| poly.terms.iter().filter(|t| t.coeff.abs() != 1.0).count();
            let before = n_scaled(&poly);
            let primitive = self.poly_divide(poly.clone(), content);
            if n_scaled(&primitive) + 1 < before {
                let inner = self.build_plain_sum(&primitive);
                let factor = self.arena.constant(content);
                return self.arena.mul(factor, inner);
            }
        }
        self.build_plain_sum(&poly)
    }

    fn build_plain_sum(&mut self, poly: &Poly) -> ExprId {
        let mut acc: Option<ExprId> = None;
        for term in &poly.terms {
            let term_id = self.build_term(term);
            acc = Some(match acc {
                Some(sum) => self.arena.add(sum, term_id),
                None => term_id,
            });
        }
        let constant = self.arena.constant(poly.constant);
        match acc {
            Some(sum) => self.arena.add(sum, constant),
            None => constant,
        }
    }

    /// `coeff · numerator / denominator`.
    fn build_term(&mut self, term: &Term) -> ExprId {
        let mut numerator: Option<ExprId> = None;
        let mut denominator: Option<ExprId> = None;
        for &(base, e) in &term.factors {
            let (slot, exponent) = if e > 0 {
                (&mut numerator, e)
            } else {
                (&mut denominator, -e)
            };
            let power = self.arena.powi(base, exponent);
            *slot = Some(match *slot {
                Some(product) => self.arena.mul(product, power),
                None => power,
            });
        }
        let coeff = self.arena.constant(term.coeff);
        match (numerator, denominator) {
            (Some(num), None) => self.arena.mul(coeff, num),
            (Some(num), Some(den)) => {
                let quotient = self.arena.div(num, den);
                self.arena.mul(coeff, quotient)
            }
            (None, Some(den)) => {
                if term.coeff.abs() == 1.0
                    && let [(base, e)] = term.factors[..]
                {
                    // x⁻ⁿ is one node; 1 / xⁿ would be two.
                    let power = self.arena.powi(base, e);
                    return self.arena.mul(coeff, power);
                }
                self.arena.div(coeff, den)
            }
            (None, None) => coeff,
        }
    }

    /// Greedily pull the factor shared by most terms out of them: `a x + a y = a (x + y)`.
    fn factor_common(&mut self, terms: &mut Vec<Term>) {
        for _ in 0..MAX_FACTOR_ROUNDS {
            let Some((base, exponent)) = most_common_factor(terms) else {
                return;
            };
            let mut inner = Poly::default();
            let mut rest: Vec<Term> = Vec::with_capacity(terms.len());
            for mut term in std::mem::take(terms) {
                let position = term
                    .factors
                    .iter()
                    .position(|&(b, e)| b == base && e.signum() == exponent.signum());
                match position {
                    Some(idx) => {
                        term.factors[idx].1 -= exponent;
                        if term.factors[idx].1 == 0 {
                            term.factors.remove(idx);
                        }
                        if term.factors.is_empty() {
                            inner.constant += term.coeff;
                        } else {
                            inner.terms.push(term);
                        }
                    }
                    None => rest.push(term),
                }
            }
            self.collect(&mut inner);
            // Factor the cofactor first: if it collapses to one product, its factors join the
            // pulled one in a flat product, which is what a second pass would make of it.
            self.factor_common(&mut inner.terms);
            let mut factored = match inner.terms.pop() {
                Some(term) if inner.constant == 0.0 && inner.terms.is_empty() => term,
                Some(term) => {
                    inner.terms.push(term);
                    self.as_factor_term(inner)
                }
                None => self.as_factor_term(inner),
            };
            factored.factors.push((base, exponent));
            self.normalize_term(&mut factored);
            rest.push(factored);
            rest.sort_by(|x, y| x.factors.cmp(&y.factors));
            *terms = rest;
        }
    }
}

fn atom_term(id: ExprId) -> Term {
    Term {
        coeff: 1.0,
        factors: vec![(id, 1)],
    }
}

fn without(factors: &[(ExprId, i32)], skip: usize) -> Factors {
    factors
        .iter()
        .enumerate()
        .filter(|&(idx, _)| idx != skip)
        .map(|(_, &factor)| factor)
        .collect()
}

fn is_power_of_two(value: f64) -> bool {
    value != 0.0 && value.is_finite() && value.abs().log2().fract() == 0.0
}

/// The number `k` such that `poly / k` has integer coefficients and a positive first term: the
/// canonical scale of a sum. `±1` when no such exact factor exists.
fn content(poly: &Poly) -> f64 {
    let Some(first) = poly.terms.first() else {
        return 1.0;
    };
    let k = first.coeff;
    let sign = if k < 0.0 { -1.0 } else { 1.0 };
    let divides = |value: f64| {
        let quotient = value / k;
        quotient.fract() == 0.0 && quotient * k == value
    };
    if k != 0.0 && divides(poly.constant) && poly.terms.iter().all(|term| divides(term.coeff)) {
        k
    } else {
        sign
    }
}

/// The `(base, exponent)` occurring in the most terms (at least two), with the smallest
/// exponent magnitude among them; ties go to the smallest base id, positive powers first.
fn most_common_factor(terms: &[Term]) -> Option<(ExprId, i32)> {
    if terms.len() < 2 {
        return None;
    }
    let mut occurrences: Vec<(ExprId, bool, i32)> = terms
        .iter()
        .flat_map(|term| term.factors.iter().map(|&(base, e)| (base, e < 0, e)))
        .collect();
    occurrences.sort_by_key(|&(base, negative, _)| (base, negative));
    let mut best: Option<(usize, ExprId, i32)> = None;
    let mut start = 0;
    while start < occurrences.len() {
        let (base, negative, _) = occurrences[start];
        let mut end = start;
        let mut smallest = i32::MAX;
        while end < occurrences.len()
            && occurrences[end].0 == base
            && occurrences[end].1 == negative
        {
            smallest = smallest.min(occurrences[end].2.abs());
            end += 1;
        }
        let count = end - start;
        if count >= 2 && best.is_none_or(|(best_count, _, _)| count > best_count) {
            let exponent = if negative { -smallest } else { smallest };
            best = Some((count, base, exponent));
        }
        start = end;
    }
    best.map(|(_, base, exponent)| (base, exponent))
}
