"""Planner decision latency at M = 1000 particles (targets.md: p95 floor 200 ms, goal 50 ms).

States cover what the field sees: grounded with a group just surfaced, grounded late in a dive, airborne over
two groups with bimodal candidates, airborne after sweeping a candidate (negative information), and grounded with
a silent group that may be pausing in its dive (surface and dive schedules mixed). Every
decision is timed with perf_counter; p50/p95/max over all decisions are written to bench/results/planner.json.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from rendezvous.core.planner import decide
from rendezvous.core.planning_types import BoatState, Candidate, Group, PlannerParams, PlanningState, UavState

OUT = Path(__file__).resolve().parent / "results" / "planner.json"
FLOOR_MS, GOAL_MS = 200.0, 50.0


def states(rng: np.random.Generator) -> list[PlanningState]:
    out = []
    for k in range(50):
        c = (Candidate(*rng.uniform(-1200, 1200, 2), 0.7, 150.0), Candidate(*rng.uniform(-1200, 1200, 2), 0.3, 150.0))
        d = (Candidate(*rng.uniform(-1500, 1500, 2), 0.5, 250.0), Candidate(*rng.uniform(-1500, 1500, 2), 0.5, 250.0))
        boat = BoatState(0.0, 0.0, *rng.uniform(-3, 3, 2))
        kind = k % 5
        if kind == 0:
            gs, uav, swept = (Group("g1", "surface", 90.0, c),), UavState(0, 0, False, 600.0), ()
        elif kind == 1:
            gs, uav, swept = (Group("g1", "dive", 1500.0, c),), UavState(0, 0, False, 600.0), ()
        elif kind == 2:
            gs = (Group("g1", "surface", 200.0, c), Group("g2", "dive", 900.0, d))
            uav, swept = UavState(*rng.uniform(-500, 500, 2), True, 420.0, 0.0, 30.0), ()
        elif kind == 4:
            gs, uav, swept = (Group("g1", "surface", 75.0, c, 0.3, 1300.0),), UavState(0, 0, False, 600.0), ()
        else:
            gs = (Group("g1", "surface", 400.0, c),)
            sweep = [
                (-200.0 + 10 * i, c[0].east + 100 * math.cos(i / 3), c[0].north + 100 * math.sin(i / 3))
                for i in range(20)
            ]
            uav, swept = UavState(c[0].east, c[0].north, True, 380.0, 0.0, 30.0), tuple(sweep)
        out.append(PlanningState(0.0, gs, uav, boat, 600.0, swept=swept))
    return out


def main() -> None:
    params = PlannerParams(n_particles=1000, flight_time_s=600.0)
    rng = np.random.default_rng(0)
    sts = states(rng)
    decide(sts[0], params, rng)  # warm-up (imports, caches)
    ms = []
    for _ in range(5):
        for s in sts:
            t0 = time.perf_counter()
            decide(s, params, rng)
            ms.append(1e3 * (time.perf_counter() - t0))
    a = np.asarray(ms)
    res = {
        "what": "planner decision latency, M = 1000 particles",
        "decisions": int(a.size),
        "p50_ms": round(float(np.percentile(a, 50)), 2),
        "p95_ms": round(float(np.percentile(a, 95)), 2),
        "max_ms": round(float(a.max()), 2),
        "floor_p95_ms": FLOOR_MS,
        "goal_p95_ms": GOAL_MS,
        "p95_vs_floor": round(float(np.percentile(a, 95)) / FLOOR_MS, 3),
        "p95_vs_goal": round(float(np.percentile(a, 95)) / GOAL_MS, 3),
        "meets_floor": bool(np.percentile(a, 95) <= FLOOR_MS),
        "meets_goal": bool(np.percentile(a, 95) <= GOAL_MS),
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(res, indent=1))
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
