"""A local ENU frame that remembers its recent scalar conversions, for the simulator's per-tick bookkeeping.

One simulated second converts the same point several times: the UAV's position for its track and for its
telemetry, the boat's for its track and its fix, the crew's target (one belief candidate) every second while the
snapshot holds. Scalar calls are answered from a small table keyed on the exact input, so the answers are the
very same numbers `LocalFrame` gives; array calls go straight through.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from numpy.typing import ArrayLike

from rendezvous.core.geo import FloatArray, LocalFrame

MEMO_SIZE = 256
"""Entries kept per direction; the table is emptied when it fills (recent points are what repeat)."""


@dataclass(frozen=True)
class MemoFrame(LocalFrame):
    """`LocalFrame` (lon0, lat0 WGS84 degrees) with scalar conversions memoised."""

    _ll: dict[tuple[float, float], tuple[FloatArray, FloatArray]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _en: dict[tuple[float, float], tuple[FloatArray, FloatArray]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def to_lonlat(self, east: ArrayLike, north: ArrayLike) -> tuple[FloatArray, FloatArray]:
        if not (isinstance(east, float) and isinstance(north, float)):
            return super().to_lonlat(east, north)
        return _memo(self._ll, (east, north), super().to_lonlat)

    def to_enu(self, lon: ArrayLike, lat: ArrayLike) -> tuple[FloatArray, FloatArray]:
        if not (isinstance(lon, float) and isinstance(lat, float)):
            return super().to_enu(lon, lat)
        return _memo(self._en, (lon, lat), super().to_enu)


def _memo(
    table: dict[tuple[float, float], tuple[FloatArray, FloatArray]],
    key: tuple[float, float],
    convert: Callable[[float, float], tuple[FloatArray, FloatArray]],
) -> tuple[FloatArray, FloatArray]:
    hit = table.get(key)
    if hit is None:
        if len(table) >= MEMO_SIZE:
            table.clear()
        hit = table[key] = convert(*key)
    return hit
