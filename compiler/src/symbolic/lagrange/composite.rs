//! The equations of motion of long joint chains in a size that grows like n², not n³.
//!
//! [`super::derive`] sums `m J_vᵀ J_v` over the bodies below both coordinates for every entry
//! M_ij, and writes each body's velocity as `Σ_k J_k q̇_k`; on a chain of n links both are n³
//! nodes (3·10⁵ at 50 links, memory exhausted at 200). Here the same equations are built from
//! quantities that each link derives from the previous one:
//!
//! - **M** by composite rigid bodies: each coordinate's joint moves the bodies of its subtree,
//!   whose inertia about the world origin (mass, first moment h = Σ m c, second moment
//!   J = Σ R I Rᵀ + m (|c|² 𝟙 − c cᵀ)) is its own bodies' plus its child joints' subtrees'.
//!   With the joint's spatial axis `S_j = (w, u)` (a revolute joint: `w = a`, `u = p × a` for
//!   the axis `a` through `p`; a prismatic joint: `w = 0`, `u = a`), the momentum of the
//!   subtree moving with unit rate is `F_j = (J w + h × u, M u − h × w)` and
//!   `M_ij = S_i · F_j` for every joint i on the path from j to the world (zero elsewhere).
//! - **velocities** as the time derivative of the positions along the motion, `v = D(r)`:
//!   positions are built link by link (`r_b = r_{b−1} + R_b d_b`), and the derivative of a
//!   shared node is made once, so each link adds a few nodes to the previous link's velocity;
//!   angular velocities in the world frame, each joint's its parent's plus its axis times its
//!   rate, with `T_rot = ½ ωᵀ R I Rᵀ ω`. ∂T/∂q then walks those chains, once per coordinate.
//! - the velocity terms in the momentum form, with the momenta `p = M q̇`.
//!
//! The results equal the direct derivation's (the tests compare them numerically); the
//! expressions differ, so small models keep the direct form, whose output the goldens fix.

use crate::symbolic::diff::{DirectionalCache, directional};
use crate::symbolic::expr::{Arena, ExprId, Node, Var};

use super::{
    Equations, MassElement, Partials, accretion_terms, dot, mat_vec, momentum_velocity_terms,
};

type Vec3 = [ExprId; 3];
type Mat3 = [[ExprId; 3]; 3];

/// A coordinate's joint, in the world frame.
#[derive(Clone, Copy, Debug)]
pub struct Axis {
    pub revolute: bool,
    pub axis: Vec3,
    /// A point on a revolute joint's axis.
    pub point: Vec3,
    /// The coordinate of the next joint towards the world.
    pub parent: Option<u32>,
}

/// Where each mass element sits in the joint tree.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    /// Rotation body → world.
    pub rotation: Mat3,
    /// The coordinate of the nearest joint that moves it; `None` on the world.
    pub coord: Option<u32>,
}

/// The number of entries of M the composite form builds: one per pair of a coordinate and a
/// coordinate on its path to the world (the upper triangle of a chain's full matrix). Lets a
/// caller refuse a model too large to derive before building anything.
pub fn coupled_pairs(axes: &[Axis]) -> usize {
    (0..axes.len())
        .map(|j| path_to_world(axes, j).count())
        .sum()
}

/// `j` and the coordinates of every joint between it and the world, nearest first. A parent
/// chain that does not end (never produced by lowering) is cut after `axes.len()` steps.
fn path_to_world(axes: &[Axis], j: usize) -> impl Iterator<Item = usize> + '_ {
    let mut next = Some(j);
    std::iter::from_fn(move || {
        let current = next?;
        next = axes[current].parent.map(|p| p as usize);
        Some(current)
    })
    .take(axes.len())
}

/// The equations of motion (as [`super::derive`] in the momentum form) from composite inertias
/// and link-by-link velocities.
pub fn derive(
    arena: &mut Arena,
    elements: &[MassElement<'_>],
    placements: &[Placement],
    axes: &[Axis],
    gravity: [ExprId; 3],
    generalized_forces: &[ExprId],
    state_rates: &[ExprId],
) -> Equations {
    let n = axes.len();
    let mass_matrix = composite_mass_matrix(arena, elements, placements, axes);
    let rates: Vec<ExprId> = (0..n).map(|k| arena.var(Var::Rate(k as u32))).collect();

    // p = M q̇, row by row over the nonzero entries.
    let momenta: Vec<ExprId> = (0..n)
        .map(|i| {
            let mut terms = Vec::new();
            for j in 0..n {
                let entry = mass_matrix[i * n + j];
                if !arena.is_const(entry, 0.0) {
                    terms.push(arena.mul(entry, rates[j]));
                }
            }
            arena.sum(terms)
        })
        .collect();

    // T from the velocities, which follow the positions link by link.
    let along_motion = |arena: &mut Arena, var: Var| match var {
        Var::Coord(k) => Some(arena.var(Var::Rate(k))),
        Var::Time | Var::Rate(_) | Var::State(_) | Var::Param(_) => None,
    };
    let mut motion = DirectionalCache::default();
    let omega = world_angular_velocities(arena, axes, &rates);
    let mut kinetic_terms = Vec::with_capacity(elements.len());
    let mut velocities = Vec::with_capacity(elements.len());
    for (e, placement) in elements.iter().zip(placements) {
        let v = e
            .com
            .map(|c| directional(arena, c, &along_motion, &mut motion));
        velocities.push(v);
        // ½ ωᵀ I ω in the world frame, where ω adds up joint by joint.
        let w = match placement.coord {
            Some(k) => omega[k as usize],
            None => [arena.zero(); 3],
        };
        let inertia = rotated_inertia(arena, e, &placement.rotation);
        let iw = mat_vec(arena, &inertia, &w);
        let vv = dot(arena, &v, &v);
        let mvv = arena.mul(e.mass, vv);
        let wiw = dot(arena, &w, &iw);
        let twice = arena.add(mvv, wiw);
        let half = arena.constant(0.5);
        kinetic_terms.push(arena.mul(half, twice));
    }
    let kinetic = arena.sum(kinetic_terms);

    let potential_terms: Vec<ExprId> = elements
        .iter()
        .map(|e| {
            let g_dot_r = dot(arena, &gravity, &e.com);
            let mgr = arena.mul(e.mass, g_dot_r);
            arena.neg(mgr)
        })
        .collect();
    let gravity_potential = arena.sum(potential_terms);

    let mut partials = Partials::new(n);
    let velocity_terms = momentum_velocity_terms(arena, &momenta, kinetic, &mut partials);
    let accretion = masses_depend_on_states(arena, elements).then(|| {
        let jacobians: Vec<Vec<[ExprId; 3]>> = elements
            .iter()
            .map(|e| {
                (0..n)
                    .map(|k| e.com.map(|c| partials.coord(arena, c, k)))
                    .collect()
            })
            .collect();
        accretion_terms(arena, n, elements, &jacobians, &velocities, state_rates)
    });
    let mut forcing = Vec::with_capacity(n);
    for (i, &c) in velocity_terms.iter().enumerate() {
        let dpi = partials.coord(arena, gravity_potential, i);
        let q = generalized_forces
            .get(i)
            .copied()
            .unwrap_or_else(|| arena.zero());
        let f = arena.sub(q, dpi);
        let f = arena.sub(f, c);
        forcing.push(match accretion.as_ref().and_then(Option::as_ref) {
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

/// The world-frame angular velocity of the bodies each coordinate's joint carries: the
/// parent's plus, for a revolute joint, its world axis times its rate. Built parents first, so
/// that each joint adds three nodes to its parent's (the body-frame Jacobian columns, summed
/// per body, are n terms per body on a spatial chain, and ∂T/∂q walks all of them).
fn world_angular_velocities(arena: &mut Arena, axes: &[Axis], rates: &[ExprId]) -> Vec<Vec3> {
    let zero = arena.zero();
    let mut omega = vec![[zero; 3]; axes.len()];
    let mut by_depth: Vec<(usize, usize)> = (0..axes.len())
        .map(|j| (path_to_world(axes, j).count(), j))
        .collect();
    by_depth.sort_unstable();
    for (_, j) in by_depth {
        let base = axes[j].parent.map_or([zero; 3], |p| omega[p as usize]);
        omega[j] = if axes[j].revolute {
            [0, 1, 2].map(|a| {
                let turn = arena.mul(axes[j].axis[a], rates[j]);
                arena.add(base[a], turn)
            })
        } else {
            base
        };
    }
    omega
}

/// `R I Rᵀ`: an element's inertia about its centre of mass in the world frame.
fn rotated_inertia(arena: &mut Arena, element: &MassElement<'_>, rotation: &Mat3) -> Mat3 {
    // (R I)_ak = Σ_l R_al I_lk, then Σ_k (R I)_ak R_bk.
    let ri: Mat3 = [0, 1, 2].map(|a| {
        [0, 1, 2].map(|k| {
            let column = [0, 1, 2].map(|l| element.inertia[l][k]);
            dot(arena, &rotation[a], &column)
        })
    });
    let mut rotated = [[arena.zero(); 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            rotated[a][b] = dot(arena, &ri[a], &rotation[b]);
            rotated[b][a] = rotated[a][b];
        }
    }
    rotated
}

fn masses_depend_on_states(arena: &Arena, elements: &[MassElement<'_>]) -> bool {
    let masses: Vec<ExprId> = elements.iter().map(|e| e.mass).collect();
    arena
        .reachable(&masses)
        .into_iter()
        .any(|id| matches!(arena.node(id), Node::Var(Var::State(_))))
}

/// Mass, first and second moment about the world origin of a set of bodies.
#[derive(Clone, Copy, Debug)]
struct Moments {
    mass: ExprId,
    first: Vec3,
    /// Symmetric.
    second: Mat3,
}

impl Moments {
    fn zero(arena: &mut Arena) -> Moments {
        let z = arena.zero();
        Moments {
            mass: z,
            first: [z; 3],
            second: [[z; 3]; 3],
        }
    }

    fn add(self, arena: &mut Arena, other: &Moments) -> Moments {
        let mut second = self.second;
        for (row, other_row) in second.iter_mut().zip(&other.second) {
            for (x, &y) in row.iter_mut().zip(other_row) {
                *x = arena.add(*x, y);
            }
        }
        Moments {
            mass: arena.add(self.mass, other.mass),
            first: [0, 1, 2].map(|a| arena.add(self.first[a], other.first[a])),
            second,
        }
    }

    /// One body: `h = m c`, `J = R I Rᵀ + m (|c|² 𝟙 − c cᵀ)`.
    fn of(arena: &mut Arena, element: &MassElement<'_>, rotation: &Mat3) -> Moments {
        let m = element.mass;
        let c = element.com;
        let first = c.map(|x| arena.mul(m, x));
        let inertia = rotated_inertia(arena, element, rotation);
        let cc = dot(arena, &c, &c);
        let mut second = [[arena.zero(); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let rotated = inertia[a][b];
                let outer = arena.mul(c[a], c[b]);
                let spread = if a == b {
                    arena.sub(cc, outer)
                } else {
                    arena.neg(outer)
                };
                let parallel = arena.mul(m, spread);
                second[a][b] = arena.add(rotated, parallel);
                second[b][a] = second[a][b];
            }
        }
        Moments {
            mass: m,
            first,
            second,
        }
    }
}

fn cross(arena: &mut Arena, a: &Vec3, b: &Vec3) -> Vec3 {
    [(1, 2), (2, 0), (0, 1)].map(|(i, j)| {
        let ab = arena.mul(a[i], b[j]);
        let ba = arena.mul(a[j], b[i]);
        arena.sub(ab, ba)
    })
}

/// `M_ij = S_i · F_j` over the subtrees' composite moments.
fn composite_mass_matrix(
    arena: &mut Arena,
    elements: &[MassElement<'_>],
    placements: &[Placement],
    axes: &[Axis],
) -> Vec<ExprId> {
    let n = axes.len();
    // Each coordinate's own bodies.
    let mut composite: Vec<Moments> = (0..n).map(|_| Moments::zero(arena)).collect();
    for (element, placement) in elements.iter().zip(placements) {
        if let Some(k) = placement.coord {
            let own = Moments::of(arena, element, &placement.rotation);
            composite[k as usize] = composite[k as usize].add(arena, &own);
        }
    }
    // Subtrees, deepest joints first, so that every child is complete before its parent.
    let mut by_depth: Vec<(usize, usize)> = (0..n)
        .map(|j| (path_to_world(axes, j).count(), j))
        .collect();
    by_depth.sort_unstable_by(|a, b| b.cmp(a));
    for &(_, j) in &by_depth {
        if let Some(parent) = axes[j].parent {
            let child = composite[j];
            composite[parent as usize] = composite[parent as usize].add(arena, &child);
        }
    }
    // Spatial axes S = (w, u).
    let zero = arena.zero();
    let spatial: Vec<(Vec3, Vec3)> = axes
        .iter()
        .map(|axis| {
            if axis.revolute {
                (axis.axis, cross(arena, &axis.point, &axis.axis))
            } else {
                ([zero; 3], axis.axis)
            }
        })
        .collect();
    let mut mass_matrix = vec![zero; n * n];
    for j in 0..n {
        let Moments {
            mass,
            first,
            second,
        } = composite[j];
        let (w, u) = spatial[j];
        let jw = mat_vec(arena, &second, &w);
        let hu = cross(arena, &first, &u);
        let angular = [0, 1, 2].map(|a| arena.add(jw[a], hu[a]));
        let hw = cross(arena, &first, &w);
        let linear = [0, 1, 2].map(|a| {
            let mu = arena.mul(mass, u[a]);
            arena.sub(mu, hw[a])
        });
        for i in path_to_world(axes, j) {
            let (wi, ui) = spatial[i];
            let turning = dot(arena, &wi, &angular);
            let moving = dot(arena, &ui, &linear);
            let entry = arena.add(turning, moving);
            mass_matrix[i * n + j] = entry;
            mass_matrix[j * n + i] = entry;
        }
    }
    mass_matrix
}
