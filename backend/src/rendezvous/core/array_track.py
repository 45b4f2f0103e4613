"""Where the towed array was at any moment, from boat GPS fixes and the batches' array poses (ENU metres).

A batch carries one array pose, but its detections span ~10 s while the array moves 20-60 m. When boat fixes are
available, each detection is placed on the boat's own track ``tow`` metres (along the track) behind the boat at
the detection's time, its axis heading being the wake's local direction there (over +-``AXIS_SPAN_M`` along the
track: the array streams behind the boat along its wake, so in a turn its axis is not the chord to the boat).
The tow length is calibrated online as the median distance between the batches' poses and the boat at the same
time; until then ``default_tow_m`` is used. Without fixes, the batch pose is extrapolated with
the array's velocity. All times in seconds, positions ENU metres, headings compass degrees.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections import deque

import numpy as np
from numpy.typing import NDArray

from rendezvous.core.geo import bearing_deg

FloatArray = NDArray[np.float64]
WINDOW = 1200
"""Boat fixes used for interpolation: the latest 1200 (20 min at 1 Hz); detections and steps are recent."""
AXIS_SPAN_M = 10.0
"""Half-length (m) of the stretch of wake whose direction is the array axis."""


class ArrayTrack:
    """Boat fixes and array poses in time order, and the array pose/velocity interpolated from them."""

    def __init__(self, default_tow_m: float, keep_s: float = 3600.0) -> None:
        self.default_tow_m = default_tow_m
        self.keep_s = keep_s
        self._bt: list[float] = []
        self._be: list[float] = []
        self._bn: list[float] = []
        self._bs: list[float] = []
        self._pose: deque[tuple[float, float, float, float]] = deque(maxlen=64)
        self._tow: deque[float] = deque(maxlen=31)
        self._offset: deque[float] = deque(maxlen=31)
        self._cache: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None = None
        self._tow_m = default_tow_m
        self._off = 0.0

    # ------------------------------------------------------------------ inputs
    def add_boat(self, t: float, east: float, north: float) -> None:
        """A boat GPS fix; out-of-order or repeated times are ignored."""
        if self._bt and t <= self._bt[-1]:
            return
        s = self._bs[-1] + float(np.hypot(east - self._be[-1], north - self._bn[-1])) if self._bt else 0.0
        self._bt.append(t)
        self._be.append(east)
        self._bn.append(north)
        self._bs.append(s)
        self._cache = None
        if len(self._bt) > 4096 and t - self._bt[0] > self.keep_s:
            cut = len(self._bt) // 2
            del self._bt[:cut], self._be[:cut], self._bn[:cut], self._bs[:cut]

    def add_pose(self, t: float, east: float, north: float, heading_deg: float) -> None:
        """A batch's array pose; calibrates the tow length and heading offset against the boat track."""
        if self._pose and t < self._pose[-1][0]:
            return
        self._pose.append((t, east, north, heading_deg))
        if self.covers(t):
            be, bn = self._boat_at(np.array([t]))
            d = float(np.hypot(be[0] - east, bn[0] - north))
            if d > 1.0:
                self._tow.append(d)
                self._tow_m = float(np.median(self._tow))
            _, _, h = self._from_boat(np.array([t]))
            self._offset.append(float((heading_deg - h[0] + 180.0) % 360.0 - 180.0))
            self._off = float(np.median(self._offset))

    # ------------------------------------------------------------------ queries
    @property
    def tow_m(self) -> float:
        """Calibrated tow length (m), or the default until a pose and a boat fix coincide."""
        return self._tow_m

    def covers(self, t: float, slack_s: float = 5.0) -> bool:
        """True when the boat fixes in use (the last ``WINDOW`` of them) bracket t (within ``slack_s``)."""
        if len(self._bt) < 2:
            return False
        first = self._bt[max(0, len(self._bt) - WINDOW)]
        return first - slack_s <= t <= self._bt[-1] + slack_s

    def has_data(self) -> bool:
        return bool(self._bt) or bool(self._pose)

    def pose(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(east, north, heading) of the array at times t."""
        t = np.asarray(t, dtype=np.float64)
        if self._bt and self.covers(float(np.min(t))) and self.covers(float(np.max(t))) and len(self._bt) >= 2:
            e, n, h = self._from_boat(t)
            return e, n, (h + self._off) % 360.0
        if self._pose:
            tp, ep, np_, hp = self._pose[-1]
            ve, vn = self._pose_velocity()
            return ep + ve * (t - tp), np_ + vn * (t - tp), np.full_like(t, hp)
        if self._bt:
            return np.full_like(t, self._be[-1]), np.full_like(t, self._bn[-1]), np.zeros_like(t)
        return np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)

    def course(self, t: float, span_s: float = 10.0) -> float | None:
        """The boat's course over ground (compass deg) over about ``span_s`` seconds of fixes up to t; None without
        two fixes that far apart, or when the boat moved less than a metre (its course is then undefined)."""
        i = bisect_right(self._bt, t) - 1
        if i < 1:
            return None
        j = max(bisect_right(self._bt, self._bt[i] - span_s) - 1, 0)
        de, dn = self._be[i] - self._be[j], self._bn[i] - self._bn[j]
        if j >= i or math.hypot(de, dn) < 1.0:
            return None
        return float(bearing_deg(de, dn))

    def velocity(self, t: float, window_s: float = 60.0) -> FloatArray:
        """Array velocity (m/s, ENU) averaged over the ``window_s`` seconds before t."""
        t0 = t - window_s
        if self.covers(t) and not self.covers(t0):
            t0 = self._bt[max(0, len(self._bt) - WINDOW)]
        if t - t0 < 1.0:
            ve, vn = self._pose_velocity()
            return np.array([ve, vn])
        e, n, _ = self.pose(np.array([t0, t]))
        return np.array([(e[1] - e[0]) / (t - t0), (n[1] - n[0]) / (t - t0)])

    def followed(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Position (ENU m) of what the crew steers: the boat when fixes cover t, else the array."""
        t = np.asarray(t, dtype=np.float64)
        if len(self._bt) >= 2 and self.covers(float(np.min(t))) and self.covers(float(np.max(t))):
            return self._boat_at(t)
        e, n, _ = self.pose(t)
        return e, n

    def boat_position(self) -> tuple[float, float] | None:
        """Latest boat fix (ENU m) or None."""
        return (self._be[-1], self._bn[-1]) if self._bt else None

    # ------------------------------------------------------------------ internals
    def _arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        if self._cache is None:
            k = max(0, len(self._bt) - WINDOW)
            self._cache = (
                np.array(self._bt[k:]),
                np.array(self._be[k:]),
                np.array(self._bn[k:]),
                np.array(self._bs[k:]),
            )
        return self._cache

    def _boat_at(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        bt, be, bn, _ = self._arrays()
        return np.interp(t, bt, be), np.interp(t, bt, bn)

    def _from_boat(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        bt, be, bn, bs = self._arrays()
        s = np.interp(t, bt, bs) - self.tow_m
        ta = np.interp(s, bs, bt)
        e, n = np.interp(ta, bt, be), np.interp(ta, bt, bn)
        ahead = np.interp(np.minimum(s + AXIS_SPAN_M, bs[-1]), bs, bt)
        behind = np.interp(s - AXIS_SPAN_M, bs, bt)
        de = np.interp(ahead, bt, be) - np.interp(behind, bt, be)
        dn = np.interp(ahead, bt, bn) - np.interp(behind, bt, bn)
        h = np.degrees(np.arctan2(de, dn)) % 360.0
        # Boat stopped on its own wake: fall back to the latest pose's heading or the motion direction.
        still = np.hypot(de, dn) < 1.0
        if np.any(still):
            h = np.where(still, self._pose[-1][3] if self._pose else 0.0, h)
        return e, n, h

    def _pose_velocity(self) -> tuple[float, float]:
        if len(self._pose) < 2:
            return 0.0, 0.0
        t1, e1, n1, _ = self._pose[-1]
        for t0, e0, n0, _ in reversed(self._pose):
            if t1 - t0 >= 30.0:
                return (e1 - e0) / (t1 - t0), (n1 - n0) / (t1 - t0)
        t0, e0, n0, _ = self._pose[0]
        if t1 - t0 <= 0:
            return 0.0, 0.0
        return (e1 - e0) / (t1 - t0), (n1 - n0) / (t1 - t0)
