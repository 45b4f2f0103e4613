"""`rendezvous simulate`: the closed-loop rendezvous study of contracts.md on one trace's ground truth.

Runs are independent (each seeded from --seed and its index), spread over worker processes; the output is the
same whatever the number of workers.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
from pathlib import Path
from typing import Any

from rendezvous.errors import InputError
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.whale import WhaleTruth

NAME = "simulate"
HELP = "closed-loop rendezvous study (estimator + planner + simulated boat, array and UAV) on a trace's truth"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("trace_dir", type=Path, help="trace folder (ground_truth, surface_interval, acoustic_end_start)")
    p.add_argument("--name", required=True, help="trace name prefix, e.g. 2008-3-26_5723")
    p.add_argument("--flight-time-min", type=float, required=True, help="UAV flight time per battery, minutes")
    p.add_argument("--runs", type=int, required=True, help="number of runs")
    p.add_argument("--seed", type=int, required=True, help="study seed (run i uses a seed derived from it and i)")
    p.add_argument("--out", type=Path, required=True, help="output JSON")
    p.add_argument("--acoustic-noise-deg", type=float, default=5.0, help="acoustic AOA noise std, degrees")
    p.add_argument("--vhf-noise-deg", type=float, default=None, help="VHF AOA noise std, degrees (default: no VHF)")
    p.add_argument("--rendezvous-radius-m", type=float, default=200.0, help="rendezvous radius, metres")
    p.add_argument("--first-surfacing", type=int, default=0, help="index of the first of the three surfacings")
    p.add_argument("--uav-model", choices=("fast", "mavlink"), default="fast", help="UAV model (default fast)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: one per CPU it may use)")


def study_config(args: argparse.Namespace) -> StudyConfig:
    """The StudyConfig of the command line, validated (InputError on bad values)."""
    checks = [
        (args.flight_time_min > 0 and math.isfinite(args.flight_time_min), "--flight-time-min must be > 0"),
        (args.runs >= 1, "--runs must be >= 1"),
        (args.acoustic_noise_deg >= 0 and math.isfinite(args.acoustic_noise_deg), "--acoustic-noise-deg must be >= 0"),
        (
            args.vhf_noise_deg is None or (args.vhf_noise_deg >= 0 and math.isfinite(args.vhf_noise_deg)),
            "--vhf-noise-deg must be >= 0",
        ),
        (args.rendezvous_radius_m > 0 and math.isfinite(args.rendezvous_radius_m), "--rendezvous-radius-m must be > 0"),
        (args.first_surfacing >= 0, "--first-surfacing must be >= 0"),
    ]
    for ok, msg in checks:
        if not ok:
            raise InputError(msg)
    return StudyConfig(
        trace_dir=args.trace_dir,
        prefix=args.name,
        flight_time_min=args.flight_time_min,
        runs=args.runs,
        seed=args.seed,
        acoustic_noise_deg=args.acoustic_noise_deg,
        vhf_noise_deg=args.vhf_noise_deg,
        rendezvous_radius_m=args.rendezvous_radius_m,
        first_surfacing=args.first_surfacing,
        uav_model=args.uav_model,
    )


def _worker(job: tuple[StudyConfig, int]) -> dict[str, Any]:
    from threadpoolctl import threadpool_limits

    from rendezvous.sim.study import run_one
    from rendezvous.sim.study_uav import uav_factory

    cfg, run = job
    with threadpool_limits(1):
        whale = WhaleTruth.load(cfg.trace_dir, cfg.prefix)
        return run_one(cfg, whale, run, uav_factory=uav_factory(cfg))


def available_cpus() -> int:
    """CPUs this process may run on (its affinity mask, e.g. under a container's or taskset's limit)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # no affinity call on this platform
        return max(1, os.cpu_count() or 1)


def run_study(cfg: StudyConfig, workers: int | None = None) -> dict[str, Any]:
    """All runs of a study and the summary, in the contracts.md shape; `workers` processes (default: one per
    available CPU, each with one BLAS thread), which does not change the output."""
    whale = WhaleTruth.load(cfg.trace_dir, cfg.prefix)
    whale.study_windows(cfg.first_surfacing)  # fail early if the trace is too short
    jobs = [(cfg, r) for r in range(cfg.runs)]
    n = max(1, min(workers or available_cpus(), len(jobs)))
    if cfg.uav_model == "mavlink":
        n = 1  # one loopback vehicle at a time
    if n == 1:
        runs = [_worker(j) for j in jobs]
    else:
        import sklearn.mixture  # noqa: F401  (the estimator's; imported once here, not in every forked worker)

        with multiprocessing.get_context("fork").Pool(n) as pool:
            runs = pool.map(_worker, jobs, chunksize=1)
    runs.sort(key=lambda r: int(r["run"]))
    return {"config": cfg.as_json(), "runs": runs, "summary": summarise(runs)}


def summarise(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Success rate and safety counts over runs."""
    n = len(runs)
    ok = sum(1 for r in runs if r["success"])
    times = [r["first_rendezvous_t"] - r["start_t"] for r in runs if r["success"]]
    return {
        "runs": n,
        "success_rate": ok / n if n else 0.0,
        "successes": ok,
        "battery_empty_airborne_runs": sum(1 for r in runs if r["battery_empty_airborne"]),
        "failsafe_rtl_runs": sum(1 for r in runs if r.get("failsafe_rtl", 0) > 0),
        "mean_flights": sum(r["flights"] for r in runs) / n if n else 0.0,
        "median_time_to_rendezvous_s": sorted(times)[len(times) // 2] if times else None,
    }


def run(args: argparse.Namespace) -> int:
    cfg = study_config(args)
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers must be >= 1")
    out = run_study(cfg, args.workers)
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(out, separators=(",", ":")))
    except OSError as err:
        raise InputError(f"cannot write {args.out}: {err.strerror}") from err
    s = out["summary"]
    print(
        f"{cfg.prefix}: {s['successes']}/{s['runs']} runs met the whale (success rate {s['success_rate']:.3f}), "
        f"{s['battery_empty_airborne_runs']} airborne on an empty battery; wrote {args.out}"
    )
    return 0
