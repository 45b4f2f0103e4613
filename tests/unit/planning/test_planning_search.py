"""Search points: the surviving surfaced particles of a swept group become targets; the planner flies to them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rendezvous.app.pipeline import MemoryLog, Pipeline
from rendezvous.app.planner_consumer import PlannerConsumer
from rendezvous.contracts.proposals import Proposal
from rendezvous.core.geo import LocalFrame
from rendezvous.core.planner import _resolve_current, decide, target_label
from rendezvous.core.planning_belief import informs, sample_belief
from rendezvous.core.planning_search import with_search_points
from rendezvous.core.planning_types import BoatState, Candidate, Group, PlannerParams, PlanningState, UavState

P = PlannerParams(n_particles=600, flight_time_s=600.0)
WIDE = (Candidate(600.0, 0.0, 1.0, 250.0),)  # one candidate, a wide cloud: an orbit covers only its middle


def _orbit(cx: float, cy: float, t_end: float, n: int = 24) -> tuple[tuple[float, float, float], ...]:
    """A 100 m orbit around (cx, cy), one point per 10 s, ending t_end s after the decision (t = 0)."""
    return tuple(
        (t_end - 10.0 * (n - 1 - k), cx + 100.0 * math.cos(k / 4), cy + 100.0 * math.sin(k / 4)) for k in range(n)
    )


def _swept_state(seconds_up: float = 400.0) -> PlanningState:
    g = Group("g1", "surface", seconds_up, WIDE)
    uav = UavState(600.0, 100.0, True, 420.0, 0.0, 30.0)
    return PlanningState(0.0, (g,), uav, BoatState(0.0, 0.0), 600.0, swept=_orbit(600.0, 0.0, 0.0))


def test_swept_candidate_gets_search_points_away_from_it() -> None:
    s = _swept_state()
    swept = np.array(s.swept)
    b = sample_belief(s.groups, P, np.random.default_rng(1), swept=swept)
    (g,) = with_search_points(s.groups, b, (informs(swept, s.groups[0]),), P, np.random.default_rng(2))
    assert g.candidates[0] == WIDE[0] and g.n_search == len(g.candidates) - 1 >= 1
    for c in g.candidates[1:]:
        assert c.weight == 0.0 and c.sd_m == 0.0
        assert math.hypot(c.east - 600.0, c.north) > P.search_sep_m
    pts = [(c.east, c.north) for c in g.candidates[1:]]
    assert all(math.dist(a, b) > P.search_sep_m for i, a in enumerate(pts) for b in pts[i + 1 :])
    assert target_label(("g1", 1), (g,)) == "g1 search 1" and target_label(("g1", 0), (g,)) == "g1#0"


def test_no_sweep_no_search_points() -> None:
    s = _swept_state()
    b = sample_belief(s.groups, P, np.random.default_rng(1))
    assert not informs(None, s.groups[0])
    assert with_search_points(s.groups, b, (False,), P, np.random.default_rng(2)) == s.groups
    diving = Group("g1", "dive", 400.0, WIDE)
    assert not informs(np.array(s.swept), diving)  # a diving whale cannot be seen: the sweep says nothing


def test_disabled_by_zero_search_points() -> None:
    s = _swept_state()
    swept = np.array(s.swept)
    p0 = PlannerParams(n_particles=600, flight_time_s=600.0, search_points=0)
    b = sample_belief(s.groups, p0, np.random.default_rng(1), swept=swept)
    assert with_search_points(s.groups, b, (True,), p0, np.random.default_rng(2)) == s.groups


def test_after_orbiting_the_only_candidate_the_planner_searches() -> None:
    d = decide(_swept_state(), P, np.random.default_rng(4))
    assert d.action == "goto" and d.target is not None and d.target[1] >= 1, d.reason
    assert "search" in d.reason
    assert d.east is not None and d.north is not None and math.hypot(d.east - 600.0, d.north) > P.search_sep_m


def test_a_search_point_drawn_again_nearby_is_the_current_target() -> None:
    cands = (*WIDE, Candidate(900.0, 0.0, 0.0, 0.0), Candidate(300.0, 0.0, 0.0, 0.0))
    g = Group("g1", "surface", 400.0, cands, n_search=2)
    s = _swept_state()
    near = PlanningState(s.t, (g,), s.uav, s.boat, s.battery_s, current_at=("g1", 320.0, 40.0))
    assert _resolve_current(near, (g,), P).current == ("g1", 2)
    far = PlanningState(s.t, (g,), s.uav, s.boat, s.battery_s, current_at=("g1", 600.0, 400.0))
    assert _resolve_current(far, (g,), P).current is None
    other = PlanningState(s.t, (g,), s.uav, s.boat, s.battery_s, current_at=("g2", 320.0, 40.0))
    assert _resolve_current(other, (g,), P).current is None


FRAME = LocalFrame(-61.40, 15.30)


def _ll(e: float, n: float) -> tuple[float, float]:
    lon, lat = FRAME.to_lonlat(e, n)
    return float(lat), float(lon)


def test_consumer_proposes_a_search_point_and_holds_it_until_the_uav_gets_there() -> None:
    """Airborne over a surfaced group's only candidate with nothing seen: the proposals that follow go to search
    points, carry the group but no candidate index, and a search point is not given up (for a redraw) before the
    UAV, flying to it at 10 m/s, has come within the sweep's radius of it."""
    pipe = Pipeline(MemoryLog(), [PlannerConsumer(P, seed=0)])
    clat, clon = _ll(600.0, 0.0)
    blat, blon = _ll(0.0, 0.0)
    snap: dict[str, Any] = {
        "t": 0.0,
        "beliefs": [
            {
                "id": "g1",
                "status": "surfaced",
                "status_since_t": 600.0,
                "last_match_t": 600.0,
                "candidates": [{"lat": clat, "lon": clon, "weight": 1.0, "sd_m": 250.0}],
            }
        ],
    }
    props: list[Proposal] = []
    here = (700.0, 0.0)
    gaps: list[float] = []  # UAV to the search point flown to, when a new proposal replaced it
    for k in range(90):
        t = 1000.0 + 5.0 * k
        if not props:  # orbit the candidate
            here = (600.0 + 100.0 * math.cos(k / 3), 100.0 * math.sin(k / 3))
        else:  # fly to the last proposal's target
            goal = FRAME.to_enu(props[-1].target_lon, props[-1].target_lat)
            gap = math.dist(here, goal)
            step = min(1.0, 5.0 * P.speed_mps / gap) if gap > 0 else 0.0
            here = (here[0] + step * (goal[0] - here[0]), here[1] + step * (goal[1] - here[1]))
        lat, lon = _ll(*here)
        tele = {"t": t, "lat": lat, "lon": lon, "alt_m": 30.0, "landed": "in_air", "remaining_flight_s": 560.0 - k}
        evs = pipe.submit("boat_fix", t, {"t": t, "lat": blat, "lon": blon, "sog_mps": 0.0, "cog_deg": 0.0})
        evs += pipe.submit("uav_telemetry", t, tele)
        evs += pipe.submit("belief_snapshot", t, {**snap, "t": t})
        new = [Proposal.model_validate(e.payload) for e in evs if e.type == "proposal"]
        if new and props and props[-1].candidate is None:
            gaps.append(math.dist(here, FRAME.to_enu(props[-1].target_lon, props[-1].target_lat)))
        props += new
    search = [p for p in props if p.kind == "target" and p.candidate is None]
    assert search, [p.reason for p in props]
    assert search[0].group_id == "g1" and "search" in search[0].reason
    assert any(a.chosen and a.candidate is None and a.group_id == "g1" for a in search[0].alternatives)
    assert len(search) >= 3 and gaps, "the sweep goes on from one search point to the next"
    seen_r = P.seen_radius_frac * P.rendezvous_radius_m
    assert all(g <= seen_r for g in gaps), gaps  # re-centred on each draw, it was given up 654 m short
