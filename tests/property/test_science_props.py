"""Property: a track cut at the antimeridian for GeoJSON (app/science.cut_at_antimeridian) keeps every point, in
order, adds only points on the line, and no part crosses it."""

from __future__ import annotations

from itertools import pairwise

from hypothesis import given, settings
from hypothesis import strategies as st

from rendezvous.app.science import cut_at_antimeridian
from rendezvous.core.geo import lon_delta_deg


@st.composite
def tracks(draw: st.DrawFn) -> list[list[float]]:
    """A boat or UAV track starting within 0.2 deg of 180 deg: steps of up to ~1 km (0.01 deg) east or west, 1-60 s
    apart, so that many cross the line, some several times."""
    lon = lon_delta_deg(180.0 + draw(st.floats(-0.2, 0.2)), 0.0)
    lat = draw(st.floats(-60.0, 60.0))
    t = 0.0
    pts = [[t, lon, lat]]
    for _ in range(draw(st.integers(0, 40))):
        t += draw(st.floats(1.0, 60.0))
        lon = lon_delta_deg(lon + draw(st.floats(-0.01, 0.01)), 0.0)
        lat += draw(st.floats(-0.01, 0.01))
        pts.append([t, lon, lat])
    return pts


@settings(max_examples=300, deadline=None)
@given(tracks())
def test_cut_keeps_every_point_and_no_part_crosses(pts: list[list[float]]) -> None:
    parts = cut_at_antimeridian(pts)
    crossings = sum(1 for a, b in pairwise(pts) if abs(b[1] - a[1]) > 180.0)
    assert len(parts) == 1 + crossings
    for part in parts:
        assert len(part) >= 1
        assert all(-180.0 <= p[1] <= 180.0 for p in part)
        assert all(abs(b[1] - a[1]) <= 180.0 for a, b in pairwise(part)), "no part crosses"
        assert all(b[0] >= a[0] for a, b in pairwise(part)), "times stay in order"
    original = {id(p) for p in pts}
    # joined back without the inserted points, the track is the same points in the same order
    assert [p for part in parts for p in part if id(p) in original] == pts
    inserted = [p for part in parts for p in part if id(p) not in original]
    assert len(inserted) <= 2 * crossings and all(abs(p[1]) == 180.0 for p in inserted)
    # a point is never doubled at the line (no zero-length segment the track did not have)
    for part in parts:
        for a, b in pairwise(part):
            assert a[:3] != b[:3] or (id(a) in original and id(b) in original)
