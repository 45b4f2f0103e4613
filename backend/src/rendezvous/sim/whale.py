"""The simulated whale: a trace's ground truth (position and surfacing), read only by the simulator.

Files of a trace PREFIX (see ../shared/data/README.md): `PREFIXground_truth.csv` (t, lon, lat, ... ; no header),
`PREFIXsurface_interval.csv` (start_s, end_s, fluke heading or None; seconds, unsorted) and
`PREFIXacoustic_end_start.csv` (silence_start_s, silence_end_s, ...). Times are trace seconds (may be negative).
Loaders are tolerant of unsorted rows, blank trailing columns, 'None', header rows and NaN, and raise
`InputError` with a one-line reason for anything unusable.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from rendezvous.core.geo import wrap_lon_deg
from rendezvous.errors import InputError

FloatArray = NDArray[np.float64]


def _float(text: str) -> float | None:
    text = text.strip()
    if not text or text.lower() in ("none", "nan", "null"):
        return None
    try:
        v = float(text)
    except ValueError:
        return None
    return v if math.isfinite(v) else None


def _rows(path: Path, min_cols: int) -> list[list[float]]:
    """Rows whose first `min_cols` cells are numbers (those cells only); other rows are skipped."""
    if not path.is_file():
        raise InputError(f"missing trace file: {path}")
    try:
        with path.open(newline="") as fh:
            raw = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise InputError(f"cannot read {path}: {err}") from err
    out: list[list[float]] = []
    for row in raw:
        vals = [_float(x) for x in row[:min_cols]]
        nums = [v for v in vals if v is not None]
        if len(nums) == min_cols:
            out.append(nums)
    return out


def load_intervals(path: Path) -> FloatArray:
    """(start_s, end_s) rows, sorted by start, overlapping rows merged; shape (K, 2)."""
    rows = _rows(path, 2)
    iv = sorted((min(r[0], r[1]), max(r[0], r[1])) for r in rows)
    merged: list[list[float]] = []
    for s, e in iv:
        if merged and s <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], e)
        else:
            merged.append([s, e])
    return np.asarray(merged, dtype=np.float64).reshape(-1, 2)


def load_track(path: Path) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(t, lon, lat) sorted by t, duplicates dropped, positions validated."""
    rows = _rows(path, 3)
    if len(rows) < 2:
        raise InputError(f"{path}: fewer than two ground-truth rows with t, lon, lat")
    a = np.asarray([r[:3] for r in rows], dtype=np.float64)
    a = a[np.argsort(a[:, 0], kind="stable")]
    keep = np.concatenate([[True], np.diff(a[:, 0]) > 0])
    a = a[keep]
    if np.any(np.abs(a[:, 1]) > 180.0) or np.any(np.abs(a[:, 2]) > 90.0):
        raise InputError(f"{path}: longitude/latitude out of range")
    return a[:, 0], a[:, 1], a[:, 2]


@dataclass(frozen=True)
class WhaleTruth:
    """Ground truth of one whale: 1 Hz-ish track (trace s, WGS84 deg), surface and silence intervals (s)."""

    t: FloatArray
    lon: FloatArray
    lat: FloatArray
    surface: FloatArray
    silence: FloatArray
    _surface: tuple[tuple[float, float], ...] = field(default=(), init=False, repr=False, compare=False)
    _silence: tuple[tuple[float, float], ...] = field(default=(), init=False, repr=False, compare=False)
    _lon_unwrapped: FloatArray = field(default_factory=lambda: np.zeros(0), init=False, repr=False, compare=False)

    @classmethod
    def load(cls, trace_dir: Path, prefix: str) -> WhaleTruth:
        """Read the trace's truth files (ground truth, surface intervals, acoustic silences if present)."""
        d = Path(trace_dir)
        if not d.is_dir():
            raise InputError(f"trace folder not found: {d}")
        t, lon, lat = load_track(d / f"{prefix}ground_truth.csv")
        surface = load_intervals(d / f"{prefix}surface_interval.csv")
        if surface.shape[0] == 0:
            raise InputError(f"{d / (prefix + 'surface_interval.csv')}: no surface intervals")
        sil_path = d / f"{prefix}acoustic_end_start.csv"
        silence = load_intervals(sil_path) if sil_path.is_file() else surface.copy()
        return cls(t, lon, lat, surface, silence)

    def position(self, t: float | FloatArray) -> tuple[FloatArray, FloatArray]:
        """(lon, lat) at trace time t, linearly interpolated, held at the ends. Longitude is interpolated along
        the track (unwrapped), so a step across the antimeridian stays short; it is returned in [-180, 180)."""
        return wrap_lon_deg(np.interp(t, self.t, self._lon_unwrapped)), np.asarray(np.interp(t, self.t, self.lat))

    def at_surface(self, t: float) -> bool:
        """Whether the whale is at the surface at t (inside a closed surface interval)."""
        return any(s <= t <= e for s, e in self._surface)

    def vocal(self, t: float) -> bool:
        """Whether the whale is clicking at t (outside every silence interval)."""
        return not any(s <= t <= e for s, e in self._silence)

    def __post_init__(self) -> None:
        # plain tuples: interval tests run every simulated second, faster in Python than through numpy
        object.__setattr__(self, "_surface", tuple((float(a), float(b)) for a, b in self.surface))
        object.__setattr__(self, "_silence", tuple((float(a), float(b)) for a, b in self.silence))
        object.__setattr__(self, "_lon_unwrapped", np.unwrap(self.lon, period=360.0))

    def study_windows(self, first: int = 0) -> tuple[float, float, float]:
        """(first surfacing end, third surfacing end, third surfacing start) for surfacings first..first+2."""
        if self.surface.shape[0] < first + 3:
            raise InputError(
                f"the study needs three consecutive surfacings from #{first}; the trace has {self.surface.shape[0]}"
            )
        return float(self.surface[first, 1]), float(self.surface[first + 2, 1]), float(self.surface[first + 2, 0])
