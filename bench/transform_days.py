"""Whale-days the method has never seen, made from the shared DSWP days by moves that keep every physical fact.

A transformed day is the same whale on the same dive schedule with its horizontal track turned by `rotate_deg`
(compass, about its first fix), optionally mirrored east-west first, carried to another place on the globe
(`lon0`, `lat0`: where the first fix lands) and shifted in time by `shift_s`. Distances, speeds, turning and the
surface and silence intervals are kept (fluke headings are turned with the track); what changes is everything a
method could have been fitted to by accident: the compass headings of the whale's travel, its handedness, the
latitude (metres per degree of longitude: 39 km at Andenes against 107 km at Dominica), a track across the
antimeridian, and the trace's time base.

Only the simulator's truth files are written (ground truth, surface intervals, acoustic silences); the shared
days' `aoa.csv` and `xy.csv` are synthetic and no study reads them. Pure file-to-file; no randomness.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rendezvous.core.geo import LocalFrame
from rendezvous.sim.whale import load_track


@dataclass(frozen=True)
class Move:
    """One transform: turn (compass deg, clockwise), mirror east-west first, new first-fix place, time shift (s)."""

    name: str
    rotate_deg: float
    mirror: bool
    lon0: float
    lat0: float
    shift_s: float


# A site per move, each a real sperm-whale ground: the Azores, Andenes (69 N, north of the Arctic circle),
# Kaikoura (southern hemisphere) and Taveuni, Fiji (1.6 km west of the antimeridian,
# turned to travel east across it).
MOVES = (
    Move("azores-rot90", 90.0, False, -28.6, 38.4, 0.0),
    Move("andenes-mirror", 0.0, True, 16.0, 69.3, 3600.0),
    Move("kaikoura-rot200-mirror", 200.0, True, 173.7, -42.5, -5000.0),
    Move("fiji-antimeridian-rot260", 260.0, False, 179.985, -16.8, 86400.0),
)


def _heading(text: str, move: Move) -> str:
    """A fluke-heading cell turned with the track ('None' and blanks kept as they are)."""
    try:
        h = float(text)
    except ValueError:
        return text
    if not math.isfinite(h):
        return text
    if move.mirror:
        h = -h
    return repr((h + move.rotate_deg) % 360.0)


def _intervals(src: Path, dst: Path, move: Move) -> None:
    with src.open(newline="") as fh:
        rows = list(csv.reader(fh))
    out = []
    for row in rows:
        cells = list(row)
        for k in (0, 1):
            if k < len(cells):
                try:
                    cells[k] = repr(float(cells[k]) + move.shift_s)
                except ValueError:
                    pass
        if len(cells) > 2:
            cells[2] = _heading(cells[2], move)
        out.append(cells)
    with dst.open("w", newline="") as fh:
        csv.writer(fh).writerows(out)


def transform_day(src_dir: Path, prefix: str, dst_dir: Path, move: Move) -> str:
    """Write the moved copy of day `prefix` into dst_dir; returns its prefix (`<move>_<prefix>`)."""
    t, lon, lat = load_track(src_dir / f"{prefix}ground_truth.csv")
    e, n = LocalFrame(float(lon[0]), float(lat[0])).to_enu(lon, lat)
    if move.mirror:
        e = -e
    a = math.radians(move.rotate_deg)  # compass: clockwise seen from above, so east turns towards south
    e2 = e * math.cos(a) + n * math.sin(a)
    n2 = -e * math.sin(a) + n * math.cos(a)
    lon2, lat2 = LocalFrame(move.lon0, move.lat0).to_lonlat(e2, n2)
    lon2 = (np.asarray(lon2) + 180.0) % 360.0 - 180.0
    name = f"{move.name}_{prefix}"
    dst_dir.mkdir(parents=True, exist_ok=True)
    with (dst_dir / f"{name}ground_truth.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        for ti, lo, la in zip(t + move.shift_s, lon2, lat2, strict=True):
            w.writerow([repr(float(ti)), repr(float(lo)), repr(float(la)), "", "", ""])
    for kind in ("surface_interval", "acoustic_end_start"):
        src = src_dir / f"{prefix}{kind}.csv"
        if src.is_file():
            _intervals(src, dst_dir / f"{name}{kind}.csv", move)
    return name
