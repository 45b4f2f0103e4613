"""Closed-loop study benchmark: wall time of 60 runs of ~2 h, and the success table of targets.md.

1. Speed: 60 runs on the two longest shared DSWP days (30 each, ~1.8 h of trace time per run), 10 min battery,
   5 deg acoustic noise, 2 workers (CORES: targets.md's machine). targets.md: floor 600 s, goal 120 s.
2. Success: 40 runs per flight time (8 per whale-day on the 5 shared days) at 5 / 10 / 15 min, 5 deg noise,
   200 m radius; success recomputed here from the output tracks and the truth; runs airborne on an empty battery.
   targets.md: floor 92 / 97 / 98 %, goal 98 / 99.5 / 100 %, paper 91.5 / 96.6 / 98.3 %.

`--quick` runs 2 per day and 10 speed runs (for a smoke check); `--part speed|success` and `--minutes 5,10`
measure one part (the other figures of bench/results/simulate.json are kept, each with its `measured_at`).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path
from typing import Any

from geographiclib.geodesic import Geodesic

from rendezvous.commands.simulate import run_study
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.whale import WhaleTruth

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "bench" / "results" / "simulate.json"
DSWP = Path(os.environ.get("RENDEZVOUS_SHARED_DATA", REPO.parent / "shared" / "data")) / "traces" / "dswp"
DAYS = ["2005-3-10_5733", "2008-3-26_5723", "2008-4-27_5698", "2008-5-2_5561", "2008-5-5_5560"]
LONG = ["2008-5-2_5561", "2008-5-5_5560"]
CORES = min(2, os.cpu_count() or 1)  # targets.md times "this kind of machine: 2 cores", whatever this one has
TARGETS = {5: (91.5, 92.0, 98.0), 10: (96.6, 97.0, 99.5), 15: (98.3, 98.0, 100.0)}  # paper, floor, goal (%)


def recompute(run: dict[str, Any], whale: WhaleTruth, radius: float) -> bool:
    """Success from the UAV track and the truth alone (WGS84 geodesic distance)."""
    for t, lon, lat, _alt in run["uav_track"]:
        if whale.at_surface(t):
            wlon, wlat = whale.position(t)
            if Geodesic.WGS84.Inverse(lat, lon, float(wlat), float(wlon), Geodesic.DISTANCE)["s12"] <= radius:
                return True
    return False


def _steal_s() -> float | None:
    """CPU time stolen from this VM by its host so far (s, all cores; Linux /proc/stat), None elsewhere."""
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def _cpu_s() -> float:
    """CPU time (s) of this process and its reaped children (the study's worker pool)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def speed(n_per_day: int) -> dict[str, Any]:
    """Wall time of the runs, with the CPU time they used and the time the host stole from this VM meanwhile: on
    a shared machine the wall time alone mixes the code's speed with the neighbours'."""
    steal0, cpu0 = _steal_s(), _cpu_s()
    t0 = time.perf_counter()
    trace_s = 0.0
    runs = 0
    for k, day in enumerate(LONG):
        out = run_study(StudyConfig(DSWP, day, flight_time_min=10.0, runs=n_per_day, seed=100 + k), CORES)
        trace_s += sum(r["end_t"] - r["start_t"] for r in out["runs"])
        runs += len(out["runs"])
    wall = time.perf_counter() - t0
    cpu = _cpu_s() - cpu0
    steal1 = _steal_s()
    stolen = None if steal0 is None or steal1 is None else steal1 - steal0
    return {
        "runs": runs,
        "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1),
        "cores": CORES,
        "cpu_s_per_60_runs_per_core": round(cpu * 60.0 / runs / CORES, 1),
        "stolen_share_of_cores": None if stolen is None else round(stolen / (wall * (os.cpu_count() or 1)), 3),
        "trace_h_per_run": round(trace_s / runs / 3600.0, 2),
        "wall_s_per_60_runs": round(wall * 60.0 / runs, 1),
        "floor_s": 600.0,
        "goal_s": 120.0,
        "vs_floor": round(wall * 60.0 / runs / 600.0, 3),
        "vs_goal": round(wall * 60.0 / runs / 120.0, 3),
        "real_time_factor": round(trace_s / wall, 1),
    }


def success(n_per_day: int, minutes_list: list[int]) -> dict[str, Any]:
    table = {}
    for minutes in minutes_list:
        paper, floor, goal = TARGETS[minutes]
        ok = total = empty = flights = 0
        per_day = {}
        for k, day in enumerate(DAYS):
            out = run_study(StudyConfig(DSWP, day, flight_time_min=float(minutes), runs=n_per_day, seed=10 * k), CORES)
            whale = WhaleTruth.load(DSWP, day)
            hits = [recompute(r, whale, 200.0) for r in out["runs"]]
            assert hits == [r["success"] for r in out["runs"]], "reported success differs from the tracks"
            per_day[day] = sum(hits)
            ok += sum(hits)
            total += len(hits)
            empty += sum(1 for r in out["runs"] if r["battery_empty_airborne"])
            flights += sum(r["flights"] for r in out["runs"])
        rate = 100.0 * ok / total
        table[f"{minutes}min"] = {
            "runs": total,
            "success_pct": round(rate, 1),
            "per_day_successes": per_day,
            "battery_empty_airborne_runs": empty,
            "mean_flights": round(flights / total, 2),
            "paper_pct": paper,
            "floor_pct": floor,
            "goal_pct": goal,
            "meets_floor": rate >= floor,
            "meets_goal": rate >= goal,
        }
        print(
            f"{minutes:>2} min: {rate:5.1f} % of {total} (floor {floor}, paper {paper}), empty-battery runs {empty}",
            flush=True,
        )
    return table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few runs (smoke check)")
    ap.add_argument("--part", choices=("all", "speed", "success"), default="all", help="what to measure")
    ap.add_argument("--minutes", default="5,10,15", help="flight times for the success table (comma-separated)")
    args = ap.parse_args()
    minutes = [int(m) for m in args.minutes.split(",") if m.strip()]
    if any(m not in TARGETS for m in minutes):
        ap.error(f"--minutes must be among {sorted(TARGETS)}")
    # a partial run keeps the other figures of the last results file (each part says when it was measured)
    res: dict[str, Any] = json.loads(OUT.read_text()) if OUT.is_file() and args.part != "all" else {}
    res.update({"what": "rendezvous simulate: speed and success", "quick": args.quick})
    stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    if args.part in ("all", "speed"):
        res["speed"] = speed(5 if args.quick else 30) | {"measured_at": stamp}
        print(json.dumps(res["speed"]), flush=True)
    if args.part in ("all", "success"):
        table = res.get("success", {}) if args.part != "all" else {}
        for key, row in success(2 if args.quick else 8, minutes).items():
            table[key] = row | {"measured_at": stamp}
        res["success"] = table
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(res, indent=1))
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
