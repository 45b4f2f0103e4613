"""Simulated sensors: the towed 4-element linear hydrophone array (PAMGuard AOA batches) and the UAV VHF payload.

Towed array: a point `cable_m` astern of the boat along its wake (the cable lies on the path the boat took, so
in a turn the array is still on that path, not on the chord to the boat); its axis is the wake's local direction
there (over +-`axis_span_m`). A linear array measures only the angle between that axis and the source (0..180 deg,
PAMGuard's convention), so each detection stands for a mirror pair of world bearings. While the whale clicks, a
batch every `batch_s` carries Poisson(`clicks_per_batch`) detections: true axis angle + Gaussian noise (reflected
into 0..180), the noise std as `std_deg`, and a received level falling 20 log10(range). Beyond `max_range_m`
nothing is heard. VHF: while the whale is at the surface and the UAV is airborne within `vhf_range_m`, one
unambiguous bearing per `vhf_every_s` from the UAV to the whale, truth + Gaussian noise.
ENU metres in the simulator's frame, compass degrees, seconds.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ArrayConfig:
    """Towed-array and detection model parameters."""

    cable_m: float = 100.0
    batch_s: float = 10.0
    clicks_per_batch: float = 5.0
    noise_deg: float = 5.0
    source_level_db: float = 190.0
    level_noise_db: float = 2.0
    max_range_m: float = 6000.0
    axis_span_m: float = 10.0

    def level_db(self, range_m: float) -> float:
        """Received level (dB) of a click from range_m metres: spherical spreading, 20 log10(range), from 1 m."""
        return self.source_level_db - 20.0 * math.log10(max(range_m, 1.0))


def _compass(dx: float, dy: float) -> float:
    return math.degrees(math.atan2(dx, dy)) % 360.0


def _reflect_0_180(a: float) -> float:
    a = abs(a) % 360.0
    return 360.0 - a if a > 180.0 else a


@dataclass
class TowedArray:
    """Array pose (ENU m, axis heading compass deg) dragged behind the boat."""

    cfg: ArrayConfig
    east: float = 0.0
    north: float = 0.0
    heading_deg: float = 0.0
    pending: list[dict[str, float]] = field(default_factory=list)

    wake: deque[tuple[float, float, float]] = field(default_factory=deque)

    def place_behind(self, boat: tuple[float, float], boat_heading_deg: float) -> None:
        """Start with a straight wake astern of a boat heading boat_heading_deg, the array `cable_m` down it."""
        r = math.radians(boat_heading_deg)
        back = self.cfg.cable_m + 2.0 * self.cfg.axis_span_m
        self.wake = deque(
            [
                (boat[0] - back * math.sin(r), boat[1] - back * math.cos(r), 0.0),
                (boat[0], boat[1], back),
            ]
        )
        self._settle()

    def follow(self, boat: tuple[float, float]) -> None:
        """The boat moved to `boat`: extend the wake and slide the array along it."""
        e, n, s = self.wake[-1]
        d = math.hypot(boat[0] - e, boat[1] - n)
        if d > 1e-6:
            self.wake.append((boat[0], boat[1], s + d))
        keep_from = self.wake[-1][2] - self.cfg.cable_m - 3.0 * self.cfg.axis_span_m
        while len(self.wake) > 2 and self.wake[1][2] <= keep_from:
            self.wake.popleft()
        self._settle()

    def _at(self, s: float) -> tuple[float, float]:
        """Wake point at arc length s (clamped to the wake kept)."""
        pts = self.wake
        if s <= pts[0][2]:
            return pts[0][0], pts[0][1]
        for (e0, n0, s0), (e1, n1, s1) in zip(pts, list(pts)[1:], strict=False):
            if s <= s1:
                k = (s - s0) / (s1 - s0) if s1 > s0 else 0.0
                return e0 + k * (e1 - e0), n0 + k * (n1 - n0)
        return pts[-1][0], pts[-1][1]

    def _settle(self) -> None:
        s = self.wake[-1][2] - self.cfg.cable_m
        self.east, self.north = self._at(s)
        a, b = self._at(s - self.cfg.axis_span_m), self._at(s + self.cfg.axis_span_m)
        if math.hypot(b[0] - a[0], b[1] - a[1]) > 1e-6:
            self.heading_deg = _compass(b[0] - a[0], b[1] - a[1])

    def listen(self, t: float, dt: float, whale: tuple[float, float], vocal: bool, rng: np.random.Generator) -> None:
        """Collect the clicks heard during the step [t - dt, t)."""
        if not vocal:
            return
        dx, dy = whale[0] - self.east, whale[1] - self.north
        rng_m = math.hypot(dx, dy)
        if rng_m > self.cfg.max_range_m:
            return
        n = int(rng.poisson(self.cfg.clicks_per_batch * dt / self.cfg.batch_s))
        for _ in range(n):
            true_angle = _reflect_0_180(_compass(dx, dy) - self.heading_deg)
            angle = _reflect_0_180(true_angle + rng.normal(0.0, self.cfg.noise_deg))
            level = self.cfg.level_db(rng_m) + rng.normal(0.0, self.cfg.level_noise_db)
            self.pending.append(
                {
                    "t": round(t - dt * float(rng.random()), 3),
                    "angle_deg": round(min(max(angle, 0.0), 180.0), 3),
                    "std_deg": round(max(self.cfg.noise_deg, 0.1), 3),
                    "amplitude_db": round(min(max(level, 0.0), 250.0), 2),
                }
            )

    def batch(self, t: float, lonlat: tuple[float, float]) -> dict[str, object] | None:
        """The AcousticAoaBatch payload of the clicks collected since the last batch (None if none)."""
        if not self.pending:
            return None
        det = sorted(self.pending, key=lambda d: d["t"])
        self.pending = []
        return {
            "type": "acoustic_aoa_batch",
            "source": "sim-array",
            "t": t,
            "array": {"lat": lonlat[1], "lon": lonlat[0], "heading_deg": round(self.heading_deg % 360.0, 3) % 360.0},
            "detections": det,
        }


@dataclass
class VhfConfig:
    """VHF AOA from the UAV payload."""

    noise_deg: float = 5.0
    every_s: float = 40.0
    range_m: float = 2000.0
    freq_mhz: float = 148.7


def vhf_aoa(
    t: float,
    cfg: VhfConfig,
    uav: tuple[float, float],
    uav_lonlat: tuple[float, float],
    whale: tuple[float, float],
    rng: np.random.Generator,
) -> dict[str, object] | None:
    """A VhfAoa payload from the UAV at `uav` to the whale, or None out of range."""
    dx, dy = whale[0] - uav[0], whale[1] - uav[1]
    if math.hypot(dx, dy) > cfg.range_m:
        return None
    bearing = (_compass(dx, dy) + rng.normal(0.0, cfg.noise_deg)) % 360.0
    return {
        "type": "vhf_aoa",
        "source": "sim-uav-vhf",
        "t": t,
        "freq_mhz": cfg.freq_mhz,
        "lat": uav_lonlat[1],
        "lon": uav_lonlat[0],
        "bearing_deg": round(bearing, 3) % 360.0,
        "std_deg": max(cfg.noise_deg, 0.1),
        "pulses": 30,
    }
