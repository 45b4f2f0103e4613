"""Local ENU frame, bearings and ranges (core/geo.py)."""

from __future__ import annotations

import numpy as np
import pytest
from geographiclib.geodesic import Geodesic

from rendezvous.core.geo import (
    LocalFrame,
    bearing_between,
    bearing_deg,
    destination,
    haversine_m,
    lon_delta_deg,
    range_between,
    wrap_lon_deg,
)

ORIGIN = (-61.41, 15.27)  # Dominica, where the shared traces were recorded


def test_round_trip_is_exact_to_a_millimetre() -> None:
    f = LocalFrame(*ORIGIN)
    rng = np.random.default_rng(1)
    e, n = rng.uniform(-20_000, 20_000, 500), rng.uniform(-20_000, 20_000, 500)
    lon, lat = f.to_lonlat(e, n)
    e2, n2 = f.to_enu(lon, lat)
    assert np.max(np.hypot(e2 - e, n2 - n)) < 1e-3


def test_distances_and_bearings_match_geodesics_within_0_1_percent() -> None:
    f = LocalFrame(*ORIGIN)
    g = Geodesic.WGS84
    for lon, lat in [(-61.40, 15.28), (-61.43, 15.25), (-61.38, 15.27), (-61.41, 15.30)]:
        inv = g.Inverse(ORIGIN[1], ORIGIN[0], lat, lon)
        e, n = f.to_enu(lon, lat)
        assert float(np.hypot(e, n)) == pytest.approx(inv["s12"], rel=1e-3)
        assert float(bearing_deg(e, n)) == pytest.approx(inv["azi1"] % 360.0, abs=0.05)


def test_compass_convention() -> None:
    assert bearing_deg(0.0, 1.0) == pytest.approx(0.0)
    assert bearing_deg(1.0, 0.0) == pytest.approx(90.0)
    assert bearing_deg(0.0, -1.0) == pytest.approx(180.0)
    assert bearing_deg(-1.0, 0.0) == pytest.approx(270.0)
    e, n = destination(10.0, 20.0, 90.0, 5.0)
    assert (float(e), float(n)) == pytest.approx((15.0, 20.0))
    assert float(bearing_between(0, 0, -3, -3)) == pytest.approx(225.0)
    assert float(range_between(0, 0, 3, 4)) == pytest.approx(5.0)


def test_vectorised_shapes() -> None:
    f = LocalFrame(*ORIGIN)
    e, n = f.to_enu(np.full((3, 4), ORIGIN[0]), np.full((3, 4), ORIGIN[1]))
    assert e.shape == (3, 4) and np.allclose(e, 0.0) and np.allclose(n, 0.0)


def test_haversine_close_to_geodesic() -> None:
    d = haversine_m(-61.41, 15.27, -61.45, 15.31)
    assert float(d) == pytest.approx(Geodesic.WGS84.Inverse(15.27, -61.41, 15.31, -61.45)["s12"], rel=5e-3)


def test_longitude_differences_take_the_short_way_across_the_antimeridian() -> None:
    assert lon_delta_deg(-179.9, 179.9) == pytest.approx(0.2)
    assert lon_delta_deg(179.9, -179.9) == pytest.approx(-0.2)
    assert lon_delta_deg(-61.4, -61.5) == pytest.approx(0.1)
    assert lon_delta_deg(0.0, 180.0) == -180.0  # half way round: the interval is [-180, 180)
    w = wrap_lon_deg(np.array([-61.523057859054546, 180.0, 180.25, -180.5, 540.0]))
    assert w[0] == -61.523057859054546  # exact when already inside
    assert w[1:] == pytest.approx([-180.0, -179.75, 179.5, -180.0])
