//! The derivation against the full loops it replaced (kept here verbatim as the reference):
//! the same equations and the same arena, node for node, on random inputs with zero columns,
//! shared subexpressions, divisions by zero and non-finite constants.

use super::*;
use crate::symbolic::expr::Func1;

/// The derivation before structural zeros were skipped.
mod reference {
    use super::super::{Equations, Form, MassElement, dot, mat_vec};
    use crate::symbolic::diff::{DiffCache, DirectionalCache, diff, directional};
    use crate::symbolic::expr::{Arena, ExprId, Var};

    pub(super) fn derive(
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
            Form::Momentum | Form::Composite => {
                momentum_velocity_terms(arena, &momenta, kinetic, &mut cache)
            }
            Form::Christoffel => {
                christoffel_velocity_terms(arena, &mass_matrix, &rates, &mut cache)
            }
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
}

/// xorshift64*, fixed seeds.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) % n as u64) as usize
    }

    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
}

/// A random expression in a few of `n` coordinates (sometimes none), built from a pool
/// that grows, so subexpressions are shared; `exotic` allows infinite constants and
/// divisions by zero.
fn random_expr(arena: &mut Arena, rng: &mut Rng, pool: &mut Vec<ExprId>, exotic: bool) -> ExprId {
    let pick =
        |rng: &mut Rng, pool: &Vec<ExprId>| pool[pool.len() - 1 - rng.below(pool.len().min(12))];
    let mut e = pick(rng, pool);
    for _ in 0..1 + rng.below(5) {
        let other = pick(rng, pool);
        e = match rng.below(12) {
            0..=3 => arena.add(e, other),
            4..=5 => arena.mul(e, other),
            6 => arena.sub(e, other),
            7 => arena.func1(Func1::Sin, e),
            8 => arena.func1(Func1::Cos, e),
            9 => arena.powi(e, 2),
            10 => {
                let denominator = if exotic && rng.chance(30) {
                    arena.zero()
                } else {
                    other
                };
                arena.div(e, denominator)
            }
            _ => {
                let c = if exotic && rng.chance(30) {
                    f64::INFINITY
                } else {
                    0.5
                };
                let c = arena.constant(c);
                arena.mul(c, e)
            }
        };
        pool.push(e);
    }
    e
}

struct Inputs {
    arena: Arena,
    n: usize,
    masses: Vec<ExprId>,
    coms: Vec<[ExprId; 3]>,
    inertias: Vec<[[ExprId; 3]; 3]>,
    omega_jacobians: Vec<Vec<[ExprId; 3]>>,
    gravity: [ExprId; 3],
    forces: Vec<ExprId>,
}

impl Inputs {
    fn elements(&self) -> Vec<MassElement<'_>> {
        (0..self.masses.len())
            .map(|b| MassElement {
                mass: self.masses[b],
                com: self.coms[b],
                inertia: self.inertias[b],
                omega_jacobian: &self.omega_jacobians[b],
            })
            .collect()
    }
}

/// `star`: each element moves with its own coordinate only, as pendulums hinged to the
/// world; otherwise each depends on a random few.
fn random_inputs(seed: u64, star: bool, exotic: bool) -> Inputs {
    let mut rng = Rng(seed);
    let mut arena = Arena::new();
    let n = 1 + rng.below(7);
    let n_elements = if star { n } else { rng.below(7) };
    let zero = arena.zero();
    let one = arena.one();
    let mass_param = arena.var(Var::Param(0));
    let element = |arena: &mut Arena, rng: &mut Rng, b: usize| {
        let mut pool: Vec<ExprId> = vec![arena.var(Var::Param(1)), arena.constant(0.25)];
        for k in 0..n {
            if if star { k == b } else { rng.chance(40) } {
                pool.push(arena.var(Var::Coord(k as u32)));
            }
        }
        let mut entry = |arena: &mut Arena, rng: &mut Rng| match rng.below(4) {
            0 => zero,
            _ => random_expr(arena, rng, &mut pool, exotic),
        };
        let com = [entry(arena, rng), entry(arena, rng), entry(arena, rng)];
        let mass = match rng.below(3) {
            0 => mass_param,
            1 if exotic => arena.constant(f64::INFINITY),
            _ => arena.constant(2.0),
        };
        let diagonal = if exotic && rng.chance(20) {
            f64::NAN
        } else {
            0.1
        };
        let inertia = [0, 1, 2].map(|r| {
            [0, 1, 2].map(|c| {
                if r == c {
                    arena.constant(diagonal)
                } else {
                    zero
                }
            })
        });
        let axis = [zero, one, zero];
        let columns = if star { b + 1 } else { rng.below(n + 1) };
        let omega_jacobian = (0..columns)
            .map(|k| {
                let moves = if star { k == b } else { rng.chance(50) };
                if moves { axis } else { [zero; 3] }
            })
            .collect();
        (mass, com, inertia, omega_jacobian)
    };
    let mut inputs = Inputs {
        arena: Arena::new(),
        n,
        masses: Vec::new(),
        coms: Vec::new(),
        inertias: Vec::new(),
        omega_jacobians: Vec::new(),
        gravity: [zero, zero, zero],
        forces: Vec::new(),
    };
    for b in 0..n_elements {
        let (mass, com, inertia, omega_jacobian) = element(&mut arena, &mut rng, b);
        inputs.masses.push(mass);
        inputs.coms.push(com);
        inputs.inertias.push(inertia);
        inputs.omega_jacobians.push(omega_jacobian);
    }
    let g = arena.constant(-9.81);
    inputs.gravity = [zero, zero, g];
    let rate = arena.var(Var::Rate(0));
    inputs.forces = (0..n)
        .map(|k| if k % 2 == 0 { arena.neg(rate) } else { zero })
        .collect();
    inputs.arena = arena;
    inputs
}

fn assert_same_derivation(inputs: &Inputs, form: Form) {
    let elements = inputs.elements();
    let mut expected_arena = inputs.arena.clone();
    let expected = reference::derive(
        &mut expected_arena,
        inputs.n,
        &elements,
        inputs.gravity,
        &inputs.forces,
        form,
    );
    let mut arena = inputs.arena.clone();
    let equations = derive(
        &mut arena,
        inputs.n,
        &elements,
        inputs.gravity,
        &inputs.forces,
        &[],
        form,
    );
    assert_eq!(equations.mass_matrix, expected.mass_matrix);
    assert_eq!(equations.forcing, expected.forcing);
    assert_eq!(equations.kinetic, expected.kinetic);
    assert_eq!(equations.gravity_potential, expected.gravity_potential);
    assert_eq!(arena.len(), expected_arena.len(), "the same nodes are made");
    for index in 0..arena.len() {
        let id = ExprId(index as u32);
        assert_eq!(arena.node(id), expected_arena.node(id), "node {index}");
    }
}

#[test]
fn derivation_is_the_full_loops_node_for_node() {
    for seed in 1..=300 {
        for (star, exotic) in [(false, false), (true, false), (false, true), (true, true)] {
            let inputs = random_inputs(seed, star, exotic);
            for form in [Form::Christoffel, Form::Momentum] {
                assert_same_derivation(&inputs, form);
            }
        }
    }
}

#[test]
fn partials_are_diff_node_for_node() {
    for seed in 1..=300 {
        let mut rng = Rng(seed);
        let mut arena = Arena::new();
        let mut pool: Vec<ExprId> = (0..3).map(|k| arena.var(Var::Coord(k))).collect();
        pool.push(arena.var(Var::Rate(0)));
        pool.push(arena.constant(1.5));
        let exotic = seed % 3 == 0;
        let mut roots = Vec::new();
        for _ in 0..6 {
            let terms: Vec<ExprId> = (0..1 + rng.below(6))
                .map(|_| random_expr(&mut arena, &mut rng, &mut pool, exotic))
                .collect();
            let sum = arena.sum(terms);
            pool.push(sum);
            roots.push(sum);
        }
        let mut expected_arena = arena.clone();
        let mut cache = DiffCache::default();
        let mut partials = Partials::new(3);
        for _ in 0..12 {
            let root = roots[rng.below(roots.len())];
            let k = rng.below(3);
            let expected = diff(&mut expected_arena, root, Var::Coord(k as u32), &mut cache);
            assert_eq!(partials.coord(&mut arena, root, k), expected, "seed {seed}");
        }
        assert_eq!(arena.len(), expected_arena.len(), "seed {seed}");
        for index in 0..arena.len() {
            let id = ExprId(index as u32);
            assert_eq!(
                arena.node(id),
                expected_arena.node(id),
                "seed {seed}, node {index}"
            );
        }
    }
}

/// One mass `m0 + x` (x a first-order state with `ẋ = g`) at `[q, 0, 0]`: `p = m q̇`, and
/// `d(p)/dt = 0` gives `m q̈ = −g q̇`.
fn sliding_accretion(arena: &mut Arena) -> (ExprId, [ExprId; 3], ExprId) {
    let m0 = arena.var(Var::Param(0));
    let x = arena.var(Var::State(0));
    let mass = arena.add(m0, x);
    let zero = arena.zero();
    let com = [arena.var(Var::Coord(0)), zero, zero];
    let rate = arena.var(Var::Param(1));
    (mass, com, rate)
}

#[test]
fn a_mass_gathered_from_rest_brakes_by_its_rate_times_the_speed() {
    use crate::symbolic::eval::{Env, eval};
    for form in [Form::Christoffel, Form::Momentum] {
        let mut arena = Arena::new();
        let (mass, com, state_rate) = sliding_accretion(&mut arena);
        let zero = arena.zero();
        let inertia = [[zero; 3]; 3];
        let omega: Vec<[ExprId; 3]> = vec![[zero; 3]];
        let elements = [MassElement {
            mass,
            com,
            inertia,
            omega_jacobian: &omega,
        }];
        let equations = derive(
            &mut arena,
            1,
            &elements,
            [zero; 3],
            &[],
            &[state_rate],
            form,
        );
        // m0 = 3 kg, ṁ = 0.5 kg/s, q̇ = 2 m/s, x = 1 kg.
        let env = Env {
            time: 0.0,
            coords: &[0.7],
            rates: &[2.0],
            states: &[1.0],
            params: &[3.0, 0.5],
        };
        let values = eval(
            &arena,
            &[equations.mass_matrix[0], equations.forcing[0]],
            &env,
        );
        assert_eq!(values, vec![4.0, -1.0], "{form:?}");
    }
}

#[test]
fn masses_free_of_states_add_no_node_for_the_states() {
    for seed in 1..=100 {
        let inputs = random_inputs(seed, seed % 2 == 0, false);
        let elements = inputs.elements();
        for form in [Form::Christoffel, Form::Momentum] {
            let mut without = inputs.arena.clone();
            let mut with = inputs.arena.clone();
            let rate = with.var(Var::Rate(0));
            without.var(Var::Rate(0));
            let a = derive(
                &mut without,
                inputs.n,
                &elements,
                inputs.gravity,
                &inputs.forces,
                &[],
                form,
            );
            let b = derive(
                &mut with,
                inputs.n,
                &elements,
                inputs.gravity,
                &inputs.forces,
                &[rate],
                form,
            );
            assert_eq!(a.forcing, b.forcing, "seed {seed}");
            assert_eq!(without.len(), with.len(), "seed {seed}");
        }
    }
}
