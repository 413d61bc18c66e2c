"""Writing a run's results: timeseries.csv, events.csv and summary.json.

Contract: write_results(result, scenario, directory) writes
    timeseries.csv   column t [s], then every output channel in SI (pandas.read_csv loads it);
    events.csv       t, event, mode, value for each discrete transition;
    summary.json     scenario, model, status and message, run statistics, the unit of every
                     channel, and per channel its initial, final, minimum and maximum value.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .scenario import Scenario
from .simulator import Result


def channel_summary(result: Result) -> dict:
    summary = {}
    for index, name in enumerate(result.names):
        column = result.y[:, index]
        finite = column[np.isfinite(column)]
        if finite.size == 0:
            continue
        summary[name] = {"unit": result.units[name], "initial": float(finite[0]), "final": float(finite[-1]),
                         "min": float(finite.min()), "max": float(finite.max())}
    return summary


def summary_dict(result: Result, scenario: Scenario) -> dict:
    return {
        "scenario": scenario.name, "title": scenario.title, "thesis": scenario.thesis,
        "model": scenario.model_name, "modules": scenario.modules, "status": result.status,
        "message": result.message,
        "simulation": {**scenario.simulation, "dt": result.stats.get("dt"),
                       "integrator": result.stats.get("integrator")},
        "stats": {k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in result.stats.items()},
        "events": result.events,
        "channels": channel_summary(result),
        "units": {"t": "s", **result.units},
    }


def write_results(result: Result, scenario: Scenario, directory: Path) -> Path:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    data = np.column_stack([result.t, result.y]) if len(result.t) else np.zeros((0, len(result.names) + 1))
    with open(directory / "timeseries.csv", "w", newline="") as handle:
        handle.write(",".join(["t", *result.names]) + "\n")
        np.savetxt(handle, data, delimiter=",", fmt="%.10g")
    with open(directory / "events.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t", "event", "mode", "value"])
        for event in result.events:
            writer.writerow([f"{event['t']:.9f}", event["event"], event["mode"], event["value"]])
    (directory / "summary.json").write_text(json.dumps(summary_dict(result, scenario), indent=1) + "\n")
    return directory
