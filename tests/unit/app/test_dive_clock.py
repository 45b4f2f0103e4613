"""Dive clocks (app/dive_clock.py) against the dive model's own quantiles, and how the live view publishes them."""

from __future__ import annotations

import asyncio
import concurrent.futures
import json
import math

import pytest

from rendezvous.app.dive_clock import STEP_S, dive_clock, dive_clocks
from rendezvous.app.hub import Hub
from rendezvous.app.live_view import LiveView
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.core import dive_model
from rendezvous.core.dive_model import DiveParams

Q = (0.05, 0.5, 0.95)


def test_diving_group_window_matches_the_dive_model() -> None:
    clock = dive_clock({"id": "g1", "status": "vocal", "status_since_t": 1000.0, "last_match_t": 1590.0}, 1600.0)
    assert clock["phase"] == "dive" and clock["basis"] == "clicks_began" and not clock["at_surface"]
    assert clock["since_t"] == 1000.0 and clock["elapsed_s"] == 600.0
    # 600 s is below the 1140 s floor: the unconditional dive (2040 +- 1140 s, 21 % point mass at the floor)
    assert [dive_model.remaining_quantile("dive", 600.0, q) for q in Q] == pytest.approx(
        [540.0, 1440.0, 2040.0 + 1.6449 * 1140.0 - 600.0], abs=1.0
    )
    for got, q in zip(clock["start_t"], Q, strict=True):
        want = 1600.0 + dive_model.remaining_quantile("dive", 600.0, q)
        assert want - STEP_S - 0.1 <= got <= want + 0.1, (q, got, want)
    assert clock["opens_t"] == clock["start_t"][0]  # below the floor, conditioning changes nothing
    assert clock["overdue_t"] == clock["start_t"][2]
    # the surface stay follows: its end is later than the start by about the 540 s mean surface duration
    assert clock["end_mean_t"] - clock["start_mean_t"] == pytest.approx(540.0, abs=STEP_S)


def test_long_dive_window_is_open_and_narrows() -> None:
    """50 min into a dive (mean 34 min): the window opened at the floor (19 min) and stays open; surfacing is near."""
    b = {"id": "g1", "status": "vocal", "status_since_t": 1000.0}
    clocks = [dive_clock(b, t) for t in (1600.0, 2130.0, 2150.0, 2500.0, 4000.0)]
    # opening and overdue times belong to the dive, not to the snapshot: they never move while it lasts
    assert {c["opens_t"] for c in clocks} == {clocks[0]["opens_t"]}
    assert {c["overdue_t"] for c in clocks} == {clocks[0]["overdue_t"]}
    assert clocks[0]["opens_t"] == pytest.approx(1000.0 + 1140.0, abs=STEP_S)  # the 1140 s floor holds the 5 %
    assert clocks[0]["overdue_t"] == pytest.approx(1000.0 + 2040.0 + 1.6449 * 1140.0, abs=STEP_S)
    # whereas the conditioned 5 % keeps moving ahead of the clock (why it is not the opening time)
    assert clocks[2]["start_t"][0] > 2150.0 + 100.0
    last = clocks[-1]
    assert last["elapsed_s"] == 3000.0 and last["opens_t"] < 4000.0 < last["overdue_t"]
    assert last["start_t"][0] - 4000.0 == pytest.approx(dive_model.remaining_quantile("dive", 3000.0, 0.05), abs=STEP_S)
    assert last["start_t"][0] - 4000.0 < 60.0
    assert last["start_t"][1] - 4000.0 == pytest.approx(500.0, abs=STEP_S)  # median remaining at e = 3000 s


def test_silent_group_is_at_the_surface_since_its_clicks_stopped() -> None:
    clock = dive_clock({"id": "g2", "status": "silent", "status_since_t": 1560.0, "last_match_t": 1500.0}, 1600.0)
    assert clock["phase"] == "surface" and clock["at_surface"] and clock["basis"] == "clicks_stopped"
    assert clock["since_t"] == 1500.0 and clock["elapsed_s"] == 100.0
    assert clock["p_surface"] is None  # a snapshot without the estimator's odds

    assert clock["start_t"] == [1500.0, 1500.0, 1500.0] and clock["opens_t"] == 1500.0
    assert clock["overdue_t"] == pytest.approx(1500.0 + 540.0 + 1.6449 * 180.0, abs=STEP_S)  # 95 % surface stay
    # surface 540 +- 180 s: 5 % at 540 - 1.645 * 180 = 244 s, median 540 s, 95 % 836 s of stay, 100 s already spent
    assert [e - 1600.0 for e in clock["end_t"]] == pytest.approx([144.0, 440.0, 736.0], abs=STEP_S + 1.0)


def test_a_silent_groups_odds_of_being_at_the_surface_are_passed_on() -> None:
    b = {"id": "g2", "status": "silent", "status_since_t": 1560.0, "last_match_t": 1500.0, "p_surface": 0.31234}
    assert dive_clock(b, 1600.0)["p_surface"] == 0.312
    assert dive_clock(b | {"p_surface": float("nan")}, 1600.0)["p_surface"] is None
    assert dive_clock(b | {"status": "surfaced", "p_surface": 1.0}, 1600.0)["p_surface"] is None  # no doubt then
    assert dive_clock(b | {"status": "vocal", "p_surface": 0.0}, 1600.0)["p_surface"] is None


def test_operator_sighting_dates_the_dive_and_params_are_used() -> None:
    b = {"id": "g1", "status": "vocal", "status_since_t": 1000.0}
    assert dive_clock(b, 1600.0, last_seen_t=800.0)["since_t"] == 800.0
    assert dive_clock(b, 1600.0, last_seen_t=800.0)["basis"] == "seen_diving"
    assert dive_clock(b, 1600.0, last_seen_t=0.0)["since_t"] == 1000.0  # 1000 s before: another dive
    short = DiveParams(dive_mean_s=600.0, dive_sd_s=120.0)
    clock = dive_clock(b, 1100.0, short)
    assert clock["start_t"][1] - 1100.0 == pytest.approx(500.0, abs=STEP_S)  # median 600 s minus 100 s elapsed
    assert dive_clocks(None) == [] and dive_clocks({"t": None, "beliefs": []}) == []
    snap = {"t": 1600.0, "beliefs": [b, {"id": "g2", "status": "surfaced", "status_since_t": 1590.0}]}
    assert [c["id"] for c in dive_clocks(snap)] == ["g1", "g2"]
    assert all(math.isfinite(x) for c in dive_clocks(snap) for x in c["start_t"] + c["end_t"])


def _snapshot_event(seq: int, t: float) -> StoredEvent:
    payload = {"t": t, "beliefs": [{"id": "g1", "status": "vocal", "status_since_t": 1000.0, "candidates": []}]}
    return StoredEvent(seq, "belief_snapshot", t, payload, "e")


def test_live_view_and_hub_publish_dive_clocks_with_belief_snapshots() -> None:
    async def go() -> None:
        view = LiveView()
        hub = Hub(view, lambda: {"status": "ok"}, client_queue=10, clock=lambda: 0.0)
        hub.publish(_snapshot_event(1, 1600.0))
        c, first = hub.connect("observer")
        state = json.loads(first[0])["state"]
        assert [d["id"] for d in state["dive_clocks"]] == ["g1"]
        assert state["dive_clocks"][0]["elapsed_s"] == 600.0
        hub.publish(StoredEvent(2, "boat_fix", 1605.0, {"t": 1605.0, "lat": 15.0, "lon": -61.0}, "e"))
        hub.publish(_snapshot_event(3, 1610.0))
        fix, snap = json.loads(await hub.next_message(c)), json.loads(await hub.next_message(c))
        assert "dive_clocks" not in fix
        assert snap["dive_clocks"][0]["elapsed_s"] == 610.0
        assert "dive_clocks" not in snap["event"]["payload"]  # the logged payload is untouched

    # its own thread: the browser tests (sync Playwright) leave an event loop running in this one
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        pool.submit(asyncio.run, go()).result(timeout=60)


def test_live_view_computes_clocks_lazily_with_its_params() -> None:
    view = LiveView()
    for s in range(1, 50):
        view.apply(_snapshot_event(s, 1000.0 + 10 * s))
    assert view._dive[0] is None  # a rebuild folds events without computing clocks
    view.dive_params = DiveParams(dive_mean_s=600.0, dive_sd_s=120.0)
    first = view.dive_clocks()
    assert first is view.dive_clocks()  # cached per snapshot
    assert first[0]["t"] == 1490.0


def test_the_estimators_dive_start_outlives_the_belief_status() -> None:
    """A belief re-acquired (or started) mid-dive became vocal at 3000 s, but its dive began at 1000 s."""
    b = {"id": "g5", "status": "vocal", "status_since_t": 3000.0, "dive_since_t": 1000.0}
    clock = dive_clock(b, 3100.0)
    assert clock["since_t"] == 1000.0 and clock["elapsed_s"] == 2100.0 and clock["basis"] == "clicks_began"
    assert dive_clock({**b, "dive_since_t": None}, 3100.0)["since_t"] == 3000.0  # older snapshots: status time
    silent = {**b, "status": "silent", "last_match_t": 3050.0}
    assert dive_clock(silent, 3100.0)["since_t"] == 3000.0  # at the surface: since the clicks stopped
