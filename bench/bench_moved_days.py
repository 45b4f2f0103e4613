"""The method on traces it was never run on: the shared traces moved (bench/transform_days.py).

1. Rendezvous success on the 5 DSWP whale-days, moved.

Each day is turned, mirrored, carried to another sperm-whale ground (the Azores, Andenes at 69 N, Kaikoura,
across the antimeridian off Fiji) and shifted in time; its dive schedule and speeds are the real ones. The
closed-loop study of contracts.md then runs on the moved copies exactly as the success table of
bench_simulate.py does (5 deg acoustic noise, 200 m radius, success recomputed from the output tracks and the
moved truth), 2 runs per day and move, 40 runs per flight time. A method fitted by accident to Dominica's
headings, latitude, time base or longitudes would fall below the floors here.

2. Localisation (`rendezvous track`, scored as targets.md says by bench/score_track.py) on the 4 engineered-whale
   traces, moved with their real bearings, against the same traces unmoved: median error per trace, median over
   seeds 0-4 (as bench_track.py reports), and the worst coverage.

`--quick`: 1 run per day and move at 5 min, seed 0 only (smoke check). Results: bench/results/moved_days.json.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from bench_simulate import DAYS, DSWP, TARGETS, recompute
from bench_track import DATA as ENGINEERED
from bench_track import TRACES
from common import write_result
from rendezvous.commands.simulate import run_study
from rendezvous.commands.track import run_track
from rendezvous.core.estimator_params import EstimatorParams
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.whale import WhaleTruth
from score_track import score_snapshots
from transform_days import MOVES, transform_day


def moved_success(days_dir: Path, names: dict[str, list[str]], runs: int, minutes: int) -> dict[str, Any]:
    """Success at one flight time over every moved day (names: move -> its day prefixes)."""
    paper, floor, goal = TARGETS[minutes]
    ok = total = empty = 0
    per_move: dict[str, int] = {}
    for m, (move, prefixes) in enumerate(names.items()):
        per_move[move] = 0
        for k, prefix in enumerate(prefixes):
            seed = 5000 + 100 * m + 10 * k
            out = run_study(StudyConfig(days_dir, prefix, flight_time_min=float(minutes), runs=runs, seed=seed))
            whale = WhaleTruth.load(days_dir, prefix)
            hits = [recompute(r, whale, 200.0) for r in out["runs"]]
            assert hits == [r["success"] for r in out["runs"]], "reported success differs from the tracks"
            per_move[move] += sum(hits)
            ok += sum(hits)
            total += len(hits)
            empty += sum(1 for r in out["runs"] if r["battery_empty_airborne"])
    rate = 100.0 * ok / total
    print(f"{minutes:>2} min: {rate:5.1f} % of {total} (floor {floor}), per move {per_move}, empty {empty}", flush=True)
    return {
        "runs": total,
        "success_pct": round(rate, 1),
        "per_move_successes": per_move,
        "runs_per_move": total // len(names),
        "battery_empty_airborne_runs": empty,
        "paper_pct": paper,
        "floor_pct": floor,
        "goal_pct": goal,
        "meets_floor": rate >= floor,
    }


def _track_score(job: tuple[Path, str, int]) -> tuple[str, int, dict[str, Any]]:
    trace_dir, prefix, seed = job
    return (
        prefix,
        seed,
        score_snapshots(run_track(trace_dir, prefix, EstimatorParams(), seed, "enu", 600.0), trace_dir, prefix),
    )


def moved_track(tmp: Path, seeds: list[int]) -> dict[str, Any]:
    """Median localisation error (m, median over seeds) per engineered trace, unmoved and per move."""
    jobs = [(ENGINEERED, p, s) for p in TRACES for s in seeds]
    moved_name: dict[tuple[str, str], str] = {}
    for mv in MOVES:
        for p in TRACES:
            moved_name[(mv.name, p)] = transform_day(ENGINEERED, p, tmp, mv, with_aoa=True)
            jobs += [(tmp, moved_name[(mv.name, p)], s) for s in seeds]
    with ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as pool:
        scores = {(prefix, seed): r for prefix, seed, r in pool.map(_track_score, jobs)}

    def row(prefix_of: dict[str, str]) -> dict[str, Any]:
        out = {}
        for p in TRACES:
            rs = [scores[(prefix_of[p], s)] for s in seeds]
            out[p] = {
                "median_error_m_over_seeds": statistics.median(r["median_error_m"] for r in rs),
                "worst_coverage": min(r["coverage"] for r in rs),
            }
        return out

    table = {"unmoved": row({p: p for p in TRACES})}
    for mv in MOVES:
        table[mv.name] = row({p: moved_name[(mv.name, p)] for p in TRACES})
    for key, r in table.items():
        print(f"track {key:>26}: " + " / ".join(f"{v['median_error_m_over_seeds']:.1f}" for v in r.values()) + " m")
    return table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 run per day and move, 5 min only")
    args = ap.parse_args()
    runs, minutes, seeds = (1, [5], [0]) if args.quick else (2, [5, 10, 15], [0, 1, 2, 3, 4])
    with tempfile.TemporaryDirectory(prefix="moved_days_") as tmp:
        days_dir = Path(tmp)
        track = moved_track(days_dir, seeds)
        names = {mv.name: [transform_day(DSWP, day, days_dir, mv) for day in DAYS] for mv in MOVES}
        table = {f"{mi}min": moved_success(days_dir, names, runs, mi) for mi in minutes}
    write_result(
        "moved_days",
        {
            "what": "the shared traces turned, mirrored, moved and time-shifted: closed-loop success on the DSWP days, "
            "rendezvous track on the engineered-whale traces",
            "quick": args.quick,
            "moves": [vars(mv) for mv in MOVES],
            "days": DAYS,
            "runs_per_day_and_move": runs,
            "acoustic_noise_deg": 5.0,
            "success": table,
            "track_seeds": seeds,
            "track_median_error_m": track,
            "track_floor_median_m": 100.0,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
