"""The console in a real browser against the real demo server: login, live track and bearing fans, no egress.

Screenshots go to tests/e2e/output/ (gitignored).
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import pytest

from .conftest import PageGuard, Server, open_guarded

pytestmark = pytest.mark.e2e

# The demo starts its replay ~30 s before the first bearing; allow for a slow CI machine on top.
FIRST_DATA_TIMEOUT_MS = 90_000
MIN_TOUCH_PX = 44


def login(page: Any, server: Server, token: str) -> None:
    page.goto(server.base_url + "/")
    page.get_by_test_id("login-form").wait_for(state="visible")
    page.get_by_test_id("login-token").fill(token)
    page.get_by_test_id("login-submit").click()


def count(page: Any, layer: str) -> int:
    return int(page.get_by_test_id(f"layer-{layer}").get_attribute("data-count") or 0)


def wait_count_above(page: Any, layer: str, floor: int, timeout_ms: int) -> int:
    page.wait_for_function(
        "([id, floor]) => { const el = document.querySelector(`[data-testid=layer-${id}]`);"
        " return el && Number(el.dataset.count) > floor; }",
        arg=[layer, floor],
        timeout=timeout_ms,
    )
    return count(page, layer)


def small_touch_targets(page: Any) -> list[str]:
    """Visible buttons/inputs/map controls smaller than 44 x 44 CSS px."""
    return page.evaluate(
        """(min) => [...document.querySelectorAll('button, input, .leaflet-control-zoom a')]
          .filter(el => el.offsetParent !== null)
          .map(el => [el, el.getBoundingClientRect()])
          .filter(([, r]) => r.width < min || r.height < min)
          .map(([el, r]) => `${el.dataset.testid || el.className || el.tagName} ${r.width}x${r.height}`)""",
        MIN_TOUCH_PX,
    )


def assert_stayed_local(guard: PageGuard) -> None:
    assert guard.blocked == [], f"requests that tried to leave the server: {guard.blocked}"
    assert guard.foreign_websockets() == [], f"websockets to elsewhere: {guard.foreign_websockets()}"
    assert guard.websockets, "the console never opened its websocket"
    assert guard.page_errors == [], f"uncaught errors in the page: {guard.page_errors}"


def test_observer_sees_boat_track_and_bearing_fans(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    page, guard = guarded
    login(page, demo_server, demo_server.observer_token)
    page.get_by_test_id("console").wait_for(state="visible")
    assert page.get_by_test_id("role-badge").inner_text().strip().lower() == "observer"
    page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)
    assert wait_count_above(page, "coast", 0, 20_000) > 100, "GSHHG coastline not drawn"
    # no land polygon drawn across the world but Antarctica's (Eurasia's and Fiji's cross 180 deg in the file)
    assert page.get_by_test_id("layer-coast").get_attribute("data-torn-polygons") == "1"

    track_1 = wait_count_above(page, "track", 1, FIRST_DATA_TIMEOUT_MS)
    fans_1 = wait_count_above(page, "fans", 0, FIRST_DATA_TIMEOUT_MS)
    page.get_by_test_id("boat-marker").wait_for(state="visible")
    seq_1 = int(page.evaluate("document.body.dataset.lastSeq"))
    newest_fan_1 = int(page.get_by_test_id("layer-fans").get_attribute("data-newest-seq") or -1)

    # Live: both keep growing as the replay goes on.
    track_2 = wait_count_above(page, "track", track_1, 60_000)
    fans_2 = wait_count_above(page, "fans", fans_1, 60_000)
    seq_2 = int(page.evaluate("document.body.dataset.lastSeq"))
    assert track_2 > track_1 and fans_2 > fans_1 and seq_2 > seq_1
    # the fan count and the newest batch's seq are two attributes: wait for the second rather than race it
    assert newest_fan_1 >= 0
    page.wait_for_function(
        "(s) => Number(document.querySelector('[data-testid=layer-fans]').dataset.newestSeq) > s",
        arg=newest_fan_1,
        timeout=60_000,
    )
    fans = page.evaluate("({...document.querySelector('[data-testid=layer-fans]').dataset})")
    assert int(fans["batches"]) >= 1
    assert int(fans["lines"]) == 2 * int(fans["count"]), "every detection is drawn on both mirror bearings"
    # No estimator output has been faked: without a beliefs snapshot nothing is drawn. The three attributes are
    # read in one evaluation (a snapshot arriving between two reads would change them)
    snap = page.evaluate(
        "() => ['beliefs', 'particles'].map((id) => document.querySelector(`[data-testid=layer-${id}]`).dataset)"
        ".map((d) => [d.beliefs ?? null, Number(d.count || 0)])"
    )
    if snap[0][0] == "0":
        assert snap[0][1] == 0 and snap[1][1] == 0, snap

    page.screenshot(path=str(output_dir / "console-observer-landscape.png"))
    assert small_touch_targets(page) == []
    assert page.get_by_test_id("health-badge").get_attribute("data-rejected") is not None
    assert page.get_by_test_id("stale-indicator").get_attribute("data-stale") in ("true", "false")

    page.set_viewport_size({"width": 820, "height": 1180})
    time.sleep(0.5)
    page.screenshot(path=str(output_dir / "console-observer-portrait.png"))
    assert small_touch_targets(page) == []
    page.get_by_test_id("theme-toggle").click()
    assert page.evaluate("document.body.classList.contains('theme-hc')")
    if page.get_by_test_id("toggle-fans").is_hidden():
        page.get_by_test_id("layers-button").click()
    page.get_by_test_id("toggle-fans").wait_for(state="visible")
    page.screenshot(path=str(output_dir / "console-observer-portrait-high-contrast.png"))

    page.get_by_test_id("toggle-fans").click()
    assert page.get_by_test_id("toggle-fans").get_attribute("aria-pressed") == "false"
    assert_stayed_local(guard)


def test_wrong_token_shows_login_error(browser: Any, demo_server: Server, output_dir: Path) -> None:
    context, page, guard = open_guarded(browser, demo_server, {"width": 820, "height": 1180})
    try:
        login(page, demo_server, "not-a-valid-token")
        error = page.get_by_test_id("login-error")
        error.wait_for(state="visible", timeout=10_000)
        assert "401" in error.inner_text()
        assert page.get_by_test_id("console").is_hidden()
        assert page.evaluate("sessionStorage.getItem('rendezvous.token')") is None
        page.screenshot(path=str(output_dir / "login-wrong-token.png"))
        assert small_touch_targets(page) == []
        assert guard.blocked == [] and guard.page_errors == []
    finally:
        context.close()


def test_ingest_token_cannot_open_the_console(browser: Any, demo_server: Server) -> None:
    if os.environ.get("RENDEZVOUS_E2E_BASE_URL"):
        pytest.skip("the external server's ingest token is unknown")
    context, page, guard = open_guarded(browser, demo_server, {"width": 1180, "height": 820})
    try:
        login(page, demo_server, demo_server.ingest_token)
        error = page.get_by_test_id("login-error")
        error.wait_for(state="visible", timeout=10_000)
        assert "ingest" in error.inner_text()
        assert page.get_by_test_id("console").is_hidden()
        assert guard.blocked == [] and guard.page_errors == []
    finally:
        context.close()


def test_saved_token_survives_reload_and_logout_clears_it(guarded: tuple[Any, PageGuard], demo_server: Server) -> None:
    page, guard = guarded
    login(page, demo_server, demo_server.observer_token)
    page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)
    page.reload()
    page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)
    assert page.get_by_test_id("login-screen").is_hidden()
    page.get_by_test_id("logout").click()
    page.get_by_test_id("login-form").wait_for(state="visible")
    assert page.evaluate("sessionStorage.getItem('rendezvous.token')") is None
    assert_stayed_local(guard)
