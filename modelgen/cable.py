"""The hoisting cable: elastic with internal damping, slack, buoyancy, half its mass at each end.

Maths contract (thesis 4.4.3, 4.5, 4.7, 4.8; corrections in docs/model.md), z up:

    dL = z_b - z_l - L_c,   dL' = z_b' - z_l' - L_c'                         (4.3); (4.42) corrected
    k = E A_c / L_c,  d = zeta_c sqrt(2 E A_c rho_c)                         (4.41), (4.46)-(4.47)
    F_hook = max(0, k dL + d dL')  when taut, 0 when slack (a cable cannot push)   (4.48)-(4.49), (4.54)
    L_cs = min(max(0, z_w - z_l), L_c),  L_cs,load = min(L_cs, L_c/2),  L_cs,boom = L_cs - L_cs,load
                                                                             (4.33)-(4.38), (4.34) corrected
    F_boom = rho_c L_c (g + z_b'' - L_c'') / 2 - rho_w A_c L_cs,boom g + F_hook      (4.55)
    F_hook,static = (M_l + rho_c L_c / 2 - rho_w (Omega + A_c L_cs,load)) g          (4.61)
    F_boom,static = (M_l + rho_c L_c - rho_w (Omega + A_c L_cs)) g                    (4.65)

(4.42) damps z_b' - z_l' only; the cable stretches at dL' = z_b' - z_l' - L_c', so paying out
at the speed the load sinks would be damped as if the cable were stretching. The taut/slack
switch is a hybrid mode of the payload module (guards dL and k dL + d dL').
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca


@dataclass(frozen=True)
class Cable:
    area: ca.SX
    youngs_modulus: ca.SX
    mass_per_length: ca.SX
    damping_ratio: ca.SX

    def stiffness(self, length):
        return self.youngs_modulus * self.area / length

    def damping(self):
        return self.damping_ratio * ca.sqrt(2 * self.youngs_modulus * self.area * self.mass_per_length)

    def spring_damper(self, length, elongation, elongation_rate):
        """k dL + d dL' [N]: the tension of a taut cable, (4.41)-(4.42)."""
        return self.stiffness(length) * elongation + self.damping() * elongation_rate


def submerged_lengths(z_wave, z_load, length):
    """(L_cs, L_cs,load, L_cs,boom) [m], (4.34)-(4.38)."""
    submerged = ca.fmin(ca.fmax(0, z_wave - z_load), length)
    load_part = ca.fmin(submerged, 0.5 * length)
    return submerged, load_part, submerged - load_part
