"""WGS84 geodetic <-> local East-North-Up (ENU) metres, compass bearings and ranges.

A `LocalFrame` is a tangent plane at a fixed origin (longitude, latitude on the WGS84 ellipsoid, height 0).
Conversions go through Earth-centred Earth-fixed (ECEF) coordinates, so they are exact on the ellipsoid (the
vertical component is dropped; at 10 km from the origin that moves a point horizontally by well under 1 cm).
All functions are vectorised over numpy arrays. Bearings are compass degrees, clockwise from true north.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

WGS84_A = 6378137.0
"""WGS84 semi-major axis, metres."""
WGS84_F = 1.0 / 298.257223563
"""WGS84 flattening."""
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
"""WGS84 first eccentricity squared."""

FloatArray = NDArray[np.float64]


def _ecef(
    lon_deg: FloatArray | np.float64, lat_deg: FloatArray | np.float64, h: FloatArray | float = 0.0
) -> FloatArray:
    """Geodetic (degrees, metres above the ellipsoid) to ECEF metres, shape (..., 3)."""
    lam = np.radians(lon_deg)
    phi = np.radians(lat_deg)
    sphi = np.sin(phi)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * sphi * sphi)
    x = (n + h) * np.cos(phi) * np.cos(lam)
    y = (n + h) * np.cos(phi) * np.sin(lam)
    z = (n * (1.0 - WGS84_E2) + h) * sphi
    return _last_axis(x, y, z)


def _last_axis(x: FloatArray, y: FloatArray, z: FloatArray) -> FloatArray:
    """x, y, z (same shape) stacked on a new last axis of length 3: np.stack's result, without its overhead on
    the scalars the simulator converts every second."""
    out = np.empty((*np.shape(x), 3), dtype=np.float64)
    out[..., 0], out[..., 1], out[..., 2] = x, y, z
    return out


def _geodetic(xyz: FloatArray) -> tuple[FloatArray, FloatArray]:
    """ECEF metres (..., 3) to (lon_deg, lat_deg); Bowring's iteration, converged to < 1e-12 rad."""
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    lon = np.arctan2(y, x)
    p = np.hypot(x, y)
    lat = np.arctan2(z, p * (1.0 - WGS84_E2))
    for _ in range(4):
        s = np.sin(lat)
        n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * s * s)
        lat = np.arctan2(z + WGS84_E2 * n * s, p)
    return np.degrees(lon), np.degrees(lat)


@dataclass(frozen=True)
class LocalFrame:
    """A local ENU tangent plane at (lon0, lat0), WGS84 degrees. East and north in metres."""

    lon0: float
    lat0: float
    _rot: FloatArray = field(init=False, repr=False, compare=False)
    _origin: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lam, phi = np.radians(self.lon0), np.radians(self.lat0)
        sl, cl, sp, cp = np.sin(lam), np.cos(lam), np.sin(phi), np.cos(phi)
        rot = np.array([[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]])
        object.__setattr__(self, "_rot", rot)
        object.__setattr__(self, "_origin", _ecef(np.float64(self.lon0), np.float64(self.lat0)))

    def _rotation(self) -> FloatArray:
        return self._rot

    def to_enu(self, lon: ArrayLike, lat: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """WGS84 degrees -> (east_m, north_m) in this frame."""
        lon_a = np.asarray(lon, dtype=np.float64)
        lat_a = np.asarray(lat, dtype=np.float64)
        d = _ecef(lon_a, lat_a) - self._origin
        enu = d @ self._rot.T
        return enu[..., 0], enu[..., 1]

    def to_lonlat(self, east: ArrayLike, north: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(east_m, north_m) in this frame -> WGS84 (lon_deg, lat_deg) on the ellipsoid surface."""
        e = np.asarray(east, dtype=np.float64)
        n = np.asarray(north, dtype=np.float64)
        rot = self._rotation()
        # Choose "up" so the point lies on the ellipsoid (u ~ -d^2 / 2R); one correction step is plenty.
        up = -(e * e + n * n) / (2.0 * WGS84_A)
        enu = _last_axis(e, n, up)
        xyz = enu @ rot + self._origin
        return _geodetic(xyz)


def lon_delta_deg(lon: float, lon0: float) -> float:
    """lon - lon0 in degrees, wrapped into [-180, 180): the short way round, also across the antimeridian."""
    d = lon - lon0
    return d if -180.0 <= d < 180.0 else (d + 180.0) % 360.0 - 180.0


def wrap_lon_deg(lon: ArrayLike) -> FloatArray:
    """Longitudes (degrees) wrapped into [-180, 180); values already inside are returned exactly."""
    a = np.asarray(lon, dtype=np.float64)
    return np.where((a < -180.0) | (a >= 180.0), (a + 180.0) % 360.0 - 180.0, a)


def bearing_deg(east: ArrayLike, north: ArrayLike) -> FloatArray:
    """Compass bearing (0..360, clockwise from north) of the ENU vector (east, north)."""
    b = np.degrees(np.arctan2(np.asarray(east, dtype=np.float64), np.asarray(north, dtype=np.float64)))
    return np.mod(b, 360.0)


def unit_vector(bearing: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """(east, north) unit vector of a compass bearing in degrees."""
    r = np.radians(np.asarray(bearing, dtype=np.float64))
    return np.sin(r), np.cos(r)


def bearing_between(e0: ArrayLike, n0: ArrayLike, e1: ArrayLike, n1: ArrayLike) -> FloatArray:
    """Compass bearing from point 0 to point 1, ENU metres in, degrees out."""
    return bearing_deg(np.asarray(e1) - np.asarray(e0), np.asarray(n1) - np.asarray(n0))


def range_between(e0: ArrayLike, n0: ArrayLike, e1: ArrayLike, n1: ArrayLike) -> FloatArray:
    """Horizontal distance in metres between ENU points."""
    de = np.asarray(e1, dtype=np.float64) - np.asarray(e0, dtype=np.float64)
    dn = np.asarray(n1, dtype=np.float64) - np.asarray(n0, dtype=np.float64)
    return np.asarray(np.hypot(de, dn), dtype=np.float64)


def destination(e: ArrayLike, n: ArrayLike, bearing: ArrayLike, dist_m: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The ENU point at distance dist_m (metres) along a compass bearing (degrees) from (e, n)."""
    ue, un = unit_vector(bearing)
    d = np.asarray(dist_m, dtype=np.float64)
    return np.asarray(e, dtype=np.float64) + ue * d, np.asarray(n, dtype=np.float64) + un * d


def haversine_m(lon0: ArrayLike, lat0: ArrayLike, lon1: ArrayLike, lat1: ArrayLike) -> FloatArray:
    """Great-circle distance in metres (mean Earth radius 6371008.8 m); good to ~0.5 % anywhere."""
    p0, p1 = np.radians(np.asarray(lat0, dtype=np.float64)), np.radians(np.asarray(lat1, dtype=np.float64))
    dl = np.radians(np.asarray(lon1, dtype=np.float64) - np.asarray(lon0, dtype=np.float64))
    a = np.sin((p1 - p0) / 2.0) ** 2 + np.cos(p0) * np.cos(p1) * np.sin(dl / 2.0) ** 2
    return np.asarray(2.0 * 6371008.8 * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0))), dtype=np.float64)
