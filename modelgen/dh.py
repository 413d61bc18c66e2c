"""Denavit-Hartenberg kinematics of a serial chain of revolute and prismatic joints.

Maths contract (thesis Ch. 2.2-2.3, Siciliano et al.):

    A_i^{i-1}(q_i) = Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)     (2.1)
    revolute:  theta_i = q_i + theta0_i,  d_i = d0_i
    prismatic: theta_i = theta0_i,        d_i = q_i + d0_i
    T_i^0 = A_1^0 ... A_i^{i-1}                                                 (2.5)
    J = [j_1 ... j_n],  revolute j_i = [z_{i-1} x (p - p_{i-1}); z_{i-1}],
                        prismatic j_i = [z_{i-1}; 0]                            (2.10)
    boom tip acceleration  [p''; w'] = J(q) a + Jdot(q, v) v                  (2.18)

Sizes: q, v, a: n (number of joints); T: 4x4; J: 6 x n. Frame 0 is the crane base (z up).
The chain's structure (joint kinds and link twists alpha_i) is fixed when the model is generated;
the lengths a_i, d0_i and offsets theta0_i are symbols (run-time parameters).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

REVOLUTE = "revolute"
PRISMATIC = "prismatic"


@dataclass(frozen=True)
class DHChain:
    """Symbolic DH table: kinds and twists are structural, lengths and offsets symbolic.

    kinds: n joint kinds; alpha: n twists [rad] (numbers, structural);
    a, d0, theta0: n-vectors of CasADi symbols [m], [m], [rad].
    """

    kinds: tuple[str, ...]
    alpha: tuple[float, ...]
    a: ca.SX
    d0: ca.SX
    theta0: ca.SX

    @property
    def n(self) -> int:
        return len(self.kinds)


def _exact_trig(angle: float) -> tuple[float, float]:
    """cos and sin of a structural twist, exact at multiples of pi/2 so zeros vanish from the graph."""
    import math

    quarter = angle / (math.pi / 2)
    if abs(quarter - round(quarter)) < 1e-12:
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(round(quarter)) % 4]
    return math.cos(angle), math.sin(angle)


def joint_transform(chain: DHChain, i: int, qi) -> ca.SX:
    """A_i^{i-1}: homogeneous transform of joint i (0-based) at joint coordinate qi, (2.1)."""
    ca_, sa = _exact_trig(chain.alpha[i])
    if chain.kinds[i] == REVOLUTE:
        theta, d = qi + chain.theta0[i], chain.d0[i]
    else:
        theta, d = chain.theta0[i], qi + chain.d0[i]
    ct, st = ca.cos(theta), ca.sin(theta)
    a = chain.a[i]
    return ca.vertcat(
        ca.horzcat(ct, -st * ca_, st * sa, a * ct),
        ca.horzcat(st, ct * ca_, -ct * sa, a * st),
        ca.horzcat(0, sa, ca_, d),
        ca.horzcat(0, 0, 0, 1),
    )


def link_origin_in_own_frame(chain: DHChain, i: int, qi) -> ca.SX:
    """r_{i-1,i}^i = [a_i, d_i sin(alpha_i), d_i cos(alpha_i)]: O_{i-1} to O_i in frame i, (2.81)."""
    ca_, sa = _exact_trig(chain.alpha[i])
    d = qi + chain.d0[i] if chain.kinds[i] == PRISMATIC else chain.d0[i]
    return ca.vertcat(chain.a[i], d * sa, d * ca_)


def forward_kinematics(chain: DHChain, q) -> list[ca.SX]:
    """[T_0^0, T_1^0, ..., T_n^0] for joint coordinates q (size n), (2.5)-(2.6)."""
    transforms = [ca.SX.eye(4)]
    for i in range(chain.n):
        transforms.append(transforms[-1] @ joint_transform(chain, i, q[i]))
    return transforms


def boom_tip_position(chain: DHChain, q) -> ca.SX:
    """p_n^0: origin of the last frame in the base frame [m], (2.6)."""
    return forward_kinematics(chain, q)[-1][0:3, 3]


def geometric_jacobian(chain: DHChain, q) -> ca.SX:
    """J(q), 6 x n, linear rows first, (2.8)-(2.17)."""
    transforms = forward_kinematics(chain, q)
    p = transforms[-1][0:3, 3]
    columns = []
    for i in range(chain.n):
        z = transforms[i][0:3, 2]
        if chain.kinds[i] == REVOLUTE:
            columns.append(ca.vertcat(ca.cross(z, p - transforms[i][0:3, 3]), z))
        else:
            columns.append(ca.vertcat(z, ca.SX.zeros(3)))
    return ca.horzcat(*columns)


def jacobian_dot_times_v(chain: DHChain, q, v) -> ca.SX:
    """Jdot(q, v) v, 6-vector, (2.19)-(2.20): the directional derivative of J(q) v along v."""
    jv = geometric_jacobian(chain, q) @ v
    return ca.jtimes(jv, q, v)
