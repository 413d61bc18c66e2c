"""Independent Euler-Lagrange reference dynamics of a DH chain, derived with sympy.

Nothing here uses cranesim: the forward kinematics, the velocities and the energies are derived
from the DH table alone. For a base that does not rotate, with a constant "effective gravity"
(the base frame may translate with constant acceleration a0; g_eff = g0 - a0, all in frame 0):

    T = sum_i 1/2 m_i |dp_Ci/dt|^2 + 1/2 W_i^T I_i W_i,   S(W_i) = R_i^T dR_i/dt  (body rate, frame i)
    V = -sum_i m_i g_eff . p_Ci
    B(q) = d^2 T / dv^2 = sum_i m_i Jv_i^T Jv_i + Jb_i^T I_i Jb_i
    (C(q, v) v)_i = sum_jk (dB_ij/dq_k - 1/2 dB_jk/dq_i) v_j v_k        (Christoffel symbols)
    g_i(q) = dV/dq_i

so that tau = B a + C v + g (no tip force).

To keep the symbolic expressions small, every quantity is an exact polynomial (sympy sparse
polynomial ring) in c_i = cos(theta_i), s_i = sin(theta_i) of the revolute joints and in the
prismatic joint coordinates x_i = q_i, reduced to its normal form modulo s_i^2 + c_i^2 - 1
(a Groebner basis: the leading terms s_i^2 are coprime), and d/dq_i = c_i d/ds_i - s_i d/dc_i.
"""
from __future__ import annotations

import math

import numpy as np
from sympy import RR
from sympy.polys.orderings import lex
from sympy.polys.rings import ring


class LagrangeDynamics:
    """Numerical B(q), g(q) and C(q, v) v + g(q) from the Lagrangian of a DH chain.

    kinds: "revolute"/"prismatic"; alpha, a, d0, theta0: floats (standard DH,
    A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)); masses: floats; coms: 3-vectors r_{i,Ci}^i;
    inertias: 3x3 about C_i in frame i; g_eff: 3-vector in frame 0.
    """

    def __init__(self, kinds, alpha, a, d0, theta0, masses, coms, inertias, g_eff):
        n = len(kinds)
        self.n, self.kinds, self.theta0 = n, tuple(kinds), np.asarray(theta0, dtype=float)
        names = []
        for i, kind in enumerate(kinds):
            if kind == "revolute":
                names += [f"s{i}", f"c{i}"]
            elif kind == "prismatic":
                names += [f"x{i}"]
            else:
                raise ValueError(kind)
        ring_, *gens = ring(",".join(names), RR, lex)
        self._ring = ring_
        gen = {name: gens[k] for k, name in enumerate(names)}
        self._gen_names = names
        basis = [gen[f"s{i}"] ** 2 + gen[f"c{i}"] ** 2 - 1 for i in range(n) if kinds[i] == "revolute"]

        def reduce(p):
            return p.rem(basis) if basis else p

        def const(x):
            return ring_(float(x))

        def matmul(x, y):
            rows, inner, cols = len(x), len(y), len(y[0])
            return [[reduce(sum((x[r][k] * y[k][c] for k in range(inner)), ring_.zero)) for c in range(cols)]
                    for r in range(rows)]

        def transpose(x):
            return [list(col) for col in zip(*x)]

        def d_dq(p, k):
            if kinds[k] == "revolute":
                s, c = gen[f"s{k}"], gen[f"c{k}"]
                return reduce(c * p.diff(s) - s * p.diff(c))
            return p.diff(gen[f"x{k}"])

        transform = [[const(1.0 if r == c else 0.0) for c in range(4)] for r in range(4)]
        inertia_matrix = [[ring_.zero] * n for _ in range(n)]
        potential = ring_.zero
        for i in range(n):
            if kinds[i] == "revolute":
                ct, st, d = gen[f"c{i}"], gen[f"s{i}"], const(d0[i])
            else:
                ct, st = const(math.cos(theta0[i])), const(math.sin(theta0[i]))
                d = gen[f"x{i}"] + float(d0[i])
            cal, sal = const(math.cos(alpha[i])), const(math.sin(alpha[i]))
            ai = const(a[i])
            z = ring_.zero
            one = const(1.0)
            dh_matrix = [[ct, -st * cal, st * sal, ai * ct],
                         [st, ct * cal, -ct * sal, ai * st],
                         [z, sal, cal, d],
                         [z, z, z, one]]
            transform = matmul(transform, dh_matrix)
            rot = [row[0:3] for row in transform[0:3]]
            com = [float(x) for x in coms[i]]
            p_c = [reduce(transform[r][3] + sum((rot[r][k] * com[k] for k in range(3)), ring_.zero)) for r in range(3)]
            jac_v = [[d_dq(p_c[r], k) for k in range(n)] for r in range(3)]
            rot_t = transpose(rot)
            jac_b = [[ring_.zero] * n for _ in range(3)]
            for k in range(n):
                skew = matmul(rot_t, [[d_dq(rot[r][c], k) for c in range(3)] for r in range(3)])
                vee = [(skew[2][1] - skew[1][2]) * 0.5, (skew[0][2] - skew[2][0]) * 0.5,
                       (skew[1][0] - skew[0][1]) * 0.5]
                for r in range(3):
                    jac_b[r][k] = vee[r]
            inertia = [[const(x) for x in row] for row in np.asarray(inertias[i], dtype=float)]
            m = float(masses[i])
            rotational = matmul(transpose(jac_b), matmul(inertia, jac_b))
            for r in range(n):
                for c in range(n):
                    translational = sum((jac_v[k][r] * jac_v[k][c] for k in range(3)), ring_.zero)
                    inertia_matrix[r][c] = reduce(inertia_matrix[r][c] + m * translational + rotational[r][c])
            potential = potential - m * sum((p_c[r] * float(g_eff[r]) for r in range(3)), ring_.zero)

        d_inertia = [[[d_dq(inertia_matrix[r][c], k) for c in range(n)] for r in range(n)] for k in range(n)]
        gravity = [d_dq(potential, k) for k in range(n)]
        self._B = [[self._compile(p) for p in row] for row in inertia_matrix]
        self._dB = [[[self._compile(p) for p in row] for row in mat] for mat in d_inertia]
        self._g = [self._compile(p) for p in gravity]

    def _compile(self, poly):
        terms = poly.terms()
        if not terms:
            return (np.zeros((0, len(self._gen_names)), dtype=int), np.zeros(0))
        exponents = np.array([monom for monom, _ in terms], dtype=int)
        coefficients = np.array([float(coeff) for _, coeff in terms])
        return exponents, coefficients

    def _point(self, q):
        values = []
        for i, kind in enumerate(self.kinds):
            if kind == "revolute":
                theta = float(q[i]) + self.theta0[i]
                values += [math.sin(theta), math.cos(theta)]
            else:
                values += [float(q[i])]
        return np.array(values)

    @staticmethod
    def _eval(compiled, point):
        exponents, coefficients = compiled
        if coefficients.size == 0:
            return 0.0
        return float(coefficients @ np.prod(point[None, :] ** exponents, axis=1))

    def inertia(self, q) -> np.ndarray:
        x = self._point(q)
        return np.array([[self._eval(p, x) for p in row] for row in self._B])

    def gravity(self, q) -> np.ndarray:
        x = self._point(q)
        return np.array([self._eval(p, x) for p in self._g])

    def coriolis_times_v(self, q, v) -> np.ndarray:
        x = self._point(q)
        v = np.asarray(v, dtype=float)
        # dB[k][i][j] = dB_ij / dq_k
        db = np.array([[[self._eval(p, x) for p in row] for row in mat] for mat in self._dB])
        first = np.einsum("kij,j,k->i", db, v, v)
        second = 0.5 * np.einsum("ijk,j,k->i", db, v, v)
        return first - second

    def nonlinear(self, q, v) -> np.ndarray:
        """C(q, v) v + g(q)."""
        return self.coriolis_times_v(q, v) + self.gravity(q)
