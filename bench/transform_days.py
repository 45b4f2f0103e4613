"""Traces the method has never seen, made from the shared ones by moves that keep every physical fact.

A moved trace is the same whale (or engineered source) and the same boat with every horizontal position turned
by `rotate_deg` (compass, about the first ground-truth fix), optionally mirrored east-west first, carried to
another place on the globe (`lon0`, `lat0`: where that fix lands) and shifted in time by `shift_s`. Kept:
distances, speeds, turning, the surface and silence intervals, and the bearings' errors (fluke headings and
bearings are turned with the track; kept to 0.15 deg at Andenes, where meridians 5 km apart converge by 0.12
deg). Changed: everything a method could have been fitted to by accident: the compass headings of travel,
handedness, the latitude (metres per degree of longitude: 39 km at Andenes against 107 km at Dominica), a track
across the antimeridian, and the trace's time base.

Written: ground truth (its valid rows as `load_track` reads them: sorted, t, lon, lat), surface intervals, acoustic
silences, the boat GPS track when there is one, and on request the bearings (`aoa.csv`: the engineered traces' are
real; the DSWP days' are synthetic, unusable and not moved). In all but the ground truth, NaN rows and blank cells
are kept as written. Pure file-to-file; no randomness.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from numpy.typing import ArrayLike

from rendezvous.core.geo import FloatArray, LocalFrame, wrap_lon_deg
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


# A site per move, each a real sperm-whale ground and every moved DSWP whale position at sea (Natural Earth 50 m
# land, as the console draws it): the Azores, off Andenes at the Bleik canyon (69 N, north of the Arctic circle),
# Kaikoura (southern hemisphere) and the Koro Sea, Fiji (1.6 km west of the antimeridian, turned to travel east
# across it). Andenes and Fiji were first placed on Andoya's and Taveuni's shores (half and a fifth of the whale
# positions on land); the simulation does not know land, so only the map showed it.
MOVES = (
    Move("azores-rot90", 90.0, False, -28.6, 38.4, 0.0),
    Move("andenes-mirror", 0.0, True, 15.6, 69.4, 3600.0),
    Move("kaikoura-rot200-mirror", 200.0, True, 173.7, -42.5, -5000.0),
    Move("fiji-antimeridian-rot260", 260.0, False, 179.985, -17.3, 86400.0),
)


class _Mover:
    """The move of one trace: positions about its first ground-truth fix, compass headings, times."""

    def __init__(self, lon0: float, lat0: float, move: Move) -> None:
        self.move, self.src, self.dst = move, LocalFrame(lon0, lat0), LocalFrame(move.lon0, move.lat0)
        self.c, self.s = math.cos(math.radians(move.rotate_deg)), math.sin(math.radians(move.rotate_deg))

    def place(self, lon: ArrayLike, lat: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """WGS84 degrees in, moved WGS84 degrees out (longitude in [-180, 180))."""
        e, n = self.src.to_enu(lon, lat)
        if self.move.mirror:
            e = -e
        # compass rotation: clockwise seen from above, so north turns towards east
        lon2, lat2 = self.dst.to_lonlat(e * self.c + n * self.s, -e * self.s + n * self.c)
        return wrap_lon_deg(lon2), lat2

    def heading(self, h: float) -> float:
        """A compass heading or bearing (deg) turned with the track, in [0, 360)."""
        return ((-h if self.move.mirror else h) + self.move.rotate_deg) % 360.0

    def cell(self, text: str, convert: Callable[[float], float]) -> str:
        """A numeric CSV cell converted; blanks, 'None' and NaN kept as they were written."""
        try:
            v = float(text)
        except ValueError:
            return text
        return repr(convert(v)) if math.isfinite(v) else text

    def time(self, t: float) -> float:
        return t + self.move.shift_s


def _rewrite(src: Path, dst: Path, row: Callable[[list[str]], list[str]], header: bool = False) -> None:
    with src.open(newline="") as fh:
        rows = list(csv.reader(fh))
    out = rows[:1] if header else []
    out += [row(list(r)) if r else r for r in rows[1 if header else 0 :]]
    with dst.open("w", newline="") as fh:
        csv.writer(fh).writerows(out)


def _intervals(src: Path, dst: Path, mv: _Mover) -> None:
    """(start_s, end_s, fluke heading or None) rows."""

    def row(r: list[str]) -> list[str]:
        r[:2] = [mv.cell(x, mv.time) for x in r[:2]]
        if len(r) > 2:
            r[2] = mv.cell(r[2], mv.heading)
        return r

    _rewrite(src, dst, row)


def _aoa(src: Path, dst: Path, mv: _Mover) -> None:
    """t, sensor_lon, sensor_lat, aoa, cand1, cand2, std_deg, sensor_type. Acoustic angles are compass; the
    engineered traces' VHF angles are counter-clockwise from east (compass = 90 - value), turned the same way."""

    def vhf(v: float) -> float:
        return 90.0 - mv.heading(90.0 - v)

    def row(r: list[str]) -> list[str]:
        if len(r) < 8:
            return r
        r[:3] = _positions_row(r[:3], mv)
        turn = vhf if r[7].strip().lower() == "vhf" else mv.heading
        r[3:6] = [mv.cell(x, turn) for x in r[3:6]]
        return r

    _rewrite(src, dst, row)


def _positions_row(r: list[str], mv: _Mover) -> list[str]:
    try:
        t, lon, lat = float(r[0]), float(r[1]), float(r[2])
    except (ValueError, IndexError):
        return r
    if math.isfinite(lon) and math.isfinite(lat):
        lo, la = mv.place(lon, lat)
        r[1], r[2] = repr(float(lo)), repr(float(la))
    r[0] = repr(mv.time(t))
    return r


def transform_day(src_dir: Path, prefix: str, dst_dir: Path, move: Move, with_aoa: bool = False) -> str:
    """Write the moved copy of trace `prefix` into dst_dir; returns its prefix (`<move>_<prefix>`).

    Always: ground truth, surface intervals, acoustic silences; the boat's GPS track (`interpolated_c1_trace`)
    when there is one. `with_aoa`: the bearings too (the engineered traces' real ones; the DSWP days' are
    synthetic and not moved)."""
    t, lon, lat = load_track(src_dir / f"{prefix}ground_truth.csv")
    mv = _Mover(float(lon[0]), float(lat[0]), move)
    name = f"{move.name}_{prefix}"
    dst_dir.mkdir(parents=True, exist_ok=True)
    lon2, lat2 = mv.place(lon, lat)
    with (dst_dir / f"{name}ground_truth.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        for ti, lo, la in zip(t, lon2, lat2, strict=True):
            w.writerow([repr(mv.time(float(ti))), repr(float(lo)), repr(float(la)), "", "", ""])
    for kind in ("surface_interval", "acoustic_end_start"):
        src = src_dir / f"{prefix}{kind}.csv"
        if src.is_file():
            _intervals(src, dst_dir / f"{name}{kind}.csv", mv)
    gps = src_dir / f"{prefix}interpolated_c1_trace.csv"
    if gps.is_file():
        _rewrite(gps, dst_dir / f"{name}interpolated_c1_trace.csv", lambda r: _positions_row(r, mv), header=True)
    if with_aoa:
        _aoa(src_dir / f"{prefix}aoa.csv", dst_dir / f"{name}aoa.csv", mv)
    return name
