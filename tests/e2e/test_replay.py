"""Encounter replay in a real browser against the demo server: the scrubber shows what the live view showed, the
timeline and the map are linked, and a what-if run appears beside the recording and differs when a setting does.

Screenshots go to tests/e2e/output/ (gitignored): replay-seek-landscape.png, replay-linked.png,
replay-portrait.png, whatif-side-by-side.png, whatif-bad-setting.png.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

from .conftest import PageGuard, Server
from .test_console import assert_stayed_local, login
from .test_console import small_touch_targets as _small_touch_targets
from .uav_steps import rest

pytestmark = pytest.mark.e2e

BELIEFS_TIMEOUT_MS = 120_000
WHATIF_TIMEOUT_MS = 150_000


def small_touch_targets(page: Any) -> list[str]:
    """As the console's check, but timeline marks are pointers, not touch targets: a tap on their row (full width)
    snaps to the nearest mark within 22 px."""
    return [x for x in _small_touch_targets(page) if not x.startswith("timeline-mark ")]


def live_beliefs(page: Any) -> tuple[float, list[dict[str, Any]]]:
    """The live console's belief snapshot time and its candidates, read in one go."""
    got = page.evaluate("() => [window.rendezvousDebug.beliefsT(), window.rendezvousDebug.candidates()]")
    return float(got[0]), list(got[1])


def wait_live_beliefs(page: Any, after_t: float = 0.0) -> tuple[float, list[dict[str, Any]]]:
    page.wait_for_function(
        "(after) => { const d = window.rendezvousDebug; return d && d.beliefsT() !== null"
        " && d.beliefsT() > after && d.candidates().length > 0; }",
        arg=after_t,
        timeout=BELIEFS_TIMEOUT_MS,
    )
    return live_beliefs(page)


def open_replay(page: Any) -> None:
    page.get_by_test_id("replay-open").click()
    page.get_by_test_id("replay-view").wait_for(state="visible")
    # the demo encounter grows while the suite runs: on a slow CI host loading it took more than 30 s
    page.wait_for_selector("[data-testid=replay-info][data-state=ready]", timeout=90_000)


def seek(page: Any, t: float, exact: bool = True) -> None:
    """Drag the scrubber to t (the range input keeps ~15 digits: the exact time then comes from the debug hook)."""
    page.get_by_test_id("replay-scrubber").fill(repr(t))
    page.wait_for_function(
        "(t) => Math.abs(Number(document.querySelector('[data-testid=replay-time]').dataset.t) - t) < 0.01",
        arg=t,
        timeout=10_000,
    )
    if exact:
        page.evaluate("(t) => window.rendezvousReplayDebug.seek(t)", t)
        page.wait_for_function(
            "(t) => Number(document.querySelector('[data-testid=replay-time]').dataset.t) === t", arg=t, timeout=5_000
        )


def wait_snapshot(page: Any, testid: str, t: float) -> None:
    """Until the pane shows the belief snapshot made at t."""
    page.wait_for_function(
        "([id, t]) => { const el = document.querySelector(`[data-testid=${id}-beliefs]`);"
        " return el && el.dataset.t !== '' && Number(el.dataset.t) === t; }",
        arg=[testid, t],
        timeout=20_000,
    )


def replay_candidates(page: Any, which: str = "candidates") -> list[dict[str, Any]]:
    return list(page.evaluate(f"() => window.rendezvousReplayDebug.{which}()"))


def test_replay_scrubber_shows_what_the_live_view_showed(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    page, guard = guarded
    login(page, demo_server, demo_server.observer_token)
    page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)
    t_live, seen = wait_live_beliefs(page)
    assert seen, "the live view drew candidates"
    # Let the encounter move on (trace time runs 10x), so the replay has to go back to t_live.
    t_later, _ = wait_live_beliefs(page, t_live + 120.0)
    assert t_later > t_live

    open_replay(page)
    assert page.evaluate("document.body.dataset.view") == "replay"
    t0, t1 = page.evaluate("window.rendezvousReplayDebug.range()")
    assert t0 <= t_live < t_later <= t1
    seek(page, t_live)
    wait_snapshot(page, "replay-map", t_live)
    assert replay_candidates(page) == seen, "the replay at t shows the candidates the live view showed at t"
    status = page.get_by_test_id("replay-map-beliefs")
    assert int(status.get_attribute("data-count") or -1) == len(seen)
    assert "#replay?e=" in page.url and f"&t={t_live:.1f}" in page.url, "the seek point is in the URL"
    page.screenshot(path=str(output_dir / "replay-seek-landscape.png"))
    assert small_touch_targets(page) == []

    # Map -> timeline: hovering a candidate lights up that group's marks.
    cand = seen[0]
    pt = page.evaluate("([a, b]) => window.rendezvousReplayDebug.toPage(a, b)", [cand["lat"], cand["lon"]])
    page.mouse.move(pt["x"], pt["y"])
    page.wait_for_function(
        "(id) => document.querySelector('[data-testid=replay-timeline]').dataset.highlight === id",
        arg=cand["belief"],
        timeout=5_000,
    )
    lit = page.locator(f"[data-testid=timeline-mark][data-belief='{cand['belief']}'][data-highlight=true]")
    assert lit.count() >= 1, "the hovered group's status marks are highlighted"
    page.screenshot(path=str(output_dir / "replay-linked.png"))

    # Timeline -> scrubber: a tapped mark seeks to its time.
    mark = page.locator("[data-testid=timeline-mark][data-kind=status]").first
    mark_t = float(mark.get_attribute("data-t") or "nan")
    mark.click()
    info = page.get_by_test_id("timeline-info")
    if info.get_attribute("data-choices"):  # other marks within a fingertip of it: the line offers them all
        page.locator(f"[data-testid=timeline-choice][data-seq='{mark.get_attribute('data-seq')}']").click()
    page.wait_for_function(
        "(t) => Number(document.querySelector('[data-testid=replay-time]').dataset.t) === t", arg=mark_t
    )
    # ... and says on screen what it was (a tablet has no hover to show the mark's title)
    assert info.is_visible() and (mark.get_attribute("aria-label") or "?") in info.inner_text()

    # Play at 60x: time moves forward, pause stops it.
    page.get_by_test_id("replay-speed").select_option("60")
    page.get_by_test_id("replay-play").click()
    page.wait_for_function(
        "(t) => Number(document.querySelector('[data-testid=replay-time]').dataset.t) > t + 30", arg=mark_t
    )
    page.get_by_test_id("replay-play").click()
    assert page.get_by_test_id("replay-play").get_attribute("data-playing") == "false"
    paused = float(page.get_by_test_id("replay-time").get_attribute("data-t") or "nan")
    time.sleep(0.5)
    assert float(page.get_by_test_id("replay-time").get_attribute("data-t") or "nan") == paused

    page.set_viewport_size({"width": 820, "height": 1180})
    time.sleep(0.5)
    page.screenshot(path=str(output_dir / "replay-portrait.png"))
    assert small_touch_targets(page) == []
    page.get_by_test_id("replay-back").click()
    page.get_by_test_id("console").wait_for(state="visible")
    assert page.get_by_test_id("replay-view").count() == 0
    assert_stayed_local(guard)


def run_whatif(page: Any, fields: dict[str, float]) -> None:
    for key, value in fields.items():
        page.get_by_test_id(f"whatif-field-{key}").fill(repr(value))
    page.get_by_test_id("whatif-run").click()


def whatif_reach(page: Any, server: Server, t: float) -> float:
    """min(t, the time of the what-if run's last snapshot): a run on a busy host may stop early (`truncated`), so
    the panes are compared where the what-if got to."""
    name = page.get_by_test_id("replay-info").get_attribute("data-encounter")
    run = page.get_by_test_id("whatif-status").get_attribute("data-run")
    status, summary = rest(server, f"/api/v1/encounters/{name}/whatif/{run}", server.observer_token)
    assert status == 200, summary
    snaps = [float(st) for st, _ in summary["snapshots"]]
    assert snaps, f"the what-if made no snapshot: {summary.get('truncated')}"
    return min(t, max(snaps))


def wait_same_snapshot(page: Any) -> float:
    """Until both panes show a snapshot, the same one (by its time); returns that time."""
    page.wait_for_function(
        "() => { const a = document.querySelector('[data-testid=replay-map-beliefs]');"
        " const b = document.querySelector('[data-testid=whatif-map-beliefs]');"
        " return a && b && a.dataset.t !== '' && a.dataset.t === b.dataset.t; }",
        timeout=20_000,
    )
    return float(page.get_by_test_id("replay-map-beliefs").get_attribute("data-t") or "nan")


def test_whatif_side_by_side_differs_when_a_setting_changes(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    page, guard = guarded
    page.goto(demo_server.base_url + "/replay")  # redirected to /#replay: the replay view after login
    page.get_by_test_id("login-form").wait_for(state="visible")
    page.get_by_test_id("login-token").fill(demo_server.observer_token)
    page.get_by_test_id("login-submit").click()
    page.get_by_test_id("replay-view").wait_for(state="visible")
    # the demo encounter grows while the suite runs: on a slow CI host loading it took more than 30 s
    page.wait_for_selector("[data-testid=replay-info][data-state=ready]", timeout=90_000)
    page.wait_for_function(
        "() => Number(document.querySelector('[data-testid=replay-map-beliefs]').dataset.count) > 0",
        timeout=BELIEFS_TIMEOUT_MS,
    )
    page.get_by_test_id("whatif-open").click()
    page.get_by_test_id("whatif-panel").wait_for(state="visible")
    page.get_by_test_id("whatif-planner").uncheck()

    # A nonsense value is refused with the reason, and nothing runs.
    run_whatif(page, {"estimator-delta_silent_s": -5.0})
    err = page.get_by_test_id("whatif-error")
    err.wait_for(state="visible", timeout=10_000)
    assert "delta_silent_s" in err.inner_text()
    page.screenshot(path=str(output_dir / "whatif-bad-setting.png"))
    assert page.get_by_test_id("whatif-map").count() == 0

    # Same settings: the what-if rebuilds the recorded beliefs exactly (same code path as the live server).
    run_whatif(page, {"estimator-delta_silent_s": 60.0})
    page.wait_for_selector("[data-testid=whatif-status][data-state=done]", timeout=WHATIF_TIMEOUT_MS)
    page.get_by_test_id("whatif-map").wait_for(state="visible")
    rec_t = float(page.get_by_test_id("replay-map-beliefs").get_attribute("data-t") or "nan")
    # Compare at a recorded snapshot's own time that the what-if reached, not at the replay head: the demo is live
    # (a later what-if run may hold a snapshot between rec_t and the head that the recorded pane has not loaded), and
    # a what-if run on a busy host may stop early.
    seek(page, whatif_reach(page, demo_server, rec_t))
    same_t = wait_same_snapshot(page)
    assert replay_candidates(page, "whatifCandidates") == replay_candidates(page)

    # Another range prior: the same inputs place the groups elsewhere.
    run_whatif(page, {"estimator-delta_silent_s": 60.0, "estimator-range_prior_m": 2000.0})
    page.wait_for_function(
        "() => { const s = document.querySelector('[data-testid=whatif-status]');"
        " return s.dataset.state === 'done' && document.querySelector('.replay-pane.is-whatif .replay-pane-title')"
        ".textContent.includes('range_prior_m'); }",
        timeout=WHATIF_TIMEOUT_MS,
    )
    seek(page, whatif_reach(page, demo_server, same_t))
    wait_same_snapshot(page)
    recorded = replay_candidates(page)
    whatif = replay_candidates(page, "whatifCandidates")
    assert recorded and whatif
    assert [(c["lat"], c["lon"]) for c in whatif] != [(c["lat"], c["lon"]) for c in recorded]
    assert page.locator("[data-testid=timeline-mark][data-source=whatif]").count() >= 1
    page.screenshot(path=str(output_dir / "whatif-side-by-side.png"))
    assert page.evaluate("document.body.dataset.view") == "replay"
    assert_stayed_local(guard)


def test_stop_and_return_stay_on_screen_during_a_replay(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    """An operator looking back at the encounter keeps the live STOP/RETURN (issue 7: always on screen) and sees
    how many live approvals wait; leaving the replay puts them back on the live map."""
    page, guard = guarded
    login(page, demo_server, demo_server.operator_token)
    page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)
    page.get_by_test_id("uav-stop").wait_for(state="visible", timeout=60_000)
    open_replay(page)
    for testid in ("uav-stop", "uav-rtl"):
        button = page.get_by_test_id(testid)
        assert button.is_visible(), f"{testid} is on screen in the replay"
        box = button.bounding_box()
        vw, vh = page.viewport_size["width"], page.viewport_size["height"]
        assert box is not None and box["x"] >= 0 and box["y"] >= 0 and box["x"] + box["width"] <= vw
        assert box["y"] + box["height"] <= vh and box["width"] >= 44 and box["height"] >= 44
    assert page.get_by_test_id("replay-live").locator("[data-testid=uav-stop]").count() == 1
    page.screenshot(path=str(output_dir / "replay-live-controls.png"))
    page.get_by_test_id("replay-live-pending").wait_for(state="attached")
    page.evaluate("location.hash = ''")
    page.wait_for_function("document.body.dataset.view === 'console'")
    assert page.locator(".stage [data-testid=uav-stop]").count() == 1, "STOP is back on the live map"
    assert page.get_by_test_id("uav-stop").is_visible()
    assert_stayed_local(guard)
