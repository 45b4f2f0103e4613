"""`rendezvous noise-study`: the 2025 paper's localisation noise table from closed-loop simulations.

For each noise level (acoustic AOA std, and the same std for VHF AOA in the "+VHF" rows) and each whale-day, it
runs the simulate study and takes, for every surfacing inside a run, the minimum localisation error during that
surfacing (error = distance from the highest-weight candidate of the belief nearest the truth to the truth, over
the belief snapshots). The table reports the mean of those minima relative to acoustic-only at the lowest noise
level (the paper's normalisation: acoustic-only at 0.1 deg = 1.00), with its standard error, and the absolute metres.

The standard error says whether a cell differs from the paper's by more than the study's own scatter: a few
surfacings far off (a belief lost mid-surfacing) move a cell's mean by tens of metres. It treats the surfacings as
independent samples and the two cells of a ratio as independent (delta method), so it is a guide, not a test.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from dataclasses import replace
from pathlib import Path
from typing import Any

from rendezvous.commands.simulate import run_study
from rendezvous.errors import InputError
from rendezvous.sim.study_config import StudyConfig

NAME = "noise-study"
HELP = "localisation error vs AOA noise, acoustic only and acoustic + VHF (the paper's noise table)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("trace_dir", type=Path, help="folder of DSWP-style traces")
    p.add_argument("--name", action="append", default=None, help="trace prefix (repeatable; default: every trace)")
    p.add_argument("--noises", default="0.1,5,10,15", help="comma-separated noise stds, degrees")
    p.add_argument("--runs", type=int, default=4, help="runs per trace and setting")
    p.add_argument("--seed", type=int, default=0, help="study seed")
    p.add_argument("--flight-time-min", type=float, default=10.0, help="UAV flight time per battery, minutes")
    p.add_argument("--out", type=Path, required=True, help="output JSON")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: one per CPU it may use)")


def trace_names(trace_dir: Path, names: list[str] | None) -> list[str]:
    """The trace prefixes to use: the given ones, else every PREFIX with a ground_truth file."""
    if names:
        return names
    if not trace_dir.is_dir():
        raise InputError(f"trace folder not found: {trace_dir}")
    found = sorted(p.name[: -len("ground_truth.csv")] for p in trace_dir.glob("*ground_truth.csv"))
    if not found:
        raise InputError(f"no *ground_truth.csv in {trace_dir}")
    return found


def _mean(xs: list[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def _sem(xs: list[float]) -> float | None:
    """Standard error of the mean (sample std / sqrt(n)); None below two samples."""
    return statistics.stdev(xs) / math.sqrt(len(xs)) if len(xs) >= 2 else None


def _ratio_sem(num: float, num_sem: float | None, den: float, den_sem: float | None) -> float | None:
    """Standard error of num / den for independent estimates (first-order delta method)."""
    if num_sem is None or den_sem is None or num == 0.0 or den == 0.0:
        return None
    return abs(num / den) * math.hypot(num_sem / num, den_sem / den)


def study(
    trace_dir: Path, names: list[str], noises: list[float], runs: int, seed: int, flight_min: float, workers: int | None
) -> dict[str, Any]:
    """Every cell: mean over runs and surfacings of the per-surfacing minimum error (m), and counts."""
    cells: list[dict[str, Any]] = []
    for vhf in (False, True):
        for noise in noises:
            minima: list[float] = []
            missing = 0
            for k, name in enumerate(names):
                cfg = StudyConfig(
                    trace_dir,
                    name,
                    flight_time_min=flight_min,
                    runs=runs,
                    seed=seed + 1000 * k,
                    acoustic_noise_deg=noise,
                    vhf_noise_deg=noise if vhf else None,
                )
                out = run_study(cfg, workers)
                for r in out["runs"]:
                    for m in r["min_error_by_surfacing_m"]:
                        if m is None:
                            missing += 1
                        else:
                            minima.append(float(m))
            cells.append(
                {
                    "vhf": vhf,
                    "noise_deg": noise,
                    "mean_min_error_m": _mean(minima),
                    "sem_m": _sem(minima),
                    "surfacings": len(minima),
                    "surfacings_without_estimate": missing,
                }
            )
    return add_relative(cells, noises)


def add_relative(cells: list[dict[str, Any]], noises: list[float]) -> dict[str, Any]:
    """Give every cell its ratio to acoustic-only at the lowest noise, with the ratio's standard error."""
    ref_cell = next(c for c in cells if not c["vhf"] and c["noise_deg"] == min(noises))
    ref = ref_cell["mean_min_error_m"]
    for c in cells:
        m = c["mean_min_error_m"]
        if ref in (None, 0.0) or m is None:
            c["relative"] = c["relative_sem"] = None
        elif c is ref_cell:  # 1 by definition: its own scatter is in every other cell's error
            c["relative"], c["relative_sem"] = 1.0, None
        else:
            c["relative"] = m / ref
            c["relative_sem"] = _ratio_sem(m, c["sem_m"], ref, ref_cell["sem_m"])
    return {"cells": cells, "reference_m": ref}


def table(result: dict[str, Any], noises: list[float]) -> str:
    """The paper-style table: rows acoustic / acoustic+VHF, columns noise levels; relative +- its standard error
    (metres)."""
    head = "| setting | " + " | ".join(f"{n:g} deg" for n in noises) + " |"
    lines = [head, "|" + "---|" * (len(noises) + 1)]
    for vhf, label in ((False, "acoustic only"), (True, "acoustic + VHF")):
        row = []
        for n in noises:
            c = next(c for c in result["cells"] if c["vhf"] == vhf and c["noise_deg"] == n)
            rel, se, m = c["relative"], c["relative_sem"], c["mean_min_error_m"]
            pm = "" if se is None else f" +- {se:.2f}"
            row.append("-" if rel is None else f"{rel:.2f}{pm} ({m:.0f} m)")
        lines.append(f"| {label} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    try:
        noises = [float(x) for x in str(args.noises).split(",") if x.strip()]
    except ValueError as err:
        raise InputError(f"--noises must be comma-separated numbers: {args.noises}") from err
    if not noises or any(not math.isfinite(n) or n < 0 for n in noises):
        raise InputError("--noises must be non-negative numbers")
    if args.runs < 1 or not args.flight_time_min > 0:
        raise InputError("--runs must be >= 1 and --flight-time-min > 0")
    names = trace_names(args.trace_dir, args.name)
    result = study(args.trace_dir, names, noises, args.runs, args.seed, args.flight_time_min, args.workers)
    text = table(result, noises)
    payload = {
        "config": {
            "trace_dir": str(args.trace_dir),
            "names": names,
            "noises_deg": noises,
            "runs": args.runs,
            "seed": args.seed,
            "flight_time_min": args.flight_time_min,
            "study": replace(StudyConfig(args.trace_dir, names[0])).as_json(),
        },
        **result,
        "table": text,
    }
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(payload, indent=1))
    except OSError as err:
        raise InputError(f"cannot write {args.out}: {err.strerror}") from err
    print(text)
    return 0
