"""Property: the planner never proposes a flight whose round trip exceeds the battery minus the reserve.

Over random states (UAV grounded or airborne anywhere, any battery level, a moving boat, one or two groups with
one or two candidates, any dive phase, a sweep around a candidate), every takeoff or go-to the planner picks must
fit: the check point's own mission estimate (core.safety, pure pursuit of the moving boat) to the target and back,
plus the reserve, is within the remaining flight time.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rendezvous.core import safety
from rendezvous.core.geo import LocalFrame
from rendezvous.core.planner import decide
from rendezvous.core.planning_types import BoatState, Candidate, Group, PlannerParams, PlanningState, UavState

FRAME = LocalFrame(-61.4, 15.3)
coord = st.floats(-3000.0, 3000.0)
near = st.floats(-1500.0, 1500.0)


@st.composite
def states(draw: st.DrawFn) -> tuple[PlanningState, PlannerParams]:
    flight = draw(st.sampled_from([300.0, 600.0, 900.0]))
    bx, by = draw(coord), draw(coord)
    params = PlannerParams(n_particles=60, flight_time_s=flight, reserve_s=draw(st.sampled_from([30.0, 40.0, 90.0])))
    groups = []
    for gi in range(draw(st.integers(1, 2))):
        n = draw(st.integers(1, 2))
        w = draw(st.floats(0.05, 0.95))
        cands = tuple(
            Candidate(bx + draw(near), by + draw(near), w if k == 0 else 1.0 - w, draw(st.floats(0.0, 600.0)))
            for k in range(n)
        )
        cands = cands if n == 2 else (Candidate(cands[0].east, cands[0].north, 1.0, cands[0].sd_m),)
        groups.append(Group(f"g{gi}", draw(st.sampled_from(["dive", "surface"])), draw(st.floats(0.0, 4000.0)), cands))
    airborne = draw(st.booleans())
    remaining = draw(st.one_of(st.floats(0.0, flight), st.floats(0.6 * flight, flight))) if airborne else flight
    boat = BoatState(bx, by, draw(st.floats(-6.0, 6.0)), draw(st.floats(-6.0, 6.0)))
    uav = (
        UavState(bx + draw(near), by + draw(near), True, remaining, 0.0, 30.0)
        if airborne
        else UavState(boat.east, boat.north, False, remaining, 0.0, 0.0)
    )
    # a sweep around the first candidate: negative information (planning_belief) moves the choice elsewhere
    c0 = groups[0].candidates[0]
    swept = tuple(
        (
            -draw(st.floats(0.0, 600.0)),
            c0.east + draw(st.floats(-300.0, 300.0)),
            c0.north + draw(st.floats(-300.0, 300.0)),
        )
        for _ in range(draw(st.integers(0, 12)))
    )
    return PlanningState(0.0, tuple(groups), uav, boat, flight, swept=swept), params


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(states(), st.integers(0, 2**31 - 1))
def test_no_proposed_flight_eats_into_the_reserve(sp: tuple[PlanningState, PlannerParams], seed: int) -> None:
    s, p = sp
    d = decide(s, p, np.random.default_rng(seed))
    if d.action not in ("takeoff", "goto"):
        return
    assert d.east is not None and d.north is not None and d.round_trip_s is not None
    assert d.round_trip_s <= s.uav.remaining_s - p.reserve_s
    lon, lat = FRAME.to_lonlat(d.east, d.north)
    ulon, ulat = FRAME.to_lonlat(s.uav.east, s.uav.north)
    blon, blat = FRAME.to_lonlat(s.boat.east, s.boat.north)
    limits = safety.Limits(
        reserve_s=p.reserve_s,
        cruise_mps=p.speed_mps,
        climb_mps=p.climb_mps,
        descent_mps=p.descent_mps,
        return_alt_m=p.cruise_alt_m,
    )
    uav = safety.UavState(float(ulat), float(ulon), s.uav.alt_m, None, s.uav.remaining_s, True, True)
    boat = safety.BoatState(float(blat), float(blon), s.boat.v_east, s.boat.v_north)
    target = safety.Target(float(lat), float(lon), p.cruise_alt_m, p.orbit_radius_m, 0.0)
    need = safety.mission_time_s(target, uav, boat, limits) + p.reserve_s
    assert need <= s.uav.remaining_s


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    coord,
    coord,
    st.floats(-6.0, 6.0),
    st.floats(-6.0, 6.0),
    near,
    near,
    st.floats(0.0, 900.0),
    st.floats(1.0, 200.0),
    st.floats(0.0, 400.0),
)
def test_an_orbit_the_battery_surely_covers_is_the_orbit_checked_chord_by_chord(
    bx: float, by: float, ve: float, vn: float, cx: float, cy: float, battery: float, dur: float, offset: float
) -> None:
    """The shortcut that skips the per-chord return check (`_orbit_fits`) only fires when every chord passes it."""
    from rendezvous.core.planning_paths import PathBuilder

    p = PlannerParams(n_particles=10, flight_time_s=900.0)
    pb = PathBuilder(p, BoatState(bx, by, ve, vn), 0.0, (bx, by), battery, t_offset=offset)
    if not pb.fly_to((bx + cx + p.orbit_radius_m, by + cy)) or not pb._orbit_fits((bx + cx, by + cy), dur):
        return
    checked = PathBuilder(p, pb.boat, pb.t0, pb.pos, battery, t_offset=offset, used_s=pb.used_s)
    checked._orbit_fits = lambda center, d: False  # type: ignore[method-assign]
    pb.orbit((bx + cx, by + cy), dur)
    checked.orbit((bx + cx, by + cy), dur)
    assert checked.durs == pb.durs[-len(checked.durs) :] and checked.p0s == pb.p0s[-len(checked.p0s) :]
    assert sum(checked.durs) == pytest.approx(dur, abs=1e-6)
