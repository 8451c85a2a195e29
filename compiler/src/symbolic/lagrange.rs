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

use crate::symbolic::diff::{DiffCache, DirectionalCache, diff, directional};
use crate::symbolic::expr::{Arena, ExprId, Var};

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
}

pub fn derive(
    arena: &mut Arena,
    n_coords: usize,
    elements: &[MassElement<'_>],
    gravity: [ExprId; 3],
    generalized_forces: &[ExprId],
    form: Form,
) -> Equations {
    let n = n_coords;
    let mut cache = DiffCache::default();
    // Translational Jacobians ∂r/∂q_k of every centre of mass.
    let jacobians: Vec<Vec<[ExprId; 3]>> = elements
        .iter()
        .map(|e| {
            (0..n)
                .map(|k| {
                    e.com
                        .map(|c| diff(arena, c, Var::Coord(k as u32), &mut cache))
                })
                .collect()
        })
        .collect();
    // I J_ω columns, reused by every M_ij.
    let inertia_omega: Vec<Vec<[ExprId; 3]>> = elements
        .iter()
        .map(|e| {
            e.omega_jacobian
                .iter()
                .map(|col| mat_vec(arena, &e.inertia, col))
                .collect()
        })
        .collect();

    let mut mass_matrix = vec![arena.zero(); n * n];
    for i in 0..n {
        for j in i..n {
            let mut terms = Vec::with_capacity(2 * elements.len());
            for (b, e) in elements.iter().enumerate() {
                let jv = dot(arena, &jacobians[b][i], &jacobians[b][j]);
                terms.push(arena.mul(e.mass, jv));
                if j < e.omega_jacobian.len() {
                    terms.push(dot(arena, &e.omega_jacobian[i], &inertia_omega[b][j]));
                }
            }
            let m = arena.sum(terms);
            mass_matrix[i * n + j] = m;
            mass_matrix[j * n + i] = m;
        }
    }

    let rates: Vec<ExprId> = (0..n).map(|k| arena.var(Var::Rate(k as u32))).collect();
    // Velocities of every element, then T and the generalized momenta from them.
    let mut kinetic_terms = Vec::new();
    let mut momentum_terms: Vec<Vec<ExprId>> = vec![Vec::new(); n];
    for (b, e) in elements.iter().enumerate() {
        let v = combine(arena, &jacobians[b], &rates);
        let w = combine(arena, e.omega_jacobian, &rates);
        let iw = mat_vec(arena, &e.inertia, &w);
        let vv = dot(arena, &v, &v);
        let mvv = arena.mul(e.mass, vv);
        let wiw = dot(arena, &w, &iw);
        let twice = arena.add(mvv, wiw);
        let half = arena.constant(0.5);
        kinetic_terms.push(arena.mul(half, twice));
        // Only the momentum form needs the generalized momenta.
        let momentum_terms = if form == Form::Momentum {
            &mut momentum_terms[..]
        } else {
            &mut []
        };
        for (i, terms) in momentum_terms.iter_mut().enumerate() {
            let vj = dot(arena, &v, &jacobians[b][i]);
            terms.push(arena.mul(e.mass, vj));
            if i < e.omega_jacobian.len() {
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
        Form::Momentum => momentum_velocity_terms(arena, &momenta, kinetic, &mut cache),
        Form::Christoffel => christoffel_velocity_terms(arena, &mass_matrix, &rates, &mut cache),
    };
    let mut forcing = Vec::with_capacity(n);
    for (i, &c) in velocity_terms.iter().enumerate() {
        let coord = Var::Coord(i as u32);
        let dpi = diff(arena, gravity_potential, coord, &mut cache);
        let q = generalized_forces
            .get(i)
            .copied()
            .unwrap_or_else(|| arena.zero());
        let f = arena.sub(q, dpi);
        forcing.push(arena.sub(f, c));
    }
    Equations {
        mass_matrix,
        forcing,
        kinetic,
        gravity_potential,
    }
}

/// `c = D(p) − ∂T/∂q`, D the time derivative at zero acceleration.
fn momentum_velocity_terms(
    arena: &mut Arena,
    momenta: &[ExprId],
    kinetic: ExprId,
    cache: &mut DiffCache,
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
            let dt_dq = diff(arena, kinetic, Var::Coord(i as u32), cache);
            arena.sub(dp_dt, dt_dq)
        })
        .collect()
}

/// `c_i = Σ_jk Γ_ijk q̇_j q̇_k` from the partial derivatives of M.
fn christoffel_velocity_terms(
    arena: &mut Arena,
    mass_matrix: &[ExprId],
    rates: &[ExprId],
    cache: &mut DiffCache,
) -> Vec<ExprId> {
    let n = rates.len();
    // dm[(i*n + j)*n + k] = ∂M_ij/∂q_k.
    let mut dm = vec![arena.zero(); n * n * n];
    for i in 0..n {
        for j in i..n {
            for k in 0..n {
                let d = diff(arena, mass_matrix[i * n + j], Var::Coord(k as u32), cache);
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
                    // Γ_ijk, symmetric in j and k, so off-diagonal pairs count twice.
                    let a = arena.add(dm[(i * n + j) * n + k], dm[(i * n + k) * n + j]);
                    let b = arena.sub(a, dm[(j * n + k) * n + i]);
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

/// Σ_k columns[k] · rates[k], for columns that may be fewer than the rates.
fn combine(arena: &mut Arena, columns: &[[ExprId; 3]], rates: &[ExprId]) -> [ExprId; 3] {
    let mut out = [arena.zero(); 3];
    for (col, &rate) in columns.iter().zip(rates) {
        for a in 0..3 {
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
