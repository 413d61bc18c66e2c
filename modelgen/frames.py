"""Reference frames: the vessel's motion into the crane base, the boom tip back into the n-frame.

Maths contract (thesis 2.5, (2.39)-(2.68), with the corrections listed in docs/model.md):

    n: North-East-Down, inertial, origin at the mean free surface. b: vessel body (x fore,
    y starboard, z down). 0: crane base at p_b0^b, R_b^0 = R_0^b = diag(-1, 1, -1)      (2.39)
    R_b^n(Theta) = Rz(psi) Ry(theta) Rx(phi),  d/dt R_b^n = R_b^n S(w_nb^b)            (2.46), (2.49)
    w0 = R_b^0 w_nb^b,  dw0 = R_b^0 dw_nb^b                                             (2.53)-(2.54)
    a0 = R_b^0 (dv^b + w x v^b + dw x p_b0^b + w x (w x p_b0^b))                       (2.55) corrected
    g0 = R_b^0 R_n^b g^n,  g^n = [0, 0, g]                                              (2.56)-(2.57)
    h0 = R_b^0 R_n^b f_boom^n                                                           (2.58)
    r = p_b0^b + R_0^b p3^0
    p3^n   = p^n + R_b^n r                                                              (2.62)
    p3'^n  = R_b^n (v + w x r + R_0^b p3'^0)                                            (2.65)
    p3''^n = R_b^n (dv + w x v + dw x r + w x (w x r) + 2 w x R_0^b p3'^0 + R_0^b p3''^0)  (2.68)

(2.55) in the thesis drops w x v and the lever arm p_b0 of the crane base: the base frame's
origin, 12 m above the b-frame origin, accelerates with the vessel's rotation. Vessel inputs:
Theta = [phi, theta, psi] [rad], w = w_nb^b [rad/s], dw [rad/s^2], p^n [m], v = v^b [m/s], dv [m/s^2].
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .rnea import BaseMotion

R_B0 = ca.DM([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])

VESSEL_CHANNELS = (
    ("roll", "rad"), ("pitch", "rad"), ("yaw", "rad"),
    ("roll_rate", "rad/s"), ("pitch_rate", "rad/s"), ("yaw_rate", "rad/s"),
    ("roll_acc", "rad/s^2"), ("pitch_acc", "rad/s^2"), ("yaw_acc", "rad/s^2"),
    ("north", "m"), ("east", "m"), ("down", "m"),
    ("surge_vel", "m/s"), ("sway_vel", "m/s"), ("heave_vel", "m/s"),
    ("surge_acc", "m/s^2"), ("sway_acc", "m/s^2"), ("heave_acc", "m/s^2"),
)
"""Vessel motion inputs (Theta, w_nb^b, dw_nb^b, p^n, v^b, dv^b), names prefixed 'vessel_'."""


@dataclass(frozen=True)
class VesselMotion:
    """Symbolic vessel motion, split from the 18 vessel input channels."""

    euler: ca.SX
    angular_velocity: ca.SX
    angular_acceleration: ca.SX
    position: ca.SX
    velocity: ca.SX
    acceleration: ca.SX

    @staticmethod
    def from_vector(u: ca.SX) -> "VesselMotion":
        return VesselMotion(u[0:3], u[3:6], u[6:9], u[9:12], u[12:15], u[15:18])


def rotation_b_to_n(euler) -> ca.SX:
    """R_b^n(Theta), zyx convention, (2.46)."""
    phi, theta, psi = euler[0], euler[1], euler[2]
    cph, sph, cth, sth, cps, sps = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta), ca.cos(psi), ca.sin(psi)
    return ca.vertcat(
        ca.horzcat(cps * cth, -sps * cph + cps * sth * sph, sps * sph + cps * cph * sth),
        ca.horzcat(sps * cth, cps * cph + sph * sth * sps, -cps * sph + sth * sps * cph),
        ca.horzcat(-sth, cth * sph, cth * cph),
    )


def base_motion(vessel: VesselMotion, base_position_b, gravity) -> BaseMotion:
    """Crane base inputs (w0, dw0, a0 - g0) in frame 0, (2.53)-(2.57) with (2.55) corrected."""
    w, dw, r = vessel.angular_velocity, vessel.angular_acceleration, base_position_b
    a_base_b = (vessel.acceleration + ca.cross(w, vessel.velocity)
                + ca.cross(dw, r) + ca.cross(w, ca.cross(w, r)))
    g_n = ca.vertcat(0, 0, gravity)
    g_b = rotation_b_to_n(vessel.euler).T @ g_n
    return BaseMotion(R_B0 @ w, R_B0 @ dw, R_B0 @ (a_base_b - g_b))


def force_n_to_base(vessel: VesselMotion, force_n) -> ca.SX:
    """h0 = R_b^0 R_n^b f^n, (2.58)."""
    return R_B0 @ (rotation_b_to_n(vessel.euler).T @ force_n)


def boom_tip_in_n(vessel: VesselMotion, base_position_b, p0, v0, a0):
    """Boom tip position, velocity, acceleration in the n-frame from frame-0 values, (2.62)-(2.68)."""
    w, dw = vessel.angular_velocity, vessel.angular_acceleration
    r_nb = rotation_b_to_n(vessel.euler)
    r = base_position_b + R_B0 @ p0
    v_rel = R_B0 @ v0
    position = vessel.position + r_nb @ r
    velocity = r_nb @ (vessel.velocity + ca.cross(w, r) + v_rel)
    acceleration = r_nb @ (vessel.acceleration + ca.cross(w, vessel.velocity) + ca.cross(dw, r)
                           + ca.cross(w, ca.cross(w, r)) + 2 * ca.cross(w, v_rel) + R_B0 @ a0)
    return position, velocity, acceleration


def base_reaction_b(base_position_b, force_on_link1_0, moment_on_link1_0):
    """Force and moment the crane exerts on the vessel, in the b-frame, the moment about the b-origin.

    The base exerts (f_1^0, mu_1^0 about O_0) on link 1; the crane exerts the opposite on the
    vessel. Moved from O_0 to the b-frame origin: M_b = M_0 + p_b0 x F.
    """
    force_b = -(R_B0 @ force_on_link1_0)
    moment_base_b = -(R_B0 @ moment_on_link1_0)
    return force_b, moment_base_b + ca.cross(base_position_b, force_b)
