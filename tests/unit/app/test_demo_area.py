"""The demo's operating area: a circle about the trace's boat track, consistent with the check point's rule."""

from __future__ import annotations

import math
from pathlib import Path

from rendezvous.adapters.store import EventStore
from rendezvous.commands.demo import AREA_MARGIN_M, boat_area
from rendezvous.commands.import_trace import import_trace
from rendezvous.core.safety import OperatingArea, inside_area


def test_area_holds_the_boat_track_with_margin(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    try:
        fixes = [(15.30, -61.40), (15.32, -61.40), (15.31, -61.45)]
        for i, (lat, lon) in enumerate(fixes):
            store.append("boat_fix", float(i), {"t": float(i), "lat": lat, "lon": lon}, "e")
        lat0, lon0, r = boat_area(store, "e")
        store.append("clock", 0.0, {"t": 0.0}, "empty")
        assert boat_area(store, "empty") is None
    finally:
        store.close()
    assert (lat0, lon0) == (15.31, -61.425)
    # the farthest fix is ~2.9 km from the centre: + 4 km margin, rounded up to 500 m
    far = max(
        math.hypot((la - lat0) * 111_319.5, (lo - lon0) * 111_319.5 * math.cos(math.radians(lat0))) for la, lo in fixes
    )
    assert 2850.0 < far < 2950.0
    assert r == 7000.0
    area = OperatingArea(centre_lat=lat0, centre_lon=lon0, radius_m=r)
    for lat, lon in fixes:  # a UAV target anywhere within the margin of the boat's track is allowed
        assert inside_area(lat, lon, AREA_MARGIN_M - 50.0, area) is None
    assert inside_area(lat0 + 0.1, lon0, 0.0, area) is not None  # 11 km north: refused


def test_demo_trace_area_covers_the_whale(tmp_path: Path, shared_data: Path) -> None:
    """On the default demo trace the area holds the boat track and every ground-truth whale position."""
    trace_dir = shared_data / "traces" / "engineered-whale-2023-11"
    store = EventStore(tmp_path)
    try:
        import_trace(store, trace_dir, "2023-11-21_trace0", "trace")
        lat0, lon0, r = boat_area(store, "trace")
    finally:
        store.close()
    area = OperatingArea(centre_lat=lat0, centre_lon=lon0, radius_m=r)
    assert 7000.0 <= r <= 9000.0
    truth = (trace_dir / "2023-11-21_trace0ground_truth.csv").read_text().splitlines()
    outside = [row for row in truth if inside_area(float(row.split(",")[2]), float(row.split(",")[1]), 0.0, area)]
    assert outside == []


def test_area_of_a_track_across_180_deg_is_there_not_at_greenwich(tmp_path: Path) -> None:
    """Off Taveuni the boat steams east across the antimeridian: the box is taken about the first fix, not about
    the plain mean of +-180 (which put the centre at 0 deg and the radius at 19,000 km, past the setting's limit)."""
    store = EventStore(tmp_path)
    try:
        fixes = [(-16.80, 179.99), (-16.81, -179.99), (-16.79, 179.995)]
        for i, (lat, lon) in enumerate(fixes):
            store.append("boat_fix", float(i), {"t": float(i), "lat": lat, "lon": lon}, "e")
        lat0, lon0, r = boat_area(store, "e")
    finally:
        store.close()
    assert (lat0, lon0) == (-16.8, -180.0)
    assert r == 6000.0  # the farthest fix is 1.5 km from the centre, + 4 km margin, rounded up
    area = OperatingArea(centre_lat=lat0, centre_lon=lon0, radius_m=r)
    for lat, lon in fixes:
        assert inside_area(lat, lon, AREA_MARGIN_M - 50.0, area) is None
