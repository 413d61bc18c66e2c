"""Figures like the thesis's (Ch. 7): joint angles, pistons and spools, chamber pressures, energy.

Contract: plot_result(result, scenario, directory) -> list of PNG paths. Each figure is drawn
only when the model has its channels; angles are shown in degrees, pressures in MPa, forces
in kN, as the thesis plots them.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the non-interactive backend)

from .scenario import Scenario  # noqa: E402
from .simulator import Result  # noqa: E402


def _event_lines(ax, result: Result) -> None:
    for event in result.events:
        ax.axvline(event["t"], color="0.75", lw=0.6, zorder=0)


def _figure(rows: int, title: str):
    fig, axes = plt.subplots(rows, 1, figsize=(8, 2.4 * rows + 0.6), sharex=True, squeeze=False)
    fig.suptitle(title, fontsize=10)
    return fig, axes[:, 0]


def _save(fig, path: Path) -> Path:
    fig.axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_result(result: Result, scenario: Scenario, directory: Path) -> list[Path]:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    names = set(result.names)
    title = f"{scenario.name}: {scenario.title}"
    paths = []
    joints = sorted(n for n in names if n[0] == "q" and n[1:].isdigit())

    fig, axes = _figure(len(joints), title)
    for ax, name in zip(axes, joints):
        ax.plot(result.t, [math.degrees(v) for v in result[name]], lw=1.2)
        ax.set_ylabel(f"{name} [deg]")
        ax.grid(alpha=0.3)
        _event_lines(ax, result)
    paths.append(_save(fig, directory / "joint_angles.png"))

    cylinders = sorted(n.split("_j")[1] for n in names if n.startswith("x_p_j"))
    if cylinders:
        fig, axes = _figure(2 * len(cylinders), title)
        for k, j in enumerate(cylinders):
            ax = axes[2 * k]
            ax.plot(result.t, result[f"x_p_j{j}"], lw=1.2, label="piston")
            ax.set_ylabel(f"x_p joint {j} [m]")
            ax.grid(alpha=0.3)
            _event_lines(ax, result)
            ax = axes[2 * k + 1]
            ax.plot(result.t, result[f"spool_j{j}"], lw=1.2, label="spool")
            ax.plot(result.t, result[f"spool_ref_j{j}"], lw=0.8, ls="--", label="reference after latch")
            ax.set_ylabel(f"spool joint {j} [-]")
            ax.legend(fontsize=7, loc="upper right")
            ax.grid(alpha=0.3)
        paths.append(_save(fig, directory / "pistons.png"))

        fig, axes = _figure(len(cylinders), title)
        for ax, j in zip(axes, cylinders):
            ax.plot(result.t, result[f"p1_j{j}"] / 1e6, lw=1.0, label="chamber 1 (piston side)")
            ax.plot(result.t, result[f"p2_j{j}"] / 1e6, lw=1.0, label="chamber 2 (rod side)")
            supply = scenario.parameters.values.get(f"cyl{j}.supply_pressure")
            if supply:
                ax.axhline(supply / 1e6, color="k", lw=0.6, ls=":", label="supply pressure")
            ax.set_ylabel(f"joint {j} [MPa]")
            ax.legend(fontsize=7, loc="upper right")
            ax.grid(alpha=0.3)
            _event_lines(ax, result)
        paths.append(_save(fig, directory / "pressures.png"))

    fig, axes = _figure(3, title)
    axes[0].plot(result.t, result["z_boom_tip"], lw=1.2)
    axes[0].set_ylabel("boom tip height [m]")
    axes[1].plot(result.t, result["tip_load_down"] / 1e3, lw=1.2)
    axes[1].set_ylabel("tip load [kN]")
    axes[2].plot(result.t, result["mechanical_energy"] / 1e6, lw=1.2)
    axes[2].set_ylabel("mech. energy [MJ]")
    for ax in axes:
        ax.grid(alpha=0.3)
    paths.append(_save(fig, directory / "boom_tip_energy.png"))

    fig, axes = _figure(2, title)
    for axis in "xyz":
        axes[0].plot(result.t, result[f"base_force_{axis}"] / 1e3, lw=1.0, label=axis)
        axes[1].plot(result.t, result[f"base_moment_{axis}"] / 1e3, lw=1.0, label=axis)
    axes[0].set_ylabel("force on vessel [kN]")
    axes[1].set_ylabel("moment on vessel [kN m]")
    for ax in axes:
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    paths.append(_save(fig, directory / "base_reaction.png"))
    return paths
