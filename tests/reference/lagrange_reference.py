"""Reference values for tests/reference.rs, derived independently of emtm with SymPy.

Each model is written with explicit rotation matrices, angular velocity from R^T dR/dt, kinetic
energy from the velocities, and the Lagrange equations of the 2nd kind by differentiating T:

    M_ij = d2T / du_i du_j,   f_i = Q_i - dV/dq_i - d/dt(dT/du_i)|_(q''=0) + dT/dq_i.

Run `python3 tests/reference/lagrange_reference.py` (needs sympy) to print the values.
"""
import sympy as sp


def rot_x(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def rot_y(a):
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def rot_z(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def vec(*a):
    return sp.Matrix(a)


def report(name, q, u, T, V, Q, state, V_reported=None):
    """V enters f; V_reported (default V) is the potential emtm reports, which also counts the
    springs whose forces are already in Q."""
    def dt(e):
        return sum(sp.diff(e, qq) * uu for qq, uu in zip(q, u))

    n = len(q)
    M = sp.Matrix(n, n, lambda i, j: sp.diff(T, u[i], u[j]))
    f = [Q[i] - sp.diff(V, q[i]) - dt(sp.diff(T, u[i])) + sp.diff(T, q[i]) for i in range(n)]
    s = dict(zip(q + u, state))
    print(name)
    print("  M =", [[sp.N(M[i, j].subs(s), 17) for j in range(n)] for i in range(n)])
    print("  f =", [sp.N(x.subs(s), 17) for x in f])
    V_reported = V if V_reported is None else V_reported
    print("  T =", sp.N(T.subs(s), 17), " V =", sp.N(V_reported.subs(s), 17))


def body_terms(q, u, bodies):
    def dt(e):
        return sum((e.diff(qq) * uu for qq, uu in zip(q, u)), sp.zeros(*e.shape))

    T = 0
    for m, r, R, I in bodies:
        v = dt(r)
        W = R.T * dt(R)
        w = vec(W[2, 1], W[0, 2], W[1, 0])
        T += sp.Rational(1, 2) * (m * v.dot(v) + (w.T * I * w)[0])
    return T


g = vec(0, 0, -9.81)

# SpatialArm
q1, q2, u1, u2 = sp.symbols("q1 q2 u1 u2")
R1 = rot_z(q1)
R2 = R1 * rot_x(q2)
o2 = R1 * vec(sp.Rational(6, 10), 0, 0)
r1 = R1 * vec(sp.Rational(3, 10), 0, 0)
r2 = o2 + R2 * vec(0, sp.Rational(5, 10), sp.Rational(2, 10))
I1 = sp.diag(0.1, 0.2, 0.3)
I2 = sp.Matrix([[0.05, 0.01, 0], [0.01, 0.07, 0], [0, 0, 0.04]])
T = body_terms([q1, q2], [u1, u2], [(2, r1, R1, I1), (1, r2, R2, I2)])
V = -(2 * g.dot(r1) + 1 * g.dot(r2))
report("SpatialArm", [q1, q2], [u1, u2], T, V, [0, 0], [0.4, 0.7, 1.3, -0.8])

# SliderArm
q1, q2, q3, u1, u2, u3 = sp.symbols("q1 q2 q3 u1 u2 u3")
q, u = [q1, q2, q3], [u1, u2, u3]
R1 = rot_y(q1)
R2 = R1
R3 = R2 * rot_y(q3)
o1 = vec(0, 0, 0)
o2 = o1 + R1 * (vec(0.5, 0, 0) + q2 * vec(1, 0, 0))
o3 = o2 + R2 * vec(0, 0, -0.2)
r1 = o1 + R1 * vec(0.3, 0, 0.1)
r2 = o2 + R2 * vec(0.1, 0, 0)
r3 = o3 + R3 * vec(0, 0.1, -0.4)
I1 = sp.diag(0.1, 0.2, 0.3)
I2 = sp.diag(0.02, 0.03, 0.04)
I3 = sp.Matrix([[0.05, 0.01, 0], [0.01, 0.07, 0], [0, 0, 0.04]])
T = body_terms(q, u, [(2, r1, R1, I1), (1.5, r2, R2, I2), (1, r3, R3, I3)])
Vg = -(2 * g.dot(r1) + 1.5 * g.dot(r2) + 1 * g.dot(r3))
tip = o3 + R3 * vec(0.2, 0, -0.5)
anchor = vec(1, 0.2, 0.5)
p = o1 + R1 * vec(0.1, 0, 0.2)
Ls = sp.sqrt((tip - anchor).dot(tip - anchor))
La = sp.sqrt((tip - p).dot(tip - p))
Ls_rate = sum(sp.diff(Ls, qq) * uu for qq, uu in zip(q, u))
tension = 100 * (Ls - 0.3) + 5 * Ls_rate
Q = [-tension * sp.diff(Ls, qq) + 20 * sp.diff(La, qq) for qq in q]
Q[1] += 3 - 2 * u2
Q[2] += 1.5
# The potential energy reported includes the spring's 1/2 k (L - L0)^2.
report("SliderArm", q, u, T, Vg, Q, [0.4, 0.1, -0.6, 1.3, -0.8, 0.5], Vg + 50 * (Ls - 0.3) ** 2)

# OrientedArm: R_child = R_parent · Rot(axis, q) · R0 for a joint with orientation R0.
q1, q2, u1, u2 = sp.symbols("q1 q2 u1 u2")
q, u = [q1, q2], [u1, u2]
R_base = rot_z(q1)
R0_arm = rot_y(sp.pi / 6)
R_arm = R_base * rot_x(q2) * R0_arm
R0_tool = rot_x(sp.pi / 2) * rot_z(sp.pi / 12)
R_tool = R_arm * R0_tool
o_arm = R_base * vec(0.2, 0, 0.5)
o_tool = o_arm + R_arm * vec(0.8, 0, 0)
r_base = R_base * vec(0.1, 0, 0.2)
r_arm = o_arm + R_arm * vec(0.4, 0.05, 0)
r_tool = o_tool + R_tool * vec(0, 0.1, -0.05)
I_base = sp.diag(0.2, 0.25, 0.1)
I_arm = sp.Matrix([[0.02, 0.003, 0], [0.003, 0.1, 0.001], [0, 0.001, 0.11]])
I_tool = sp.diag(0.004, 0.003, 0.002)
T = body_terms(q, u, [(3, r_base, R_base, I_base), (2, r_arm, R_arm, I_arm), (0.5, r_tool, R_tool, I_tool)])
V = -(3 * g.dot(r_base) + 2 * g.dot(r_arm) + 0.5 * g.dot(r_tool))
report("OrientedArm", q, u, T, V, [0, 0], [0.3, -0.5, 0.9, 1.4])
