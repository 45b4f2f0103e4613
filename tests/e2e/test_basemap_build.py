"""The offline base map the console ships: GSHHG full-resolution coast and Natural Earth 50m land.

Checks the set-up output in frontend/dist/basemap (built by `make setup`) and runs the extractor on a custom
bounding box. Real numbers: Dominica's full-resolution outline has 801 distinct vertices in GSHHG 2.x.
"""

from __future__ import annotations

import json
import subprocess
import sys
from itertools import pairwise
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]
DIST = REPO / "frontend" / "dist" / "basemap"
SCRIPT = REPO / "frontend" / "scripts" / "build_basemap.py"
DOMINICA = (-61.50, 15.19, -61.23, 15.65)  # west, south, east, north


def _load(name: str) -> Any:
    path = DIST / name
    if not path.is_file():
        pytest.fail(f"{path} missing: run `make setup` (cd frontend && npm ci && npm run build)")
    return json.loads(path.read_text())


def _ring_box(ring: list[list[float]]) -> tuple[float, float, float, float]:
    lons = [p[0] for p in ring]
    lats = [p[1] for p in ring]
    return min(lons), min(lats), max(lons), max(lats)


def _inside(box: tuple[float, float, float, float], outer: tuple[float, float, float, float]) -> bool:
    return outer[0] <= box[0] and outer[1] <= box[1] and box[2] <= outer[2] and box[3] <= outer[3]


def _extract(bbox: str, out: Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run the GSHHG extractor on `bbox` ('west,south,east,north') into `out`."""
    return subprocess.run(
        [sys.executable, str(SCRIPT), f"--bbox={bbox}", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def test_coast_has_dominica_at_full_resolution() -> None:
    coast = _load("coast.geojson")
    manifest = _load("coast.manifest.json")
    assert manifest["resolution"] == "f"
    assert manifest["bbox"] == {"west": -63.0, "south": 13.0, "east": -59.0, "north": 18.0}
    dominica = [
        f
        for f in coast["features"]
        if _inside(_ring_box(f["geometry"]["coordinates"][0]), DOMINICA)
        and f["properties"]["level"] == 1
        and f["properties"]["area_km2"] > 500
    ]
    assert len(dominica) == 1
    ring = dominica[0]["geometry"]["coordinates"][0]
    assert ring[0] == ring[-1]
    assert 700 <= len(ring) - 1 <= 900, f"Dominica has {len(ring) - 1} vertices"
    assert 700 < dominica[0]["properties"]["area_km2"] < 800  # 750 km2 island
    assert manifest["vertices"] == sum(len(f["geometry"]["coordinates"][0]) - 1 for f in coast["features"])
    # Martinique, Guadeloupe, St Lucia ... all inside the default box
    assert sum(1 for f in coast["features"] if f["properties"]["area_km2"] > 400) >= 5


def test_natural_earth_land_is_world_wide_and_local() -> None:
    land = _load("land50m.geojson")
    manifest = _load("land50m.manifest.json")
    polys = land["features"][0]["geometry"]["coordinates"]
    assert len(polys) == manifest["polygons"] > 1000
    boxes = [_ring_box(p[0]) for p in polys]
    assert any(_inside(b, (-61.6, 15.1, -61.1, 15.8)) for b in boxes), "Dominica missing from Natural Earth 50m"
    assert min(b[0] for b in boxes) <= -179 and max(b[2] for b in boxes) >= 179


def test_extractor_clips_to_a_custom_box(tmp_path: Path) -> None:
    out = tmp_path / "bm"
    res = _extract("-61.4,15.3,-61.2,15.5", out)
    assert res.returncode == 0, res.stderr
    coast = json.loads((out / "coast.geojson").read_text())
    assert coast["features"], "the box across Dominica holds land"
    eps = 1e-9
    for f in coast["features"]:
        assert _inside(_ring_box(f["geometry"]["coordinates"][0]), (-61.4 - eps, 15.3 - eps, -61.2 + eps, 15.5 + eps))
    assert any(f["properties"]["clipped"] for f in coast["features"])


@pytest.mark.parametrize("bbox", ["1,2,3", "-60,13,-61,18", "-61,18,-60,13", "a,b,c,d", "181,13,182,18"])
def test_extractor_rejects_a_bad_box_in_one_line(tmp_path: Path, bbox: str) -> None:
    res = _extract(bbox, tmp_path / "x", timeout=60)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr


def test_extractor_takes_a_box_across_the_antimeridian(tmp_path: Path) -> None:
    """West east of east is a box across 180 deg (RFC 7946): Taveuni and Vanua Levu's east end, off Fiji. Every
    vertex is inside the box on one side of the line or the other, in [-180, 180], with land on both sides."""
    out = tmp_path / "fiji"
    res = _extract("179.6,-17.2,-179.6,-16.1", out)
    assert res.returncode == 0, res.stderr
    coast = json.loads((out / "coast.geojson").read_text())
    assert coast["bbox"] == [179.6, -17.2, -179.6, -16.1]
    lons = [p[0] for f in coast["features"] for p in f["geometry"]["coordinates"][0]]
    lats = [p[1] for f in coast["features"] for p in f["geometry"]["coordinates"][0]]
    assert all(179.6 - 1e-9 <= x <= 180.0 or -180.0 <= x <= -179.6 + 1e-9 for x in lons)
    assert all(-17.2 - 1e-9 <= y <= -16.1 + 1e-9 for y in lats)
    assert any(x > 179.9 for x in lons) and any(x < -179.9 for x in lons), "land on both sides of the line"
    for f in coast["features"]:  # each ring on one side: none jumps across the world
        ring = f["geometry"]["coordinates"][0]
        assert all(abs(b[0] - a[0]) <= 180.0 for a, b in pairwise(ring))
    big = [f for f in coast["features"] if f["properties"]["level"] == 1 and f["properties"]["area_km2"] > 400]
    assert big, "Taveuni (470 km2) and Vanua Levu are in the box"
    manifest = json.loads((out / "coast.manifest.json").read_text())
    assert manifest["bbox"] == {"west": 179.6, "south": -17.2, "east": -179.6, "north": -16.1}


def test_land_window_across_the_antimeridian(tmp_path: Path) -> None:
    """Natural Earth land kept within a window across 180 deg (land_margin_deg > 0): Fiji's islands on both sides of
    the line; before, a window whose west is east of its east kept only the world-spanning rings."""
    cfg = tmp_path / "fiji.json"
    cfg.write_text(
        json.dumps(
            {
                "bbox": {"west": 178.5, "south": -18.0, "east": -178.5, "north": -15.8},
                "land_margin_deg": 1,
                "land_decimals": 3,
            }
        )
    )
    res = subprocess.run(
        ["node", str(REPO / "frontend" / "scripts" / "build_land.mjs"), "--config", str(cfg), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=REPO / "frontend",
    )
    assert res.returncode == 0, res.stderr
    polys = json.loads((tmp_path / "land50m.geojson").read_text())["features"][0]["geometry"]["coordinates"]
    boxes = [_ring_box(p[0]) for p in polys if _ring_box(p[0])[2] - _ring_box(p[0])[0] < 180]
    assert any(b[0] >= 177.0 for b in boxes) and any(b[2] <= -178.0 for b in boxes), boxes
    assert all(b[0] >= 177.0 or b[2] <= -177.0 for b in boxes), "only land near the window"
    assert all(-20.0 <= b[1] and b[3] <= -14.0 for b in boxes), "polygons overlapping the window, not beyond"
