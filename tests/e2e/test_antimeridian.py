"""The console off Fiji, where the boat crosses 180 deg: the map draws it as one short track.

The demo server replays the shared engineered-whale trace 2023-11-21 trace0 moved by bench/transform_days.py (the
Fiji move, turned 260 deg, in the Koro Sea) with its first whale fix at 179.9985 E, so the boat, which starts about
100 m east of the whale fix, begins 35 m west of the antimeridian and steams east across it within about a minute of
trace time. Before the map placed longitudes near its view, the boat track was drawn round the world and half the data
was off screen.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from tests.integration import bench_module

from .conftest import Server, local_server, open_guarded, serving
from .test_console import FIRST_DATA_TIMEOUT_MS, assert_stayed_local, login
from .test_replay import open_replay, seek

pytestmark = pytest.mark.e2e

TRACE = "2023-11-21_trace0"
LON0 = 179.9985
# degrees-minutes label of a grid line (geodesy.ts formatDm): 179°59.5'E, 180°W, 16°50'S
LABEL = re.compile(r"^(\d+)°(?:(\d+(?:\.\d+)?)')?([NSEW])$")


@pytest.fixture(scope="module")
def fiji_server(shared_data: Path, tmp_path_factory: pytest.TempPathFactory, output_dir: Path) -> Iterator[Server]:
    tf = bench_module.load("transform_days")
    move = replace(next(m for m in tf.MOVES if "antimeridian" in m.name), lon0=LON0, shift_s=0.0)
    traces = tmp_path_factory.mktemp("fiji-trace")
    name = tf.transform_day(shared_data / "traces" / "engineered-whale-2023-11", TRACE, traces, move, with_aoa=True)
    extra = ["--trace-dir", str(traces), "--name", name, "--speed", "20", "--encounter", "fiji"]
    server = local_server(output_dir / "demo-fiji-server.log")
    with serving("demo", server, tmp_path_factory.mktemp("fiji-data"), extra):
        yield server


def label_degrees(text: str) -> float:
    m = LABEL.match(text.strip())
    assert m, f"grid label {text!r} is not degrees-minutes"
    return int(m.group(1)) + float(m.group(2) or 0) / 60


def test_a_track_across_180_deg_is_drawn_short_with_the_boat_on_screen(
    browser: Any, fiji_server: Server, output_dir: Path
) -> None:
    context, page, guard = open_guarded(browser, fiji_server, {"width": 1180, "height": 820})
    try:
        login(page, fiji_server, fiji_server.observer_token)
        # wait until the boat's recorded fixes (WGS84, as the server sends them) lie on both sides of 180 deg
        page.wait_for_function(
            "() => { const t = window.rendezvousDebug?.boatTrack() ?? [];"
            " return t.some((p) => p[1] > 179.99) && t.some((p) => p[1] < -179.99); }",
            timeout=FIRST_DATA_TIMEOUT_MS,
        )
        page.wait_for_timeout(1500)  # a redraw or two after the crossing
        track = page.evaluate("() => window.rendezvousDebug.boatTrack()")
        raw_span = max(p[1] for p in track) - min(p[1] for p in track)
        assert raw_span > 359, "the recorded track crosses 180 deg"
        span = float(page.get_by_test_id("layer-track").get_attribute("data-lon-span") or "nan")
        assert span < 0.05, f"the drawn track spans {span} deg of longitude: drawn round the world"

        # the boat (marker) and its whole track are on screen, at the default zoom, after centring on it
        box = page.get_by_test_id("map").bounding_box()
        for _, lon, lat in [track[0], track[-1]]:
            xy = page.evaluate("([lat, lon]) => window.rendezvousDebug.toPage(lat, lon)", [lat, lon])
            assert box["x"] <= xy["x"] <= box["x"] + box["width"], f"track point {lon} off screen at x={xy['x']}"
            assert box["y"] <= xy["y"] <= box["y"] + box["height"], f"track point {lat} off screen"
        page.screenshot(path=str(output_dir / "antimeridian-01-fiji.png"))
        # the marker's element is replaced as its fix ages, so find and measure it in one go
        page.wait_for_function(
            "() => { const q = (id) => document.querySelector(`[data-testid=${id}]`)?.getBoundingClientRect();"
            " const r = q('boat-marker'), b = q('map');"
            " return r && r.width > 0 && r.left >= b.left && r.right <= b.right"
            " && r.top >= b.top && r.bottom <= b.bottom; }",
            timeout=5000,
        )

        # grid labels are WGS84 longitudes, east and west of the line, never beyond 180
        labels = page.locator(".graticule-label--lon span").all_inner_texts()
        assert labels, "no longitude grid labels"
        degrees = [label_degrees(t) for t in labels]
        assert all(d <= 180 for d in degrees), labels
        hemispheres = {t.strip()[-1] for t in labels}
        assert hemispheres == {"E", "W"}, f"the view straddles 180 deg, labels {labels}"
        # the land there (Natural Earth's Vanua Levu crosses 180 deg) is whole; only Antarctica spans the world
        assert page.get_by_test_id("layer-coast").get_attribute("data-torn-polygons") == "1"

        # the replay of the same encounter places it the same way: both ends of the track on the recorded map
        open_replay(page)
        _, t1 = page.evaluate("window.rendezvousReplayDebug.range()")
        seek(page, t1)
        page.wait_for_timeout(500)
        rbox = page.get_by_test_id("replay-map").bounding_box()
        for _, lon, lat in [track[0], track[-1]]:
            xy = page.evaluate("([lat, lon]) => window.rendezvousReplayDebug.toPage(lat, lon)", [lat, lon])
            assert rbox["x"] <= xy["x"] <= rbox["x"] + rbox["width"], f"replay: track point {lon} off the map"
        page.screenshot(path=str(output_dir / "antimeridian-02-fiji-replay.png"))
        assert guard.page_errors == [], guard.page_errors
        assert_stayed_local(guard)
    finally:
        context.close()
