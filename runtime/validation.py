"""Validation against the thesis: each case is a shipped scenario whose [[checks]] say what to compare.

Contract: evaluate_check(check, result, context) -> {"name", "expected", "measured", "passed",
"note"}; run_validation(cases) runs each case, evaluates its checks and returns
[{"case", "passed", "checks": [...]}]. A check table in a scenario file:

    name      what is checked;  thesis  what the thesis expects or reports (text);
    why       the tolerance's justification, and the reason where we differ from the thesis;
    unit      display unit of expected/measured values (deg, MPa, kN, mm, ...);
    kind      one of
      window          statistic (final, min, max, max_abs, ptp, mean) of `channel` over
                      [start, end] compared by op ("<=", ">=", "~" with tolerance) to value
      event_time      time of the `occurrence`-th event whose name contains `event`, ~ value
      event_interval  time from event `from_event` to event `to_event`, ~ value
      first_out_of_range  value of `measure` when the first of `channels` leaves [low, high]
                      (range_unit); with `below_case`, it must be below that case's value
      monotonic       `channel` never increases (or decreases) by more than `tolerance` after `start`
      relative_to_case  statistic of `channel` over a window, compared (op) with factor x the
                      same statistic in another case's run (or this one's), over compare_start/end,
                      of compare_channel
    informative = true: reported beside the thesis's number but not counted as pass or fail
    (used where our model is more correct than the thesis and the difference is explained).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .errors import InputError
from .simulator import Result, simulate
from .units import UNITS

STATISTICS = {
    "final": lambda v: v[-1], "initial": lambda v: v[0], "min": np.min, "max": np.max,
    "max_abs": lambda v: np.max(np.abs(v)), "ptp": np.ptp, "mean": np.mean,
    "max_step": lambda v: np.max(np.abs(np.diff(v))),
}


def _scale(unit: str) -> float:
    for table in UNITS.values():
        if unit in table:
            return table[unit]
    raise InputError("checks.unit", unit, "a known unit (deg, m, mm, MPa, kN, s, ...)")


def _window(result: Result, channel: str, start, end) -> np.ndarray:
    if channel not in result.names:
        raise InputError("checks.channel", channel, f"an output channel ({', '.join(result.names)})")
    t = result.t
    mask = (t >= (start if start is not None else -np.inf)) & (t <= (end if end is not None else np.inf))
    if not mask.any():
        raise InputError("checks.start", start, f"a window inside the run (0 to {t[-1] if len(t) else 0} s)")
    return result[channel][mask]


def _events(result: Result, pattern: str) -> list[float]:
    return [e["t"] for e in result.events if pattern in e["event"]]


def _first_exit(check: dict, result: Result, scale: float) -> tuple[float, str]:
    """Value of check['measure'] when the first of check['channels'] leaves [low, high]."""
    range_scale = _scale(check.get("range_unit", "Pa"))
    low, high = float(check["low"]) * range_scale, float(check["high"]) * range_scale
    exits = {}
    for name in check["channels"]:
        hits = np.flatnonzero((result[name] < low) | (result[name] > high))
        if hits.size:
            exits[name] = hits[0]
    if not exits:
        return math.nan, "no channel left the range"
    first = min(exits, key=exits.get)
    index = exits[first]
    side = "above" if result[first][index] > high else "below"
    return (float(result[check["measure"]][index]) / scale,
            f"{first} first, going {side} the range at t = {result.t[index]:.2f} s")


def _compare(measured: float, op: str, value: float, tolerance: float) -> bool:
    if not math.isfinite(measured):
        return False
    return {"<=": measured <= value, ">=": measured >= value, "~": abs(measured - value) <= tolerance}[op]


def _expected_text(op: str, value: float, tolerance: float, unit: str) -> str:
    return f"{value:.4g} ± {tolerance:.3g} {unit}" if op == "~" else f"{op} {value:.4g} {unit}"


def evaluate_check(check: dict, result: Result, context: dict) -> dict:
    kind = check.get("kind")
    unit = check.get("unit", "1")
    scale = _scale(unit)
    op = check.get("op", "~")
    value, tolerance = float(check.get("value", 0.0)), float(check.get("tolerance", 0.0))
    measured, note = math.nan, ""
    if kind == "window":
        data = _window(result, check["channel"], check.get("start"), check.get("end"))
        measured = float(STATISTICS[check.get("statistic", "final")](data)) / scale
    elif kind == "event_time":
        times = _events(result, check["event"])
        occurrence = int(check.get("occurrence", 1))
        measured = times[occurrence - 1] if len(times) >= occurrence else math.nan
        note = "" if len(times) >= occurrence else f"event '{check['event']}' did not occur"
    elif kind == "event_interval":
        first, second = _events(result, check["from_event"]), _events(result, check["to_event"])
        if first and second:
            later = [t for t in second if t >= first[0]]
            measured = later[0] - first[0] if later else math.nan
        note = "" if math.isfinite(measured) else "one of the events did not occur"
    elif kind == "first_out_of_range":
        measured, note = _first_exit(check, result, scale)
        if "below_case" in check:
            other = context.get(check["below_case"])
            if other is None:
                raise InputError("checks.below_case", check["below_case"], "a case run in the same validation")
            theirs, _ = _first_exit(check, other, scale)
            op, value = "<=", theirs
    elif kind == "monotonic":
        data = _window(result, check["channel"], check.get("start"), check.get("end"))
        steps = np.diff(data)
        increasing = check.get("direction", "decreasing") == "increasing"
        worst = float(-steps.min() if increasing else steps.max()) if steps.size else 0.0
        measured = worst / scale
        op, value = "<=", tolerance
    elif kind == "relative_to_case":
        other = context.get(check["case"])
        if other is None:
            raise InputError("checks.case", check["case"], "a case run in the same validation")
        statistic = STATISTICS[check.get("statistic", "ptp")]
        mine = float(statistic(_window(result, check["channel"], check.get("start"), check.get("end"))))
        theirs = float(statistic(_window(other, check.get("compare_channel", check["channel"]),
                                         check.get("compare_start", check.get("start")),
                                         check.get("compare_end", check.get("end")))))
        measured = mine / theirs if theirs else math.inf
        unit = f"x {check['case']}"
        note = f"{mine:.4g} against {theirs:.4g}"
    else:
        raise InputError("checks.kind", kind, "window, event_time, event_interval, first_out_of_range, monotonic, "
                                              "relative_to_case")
    passed = _compare(measured, op, value, tolerance)
    informative = bool(check.get("informative", False))
    return {"name": check.get("name", kind), "thesis": check.get("thesis", ""), "why": check.get("why", ""),
            "informative": informative,
            "expected": _expected_text(op, value, tolerance, unit),
            "measured": (f"{measured:.4g} {unit}" if math.isfinite(measured) else "not measured"),
            "measured_value": measured if math.isfinite(measured) else None,
            "passed": bool(passed), "note": note}


def _verdict(check: dict, markdown: bool = False) -> str:
    if check.get("informative"):
        return "info (differs, see why)" if not check["passed"] else "info"
    return "pass" if check["passed"] else ("**FAIL**" if markdown else "FAIL")


def thesis_cases() -> list[str]:
    from .scenario import shipped_scenarios

    return [name for name in shipped_scenarios() if name.startswith("thesis-")]


def _markdown(cases: list[dict]) -> str:
    lines = ["# Validation against the thesis (Tomasgard 2008, Chapter 7)", "",
             "Generated by `cranesim validate`. Each case is a shipped scenario; its checks state what the",
             "thesis expects or reports, what we measured, and why the tolerance is what it is.", "",
             "| case | check | thesis | expected | measured | result |", "|---|---|---|---|---|---|"]
    for case in cases:
        for check in case["checks"]:
            lines.append(f"| {case['case']} | {check['name']} | {check['thesis']} | {check['expected']} | "
                         f"{check['measured']} | {_verdict(check, markdown=True)} |")
    for case in cases:
        lines += ["", f"## {case['case']}: {case['title']}", "", case["about"].strip(), ""]
        for check in case["checks"]:
            note = f" ({check['note']})" if check["note"] else ""
            lines.append(f"- **{check['name']}**: {check['measured']} against {check['expected']}{note}. "
                         f"{check['why']}")
        lines.append("")
        lines += [f"![{Path(p).stem}]({case['case']}/{Path(p).name})" for p in case["figures"]]
    return "\n".join(lines) + "\n"


def run_validation(names: list[str] | None, out: Path, json_path: str | None = None) -> list[dict]:
    """Run the cases, print a table, write out/report.md with figures, and the JSON list."""
    import json

    from .plots import plot_result
    from .scenario import load_scenario
    from .errors import SimulationError

    available = thesis_cases()
    names = names or available
    for name in names:
        if name not in available:
            raise InputError("case", name, f"one of {', '.join(available)}")
    out = Path(out)
    context, cases = {}, []
    print(f"{'case':14s} {'check':44s} {'expected':>22s} {'measured':>18s}  result")
    for name in names:
        scenario = load_scenario(name)
        for check in scenario.checks:  # cases another case's checks refer to run first
            other = check.get("case") or check.get("below_case")
            if other and other not in context and other != name:
                context[other] = simulate(load_scenario(other))
        try:
            result = simulate(scenario)
        except SimulationError as error:
            result = error.result
        context[name] = result
        checks = [evaluate_check(check, result, context) for check in scenario.checks]
        if result.status != "completed":
            checks.insert(0, {"name": "run completes", "thesis": "", "why": "", "expected": "completed",
                              "measured": result.status, "measured_value": None, "passed": False,
                              "note": result.message})
        figures = [str(p) for p in plot_result(result, scenario, out / name)]
        counted = [c for c in checks if not c.get("informative")]
        case = {"case": name, "title": scenario.title, "about": scenario.about,
                "passed": all(c["passed"] for c in counted) and bool(counted), "checks": checks, "figures": figures}
        cases.append(case)
        for check in checks:
            print(f"{name:14s} {check['name'][:44]:44s} {check['expected'][:22]:>22s} "
                  f"{check['measured'][:18]:>18s}  {_verdict(check)}")
    (out / "report.md").write_text(_markdown(cases))
    print(f"report: {out / 'report.md'}")
    if json_path:
        Path(json_path).write_text(json.dumps(
            [{"case": c["case"], "passed": c["passed"], "checks": [
                {k: ch.get(k) for k in ("name", "expected", "measured", "passed", "informative")}
                for ch in c["checks"]]}
             for c in cases], indent=1) + "\n")
    return cases
