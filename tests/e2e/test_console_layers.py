"""The console's estimator layers in a real browser against the demo: AOA cluster fans (mirror pairs of the groups the
estimator matched), the UAV operating area the check point enforces, and a dive clock per group beside the battery
clock. Landscape, portrait and high contrast; nothing leaves the server. Screenshots in tests/e2e/output/.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

from .conftest import PageGuard, Server
from .test_console import FIRST_DATA_TIMEOUT_MS, assert_stayed_local, login, small_touch_targets, wait_count_above

pytestmark = pytest.mark.e2e


def dataset(page: Any, testid: str) -> dict[str, str]:
    return page.evaluate(f"({{...document.querySelector('[data-testid={testid}]').dataset}})")


def dive_rows(page: Any) -> list[dict[str, str]]:
    return page.evaluate(
        "[...document.querySelectorAll('[data-testid=dive-clock]')].map(el => ({...el.dataset,"
        " text: el.querySelector('[data-testid=dive-text]').textContent,"
        " since: el.querySelector('[data-testid=dive-since]').textContent}))"
    )


def test_operator_sees_cluster_fans_operating_area_and_dive_clocks(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    page, guard = guarded
    login(page, demo_server, demo_server.operator_token)
    page.get_by_test_id("console").wait_for(state="visible")
    page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)

    # Operating area: the demo's circle about the boat track (commands/demo.py), with the boat inside it.
    wait_count_above(page, "area", 0, 20_000)
    area = dataset(page, "layer-area")
    assert 5000 <= int(area["radiusM"]) <= 12_000, area
    page.wait_for_selector(
        "[data-testid=layer-area][data-boat-inside=true]", state="attached", timeout=FIRST_DATA_TIMEOUT_MS
    )
    assert page.get_by_test_id("area-label").count() == 1
    assert "operating area" in page.get_by_test_id("area-label").inner_text().lower()

    # Cluster fans: every cluster of the latest batch drawn on both mirror bearings, labelled with its group.
    clusters = wait_count_above(page, "clusters", 0, FIRST_DATA_TIMEOUT_MS)
    fans = dataset(page, "layer-clusters")
    assert int(fans["fans"]) == 2 * clusters
    assert int(fans["pair"]) + int(fans["real"]) + int(fans["ghost"]) == int(fans["fans"])
    assert int(fans["real"]) == int(fans["ghost"]), "a resolved side always comes with its mirror ghost"
    assert page.locator("[data-testid=cluster-label]").count() == int(fans["fans"])

    # Dive clocks: one per belief, under the UAV card's battery clock.
    page.wait_for_selector("[data-testid=dive-clock]", timeout=FIRST_DATA_TIMEOUT_MS)
    page.wait_for_function(
        "() => { const ids = new Set(window.rendezvousDebug.candidates().map(c => c.belief));"
        " const rows = [...document.querySelectorAll('[data-testid=dive-clock]')].map(el => el.dataset.id);"
        " return rows.length === ids.size && rows.every(id => ids.has(id)); }",
        timeout=10_000,
    )
    rows = dive_rows(page)
    for r in rows:
        assert r["state"] in ("closed", "open", "overdue", "surface"), r
        assert int(r["sinceS"]) >= 0 and ":" in r["since"], r
        assert r["text"].strip(), r
        if r["state"] == "closed":
            assert int(r["opensInS"]) > 0 and "window opens in" in r["text"], r
    clocks = page.get_by_test_id("dive-clocks")
    panel = page.get_by_test_id("uav-panel")
    assert panel.locator("[data-testid=dive-clocks]").count() == 1, "the dive clocks sit in the UAV card"
    # the clock runs on the server clock between snapshots
    since_1 = int(dive_rows(page)[0]["sinceS"])
    time.sleep(1.5)
    assert int(dive_rows(page)[0]["sinceS"]) > since_1
    clocks.scroll_into_view_if_needed()
    page.screenshot(path=str(output_dir / "layers-operator-landscape.png"))
    page.locator(".leaflet-control-zoom-out").click()
    time.sleep(0.6)
    page.screenshot(path=str(output_dir / "layers-operator-landscape-area.png"))
    page.locator(".leaflet-control-zoom-in").click()
    assert small_touch_targets(page) == []

    # Every new layer is switchable (and the choice shows on its status element).
    if page.get_by_test_id("toggle-clusters").is_hidden():
        page.get_by_test_id("layers-button").click()
    for layer in ("clusters", "area"):
        page.get_by_test_id(f"toggle-{layer}").click()
        assert page.get_by_test_id(f"toggle-{layer}").get_attribute("aria-pressed") == "false"
        assert page.get_by_test_id(f"layer-{layer}").get_attribute("data-visible") == "false"
    assert page.locator("[data-testid=cluster-label]").count() == 0
    assert page.get_by_test_id("area-label").count() == 0
    page.screenshot(path=str(output_dir / "layers-switched-off.png"))
    for layer in ("clusters", "area"):
        page.get_by_test_id(f"toggle-{layer}").click()
    page.wait_for_selector("[data-testid=area-label]", state="attached", timeout=5_000)
    page.get_by_test_id("layers-button").click()

    page.set_viewport_size({"width": 820, "height": 1180})
    time.sleep(0.5)
    page.get_by_test_id("dive-clocks").scroll_into_view_if_needed()
    assert page.get_by_test_id("dive-clocks").is_visible()
    page.screenshot(path=str(output_dir / "layers-operator-portrait.png"))
    assert small_touch_targets(page) == []
    page.get_by_test_id("theme-toggle").click()
    assert page.evaluate("document.body.classList.contains('theme-hc')")
    time.sleep(0.5)
    page.screenshot(path=str(output_dir / "layers-operator-portrait-high-contrast.png"))
    assert small_touch_targets(page) == []
    page.get_by_test_id("theme-toggle").click()
    assert_stayed_local(guard)
