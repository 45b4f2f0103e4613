"""Paired open-loop noise study: how the estimator's error at the surfacing depends on the bearing noise alone.

The closed-loop noise study (`rendezvous noise-study`) cannot tell the estimator's sensitivity to bearing noise from
the scatter of the closed loop: a different noise changes the beliefs, so the crew steers elsewhere, and each
noise level meets different surfacings from a different boat track. Here the loop is opened so that only the noise
differs. The crew steers by the truth (the simulator's crew, given a belief at the true whale position and the level
it would hear) and ignores the estimator's maneuver advice, which depends on the beliefs; the UAV never flies. (A
scripted turn instead of the advice would be a maneuver the estimator was not told of, which it takes for
following.) Every random draw of the simulator (start, boat, fluke-up report, click times and counts, the noise's
unit normal draws) is then the same at every noise level, which only scales the bearing errors, and the estimator is
seeded the same. Each surfacing's minimum localisation error (the noise study's metric) is compared between noise
levels surfacing by surfacing.

Writes bench/results/noise_paired.json. Usage: .venv/bin/python bench/bench_noise_paired.py [--runs N] [--seeds 0,1]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_simulate import DSWP
from common import write_result
from rendezvous.app.pipeline_types import Consumer
from rendezvous.commands.noise_study import trace_names
from rendezvous.sim.study import _Run
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.whale import WhaleTruth

DATA = DSWP
NOISES = (0.1, 5.0, 10.0, 15.0)


def _estimator_only(cfg: StudyConfig, seed: int) -> list[Consumer]:
    from rendezvous.app.estimator_consumer import EstimatorConsumer
    from rendezvous.core.dive_model import SurfacingOdds
    from rendezvous.core.estimator_params import EstimatorParams

    return [EstimatorConsumer(EstimatorParams(display_particles=0), seed=seed, dive_model=SurfacingOdds())]


class _OpenLoopRun(_Run):
    """A study run whose crew steers by the truth and takes no advice (see the module docstring)."""

    last_vocal_t = -math.inf

    def step(self, t: float, dt: float) -> None:
        w = self.w_enu(t)
        if self.whale.vocal(t):
            self.last_vocal_t = t
        level = self.array.cfg.level_db(math.hypot(w[0] - self.array.east, w[1] - self.array.north))
        lon, lat = self.lonlat(w)
        belief = {"candidates": [{"lon": lon, "lat": lat, "weight": 1.0}], "last_match_t": self.last_vocal_t}
        self.console.snapshot = {"beliefs": [belief | {"amplitude_db": level}]}
        self.console.advice = None
        super().step(t, dt)


def run_open_loop(trace_dir: Path, prefix: str, seed: int, run: int, noise_deg: float) -> dict[str, Any]:
    """One open-loop run (its record, as `rendezvous simulate` writes runs) at acoustic noise ``noise_deg``."""
    cfg = StudyConfig(trace_dir, prefix, runs=run + 1, seed=seed, acoustic_noise_deg=noise_deg)
    r = _OpenLoopRun(cfg, WhaleTruth.load(trace_dir, prefix), run, _estimator_only, None)
    try:
        r.report_fluke_up()
        t = r.start_t
        while t < r.end_t:
            t += 1.0
            r.step(t, 1.0)
    finally:
        r.uav.close()
    return r.record()


def _one(job: tuple[str, int, int, float]) -> tuple[str, int, int, float, list[float | None]]:
    prefix, seed, run, noise = job
    return prefix, seed, run, noise, run_open_loop(DATA, prefix, seed, run, noise)["min_error_by_surfacing_m"]


def summary(pairs: list[tuple[float, float]]) -> dict[str, Any]:
    """Mean of each side, the ratio of the means, and the paired difference's mean and standard error."""
    a = [p[0] for p in pairs]
    b = [p[1] for p in pairs]
    d = [y - x for x, y in pairs]
    ma, mb = statistics.fmean(a), statistics.fmean(b)
    sd = statistics.stdev(d) / math.sqrt(len(d)) if len(d) >= 2 else None
    return {
        "surfacings": len(pairs),
        "reference_mean_m": round(ma, 1),
        "mean_m": round(mb, 1),
        "ratio_of_means": round(mb / ma, 3) if ma else None,
        "paired_difference_m": round(statistics.fmean(d), 1),
        "paired_difference_sem_m": round(sd, 1) if sd is not None else None,
        "ratio_sem": round(sd / ma, 3) if sd is not None and ma else None,
        "worse_than_reference": sum(1 for x, y in pairs if y > x),
        "better_than_reference": sum(1 for x, y in pairs if y < x),
        "median_of_ratios": round(statistics.median(y / x for x, y in pairs if x > 0), 3),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10, help="runs per whale-day and study seed")
    ap.add_argument("--seeds", default="0,1", help="study seeds, comma-separated (whale-day k uses seed + 1000 k)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    seeds = [int(x) for x in str(args.seeds).split(",") if x.strip()]
    names = trace_names(DATA, None)
    jobs = [
        (n, s + 1000 * k, run, z)
        for s in seeds
        for k, n in enumerate(names)
        for run in range(args.runs)
        for z in NOISES
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        done = list(pool.map(_one, jobs))
    by = {(p, seed, run, z): m for p, seed, run, z, m in done}
    ref = NOISES[0]
    cells: dict[str, Any] = {}
    for z in NOISES[1:]:
        pairs: list[tuple[float, float]] = []
        for p, seed, run, zz in by:
            if zz != z:
                continue
            for x, y in zip(by[(p, seed, run, ref)], by[(p, seed, run, z)], strict=True):
                if x is not None and y is not None:
                    pairs.append((x, y))
        cells[f"{z:g}"] = summary(pairs)
    write_result(
        "noise_paired",
        {
            "method": "open loop, crew steers by the truth, takes no advice, no UAV; same draws at every noise",
            "traces": names,
            "runs_per_trace_and_seed": args.runs,
            "seeds": seeds,
            "reference_noise_deg": ref,
            "against_reference": cells,
            "per_run": [
                {"trace": p, "seed": seed, "run": run, "noise_deg": z, "min_error_by_surfacing_m": m}
                for p, seed, run, z, m in done
            ],
        },
    )


if __name__ == "__main__":
    main()
