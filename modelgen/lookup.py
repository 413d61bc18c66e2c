"""Piecewise-linear lookup tables in CasADi expressions.

Contract: piecewise_linear(x, breakpoints, values) = linear interpolation of `values` (symbols:
run-time parameters) over the increasing `breakpoints` (numbers: structural), held constant
beyond both ends. A geometry's hydrodynamic coefficients are such tables in non-dimensional
submergence (thesis 4.4, 7.8), so that a new geometry needs new tables, not new code.
"""
from __future__ import annotations

import casadi as ca


def piecewise_linear(x, breakpoints: list[float], values) -> ca.SX:
    if len(breakpoints) < 2 or any(b >= c for b, c in zip(breakpoints, breakpoints[1:])):
        raise ValueError(f"breakpoints {breakpoints}: at least two, strictly increasing")
    result = values[0]
    for k in range(len(breakpoints) - 1):
        x0, x1 = breakpoints[k], breakpoints[k + 1]
        segment = values[k] + (values[k + 1] - values[k]) * (x - x0) / (x1 - x0)
        result = ca.if_else(x >= x0, segment, result)
    return ca.if_else(x >= breakpoints[-1], values[len(breakpoints) - 1], result)
