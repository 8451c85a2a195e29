//! Lagrange equations of the 2nd kind, derived symbolically.
//!
//! For coordinates q with kinetic energy T = ½ q̇ᵀ M(q) q̇, potential Π(q) and generalized forces
//! Q (virtual work of every non-potential force),
//!
//! ```text
//!   d/dt ∂T/∂q̇ − ∂T/∂q + ∂Π/∂q = Q   ⇔   M(q) q̈ = Q − ∂Π/∂q − c(q, q̇)
//!   c_i = Σ_jk Γ_ijk q̇_j q̇_k,  Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)
//! ```
//!
//! M is assembled from the mass elements' Jacobians, `M = Σ m J_vᵀ J_v + J_ωᵀ I J_ω`, which is
//! the Hessian of T in q̇ and is symmetric by construction. The Christoffel form of c is the
//! expansion of d/dt ∂T/∂q̇ − ∂T/∂q, written so that each ∂M/∂q is computed once.

use crate::symbolic::diff::{DiffCache, diff};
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
    /// T = ½ q̇ᵀ M q̇.
    pub kinetic: ExprId,
    /// Gravitational potential −Σ m g·r.
    pub gravity_potential: ExprId,
}

pub fn derive(
    arena: &mut Arena,
    n_coords: usize,
    elements: &[MassElement<'_>],
    gravity: [ExprId; 3],
    generalized_forces: &[ExprId],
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
    let mut kinetic_terms = Vec::new();
    for i in 0..n {
        for j in i..n {
            let m = mass_matrix[i * n + j];
            let qq = arena.mul(rates[i], rates[j]);
            let w = if i == j { 0.5 } else { 1.0 };
            let w = arena.constant(w);
            let t = arena.mul(m, qq);
            kinetic_terms.push(arena.mul(w, t));
        }
    }
    let kinetic = arena.sum(kinetic_terms);

    let mut potential_terms = Vec::new();
    for e in elements {
        let g_dot_r = dot(arena, &gravity, &e.com);
        let mgr = arena.mul(e.mass, g_dot_r);
        potential_terms.push(arena.neg(mgr));
    }
    let gravity_potential = arena.sum(potential_terms);

    // dm[(i*n + j)*n + k] = ∂M_ij/∂q_k.
    let mut dm = vec![arena.zero(); n * n * n];
    for i in 0..n {
        for j in i..n {
            for k in 0..n {
                let d = diff(
                    arena,
                    mass_matrix[i * n + j],
                    Var::Coord(k as u32),
                    &mut cache,
                );
                dm[(i * n + j) * n + k] = d;
                dm[(j * n + i) * n + k] = d;
            }
        }
    }
    let half = arena.constant(0.5);
    let mut forcing = Vec::with_capacity(n);
    for i in 0..n {
        let mut c_terms = Vec::new();
        for j in 0..n {
            for k in j..n {
                // Γ_ijk, symmetric in j and k, so off-diagonal pairs count twice.
                let a = arena.add(dm[(i * n + j) * n + k], dm[(i * n + k) * n + j]);
                let b = arena.sub(a, dm[(j * n + k) * n + i]);
                let gamma = arena.mul(half, b);
                let qq = arena.mul(rates[j], rates[k]);
                let term = arena.mul(gamma, qq);
                c_terms.push(if j == k {
                    term
                } else {
                    let two = arena.constant(2.0);
                    arena.mul(two, term)
                });
            }
        }
        let c = arena.sum(c_terms);
        let dpi = diff(arena, gravity_potential, Var::Coord(i as u32), &mut cache);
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

/// T computed directly as Σ ½ m v·v + ½ ωᵀ I ω, with v and ω from the velocities of the
/// coordinates: an independent second derivation of the kinetic energy used to check M.
pub fn kinetic_energy_direct(
    arena: &mut Arena,
    n_coords: usize,
    elements: &[MassElement<'_>],
) -> ExprId {
    let mut cache = DiffCache::default();
    let rates: Vec<ExprId> = (0..n_coords)
        .map(|k| arena.var(Var::Rate(k as u32)))
        .collect();
    let mut terms = Vec::new();
    for e in elements {
        let mut v = [arena.zero(); 3];
        let mut w = [arena.zero(); 3];
        for (k, &rate) in rates.iter().enumerate() {
            for a in 0..3 {
                let d = diff(arena, e.com[a], Var::Coord(k as u32), &mut cache);
                let dv = arena.mul(d, rate);
                v[a] = arena.add(v[a], dv);
                if k < e.omega_jacobian.len() {
                    let dw = arena.mul(e.omega_jacobian[k][a], rate);
                    w[a] = arena.add(w[a], dw);
                }
            }
        }
        let vv = dot(arena, &v, &v);
        let mvv = arena.mul(e.mass, vv);
        let iw = mat_vec(arena, &e.inertia, &w);
        let wiw = dot(arena, &w, &iw);
        let sum = arena.add(mvv, wiw);
        let half = arena.constant(0.5);
        terms.push(arena.mul(half, sum));
    }
    arena.sum(terms)
}

fn dot(arena: &mut Arena, a: &[ExprId; 3], b: &[ExprId; 3]) -> ExprId {
    let terms: Vec<ExprId> = (0..3).map(|k| arena.mul(a[k], b[k])).collect();
    arena.sum(terms)
}

fn mat_vec(arena: &mut Arena, m: &[[ExprId; 3]; 3], v: &[ExprId; 3]) -> [ExprId; 3] {
    [0, 1, 2].map(|i| dot(arena, &m[i], v))
}
