"""PlannerConsumer: proposals from events only, valid payloads, no repeats, deterministic per seed."""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

from rendezvous.app.pipeline import MemoryLog, Pipeline
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.planner_consumer import PlannerConsumer
from rendezvous.contracts.proposals import Proposal
from rendezvous.core import safety
from rendezvous.core.geo import LocalFrame
from rendezvous.core.planner import PlanDecision, slack_s
from rendezvous.core.planning_types import BoatState, PlannerParams, PlanningState, UavState

FRAME = LocalFrame(-61.40, 15.30)
PARAMS = PlannerParams(n_particles=300, flight_time_s=600.0)


def _ll(e: float, n: float) -> tuple[float, float]:
    lon, lat = FRAME.to_lonlat(e, n)
    return float(lon), float(lat)


def _snapshot(t: float, status: str, since: float) -> dict[str, Any]:
    a, b = _ll(600.0, 200.0), _ll(-550.0, 250.0)
    return {
        "t": t,
        "beliefs": [
            {
                "id": "g1",
                "status": status,
                "status_since_t": since,
                "last_match_t": since,
                "candidates": [
                    {"lon": a[0], "lat": a[1], "weight": 0.75, "sd_m": 80.0},
                    {"lon": b[0], "lat": b[1], "weight": 0.25, "sd_m": 80.0},
                ],
            }
        ],
    }


def _feed(
    seed: int, uav_at: tuple[float, float] = (0.0, 0.0), snapshots_until: float = float("inf")
) -> list[dict[str, Any]]:
    """A grounded UAV (at `uav_at`, ENU m; the boat at the origin) while g1 clicks, then surfaces at 1095 s."""
    pipe = Pipeline(MemoryLog(), [PlannerConsumer(PARAMS, seed=seed)])
    props: list[dict[str, Any]] = []
    lon, lat = _ll(0.0, 0.0)
    ulon, ulat = _ll(*uav_at)
    for k in range(30):
        t = 1000.0 + 10.0 * k
        status = "vocal" if k < 10 else "surfaced"
        evs = pipe.submit("boat_fix", t, {"t": t, "lat": lat, "lon": lon, "sog_mps": 2.0, "cog_deg": 90.0})
        evs += pipe.submit(
            "uav_telemetry",
            t,
            {"t": t, "lat": ulat, "lon": ulon, "alt_m": 0.0, "landed": "on_ground", "remaining_flight_s": 600.0},
        )
        if t <= snapshots_until:
            evs += pipe.submit("belief_snapshot", t, _snapshot(t, status, 400.0 if k < 10 else 1095.0))
        props += [e.payload for e in evs if e.type == "proposal"]
    return props


def test_surfacing_brings_one_valid_takeoff_proposal_per_ttl() -> None:
    props = _feed(0)
    assert props, "a surfaced whale 630 m away with a full battery should be worth a takeoff"
    first = Proposal.model_validate(props[0])
    assert first.kind == "takeoff" and first.created_t >= 1100.0
    assert [c.kind for c in first.commands] == ["takeoff", "goto", "orbit"]
    assert first.group_id == "g1" and first.candidate == 0
    assert any(a.action == "wait" for a in first.alternatives) and sum(a.chosen for a in first.alternatives) == 1
    assert first.round_trip_s is not None and first.round_trip_s <= first.remaining_flight_s - first.reserve_s
    assert first.expires_t == first.created_t + PARAMS.proposal_ttl_s
    # still grounded (nobody executed it): re-proposed only once the first has expired, superseding nothing live
    times = [p["created_t"] for p in props]
    assert all(b - a >= PARAMS.proposal_ttl_s for a, b in itertools.pairwise(times))


def test_deterministic_per_seed() -> None:
    assert _feed(3) == _feed(3)


def _orbit_need_s(consumer: PlannerConsumer, st: PlanningState, target: tuple[float, float], dwell: float) -> float:
    """The check point's mission estimate for an orbit of `dwell` s about target, plus reserve and slack."""
    p = consumer.params
    (tl, ta), (ul, ua), (bl, ba) = _ll(*target), _ll(st.uav.east, st.uav.north), _ll(st.boat.east, st.boat.north)
    uav = safety.UavState(ua, ul, st.uav.alt_m, None, st.uav.remaining_s, True, True)
    boat = safety.BoatState(ba, bl, st.boat.v_east, st.boat.v_north)
    tgt = safety.Target(ta, tl, p.cruise_alt_m, p.orbit_radius_m, dwell)
    return safety.mission_time_s(tgt, uav, boat, consumer.limits()) + p.reserve_s + slack_s(p)


def test_the_orbit_time_is_the_longest_the_check_point_accepts_with_the_boat_steaming_away() -> None:
    """A dwell costs more than itself when the boat moves on: at 5 m/s away from a UAV flying 10 m/s, each second
    of orbit adds a second of pursuit on the way home. The proposed orbit time fits, and 0.2 s more would not."""
    consumer = PlannerConsumer(PARAMS, seed=0)
    consumer.frame = FRAME
    target = (0.0, 800.0)
    boat = BoatState(0.0, 0.0, 0.0, -5.0)
    decision = PlanDecision(0.0, "goto", ("g1", 0), target[0], target[1], None, "test", ())
    for remaining, expect in ((900.0, "full"), (440.0, "part"), (300.0, "none")):
        st = PlanningState(0.0, (), UavState(0.0, 400.0, True, remaining, alt_m=30.0), boat, 600.0)
        dwell = consumer._dwell_s(st, decision)
        if expect == "full":
            assert dwell == PARAMS.loiter_s
        elif expect == "none":
            assert dwell == 0.0 and _orbit_need_s(consumer, st, target, 0.0) > remaining
        else:
            assert 0.0 < dwell < PARAMS.loiter_s
            assert _orbit_need_s(consumer, st, target, dwell) <= remaining
            assert _orbit_need_s(consumer, st, target, dwell + 0.2) > remaining
            # the old estimate (battery left minus the no-dwell mission) gave nearly twice the dwell
            assert remaining - _orbit_need_s(consumer, st, target, 0.0) > 1.8 * dwell


def test_no_takeoff_for_a_uav_down_off_the_deck() -> None:
    """The walkthrough's UAV came down at sea 2.4 km out and the planner went on proposing takeoffs from the boat."""
    assert _feed(0, uav_at=(60.0, 0.0)), "60 m from the boat antenna is still on the deck"
    assert _feed(0, uav_at=(0.0, 2400.0)) == []


def test_stale_beliefs_bring_no_flight_and_send_an_airborne_uav_home() -> None:
    # the input stops at 1100 s, 5 s after the surfacing: decisions from 1230 s on see beliefs over 120 s old
    late = 1100.0 + PARAMS.max_belief_age_s
    assert [p for p in _feed(0) if p["created_t"] > late], "with fresh beliefs the takeoff is proposed again later"
    assert [p for p in _feed(0, snapshots_until=1100.0) if p["created_t"] > late] == []
    consumer = PlannerConsumer(PARAMS, seed=0)
    pipe = Pipeline(MemoryLog(), [consumer])
    lon, lat = _ll(0.0, 0.0)
    ulon, ulat = _ll(300.0, 300.0)
    pipe.submit("belief_snapshot", 1000.0, _snapshot(1000.0, "surfaced", 990.0))
    out = []
    for k in range(40):
        t = 1000.0 + 10.0 * k
        evs = pipe.submit("boat_fix", t, {"t": t, "lat": lat, "lon": lon, "sog_mps": 2.0, "cog_deg": 90.0})
        tel = {"t": t, "lat": ulat, "lon": ulon, "alt_m": 30.0, "landed": "in_air", "remaining_flight_s": 500.0}
        evs += pipe.submit("uav_telemetry", t, {**tel, "mode": "GUIDED"})
        out += [e.payload for e in evs if e.type == "proposal"]
    stale = [p for p in out if p["created_t"] - 1000.0 > PARAMS.max_belief_age_s]
    assert stale and stale[0]["kind"] == "return" and "old" in stale[0]["reason"], out
    assert all(p["kind"] == "return" for p in stale)


def test_a_returning_uav_is_seen_in_ardupilots_and_px4s_mode_names() -> None:
    lon, lat = _ll(500.0, 0.0)
    for mode, returning in (("RTL", True), ("AUTO.RTL", True), ("AUTO.LAND", True), ("GUIDED", False)):
        pc = PlannerConsumer(PARAMS, seed=0)
        tel = {"t": 10.0, "lat": lat, "lon": lon, "alt_m": 30.0, "landed": "in_air", "mode": mode}
        pc.handle(StoredEvent(1, "uav_telemetry", 10.0, tel, "e"))
        assert pc.vehicle_returning is returning, mode


def _command(
    t: float, kind: str, at: tuple[float, float] | None, origin: str = "operator", **kw: Any
) -> dict[str, Any]:
    """A `uav_command` record as the MAVLink bridge logs a command's final ACK (at: ENU m, or None)."""
    params: dict[str, Any] = {"final": "yes", **kw}
    if at is not None:
        params["lon"], params["lat"] = _ll(*at)
    return {"t": t, "command_id": f"c{t:.0f}", "kind": kind, "origin": origin, "stage": "acked", "params": params}


def _airborne(
    commands: dict[float, dict[str, Any]],
    uav_at: Any = lambda t: (300.0, 0.0),
    mode: Any = lambda t: "GUIDED",
    drift_mps: float = 0.0,
    remaining: Any = lambda t: 550.0,
    params: PlannerParams = PARAMS,
    resolutions: dict[float, dict[str, Any]] | None = None,
) -> list[dict[str, Any]]:
    """The UAV in the air (at uav_at(t), ENU m; the boat at the origin) while g1 is surfaced 630 m out (its
    candidates drifting north at drift_mps); a command is fed right after the planner's decision of its tick.
    Returns the proposals of 1000-1400 s."""
    pipe = Pipeline(MemoryLog(), [PlannerConsumer(params, seed=0)])
    lon, lat = _ll(0.0, 0.0)
    props: list[dict[str, Any]] = []
    for k in range(41):
        t = 1000.0 + 10.0 * k
        ulon, ulat = _ll(*uav_at(t))
        evs = pipe.submit("boat_fix", t, {"t": t, "lat": lat, "lon": lon, "sog_mps": 0.0, "cog_deg": 90.0})
        tel = {"t": t, "lat": ulat, "lon": ulon, "alt_m": 30.0, "landed": "in_air", "remaining_flight_s": remaining(t)}
        evs += pipe.submit("uav_telemetry", t, {**tel, "mode": mode(t)})
        snap = _snapshot(t, "surfaced", 990.0)
        for c in snap["beliefs"][0]["candidates"]:
            c["lat"] += drift_mps * (t - 1000.0) / 111_000.0
        evs += pipe.submit("belief_snapshot", t, snap)
        if t in commands:
            evs += pipe.submit("uav_command", t, commands[t])
        if resolutions and t in resolutions:
            evs += pipe.submit("proposal_resolution", t, resolutions[t])
        props += [e.payload for e in evs if e.type == "proposal"]
    return props


def _targets(props: list[dict[str, Any]]) -> list[tuple[float, str, Any, Any]]:
    return [(p["created_t"], p["kind"], p["group_id"], p["candidate"]) for p in props]


MIRROR = (-550.0, 250.0)  # g1's less likely candidate


def test_after_an_operators_go_to_the_planner_waits_out_the_loiter_then_proposes_the_next_candidate() -> None:
    """A walkthrough's operator flew the UAV by hand; the planner went on planning as if its own last proposal
    were being flown. Now the operator's go-to is the current target: nothing else is proposed (so autonomy
    cannot overrule it) until the UAV has loitered there, then the other candidate."""
    assert _targets(_airborne({})) == [(1000.0, "target", "g1", 0)]
    arrive = 1100.0

    def at(t: float) -> tuple[float, float]:
        return MIRROR if t >= arrive else (300.0, 0.0)

    props = _airborne({1010.0: _command(1010.0, "goto", (MIRROR[0] + 20.0, MIRROR[1]), alt_m=30.0)}, uav_at=at)
    later = [x for x in _targets(props) if x[0] > 1000.0]
    assert later and later[0][1:] == ("target", "g1", 0), later
    assert later[0][0] >= arrive + PARAMS.loiter_s
    # only the final ACK of an operator's command counts: a send, a refusal or a proposal's own command do not
    for cmd in (
        {**_command(1010.0, "goto", MIRROR), "stage": "sent"},
        {**_command(1010.0, "goto", MIRROR), "stage": "refused"},
        _command(1010.0, "goto", MIRROR, origin="proposal"),
        _command(1010.0, "goto", MIRROR, final="no"),
    ):
        assert _targets(_airborne({1010.0: cmd}, uav_at=at)) == [(1000.0, "target", "g1", 0)], cmd


def test_an_operators_own_point_holds_target_proposals_until_loitered() -> None:
    own = (-200.0, -900.0)  # near no candidate
    arrive = 1100.0

    def at(t: float) -> tuple[float, float]:
        return own if t >= arrive else (300.0, 0.0)

    later = [
        x
        for x in _targets(_airborne({1010.0: _command(1010.0, "orbit", own, radius_m=30.0)}, uav_at=at))
        if x[0] > 1000.0
    ]
    assert later and later[0][1:] == ("target", "g1", 0), later
    assert later[0][0] >= arrive + PARAMS.loiter_s
    # the whale drifting 2 m/s brings no "follow" proposal while the operator's point is being flown
    drifting = _airborne({1010.0: _command(1010.0, "orbit", own, radius_m=30.0)}, drift_mps=2.0)
    assert _targets(drifting) == [(1000.0, "target", "g1", 0)]
    # but the battery still calls the UAV home from the operator's point
    low = [
        x
        for x in _targets(
            _airborne({1010.0: _command(1010.0, "orbit", own)}, uav_at=at, remaining=lambda t: 1400.0 - t)
        )
        if x[0] > 1000.0
    ]
    assert low and low[0][1] == "return" and low[0][0] < arrive + PARAMS.loiter_s, low


def test_an_operators_or_the_guards_return_ends_target_proposals() -> None:
    # the whale drifts 2 m/s: without a return the planner follows it (its target moved over 100 m)
    assert len([x for x in _targets(_airborne({}, drift_mps=2.0)) if x[1] == "target"]) >= 2
    for origin in ("operator", "safety"):
        props = _airborne({1010.0: _command(1010.0, "rtl", None, origin=origin)}, mode=lambda t: "RTL", drift_mps=2.0)
        assert _targets(props) == [(1000.0, "target", "g1", 0)], origin
    # the operator sends it out again: the planner's advice resumes after the loiter there
    props = _airborne(
        {1010.0: _command(1010.0, "rtl", None), 1200.0: _command(1200.0, "goto", (-200.0, -900.0))},
        mode=lambda t: "RTL" if t < 1200.0 else "GUIDED",
        uav_at=lambda t: (300.0, 0.0) if t < 1200.0 else (-200.0, -900.0),
    )
    later = [x for x in _targets(props) if x[0] > 1000.0]
    assert later and all(x[0] >= 1200.0 + PARAMS.loiter_s for x in later), later


def test_after_an_operators_takeoff_the_planner_proposes_a_target() -> None:
    """The takeoff proposal's target is not where a hand-launched UAV is going: once airborne it gets a proposal."""
    props = _feed(0)
    assert props and props[0]["kind"] == "takeoff"
    t0 = props[0]["created_t"]
    pipe = Pipeline(MemoryLog(), [PlannerConsumer(PARAMS, seed=0)])
    lon, lat = _ll(0.0, 0.0)
    out: list[dict[str, Any]] = []
    for k in range(30):
        t = 1000.0 + 10.0 * k
        up = t > t0
        evs = pipe.submit("boat_fix", t, {"t": t, "lat": lat, "lon": lon, "sog_mps": 2.0, "cog_deg": 90.0})
        tel = {"t": t, "lat": lat, "lon": lon, "alt_m": 30.0 if up else 0.0, "remaining_flight_s": 600.0}
        evs += pipe.submit("uav_telemetry", t, {**tel, "landed": "in_air" if up else "on_ground", "mode": "GUIDED"})
        evs += pipe.submit("belief_snapshot", t, _snapshot(t, "vocal" if k < 10 else "surfaced", 1095.0))
        if t == t0:
            evs += pipe.submit("uav_command", t, _command(t, "takeoff", None, alt_m=30.0))
        out += [e.payload for e in evs if e.type == "proposal"]
    assert [p["kind"] for p in out][:2] == ["takeoff", "target"], [(p["kind"], p["created_t"]) for p in out]


def test_a_withdrawn_proposal_no_longer_holds_the_planner_back() -> None:
    """An e2e run: the operator's RTL withdrew the pending go-to (TTL 300 s in the demo); after the operator's STOP
    the planner, still counting that go-to as awaiting an answer, proposed nothing for 130 s."""
    long_ttl = dataclasses.replace(PARAMS, proposal_ttl_s=300.0)
    cmds = {1010.0: _command(1010.0, "rtl", None), 1100.0: _command(1100.0, "stop", None)}

    def mode(t: float) -> str:
        return "RTL" if 1010.0 <= t < 1100.0 else "BRAKE" if t >= 1100.0 else "GUIDED"

    quiet = _airborne(cmds, mode=mode, params=long_ttl)
    assert [x[0] for x in _targets(quiet)] == [1000.0, 1300.0], "the unanswered go-to holds them back to its expiry"
    withdrawn = {1010.0: {"id": "plan-00001", "status": "withdrawn", "resolved_by": "system", "t": 1010.0}}
    later = [x for x in _targets(_airborne(cmds, mode=mode, params=long_ttl, resolutions=withdrawn)) if x[0] > 1000.0]
    assert later and 1100.0 <= later[0][0] <= 1120.0, later
