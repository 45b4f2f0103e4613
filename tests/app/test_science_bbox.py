"""The science API across the antimeridian (app/science.py): bbox boxes (ordinary, across 180 deg, bad) and
GeoJSON tracks cut at the line."""

from __future__ import annotations

import pytest

from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.science import cut_at_antimeridian, in_bbox, parse_bbox, track_geojson


def fix(lon: float, lat: float) -> StoredEvent:
    return StoredEvent(seq=1, type="boat_fix", t=0.0, payload={"lon": lon, "lat": lat}, encounter="e")


def test_an_ordinary_box() -> None:
    box = parse_bbox("-61.6,15.1,-61.4,15.3")
    assert in_bbox(fix(-61.5, 15.2), box)
    assert not in_bbox(fix(-61.3, 15.2), box) and not in_bbox(fix(-61.5, 15.4), box)


def test_a_box_whose_west_edge_is_east_of_its_east_edge_crosses_the_antimeridian() -> None:
    box = parse_bbox("179.9,-17,-179.9,-16.5")
    assert in_bbox(fix(179.95, -16.8), box) and in_bbox(fix(-179.95, -16.8), box) and in_bbox(fix(180.0, -16.8), box)
    assert not in_bbox(fix(0.0, -16.8), box) and not in_bbox(fix(179.8, -16.8), box)
    assert not in_bbox(fix(179.95, -16.0), box)


@pytest.mark.parametrize("text", ["1,2,3", "a,b,c,d", "-181,0,0,1", "0,0,181,1", "0,10,1,5", "nan,0,1,1", "0,0,1,inf"])
def test_bad_boxes_are_refused_with_a_reason(text: str) -> None:
    with pytest.raises(ValueError, match="bbox"):
        parse_bbox(text)


def test_a_track_across_the_antimeridian_is_cut_there_in_geojson() -> None:
    """RFC 7946 section 3.1.9: a line across 180 deg is cut in two, neither part crossing it; the crossing point's
    latitude and time are interpolated. A track that does not cross stays one LineString, its numbers untouched."""
    pts = [[0.0, 179.998, -17.3], [10.0, 179.999, -17.3001], [20.0, -179.999, -17.3003, 40.0], [30.0, -179.998, -17.3]]
    gj = track_geojson(pts, "uav", "fiji")
    (f,) = gj["features"]
    assert f["geometry"]["type"] == "MultiLineString"
    west, east = f["geometry"]["coordinates"]
    assert west[:2] == [[179.998, -17.3], [179.999, -17.3001]] and west[-1][0] == 180.0
    assert east[0][0] == -180.0 and east[1:] == [[-179.999, -17.3003], [-179.998, -17.3]]
    assert west[-1][1] == pytest.approx(-17.3002) and east[0][1] == west[-1][1]
    assert f["properties"]["times"] == [[0.0, 10.0, pytest.approx(15.0)], [pytest.approx(15.0), 20.0, 30.0]]
    assert all(-180.0 <= c[0] <= 180.0 for part in f["geometry"]["coordinates"] for c in part)
    # westward across the line, and back
    back = cut_at_antimeridian([[0.0, -179.9, 1.0], [1.0, 179.9, 1.0], [2.0, -179.9, 1.0]])
    assert [[p[1] for p in part] for part in back] == [[-179.9, -180.0], [180.0, 179.9, 180.0], [-180.0, -179.9]]
    plain = [[0.0, -61.4, 15.3], [1.0, -61.39, 15.31]]
    assert track_geojson(plain, "boat", "e")["features"][0]["geometry"] == {
        "type": "LineString",
        "coordinates": [[-61.4, 15.3], [-61.39, 15.31]],
    }
    assert track_geojson([], "boat", "e")["features"] == []
