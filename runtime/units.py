"""Units accepted in parameter and scenario files, and their conversion to SI.

Contract: to_si(value, unit, dimension, key) -> value in SI; the unit must be one listed for
the dimension, else InputError naming the key, the unit and the allowed ones. A value written
as "25 MPa" (a string) carries its own unit; a bare number takes the file's unit for the key.
"""
from __future__ import annotations

import math
import re

from .errors import InputError

UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3},
    "angle": {"rad": 1.0, "deg": math.pi / 180},
    "angular_rate": {"rad/s": 1.0, "deg/s": math.pi / 180, "rpm": 2 * math.pi / 60},
    "angular_acceleration": {"rad/s^2": 1.0, "deg/s^2": math.pi / 180},
    "mass": {"kg": 1.0, "t": 1e3},
    "force": {"N": 1.0, "kN": 1e3, "MN": 1e6},
    "force_rate": {"N/s": 1.0, "kN/s": 1e3, "MN/s": 1e6},
    "torque": {"N m": 1.0, "kN m": 1e3, "MN m": 1e6},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "bar": 1e5},
    "linear_density": {"kg/m": 1.0},
    "rate": {"1/s": 1.0},
    "linear_damping": {"N s/m": 1.0, "kN s/m": 1e3},
    "power": {"W": 1.0, "kW": 1e3, "MW": 1e6},
    "area": {"m^2": 1.0, "cm^2": 1e-4},
    "volume": {"m^3": 1.0, "L": 1e-3},
    "density": {"kg/m^3": 1.0},
    "kinematic_viscosity": {"m^2/s": 1.0, "cSt": 1e-6},
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "frequency": {"rad/s": 1.0, "Hz": 2 * math.pi},
    "speed": {"m/s": 1.0, "mm/s": 1e-3},
    "energy": {"J": 1.0, "kJ": 1e3, "MJ": 1e6},
    "acceleration": {"m/s^2": 1.0},
    "rotational_damping": {"N m s/rad": 1.0},
    "moment_of_inertia": {"kg m^2": 1.0},
    "dimensionless": {"1": 1.0, "%": 0.01},
}

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def to_si(value: float, unit: str, dimension: str, key: str) -> float:
    allowed = UNITS[dimension]
    if unit not in allowed:
        raise InputError(key, unit, f"a unit of {dimension.replace('_', ' ')}: {', '.join(allowed)}",
                         what="unit")
    return value * allowed[unit]


def parse_quantity(text: str, key: str) -> tuple[float, str | None]:
    """'25 MPa' -> (25.0, 'MPa'); '3' -> (3.0, None)."""
    match = _QUANTITY.match(text)
    if not match:
        raise InputError(key, text, "a number, optionally followed by a unit (e.g. 25 MPa)")
    return float(match.group(1)), (match.group(2) or None)
