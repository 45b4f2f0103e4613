"""The UAV from the console, in a real browser against the demo (a simulated ArduCopter over real MAVLink):

1. an observer sees the UAV (on the deck, battery, link) and has no command controls;
2. an operator's unconfirmed (or too briefly held) takeoff lapses and sends nothing;
3. an operator takes off, goes to a tapped point, flies to a tapped candidate, STOPs, RETURNs (each behind
   confirm-to-act) and hands takeoff decisions to autonomy (banner);
4. two operator tablets share the planner's proposal: one approves it, the other sees it leave with who approved,
   and a second approval is refused.

The tests run in this order on one demo server. The demo replays at 10x, its UAV too: proposals live 3 s of our
time and the planner proposes nothing while the UAV is on its way home, so (4) first stops the return with a real
operator STOP and then waits for the planner's own next proposal. No proposal is ever faked; if none comes, (4) is
skipped and says so. Screenshots: tests/e2e/output/uav-*.png and approval-*.png.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

from .conftest import PageGuard, Server, open_guarded
from .test_console import assert_stayed_local, small_touch_targets
from .uav_steps import (
    CONFIRM_TTL_MS,
    distance_m,
    ensure_on_deck,
    events_since,
    hold_confirm,
    last_seq,
    open_console,
    panel,
    rest,
    uav_state,
    wait_panel,
)

pytestmark = pytest.mark.e2e

UAV_TIMEOUT_MS = 30_000
PROPOSAL_TIMEOUT_MS = 60_000
FIRST_PROPOSAL_TIMEOUT_MS = 420_000
"""The demo runs at 10x, so 420 s is 70 min of its encounter, longer than a dive and its surfacing: the planner
proposes only when a surfacing is likely within a battery (a silent group may be pausing in its dive), so the first
proposal can take a whole dive (run alone, this test's came after 3.5 min)."""
CONTROLS = (
    "[data-testid^=uav-cmd-], [data-testid=uav-stop], [data-testid=uav-rtl], [data-testid=uav-actions],"
    " [data-testid^=mode-][data-testid$=-manual], [data-testid^=mode-][data-testid$=-approve],"
    " [data-testid^=mode-][data-testid$=-autonomous], [data-testid=proposal-approve], [data-testid=proposal-reject],"
    " [data-testid=resume-autonomy], [data-testid=fly-here], [data-testid=confirm-hold]"
)


def command_posts(page: Any) -> list[str]:
    posts: list[str] = []

    def record(r: Any) -> None:
        if r.method == "POST" and "/api/v1/" in r.url:
            posts.append(r.post_data or "")

    page.on("request", record)
    return posts


def wait_on_deck_in_console(page: Any) -> dict[str, str]:
    page.get_by_test_id("uav-marker").wait_for(state="visible", timeout=UAV_TIMEOUT_MS)
    return wait_panel(page, "p.link === 'ok' && p.airborne === 'false'", UAV_TIMEOUT_MS)


def test_observer_sees_the_uav_and_no_command_controls(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    page, guard = guarded
    open_console(page, demo_server, demo_server.observer_token)
    page.get_by_test_id("uav-marker").wait_for(state="visible", timeout=30_000)
    p = wait_panel(page, "p.link === 'ok'", 30_000)
    assert p["airborne"] == "false", "the demo's UAV starts on the deck"
    assert float(page.get_by_test_id("uav-battery").get_attribute("data-pct") or 0) > 50
    assert page.get_by_test_id("uav-remaining").inner_text() not in ("", "—")
    assert int(page.get_by_test_id("layer-reach").get_attribute("data-radius-m") or 0) > 1000
    assert page.get_by_test_id("mode-takeoff").get_attribute("data-mode") in ("manual", "approve", "autonomous")
    assert page.locator(CONTROLS).count() == 0, "an observer gets no command controls"
    assert page.evaluate("document.body.dataset.canCommand") == "false"
    page.screenshot(path=str(output_dir / "uav-observer-landscape.png"))
    assert small_touch_targets(page) == []
    page.set_viewport_size({"width": 820, "height": 1180})
    page.wait_for_timeout(300)
    assert small_touch_targets(page) == []
    page.screenshot(path=str(output_dir / "uav-observer-portrait.png"))
    # The server refuses an observer anyway.
    status, body = rest(demo_server, "/api/v1/uav/commands", demo_server.observer_token, {"kind": "stop"})
    assert status == 403, body
    assert_stayed_local(guard)


def test_unconfirmed_takeoff_lapses_and_sends_nothing(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    page, guard = guarded
    ensure_on_deck(demo_server)
    posts = command_posts(page)
    open_console(page, demo_server, demo_server.operator_token)
    wait_on_deck_in_console(page)
    seq = last_seq(demo_server)

    page.get_by_test_id("uav-cmd-takeoff").click()
    bar = page.locator("[data-testid=confirm-bar][data-action=takeoff]")
    bar.wait_for(timeout=5_000)
    page.screenshot(path=str(output_dir / "uav-confirm-pending.png"))
    hold_confirm(page, hold_ms=300)  # let go too early: still waiting, nothing sent
    assert bar.get_attribute("data-state") == "armed"
    page.get_by_test_id("confirm-cancelled").wait_for(state="visible", timeout=CONFIRM_TTL_MS + 4_000)
    assert "nothing was sent" in page.get_by_test_id("confirm-cancelled").inner_text()
    assert page.get_by_test_id("confirm-bar").get_attribute("data-state") == "idle"
    page.screenshot(path=str(output_dir / "uav-confirm-lapsed.png"))

    assert posts == [], f"the console sent {posts}"
    sent = [e for e in events_since(demo_server, seq, "uav_command") if e["payload"]["origin"] == "operator"]
    assert sent == [], "no operator command reached the check point"
    actions = [e for e in events_since(demo_server, seq, "operator_action") if e["payload"]["action"] == "uav_command"]
    assert actions == []
    assert uav_state(demo_server)["airborne"] is False
    assert_stayed_local(guard)


def tap_clear_of_candidates(page: Any, dist_m: float) -> tuple[float, float]:
    """Tap the map `dist_m` from the UAV, on the diagonal farthest from every whale candidate (a tap near one
    would pick the candidate instead); returns the intended (lat, lon)."""
    p = panel(page)
    lat0, lon0 = float(p["lat"]), float(p["lon"])
    cands = page.evaluate("window.rendezvousDebug.candidates()")
    best: tuple[float, float, float] | None = None
    for bearing in (45.0, 135.0, 225.0, 315.0):
        lat = lat0 + dist_m * math.cos(math.radians(bearing)) / 111_320.0
        lon = lon0 + dist_m * math.sin(math.radians(bearing)) / (111_320.0 * math.cos(math.radians(lat0)))
        clear = min((distance_m(lat, lon, c["lat"], c["lon"]) for c in cands), default=math.inf)
        if best is None or clear > best[0]:
            best = (clear, lat, lon)
    assert best is not None
    xy = page.evaluate("([lat, lon]) => window.rendezvousDebug.toPage(lat, lon)", [best[1], best[2]])
    page.mouse.click(xy["x"], xy["y"])
    return best[1], best[2]


TAP_LOG_JS = """() => {
  window.__taps = [];
  if (window.__tapsHooked) return;
  window.__tapsHooked = true;
  document.addEventListener('click', (e) => {
    const b = e.target.closest?.('[data-testid=uav-stop], [data-testid=uav-rtl]');
    if (b) window.__taps.push([b.dataset.testid, Math.round(performance.now()), b.dataset.armed]);
  }, true);
}"""
"""Log each tap on STOP / RETURN, before the console handles it: (button, page ms, whether it read "tap again")."""


def tap_twice(page: Any, testid: str) -> None:
    """The operator's confirming double tap on STOP / RETURN. On a loaded machine the second tap can land after the
    5 s window has visibly lapsed (the button no longer read "tap again"): that tap armed it afresh, and the operator
    taps once more, as one would (at most twice more)."""
    page.evaluate(TAP_LOG_JS)
    button = page.get_by_test_id(testid)
    button.click()
    page.wait_for_selector(f"[data-testid={testid}][data-armed=true]")
    for _ in range(3):
        button.click()
        if page.evaluate("() => window.__taps.at(-1)?.[2]") == "true":
            return  # tapped while it read "tap again": sent
        page.wait_for_selector(f"[data-testid={testid}][data-armed=true]")


@contextmanager
def explained(page: Any, server: Server, step: str) -> Iterator[None]:
    """Run a step; if a wait in it times out, fail with what the server and the page knew: the operator actions and
    commands logged since the step began (but the home updates that follow the boat), the vehicle's own state, the
    console's result and cancellation lines, and the taps on STOP / RETURN with their page times."""
    since = last_seq(server)
    page.evaluate(TAP_LOG_JS)
    try:
        yield
    except PlaywrightTimeoutError as err:
        cmds = [
            {k: e["payload"].get(k) for k in ("kind", "origin", "stage", "reason")}
            for e in events_since(server, since, "uav_command")
            if e["payload"].get("kind") != "set_home"
        ]
        asked = [e["payload"]["detail"] for e in events_since(server, since, "operator_action")]
        shown = page.locator("[data-testid=command-result], [data-testid=confirm-cancelled]").all_inner_texts()
        st = uav_state(server)
        vehicle = {k: st.get(k) for k in ("mode", "airborne", "link", "landed")}
        taps, now = page.evaluate("() => [window.__taps, Math.round(performance.now())]")
        raise AssertionError(
            f"{step}: {err.message.splitlines()[0]}; operator actions: {asked}; commands: {cmds}; vehicle: {vehicle};"
            f" console: {shown}; taps (button, page ms, read 'tap again'): {taps}, page ms now {now}"
        ) from err


def test_operator_takes_off_flies_stops_and_returns(
    guarded: tuple[Any, PageGuard], demo_server: Server, output_dir: Path
) -> None:
    page, guard = guarded
    ensure_on_deck(demo_server)
    posts = command_posts(page)
    open_console(page, demo_server, demo_server.operator_token)
    on_deck = wait_on_deck_in_console(page)
    assert float(on_deck["battery"]) > 30
    assert page.get_by_test_id("uav-link").inner_text().strip() == "link ok"
    st = uav_state(demo_server)
    assert distance_m(st["position"]["lat"], st["position"]["lon"], st["home"]["lat"], st["home"]["lon"]) < 30
    assert page.get_by_test_id("uav-cmd-goto").is_hidden(), "no go-to on the deck"
    assert page.get_by_test_id("uav-stop").is_visible() and page.get_by_test_id("uav-rtl").is_visible()
    assert int(page.get_by_test_id("layer-reach").get_attribute("data-radius-m") or 0) > 1000
    page.screenshot(path=str(output_dir / "uav-01-on-deck.png"))

    # Take off: confirm by holding; the altitude rises.
    page.get_by_test_id("uav-cmd-takeoff").click()
    page.wait_for_selector("[data-testid=confirm-bar][data-action=takeoff]")
    page.screenshot(path=str(output_dir / "uav-02-confirm-takeoff.png"))
    hold_confirm(page)
    page.locator("[data-testid=command-result][data-ok=true]", has_text="Take off").wait_for(timeout=20_000)
    # The demo's vehicle runs at 10x, so the climb may already be done when first seen: check deck -> >= 25 m.
    high = wait_panel(page, "p.alt >= 25 && p.airborne === 'true'", 20_000)
    assert float(high["alt"]) >= 25.0 > 2.0 >= float(on_deck.get("alt") or 0.0)
    assert page.get_by_test_id("uav-cmd-takeoff").is_hidden(), "no takeoff while airborne"
    page.screenshot(path=str(output_dir / "uav-03-airborne.png"))

    # Go to a tapped point: confirm, then it flies there.
    page.get_by_test_id("uav-cmd-goto").wait_for(state="visible")
    wait_panel(page, "p.mode === 'GUIDED'", 10_000)
    for _ in range(2):  # closer in, so a tap 500 m away is clear of the candidates' 44 px tap areas
        page.locator(".leaflet-control-zoom-in").click()
        page.wait_for_timeout(400)
    page.get_by_test_id("uav-cmd-goto").click()
    page.get_by_test_id("pick-hint").wait_for(state="visible")
    want = tap_clear_of_candidates(page, 500.0)
    bar = page.locator("[data-testid=confirm-bar][data-action=goto]")
    bar.wait_for(timeout=5_000)
    t_lat, t_lon = float(bar.get_attribute("data-lat") or "nan"), float(bar.get_attribute("data-lon") or "nan")
    page.get_by_test_id("command-target").wait_for(state="visible")
    start = panel(page)
    d0 = distance_m(float(start["lat"]), float(start["lon"]), t_lat, t_lon)
    title = page.get_by_test_id("confirm-title").inner_text()
    assert distance_m(t_lat, t_lon, *want) < 60, f"picked {title} instead of the tapped point"
    assert 300 < d0 < 800, f"target {d0:.0f} m from the UAV"
    page.screenshot(path=str(output_dir / "uav-04-confirm-goto.png"))
    with explained(page, demo_server, "go to the tapped point"):
        hold_confirm(page)
        page.locator("[data-testid=command-result][data-ok=true]", has_text="Go to").wait_for(timeout=20_000)
    deadline = time.monotonic() + 20
    d = d0
    while time.monotonic() < deadline and d > 0.5 * d0:
        time.sleep(0.25)
        now = panel(page)
        d = distance_m(float(now["lat"]), float(now["lon"]), t_lat, t_lon)
    assert d <= 0.5 * d0, f"the UAV did not close on its target: {d:.0f} m of {d0:.0f} m left"
    assert page.get_by_test_id("layer-uav-track").get_attribute("data-count") not in (None, "0", "1")
    page.screenshot(path=str(output_dir / "uav-05-flying.png"))

    # Tap a whale candidate: its sheet offers "fly here", a go-to through the same confirmation.
    cands = page.evaluate("window.rendezvousDebug.candidates()")
    if cands:
        with explained(page, demo_server, "fly here"):
            c = max(cands, key=lambda x: x["weight"])
            xy = page.evaluate("([lat, lon]) => window.rendezvousDebug.toPage(lat, lon)", [c["lat"], c["lon"]])
            page.mouse.click(xy["x"], xy["y"])
            sheet = page.get_by_test_id("candidate-sheet")
            sheet.wait_for(state="visible", timeout=5_000)
            # the tapped one, not a mirror whose tap reach overlaps it (map/hit.ts)
            assert (sheet.get_attribute("data-belief"), sheet.get_attribute("data-index")) == (
                c["belief"],
                str(c["index"]),
            )
            page.screenshot(path=str(output_dir / "uav-05b-candidate-sheet.png"))
            page.get_by_test_id("fly-here").click()
            page.wait_for_selector("[data-testid=confirm-bar][data-action=goto]")
            assert f"{sheet.get_attribute('data-belief')}#" in page.get_by_test_id("confirm-title").inner_text()
            hold_confirm(page)
            page.locator("[data-testid=command-result][data-ok=true]", has_text="Go to g").wait_for(timeout=20_000)
            wait_panel(page, "p.mode === 'GUIDED'", 10_000)

    # STOP: one confirming tap; the mode changes (ArduCopter brakes).
    with explained(page, demo_server, "STOP"):
        tap_twice(page, "uav-stop")
        stopped = wait_panel(page, "p.mode !== 'GUIDED'", 15_000)
    assert stopped["mode"] in ("BRAKE", "LOITER", "POSHOLD"), stopped
    page.screenshot(path=str(output_dir / "uav-06-stopped.png"))

    # RETURN: one confirming tap; RTL.
    with explained(page, demo_server, "RETURN"):
        tap_twice(page, "uav-rtl")
        wait_panel(page, "p.mode === 'RTL'", 15_000)
    page.screenshot(path=str(output_dir / "uav-07-return.png"))

    # Takeoff decisions to autonomous (confirmed): the banner says so; back to approve (one tap).
    page.get_by_test_id("mode-takeoff-autonomous").click()
    page.wait_for_selector("[data-testid=confirm-bar][data-action=mode]")
    hold_confirm(page)
    page.wait_for_selector("[data-testid=autonomy-banner]:visible", timeout=10_000)
    assert "takeoff" in (page.get_by_test_id("autonomy-banner").get_attribute("data-kinds") or "")
    assert page.get_by_test_id("mode-takeoff-autonomous").get_attribute("aria-pressed") == "true"
    page.screenshot(path=str(output_dir / "uav-08-takeoff-autonomous.png"))
    assert small_touch_targets(page) == []
    page.set_viewport_size({"width": 820, "height": 1180})
    page.get_by_test_id("theme-toggle").click()
    time.sleep(0.5)
    assert small_touch_targets(page) == []
    page.screenshot(path=str(output_dir / "uav-09-portrait-high-contrast.png"))
    page.get_by_test_id("theme-toggle").click()
    page.get_by_test_id("mode-takeoff-approve").click()
    page.wait_for_selector("[data-testid=autonomy-banner]", state="hidden", timeout=10_000)
    assert rest(demo_server, "/api/v1/modes", demo_server.observer_token)[1]["modes"]["takeoff"] == "approve"

    kinds = [p for p in posts if '"kind"' in p]
    assert len(kinds) == 6 + (1 if cands else 0), f"takeoff, goto(s), stop, rtl and two mode changes, no more: {posts}"
    assert_stayed_local(guard)


@pytest.mark.timeout(780)  # the first proposal may take a dive (FIRST_PROPOSAL_TIMEOUT_MS)
def test_first_approval_counts_and_the_other_tablet_sees_who_approved(
    browser: Any, demo_server: Server, output_dir: Path
) -> None:
    st = uav_state(demo_server)
    if st.get("airborne") and st.get("mode") in ("RTL", "LAND"):
        # The planner proposes nothing while the vehicle flies home: hold it there (a real operator STOP).
        assert rest(demo_server, "/api/v1/uav/commands", demo_server.operator_token, {"kind": "stop"})[0] == 200
    contexts: list[Any] = []
    try:
        ctx_a, page_a, guard_a = open_guarded(browser, demo_server, {"width": 1180, "height": 820})
        ctx_b, page_b, guard_b = open_guarded(browser, demo_server, {"width": 820, "height": 1180})
        contexts = [ctx_a, ctx_b]
        open_console(page_a, demo_server, demo_server.operator_token)
        open_console(page_b, demo_server, demo_server.operator_token)
        pid, flash_b = approve_a_fresh_proposal(page_a, page_b, output_dir)

        # Tablet B: the proposal left its queue with who approved it.
        assert flash_b.get_attribute("data-by") == "operator"
        assert "approved by operator" in flash_b.inner_text()
        assert page_b.locator(f"[data-testid=proposal-card][data-id='{pid}']").count() == 0
        try:  # for the screenshot only: on a slow machine the note may be re-rendered or gone by now
            flash_b.scroll_into_view_if_needed(timeout=2_000)
        except Exception:  # noqa: BLE001 - playwright's Error: element detached
            pass
        page_b.screenshot(path=str(output_dir / "approval-2-tablet-b-sees-who-approved.png"))

        # Tablet A: its own answer (the proposal's commands and their outcomes at the check point).
        page_a.locator("[data-testid=proposal-result][data-ok=true]").wait_for(timeout=30_000)
        page_a.screenshot(path=str(output_dir / "approval-3-tablet-a-result.png"))

        # Only the first approval counts: a second one is refused, saying who approved.
        code, body = rest(demo_server, f"/api/v1/proposals/{pid}/approve", demo_server.operator_token, {})
        assert code == 409, body
        assert body["detail"]["reason"] == "proposal is approved" and body["detail"]["by"] == "operator"
        for guard in (guard_a, guard_b):
            assert_stayed_local(guard)
    finally:
        for ctx in contexts:
            ctx.close()


def approve_a_fresh_proposal(page_a: Any, page_b: Any, output_dir: Path, attempts: int = 8) -> tuple[str, Any]:
    """Approve (hold to confirm) on tablet A the next proposal to arrive; returns its id and tablet B's note.

    At 10x a proposal lives 3 s and the next one supersedes it: one that is superseded or expires while we hold
    (B then says so) is a lost race, not a failure, and the next proposal is tried. On a loaded 2-core machine
    three such races were once lost in a row (a clean-clone CI run at 7fe17b9), hence 8 attempts."""
    # Only a proposal that arrives from now on: one already on screen may be about to lapse.
    seen: set[str] = set(
        page_a.evaluate("[...document.querySelectorAll('[data-testid=proposal-card]')].map(c => c.dataset.id)")
    )

    def shoot() -> None:
        page_a.screenshot(path=str(output_dir / "approval-1-holding-on-tablet-a.png"))

    for attempt in range(attempts):
        wait_ms = FIRST_PROPOSAL_TIMEOUT_MS if attempt == 0 else PROPOSAL_TIMEOUT_MS
        card = page_a.locator("[data-testid=proposal-card][data-status=pending]").last
        try:
            page_a.wait_for_function(
                "(seen) => [...document.querySelectorAll('[data-testid=proposal-card][data-status=pending]')]"
                ".some(c => !seen.includes(c.dataset.id))",
                arg=sorted(seen),
                timeout=wait_ms,
            )
        except Exception:  # noqa: BLE001 - playwright's TimeoutError
            pytest.skip(f"the demo made no (new) proposal in {wait_ms / 1000:.0f} s: nothing to approve")
        pid = str(card.get_attribute("data-id"))
        seen.add(pid)
        try:
            card.get_by_test_id("proposal-approve").click(timeout=2_000)
            page_a.wait_for_selector(
                f"[data-testid=confirm-bar][data-action=approve][data-proposal='{pid}']", timeout=2_000
            )
            hold_confirm(page_a, during=shoot, timeout_ms=1_000)
        except Exception:  # noqa: BLE001 - playwright's TimeoutError: the card or its confirmation went first
            note = page_a.get_by_test_id("confirm-cancelled")
            print(f"attempt {attempt + 1}: {pid} left before it was confirmed ({note.text_content()!r})")
            continue
        flash_b = page_b.locator(f"[data-testid=proposal-resolved][data-id='{pid}']")
        flash_b.wait_for(state="visible", timeout=10_000)
        status = flash_b.get_attribute("data-status")
        if status == "approved":
            return pid, flash_b
        print(f"attempt {attempt + 1}: {pid} was {status} before the approval counted; trying the next proposal")
    pytest.fail(f"no proposal could be approved in {attempts} attempts (each was superseded or expired first)")
