"""Joint friction: viscous plus smoothed Coulomb.

Maths contract (thesis (2.21), (2.36), (2.87)-(2.89)):

    tau_f,i = F_v,i v_i + F_s,i tanh(v_i / v_s)

The Coulomb term sgn(v) of (2.21) is smoothed with tanh over the speed v_s [rad/s] rather than
handled as a stick-slip event: a crane joint is always driven (cylinder, slewing drive), and a
smooth law keeps the fixed-step integrators' order. With v_s small against working speeds the
difference to sgn(v) is below the step's own error. The thesis sets F_s = 0.
"""
from __future__ import annotations

import casadi as ca


def joint_friction(velocity, viscous, coulomb, smoothing_speed):
    """Friction torques [N m] (or forces [N] on prismatic joints), one per joint."""
    return viscous * velocity + coulomb * ca.tanh(velocity / smoothing_speed)
