"""Score `rendezvous track` output exactly as targets.md says ("Localisation of whales from acoustic AOA").

For each ground-truth point from 10 minutes after the first valid bearing on (truth sampled every 10 s), take the
latest snapshot no older than 30 s; error = distance from the highest-weight candidate of the nearest belief to
the truth ("nearest" = the belief whose highest-weight candidate is nearest). A point with no snapshot (or a
snapshot without beliefs) is missed. Also reported: a stricter reading (nearest belief by any of its candidates,
error still from its highest-weight one) and the trivial "whale at the array" baseline.

Usage: .venv/bin/python bench/score_track.py OUT.jsonl TRACE_DIR PREFIX
This file reads ground truth; it is a benchmark, never part of `rendezvous track`.
"""

from __future__ import annotations

import bisect
import csv
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
from geographiclib.geodesic import Geodesic

START_AFTER_S = 600.0
STEP_S = 10.0
MAX_AGE_S = 30.0


def _dist(lon0: float, lat0: float, lon1: float, lat1: float) -> float:
    return float(Geodesic.WGS84.Inverse(lat0, lon0, lat1, lon1)["s12"])


def load_truth(trace_dir: Path, prefix: str) -> np.ndarray:
    rows = [r for r in csv.reader((trace_dir / f"{prefix}ground_truth.csv").open()) if r and r[0].strip()]
    a = np.array([[float(r[0]), float(r[1]), float(r[2])] for r in rows])
    a = a[np.argsort(a[:, 0])]
    a[:, 1] = np.unwrap(a[:, 1], period=360.0)  # interpolation the short way across 180 deg (geodesics take any lon)
    return a


def load_sensor(trace_dir: Path, prefix: str) -> tuple[np.ndarray, float]:
    """Acoustic sensor positions (t, lon, lat) and the time of the first valid bearing."""
    pos, first = [], np.inf
    for r in csv.reader((trace_dir / f"{prefix}aoa.csv").open()):
        if len(r) < 8 or r[7].strip().lower() not in ("acoustic", "a"):
            continue
        t, lon, lat = float(r[0]), float(r[1]), float(r[2])
        if np.isfinite(lon) and np.isfinite(lat):
            pos.append((t, lon, lat))
        c1, c2 = (float(x) if x.strip() else np.nan for x in r[4:6])
        if np.isfinite(c1) and np.isfinite(c2):
            first = min(first, t)
    a = np.array(sorted(pos))
    a[:, 1] = np.unwrap(a[:, 1], period=360.0)
    return a, float(first)


def score_snapshots(snaps: list[dict[str, Any]], trace_dir: Path, prefix: str) -> dict[str, Any]:
    truth = load_truth(trace_dir, prefix)
    sensor, first = load_sensor(trace_dir, prefix)
    times = np.arange(first + START_AFTER_S, truth[-1, 0] + 1e-9, STEP_S)
    snaps = sorted(snaps, key=lambda s: s["t"])
    st = [float(s["t"]) for s in snaps]
    err, strict, trivial = [], [], []
    missed = 0
    for t in times:
        lon, lat = float(np.interp(t, truth[:, 0], truth[:, 1])), float(np.interp(t, truth[:, 0], truth[:, 2]))
        alon, alat = float(np.interp(t, sensor[:, 0], sensor[:, 1])), float(np.interp(t, sensor[:, 0], sensor[:, 2]))
        trivial.append(_dist(alon, alat, lon, lat))
        i = bisect.bisect_right(st, t) - 1
        if i < 0 or t - st[i] > MAX_AGE_S or not snaps[i]["beliefs"]:
            missed += 1
            continue
        best, best_any, best_any_err = np.inf, np.inf, np.inf
        for b in snaps[i]["beliefs"]:
            cands = b["candidates"]
            top = max(cands, key=lambda c: c["weight"])
            d_top = _dist(top["lon"], top["lat"], lon, lat)
            best = min(best, d_top)
            d_any = min(_dist(c["lon"], c["lat"], lon, lat) for c in cands)
            if d_any < best_any:
                best_any, best_any_err = d_any, d_top
        err.append(best)
        strict.append(best_any_err)
    n = len(times)
    return {
        "prefix": prefix,
        "points": n,
        "coverage": round((n - missed) / n, 4) if n else 0.0,
        "median_error_m": round(float(np.median(err)), 1) if err else None,
        "median_error_strict_m": round(float(np.median(strict)), 1) if strict else None,
        "p90_error_m": round(float(np.percentile(err, 90)), 1) if err else None,
        "trivial_median_m": round(float(np.median(trivial)), 1),
    }


def score_file(path: Path, trace_dir: Path, prefix: str) -> dict[str, Any]:
    snaps = [json.loads(line) for line in path.open() if line.strip()]
    return score_snapshots(snaps, trace_dir, prefix)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    print(json.dumps(score_file(Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]), indent=2))
