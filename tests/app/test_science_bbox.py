"""The science API's bbox filter (app/science.py): ordinary boxes, boxes across the antimeridian, bad boxes."""

from __future__ import annotations

import pytest

from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.science import in_bbox, parse_bbox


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
