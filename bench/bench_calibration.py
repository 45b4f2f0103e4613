"""Belief calibration in the closed-loop simulation: how far the whale is from the belief, in units of its sd_m.

For every belief snapshot (at most one per 10 s of trace time) while the true whale is at the surface, the
candidate nearest the whale (over every group): its distance d (m) and its `sd_m`. A calibrated 2-D Gaussian with
that sd per axis has d > 3 sd 1.1 % of the time (d > 1 sd 61 %, > 2 sd 13.5 %). Rows are binned by the time since
the surfacing began. 5 deg noise, `rendezvous simulate` defaults, 2 runs per shared DSWP whale-day, seeds from 1000
(not the success bench's). Writes bench/results/calibration.json.
Usage: .venv/bin/python bench/bench_calibration.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_simulate import DAYS, DSWP  # the shared whale-days, and RENDEZVOUS_SHARED_DATA if set
from common import write_result
from rendezvous.app.pipeline_types import Consumer, Emission, StoredEvent
from rendezvous.core.geo import LocalFrame
from rendezvous.sim import study
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.study_uav import uav_factory
from rendezvous.sim.whale import WhaleTruth

BINS_S = ((0.0, 120.0), (120.0, 300.0), (300.0, 600.0), (600.0, math.inf))
EVERY_S = 10.0


class _Recorder:
    """A pass-through consumer placed after the estimator: records (d m, sd m, s since surfacing) per snapshot."""

    name = "calibration"
    emits: frozenset[str] = frozenset()

    def __init__(self, whale: WhaleTruth, rows: list[tuple[float, float, float]]) -> None:
        self.whale, self.rows, self.last_t = whale, rows, -math.inf

    def handle(self, event: StoredEvent) -> list[Emission]:
        t = event.t
        if event.type != "belief_snapshot" or t - self.last_t < EVERY_S:
            return []
        began = next((s for s, e in self.whale.surface if s <= t <= e), None)
        cands = [c for b in event.payload.get("beliefs", []) for c in b.get("candidates", [])]
        if began is None or not cands:
            return []
        self.last_t = t
        lon, lat = (float(x) for x in self.whale.position(t))
        frame = LocalFrame(lon, lat)
        best = min(
            (math.hypot(*frame.to_enu(float(c["lon"]), float(c["lat"]))), float(c.get("sd_m") or 0.0)) for c in cands
        )
        self.rows.append((best[0], best[1], t - began))
        return []

    def view(self) -> dict[str, Any]:
        return {}


def _table(rows: list[tuple[float, float, float]]) -> list[dict[str, Any]]:
    a = np.array(rows, dtype=np.float64).reshape(-1, 3)
    ratio = a[:, 0] / np.maximum(a[:, 1], 1.0)
    out = []
    for lo, hi in ((0.0, math.inf), *BINS_S):
        k = (a[:, 2] >= lo) & (a[:, 2] < hi)
        if not k.any():
            continue
        out.append(
            {
                "since_surfacing_s": [lo, None if math.isinf(hi) else hi],
                "snapshots": int(k.sum()),
                "median_error_m": round(float(np.median(a[k, 0])), 1),
                "median_sd_m": round(float(np.median(a[k, 1])), 1),
                "median_error_over_sd": round(float(np.median(ratio[k])), 2),
                "beyond_1_sd_pct": round(100.0 * float((ratio[k] > 1.0).mean()), 1),
                "beyond_2_sd_pct": round(100.0 * float((ratio[k] > 2.0).mean()), 1),
                "beyond_3_sd_pct": round(100.0 * float((ratio[k] > 3.0).mean()), 1),
            }
        )
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one run on one whale-day (smoke check)")
    args = ap.parse_args()
    days, runs = (DAYS[:1], 1) if args.quick else (DAYS, 2)
    rows: list[tuple[float, float, float]] = []
    for k, day in enumerate(days):
        whale = WhaleTruth.load(DSWP, day)
        cfg = StudyConfig(DSWP, day, flight_time_min=10.0, runs=runs, seed=1000 + 10 * k)

        def consumers(c: StudyConfig, seed: int, whale: WhaleTruth = whale) -> list[Consumer]:
            est, planner = study.default_consumers(c, seed)
            return [est, _Recorder(whale, rows), planner]

        for run in range(runs):
            study.run_one(cfg, whale, run, consumers=consumers, uav_factory=uav_factory(cfg))
        print(f"{day}: {len(rows)} snapshots so far", flush=True)
    write_result(
        "calibration",
        {
            "what": "nearest belief candidate to the surfaced whale, in units of its sd_m (closed-loop simulation)",
            "setup": {"noise_deg": 5.0, "flight_time_min": 10.0, "runs_per_day": runs, "days": days, "seed_base": 1000},
            "calibrated_gaussian_pct": {"beyond_1_sd": 60.7, "beyond_2_sd": 13.5, "beyond_3_sd": 1.1},
            "table": _table(rows),
            "quick": args.quick,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
