"""Single-rod hydraulic cylinder on a luffing joint: piston geometry, chamber pressures, joint torque.

Maths contract (thesis 3.4-3.7, (3.20)-(3.46)):

    c = q + c_off   (c_off = pi/2 - k - l for joint 2, pi - k - l for joint 3)   (3.34)-(3.35), (3.49)-(3.50)
    P = sqrt(K^2 + L^2 - 2 K L cos c),  x_p = P - L_rod                            (3.33), (3.36)
    x_p' = (L K sin c / P) q'                                                      (3.37)
    V1 = V_d1 + A1 x_p,  V2 = V_d2 + A2 (x_s - x_p)                                 (3.25)-(3.26) corrected
    p1' = beta / V1 (-C_im (p1 - p2) - C_em p1 - A1 x_p' + q1)                      (3.20)
    p2' = beta / V2 (-C_im (p2 - p1) - C_em p2 + A2 x_p' + q2)                      (3.21)
    F = -B_p x_p' + A1 p1 - A2 p2                                                   (3.32)
    tau = (L K sin c / P) F                                                         (3.40)

The dead volumes V_d1, V_d2 [m^3] (hoses, end caps) keep (3.20)-(3.21) finite at the stroke
ends, where the thesis's V10 = 0 makes them singular. B_p is the viscous coefficient already
scaled by the leakage factor alpha (B.7).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca


@dataclass(frozen=True)
class CylinderGeometry:
    """K, L [m], c_off [rad], L_rod [m], x_s [m], l_b [m] (symbols)."""

    k_arm: ca.SX
    l_arm: ca.SX
    angle_offset: ca.SX
    rod_length: ca.SX
    stroke: ca.SX
    buffer_length: ca.SX

    def cylinder_length(self, q):
        """P [m], distance between the attachment points, (3.33)."""
        c = q + self.angle_offset
        return ca.sqrt(self.k_arm ** 2 + self.l_arm ** 2 - 2 * self.k_arm * self.l_arm * ca.cos(c))

    def moment_arm(self, q):
        """dx_p/dq = L K sin(c) / P [m], the map of (3.37) and (3.40)."""
        c = q + self.angle_offset
        return self.l_arm * self.k_arm * ca.sin(c) / self.cylinder_length(q)

    def piston_position(self, q):
        """x_p [m], (3.36)."""
        return self.cylinder_length(q) - self.rod_length

    def upper_buffer_guard(self, q):
        """> 0 inside the buffer zone at the extended end: x_p - (x_s - l_b) [m], (3.46)."""
        return self.piston_position(q) - (self.stroke - self.buffer_length)

    def lower_buffer_guard(self, q):
        """> 0 inside the buffer zone at the retracted end: l_b - x_p [m], (3.45)."""
        return self.buffer_length - self.piston_position(q)


@dataclass(frozen=True)
class CylinderChambers:
    """A1, A2 [m^2], V_d1, V_d2 [m^3], beta [Pa], C_im, C_em [m^3/(s Pa)], B_p [N s/m] (symbols)."""

    area_piston: ca.SX
    area_annulus: ca.SX
    dead_volume_piston_side: ca.SX
    dead_volume_rod_side: ca.SX
    bulk_modulus: ca.SX
    internal_leakage: ca.SX
    external_leakage: ca.SX
    viscous_friction: ca.SX

    def volumes(self, geometry: CylinderGeometry, piston_position):
        """(V1, V2) [m^3]."""
        return (self.dead_volume_piston_side + self.area_piston * piston_position,
                self.dead_volume_rod_side + self.area_annulus * (geometry.stroke - piston_position))

    def pressure_rates(self, geometry: CylinderGeometry, q, dq, p1, p2, q1, q2):
        """(p1', p2') [Pa/s], (3.20)-(3.21)."""
        x_p = geometry.piston_position(q)
        v_p = geometry.moment_arm(q) * dq
        v1, v2 = self.volumes(geometry, x_p)
        dp1 = self.bulk_modulus / v1 * (-self.internal_leakage * (p1 - p2) - self.external_leakage * p1
                                        - self.area_piston * v_p + q1)
        dp2 = self.bulk_modulus / v2 * (-self.internal_leakage * (p2 - p1) - self.external_leakage * p2
                                        + self.area_annulus * v_p + q2)
        return dp1, dp2

    def rod_force(self, geometry: CylinderGeometry, q, dq, p1, p2):
        """F [N] pushing the rod out, (3.32)."""
        v_p = geometry.moment_arm(q) * dq
        return -self.viscous_friction * v_p + self.area_piston * p1 - self.area_annulus * p2

    def joint_torque(self, geometry: CylinderGeometry, q, dq, p1, p2):
        """tau [N m] on the joint, (3.40)."""
        return geometry.moment_arm(q) * self.rod_force(geometry, q, dq, p1, p2)
