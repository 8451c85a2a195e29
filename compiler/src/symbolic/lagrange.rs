//! Lagrange equations of the 2nd kind, derived symbolically.
//!
//! For coordinates q with kinetic energy T(q, q̇), potential Π(q) and generalized forces Q
//! (virtual work of every non-potential force),
//!
//! ```text
//!   d/dt ∂T/∂q̇ − ∂T/∂q + ∂Π/∂q = Q   ⇔   M(q) q̈ = Q − ∂Π/∂q − c(q, q̇),
//!   c = D(∂T/∂q̇) − ∂T/∂q,   D = Σ_k q̇_k ∂/∂q_k   (the time derivative at q̈ = 0).
//! ```
//!
//! A mass may depend on first-order states x (a soil prism that grows as a blade moves): then
//! `M = M(q, x)`, `d/dt ∂T/∂q̇` gains `(Σ_s ∂M/∂x_s ẋ_s) q̇`, and f loses that term
//! ([`accretion_terms`]); Π uses the current masses.
//!
//! M is `Σ m J_vᵀ J_v + J_ωᵀ I J_ω`, the Hessian of T in q̇, symmetric by construction. The
//! velocity terms c come in two equivalent forms ([`Form`]):
//!
//! - **Christoffel**: `c_i = Σ_jk Γ_ijk q̇_j q̇_k`, `Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j −
//!   ∂M_jk/∂q_i)`. It differentiates the entries of M, which simplify well (sin² + cos²), so it
//!   gives the smallest code for a few coordinates; but the n³ partial derivatives of n²
//!   entries grow like n⁴.
//! - **Momentum**: T is written from the bodies' velocities, `Σ ½ m v·v + ½ ωᵀ I ω`, the
//!   generalized momenta `p_i = ∂T/∂q̇_i = Σ m v·J_v,i + ωᵀ I J_ω,i` share those velocities,
//!   and `c = D(p) − ∂T/∂q` with one directional pass for `D`. It grows like n³ and wins for
//!   longer chains.
//!
//! The work follows the coupling, not n: what is structurally zero is skipped rather than built
//! and folded away. A body contributes to M_ij and to p_i only through its nonzero Jacobian
//! columns, and a partial derivative ∂e/∂q_k is not computed when e does not depend on q_k
//! ([`Partials`], from one pass over the DAG). Without this, n pendulums hinged to the world (a
//! diagonal M) took n³ steps for M and n² for ∂T/∂q, ∂Π/∂q and the Jacobians: 1.1 s at n = 200,
//! 8.4 s at n = 400. Everything skipped would have folded to the existing zero node without
//! creating a node, so the arena, node for node and id for id, is what the full loops build.

pub mod composite;

use rustc_hash::FxHashMap;

use crate::symbolic::diff::{DiffCache, DirectionalCache, diff, directional};
use crate::symbolic::expr::{Arena, ExprId, Node, Var};

/// A body or point mass: mass, world position of the centre of mass, inertia about the centre of
/// mass in the body frame, and the body-frame angular velocity Jacobian (one column per
/// coordinate).
#[derive(Clone, Debug)]
pub struct MassElement<'a> {
    pub mass: ExprId,
    pub com: [ExprId; 3],
    pub inertia: [[ExprId; 3]; 3],
    pub omega_jacobian: &'a [[ExprId; 3]],
}

#[derive(Clone, Debug)]
pub struct Equations {
    /// n × n, row-major; `mass_matrix[i*n + j] == mass_matrix[j*n + i]` (the same node).
    pub mass_matrix: Vec<ExprId>,
    /// Right-hand side f = Q − ∂Π/∂q − c.
    pub forcing: Vec<ExprId>,
    /// T = Σ ½ m v·v + ½ ωᵀ I ω (equal to ½ q̇ᵀ M q̇).
    pub kinetic: ExprId,
    /// Gravitational potential −Σ m g·r.
    pub gravity_potential: ExprId,
}

/// How the velocity terms are derived (the results are equal; their expressions differ).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    Christoffel,
    Momentum,
    /// The momentum form over composite inertias and link-by-link velocities
    /// ([`composite`]): n² nodes on a chain of n links where the others need n³.
    Composite,
}

/// The equations of motion of `elements` under `gravity` and `generalized_forces`.
/// `state_rates` are the first-order states' right-hand sides `ẋ = g`, which the velocity terms
/// need when a mass depends on a state ([`accretion_terms`]).
pub fn derive(
    arena: &mut Arena,
    n_coords: usize,
    elements: &[MassElement<'_>],
    gravity: [ExprId; 3],
    generalized_forces: &[ExprId],
    state_rates: &[ExprId],
    form: Form,
) -> Equations {
    let n = n_coords;
    let mut partials = Partials::new(n);
    // Translational Jacobians ∂r/∂q_k of every centre of mass.
    let jacobians: Vec<Vec<[ExprId; 3]>> = elements
        .iter()
        .map(|e| {
            (0..n)
                .map(|k| e.com.map(|c| partials.coord(arena, c, k)))
                .collect()
        })
        .collect();
    // The zero node, once it exists: a column equal to it is structurally zero.
    let zero = partials.zero(arena);
    // I J_ω columns, reused by every M_ij; a zero column stays zero.
    let inertia_omega: Vec<Vec<[ExprId; 3]>> = elements
        .iter()
        .map(|e| {
            let inertia_safe = e.inertia.iter().flatten().all(|&x| safe(arena, x));
            e.omega_jacobian
                .iter()
                .map(|col| match zero {
                    Some(zero) if inertia_safe && *col == [zero; 3] => [zero; 3],
                    _ => mat_vec(arena, &e.inertia, col),
                })
                .collect()
        })
        .collect();
    let shapes: Vec<ElementShape> = elements
        .iter()
        .zip(&jacobians)
        .zip(&inertia_omega)
        .map(|((e, jacobian), iw)| ElementShape::new(arena, e, jacobian, iw, zero))
        .collect();
    // The elements each column can reach, ascending: M_ij sums over those of both i and j.
    let mut column_elements: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (b, shape) in shapes.iter().enumerate() {
        for (k, elements_of_k) in column_elements.iter_mut().enumerate() {
            if shape.reaches(k) {
                elements_of_k.push(b);
            }
        }
    }

    let mut mass_matrix = vec![arena.zero(); n * n];
    for i in 0..n {
        for j in i..n {
            let mut terms = Vec::new();
            for b in sorted_intersection(&column_elements[i], &column_elements[j]) {
                let (e, shape) = (&elements[b], &shapes[b]);
                if !shape.translational_term_vanishes(i, j) {
                    let jv = dot(arena, &jacobians[b][i], &jacobians[b][j]);
                    terms.push(arena.mul(e.mass, jv));
                }
                if j < e.omega_jacobian.len() && !shape.rotational_term_vanishes(i, j) {
                    terms.push(dot(arena, &e.omega_jacobian[i], &inertia_omega[b][j]));
                }
            }
            // `sum` of no terms is the zero node.
            let m = match zero {
                Some(zero) if terms.is_empty() => zero,
                _ => arena.sum(terms),
            };
            mass_matrix[i * n + j] = m;
            mass_matrix[j * n + i] = m;
        }
    }

    let rates: Vec<ExprId> = (0..n).map(|k| arena.var(Var::Rate(k as u32))).collect();
    // Velocities of every element, then T and the generalized momenta from them.
    let mut kinetic_terms = Vec::new();
    let mut momentum_terms: Vec<Vec<ExprId>> = vec![Vec::new(); n];
    let mut velocities = Vec::with_capacity(elements.len());
    for (b, e) in elements.iter().enumerate() {
        let v = combine(arena, &jacobians[b], &rates, zero);
        velocities.push(v);
        let w = combine(arena, e.omega_jacobian, &rates, zero);
        let iw = mat_vec(arena, &e.inertia, &w);
        let vv = dot(arena, &v, &v);
        let mvv = arena.mul(e.mass, vv);
        let wiw = dot(arena, &w, &iw);
        let twice = arena.add(mvv, wiw);
        let half = arena.constant(0.5);
        kinetic_terms.push(arena.mul(half, twice));
        // Only the momentum form needs the generalized momenta.
        let momentum_terms = if form != Form::Christoffel {
            &mut momentum_terms[..]
        } else {
            &mut []
        };
        let shape = &shapes[b];
        // The momentum terms of a zero column are zero if the velocities are safe to multiply.
        let skips_zeros = shape.skips_zeros && v.iter().chain(&iw).all(|&x| safe(arena, x));
        for (i, terms) in momentum_terms.iter_mut().enumerate() {
            if !(skips_zeros && shape.translational_zero[i]) {
                let vj = dot(arena, &v, &jacobians[b][i]);
                terms.push(arena.mul(e.mass, vj));
            }
            if i < e.omega_jacobian.len() && !(skips_zeros && shape.rotational_zero[i]) {
                terms.push(dot(arena, &e.omega_jacobian[i], &iw));
            }
        }
    }
    let kinetic = arena.sum(kinetic_terms);
    let momenta: Vec<ExprId> = momentum_terms.into_iter().map(|t| arena.sum(t)).collect();

    let mut potential_terms = Vec::new();
    for e in elements {
        let g_dot_r = dot(arena, &gravity, &e.com);
        let mgr = arena.mul(e.mass, g_dot_r);
        potential_terms.push(arena.neg(mgr));
    }
    let gravity_potential = arena.sum(potential_terms);

    let velocity_terms = match form {
        Form::Momentum | Form::Composite => {
            momentum_velocity_terms(arena, &momenta, kinetic, &mut partials)
        }
        Form::Christoffel => christoffel_velocity_terms(arena, &mass_matrix, &rates, &mut partials),
    };
    let accretion = accretion_terms(arena, n, elements, &jacobians, &velocities, state_rates);
    let mut forcing = Vec::with_capacity(n);
    for (i, &c) in velocity_terms.iter().enumerate() {
        let dpi = partials.coord(arena, gravity_potential, i);
        let q = generalized_forces
            .get(i)
            .copied()
            .unwrap_or_else(|| arena.zero());
        let f = arena.sub(q, dpi);
        let f = arena.sub(f, c);
        forcing.push(match &accretion {
            Some(terms) => arena.sub(f, terms[i]),
            None => f,
        });
    }
    Equations {
        mass_matrix,
        forcing,
        kinetic,
        gravity_potential,
    }
}

/// The velocity terms of masses that depend on first-order states, `Σ_s (∂M/∂x_s ẋ_s) q̇`, or
/// `None` (and no node made) when no mass does.
///
/// With `T = ½ q̇ᵀ M(q, x) q̇`, `d/dt ∂T/∂q̇ = M q̈ + (Σ_k ∂M/∂q_k q̇_k) q̇ + (Σ_s ∂M/∂x_s ẋ_s) q̇`;
/// the first two are the usual terms, the last is new. Only masses depend on states (inertia
/// tensors and geometry are constant), and a mass enters M as `m J_vᵀ J_v`, so the term is
/// `Σ_b ṁ_b J_v,bᵀ v_b` with `ṁ_b = Σ_s ∂m_b/∂x_s g_s`: the generalized force of `−ṁ v`, the
/// Meshchersky reaction of mass that joins from rest (its absolute velocity zero, so it brings
/// no momentum). It is the same in both forms: in the momentum form it is `Σ_s ∂p/∂x_s ẋ_s`,
/// the part of `dp/dt` that `D` (along the coordinates) leaves out.
fn accretion_terms(
    arena: &mut Arena,
    n: usize,
    elements: &[MassElement<'_>],
    jacobians: &[Vec<[ExprId; 3]>],
    velocities: &[[ExprId; 3]],
    state_rates: &[ExprId],
) -> Option<Vec<ExprId>> {
    let masses: Vec<ExprId> = elements.iter().map(|e| e.mass).collect();
    let depends_on_states = arena
        .reachable(&masses)
        .into_iter()
        .any(|id| matches!(arena.node(id), Node::Var(Var::State(_))));
    if !depends_on_states {
        return None;
    }
    let along_states = |_: &mut Arena, var: Var| match var {
        Var::State(s) => state_rates.get(s as usize).copied(),
        Var::Time | Var::Coord(_) | Var::Rate(_) | Var::Param(_) => None,
    };
    let mut cache = DirectionalCache::default();
    let mut terms: Vec<Vec<ExprId>> = vec![Vec::new(); n];
    for (b, e) in elements.iter().enumerate() {
        let mass_rate = directional(arena, e.mass, &along_states, &mut cache);
        if arena.is_const(mass_rate, 0.0) {
            continue;
        }
        for (i, terms) in terms.iter_mut().enumerate() {
            let vj = dot(arena, &velocities[b], &jacobians[b][i]);
            terms.push(arena.mul(mass_rate, vj));
        }
    }
    Some(terms.into_iter().map(|t| arena.sum(t)).collect())
}

/// `c = D(p) − ∂T/∂q`, D the time derivative at zero acceleration.
fn momentum_velocity_terms(
    arena: &mut Arena,
    momenta: &[ExprId],
    kinetic: ExprId,
    partials: &mut Partials,
) -> Vec<ExprId> {
    let along_motion = |arena: &mut Arena, var: Var| match var {
        Var::Coord(k) => Some(arena.var(Var::Rate(k))),
        Var::Time | Var::Rate(_) | Var::State(_) | Var::Param(_) => None,
    };
    let mut directional_cache = DirectionalCache::default();
    momenta
        .iter()
        .enumerate()
        .map(|(i, &momentum)| {
            let dp_dt = directional(arena, momentum, &along_motion, &mut directional_cache);
            let dt_dq = partials.coord(arena, kinetic, i);
            arena.sub(dp_dt, dt_dq)
        })
        .collect()
}

/// `c_i = Σ_jk Γ_ijk q̇_j q̇_k` from the partial derivatives of M.
fn christoffel_velocity_terms(
    arena: &mut Arena,
    mass_matrix: &[ExprId],
    rates: &[ExprId],
    partials: &mut Partials,
) -> Vec<ExprId> {
    let n = rates.len();
    // dm[(i*n + j)*n + k] = ∂M_ij/∂q_k.
    let zero = arena.zero();
    let mut dm = vec![zero; n * n * n];
    for i in 0..n {
        for j in i..n {
            for k in 0..n {
                let d = partials.coord(arena, mass_matrix[i * n + j], k);
                dm[(i * n + j) * n + k] = d;
                dm[(j * n + i) * n + k] = d;
            }
        }
    }
    let half = arena.constant(0.5);
    let two = arena.constant(2.0);
    (0..n)
        .map(|i| {
            let mut c_terms = Vec::new();
            for j in 0..n {
                for k in j..n {
                    let partial_derivatives = [
                        dm[(i * n + j) * n + k],
                        dm[(i * n + k) * n + j],
                        dm[(j * n + k) * n + i],
                    ];
                    if partial_derivatives == [zero; 3] {
                        // Γ_ijk = 0 and the term folds to zero; only q̇_j q̇_k is a node, and it
                        // is made (by the first i) as the full loop makes it.
                        if i == 0 {
                            arena.mul(rates[j], rates[k]);
                        }
                        continue;
                    }
                    // Γ_ijk, symmetric in j and k, so off-diagonal pairs count twice.
                    let a = arena.add(partial_derivatives[0], partial_derivatives[1]);
                    let b = arena.sub(a, partial_derivatives[2]);
                    let gamma = arena.mul(half, b);
                    let qq = arena.mul(rates[j], rates[k]);
                    let term = arena.mul(gamma, qq);
                    c_terms.push(if j == k { term } else { arena.mul(two, term) });
                }
            }
            arena.sum(c_terms)
        })
        .collect()
}

/// Σ_k columns[k] · rates[k], for columns that may be fewer than the rates; entries equal to
/// `zero` are skipped (zero times a rate adds nothing).
fn combine(
    arena: &mut Arena,
    columns: &[[ExprId; 3]],
    rates: &[ExprId],
    zero: Option<ExprId>,
) -> [ExprId; 3] {
    let mut out = [arena.zero(); 3];
    for (col, &rate) in columns.iter().zip(rates) {
        for a in 0..3 {
            if Some(col[a]) == zero {
                continue;
            }
            let term = arena.mul(col[a], rate);
            out[a] = arena.add(out[a], term);
        }
    }
    out
}

fn dot(arena: &mut Arena, a: &[ExprId; 3], b: &[ExprId; 3]) -> ExprId {
    let terms: Vec<ExprId> = (0..3).map(|k| arena.mul(a[k], b[k])).collect();
    arena.sum(terms)
}

fn mat_vec(arena: &mut Arena, m: &[[ExprId; 3]; 3], v: &[ExprId; 3]) -> [ExprId; 3] {
    [0, 1, 2].map(|i| dot(arena, &m[i], v))
}

/// Whether a product with `id` as one factor is the zero node when the other factor is (true
/// unless `id` is an infinite or NaN constant: `0 · ∞` does not fold).
fn safe(arena: &Arena, id: ExprId) -> bool {
    arena.as_const(id).is_none_or(f64::is_finite)
}

/// Which Jacobian columns of one mass element are structurally zero.
struct ElementShape {
    /// Column k of J_v is the zero vector.
    translational_zero: Vec<bool>,
    /// Column k of J_ω is the zero vector (or absent).
    rotational_zero: Vec<bool>,
    /// Column k of I J_ω is the zero vector (or absent).
    inertia_omega_zero: Vec<bool>,
    /// Products of the element's mass, Jacobians and inertia with zero fold to zero, so terms
    /// with a zero column may be skipped. False in the presence of a non-finite constant,
    /// where every term is built as written.
    skips_zeros: bool,
}

impl ElementShape {
    fn new(
        arena: &Arena,
        element: &MassElement<'_>,
        jacobian: &[[ExprId; 3]],
        inertia_omega: &[[ExprId; 3]],
        zero: Option<ExprId>,
    ) -> ElementShape {
        let is_zero = |col: Option<&[ExprId; 3]>| {
            col.is_none_or(|col| zero.is_some_and(|zero| *col == [zero; 3]))
        };
        let n = jacobian.len();
        let skips_zeros = safe(arena, element.mass)
            && jacobian
                .iter()
                .chain(element.omega_jacobian)
                .chain(inertia_omega)
                .flatten()
                .all(|&x| Some(x) == zero || safe(arena, x));
        ElementShape {
            translational_zero: jacobian.iter().map(|col| is_zero(Some(col))).collect(),
            rotational_zero: (0..n)
                .map(|k| is_zero(element.omega_jacobian.get(k)))
                .collect(),
            inertia_omega_zero: (0..n).map(|k| is_zero(inertia_omega.get(k))).collect(),
            skips_zeros,
        }
    }

    /// Whether a term of M in row or column k can be nonzero.
    fn reaches(&self, k: usize) -> bool {
        !self.skips_zeros
            || !self.translational_zero[k]
            || !self.rotational_zero[k]
            || !self.inertia_omega_zero[k]
    }

    /// `m J_v,iᵀ J_v,j` folds to zero.
    fn translational_term_vanishes(&self, i: usize, j: usize) -> bool {
        self.skips_zeros && (self.translational_zero[i] || self.translational_zero[j])
    }

    /// `J_ω,iᵀ (I J_ω,j)` folds to zero.
    fn rotational_term_vanishes(&self, i: usize, j: usize) -> bool {
        self.skips_zeros && (self.rotational_zero[i] || self.inertia_omega_zero[j])
    }
}

/// The common elements of two ascending lists, ascending.
fn sorted_intersection<'a>(a: &'a [usize], b: &'a [usize]) -> impl Iterator<Item = usize> + 'a {
    let mut b = b.iter().peekable();
    a.iter().copied().filter(move |&x| {
        while b.next_if(|&&y| y < x).is_some() {}
        b.next_if_eq(&&x).is_some()
    })
}

/// Partial derivatives by the coordinates, as [`diff`] builds them, without visiting what does
/// not depend on the coordinate.
///
/// [`diff`] walks the whole expression for every coordinate, so ∂T/∂q_k for all k costs n times
/// the size of T even when each body's energy depends on one coordinate. Here one pass over the
/// DAG gives each node the set of coordinates it depends on ([`CoordinateSets`]); a node outside
/// the set of q_k has derivative zero. Sums, the long chains of T, Π and M, are walked here; any
/// other node is handed to [`diff`] (with one shared cache) once its sum needs it.
///
/// The result is node for node what [`diff`] alone makes: the walk visits the nodes that depend
/// on q_k in [`diff`]'s order (children last to first, each once), applies its rule for sums
/// (`add(∂a, ∂b)`, which for a sum with one term in q_k is that term's derivative), and what it
/// skips would have made no node: the derivative of an expression free of q_k folds to the
/// existing zero node through every rule, except where a non-finite constant or a division by
/// the constant zero keeps a product or a quotient unfolded — such nodes count as depending on
/// every coordinate. A derivative already made by one path is only looked up by another (the
/// arena's constructors return existing nodes), so sharing does not matter either. The tests
/// below check all of this against [`diff`] and against the full loops, node for node.
struct Partials {
    cache: DiffCache,
    sets: CoordinateSets,
    /// Derivatives of the sums walked here (and of the nodes handed to [`diff`]), by node and
    /// coordinate.
    derivatives: FxHashMap<(ExprId, u32), ExprId>,
}

impl Partials {
    fn new(n_coords: usize) -> Partials {
        Partials {
            cache: DiffCache::default(),
            sets: CoordinateSets::new(n_coords),
            derivatives: FxHashMap::default(),
        }
    }

    /// The zero node, if the arena has one.
    fn zero(&mut self, arena: &Arena) -> Option<ExprId> {
        self.sets.update(arena);
        self.sets.zero
    }

    /// ∂expr/∂q_k.
    fn coord(&mut self, arena: &mut Arena, expr: ExprId, k: usize) -> ExprId {
        let var = Var::Coord(k as u32);
        self.sets.update(arena);
        // Until the arena has a zero node, skipping could change when it is made.
        let Some(zero) = self.sets.zero else {
            return diff(arena, expr, var, &mut self.cache);
        };
        if !self.sets.depends(expr, k) {
            return zero;
        }
        let key = |id: ExprId| (id, k as u32);
        let root = self.sets.through_sums(arena, expr, k);
        let mut stack: Vec<(ExprId, bool)> = vec![(root, false)];
        while let Some((id, children_done)) = stack.pop() {
            if self.derivatives.contains_key(&key(id)) {
                continue;
            }
            let derivative = match arena.node(id) {
                Node::Add(a, b) if children_done => {
                    let da = self.derivatives[&key(self.sets.through_sums(arena, a, k))];
                    let db = self.derivatives[&key(self.sets.through_sums(arena, b, k))];
                    arena.add(da, db)
                }
                Node::Add(a, b) => {
                    stack.push((id, true));
                    stack.push((self.sets.through_sums(arena, a, k), false));
                    stack.push((self.sets.through_sums(arena, b, k), false));
                    continue;
                }
                _ => diff(arena, id, var, &mut self.cache),
            };
            self.derivatives.insert(key(id), derivative);
        }
        self.derivatives[&key(root)]
    }
}

/// For every node of an arena, the coordinates it depends on, as a bit set; built in id order
/// (children before parents) and extended as the arena grows.
struct CoordinateSets {
    /// 64-bit words per node.
    words: usize,
    bits: Vec<u64>,
    /// Nodes covered so far.
    len: usize,
    /// The constant zero, once seen.
    zero: Option<ExprId>,
}

impl CoordinateSets {
    fn new(n_coords: usize) -> CoordinateSets {
        CoordinateSets {
            words: n_coords.div_ceil(64).max(1),
            bits: Vec::new(),
            len: 0,
            zero: None,
        }
    }

    fn depends(&self, id: ExprId, k: usize) -> bool {
        self.bits[id.index() * self.words + k / 64] & (1 << (k % 64)) != 0
    }

    /// The node whose derivative by q_k is that of `id` (which depends on q_k): a sum with only
    /// one term in q_k has that term's derivative (adding zero makes no node), so the walk goes
    /// straight to the term, and only sums of two such terms remain.
    fn through_sums(&self, arena: &Arena, mut id: ExprId, k: usize) -> ExprId {
        while let Node::Add(a, b) = arena.node(id) {
            match (self.depends(a, k), self.depends(b, k)) {
                (true, false) => id = a,
                (false, true) => id = b,
                _ => break,
            }
        }
        id
    }

    /// Cover the nodes made since the last call.
    fn update(&mut self, arena: &Arena) {
        let words = self.words;
        self.bits.resize(arena.len() * words, 0);
        for index in self.len..arena.len() {
            let id = ExprId(index as u32);
            let node = arena.node(id);
            let (done, rest) = self.bits.split_at_mut(index * words);
            let set = &mut rest[..words];
            match node {
                Node::Var(Var::Coord(k)) => {
                    let k = k as usize;
                    if k / 64 < words {
                        set[k / 64] |= 1 << (k % 64);
                    }
                }
                Node::Const(bits) => {
                    let value = f64::from_bits(bits);
                    if !value.is_finite() {
                        set.fill(u64::MAX);
                    } else if bits == 0.0_f64.to_bits() {
                        self.zero = Some(id);
                    }
                }
                Node::Div(_, denominator) if arena.is_const(denominator, 0.0) => {
                    set.fill(u64::MAX);
                }
                _ => {
                    for child in arena.children(id).iter() {
                        let child_set = &done[child.index() * words..][..words];
                        for (word, child_word) in set.iter_mut().zip(child_set) {
                            *word |= child_word;
                        }
                    }
                }
            }
        }
        self.len = arena.len();
    }
}

#[cfg(test)]
mod tests;
