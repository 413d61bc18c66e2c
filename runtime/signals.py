"""Timed input signals of a scenario: held values with steps, ramps and smoothed steps; harmonics.

Contract: a Signal evaluates on an array of times, vectorised, and lists its discontinuities.

    Schedule: u(t) = u0 until the first change; a change {t, value, ramp | smooth} moves the
      signal from its value at t to `value`: at once (a step), linearly over `ramp` seconds, or
      over `smooth` seconds along the C1 smoothstep 3s^2 - 2s^3 (the thesis's smoothed steps).
      side="left" evaluates the left limit, for the last stage of a step ending at a jump.
    Harmonic: u(t) = offset + sum_k a_k sin(w_k t + phi_k), with exact first and second
      derivatives (prescribed vessel motion).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError


@dataclass
class Schedule:
    initial: float = 0.0
    changes: list[tuple[float, float, str, float]] = field(default_factory=list)  # (t, value, shape, duration)

    def __post_init__(self):
        times = [c[0] for c in self.changes]
        if times != sorted(times):
            raise InputError("schedule", times, "changes in increasing order of time")

    def breakpoints(self) -> list[float]:
        return [c[0] for c in self.changes if c[2] == "step"]

    def evaluate(self, t: np.ndarray, side: str = "right") -> np.ndarray:
        t = np.asarray(t, dtype=float)
        out = np.full(t.shape, float(self.initial))
        for start, target, shape, duration in self.changes:
            before = out.copy()
            if shape == "step":
                after = t > start if side == "left" else t >= start
                out = np.where(after, target, before)
            else:
                s = np.clip((t - start) / duration, 0.0, 1.0)
                weight = s if shape == "ramp" else s * s * (3.0 - 2.0 * s)
                out = before + weight * (target - before)
        return out


@dataclass
class Harmonic:
    offset: float = 0.0
    components: list[tuple[float, float, float]] = field(default_factory=list)  # (amplitude, omega, phase)

    def breakpoints(self) -> list[float]:
        return []

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        value, rate, acc = np.full(t.shape, float(self.offset)), np.zeros(t.shape), np.zeros(t.shape)
        for amplitude, omega, phase in self.components:
            arg = omega * t + phase
            value += amplitude * np.sin(arg)
            rate += amplitude * omega * np.cos(arg)
            acc -= amplitude * omega ** 2 * np.sin(arg)
        return value, rate, acc

    def evaluate(self, t: np.ndarray, side: str = "right") -> np.ndarray:
        return self.derivatives(t)[0]
