"""Rollout planner: contact geometry against brute force, battery-feasible paths, decisions in clear situations."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from rendezvous.core.planner import Alternative, _choose, decide, round_trip_s
from rendezvous.core.planning_paths import PathBuilder, contacts, earliest_contact, first_contact, return_s
from rendezvous.core.planning_types import BoatState, Candidate, Group, PlannerParams, PlanningState, UavState

P = PlannerParams(n_particles=400, flight_time_s=600.0)


def _state(
    phase: str,
    elapsed: float,
    airborne: bool = False,
    remaining: float = 600.0,
    uav: tuple[float, float] = (0.0, 0.0),
    cands: tuple[Candidate, ...] | None = None,
    swept: tuple[tuple[float, float, float], ...] = (),
) -> PlanningState:
    cands = cands or (Candidate(700.0, 300.0, 0.7, 80.0), Candidate(-650.0, 350.0, 0.3, 80.0))
    g = Group("g1", phase, elapsed, cands)  # type: ignore[arg-type]
    return PlanningState(
        0.0, (g,), UavState(uav[0], uav[1], airborne, remaining), BoatState(0.0, 0.0, 1.0, 0.0), 600.0, swept=swept
    )


def test_first_contact_matches_brute_force_sampling() -> None:
    rng = np.random.default_rng(0)
    pb = PathBuilder(P, BoatState(0.0, 0.0), 0.0, (0.0, 0.0), 1e6)
    pb.hover(10.0)
    pb.orbit((600.0, 200.0), 90.0)
    pb.fly_to((-300.0, 500.0))
    pb.go_home()
    seg = pb.segments()
    n = 300
    whale = rng.uniform(-800, 900, size=(n, 2))
    vel = rng.normal(0, 0.7, size=(n, 2))
    starts = np.sort(rng.uniform(0, 300, size=(n, 2)), axis=1)
    ends = starts + rng.uniform(10, 120, size=(n, 2))
    got = first_contact(seg, whale, vel, starts, ends, 200.0)
    ts = np.arange(0.0, float(seg.t0[-1] + seg.dur[-1]), 0.05)
    idx = np.clip(np.searchsorted(seg.t0, ts, side="right") - 1, 0, seg.t0.size - 1)
    upos = seg.p0[idx] + (ts - seg.t0[idx])[:, None] * seg.vel[idx]
    for i in range(n):
        w = whale[i] + vel[i] * ts[:, None]
        near = np.hypot(*(upos - w).T) <= 200.0
        up = np.any((ts[:, None] >= starts[i]) & (ts[:, None] <= ends[i]), axis=1)
        hit = ts[near & up]
        if hit.size == 0:
            assert not np.isfinite(got[i]) or got[i] >= ts[-1] - 0.1
        else:
            assert got[i] == pytest.approx(float(hit[0]), abs=0.06)


def test_cached_contacts_of_a_subset_equal_first_contact_with_launch_times() -> None:
    """The planner's relaunch chain reuses one tour's geometry for any subset of particles and launch times."""
    rng = np.random.default_rng(3)
    pb = PathBuilder(P, BoatState(0.0, 0.0), 0.0, (0.0, 0.0), 1e6)
    pb.hover(10.0)
    pb.orbit((400.0, -300.0), 60.0)
    pb.go_home()
    seg = pb.segments()
    n = 400
    whale = rng.uniform(-700, 700, size=(n, 2))
    vel = rng.normal(0, 0.7, size=(n, 2))
    starts = np.sort(rng.uniform(0, 2000, size=(n, 3)), axis=1)
    ends = starts + rng.uniform(60, 600, size=(n, 3))
    whole = contacts(seg, whale, vel, 200.0)
    rows = np.sort(rng.choice(n, size=150, replace=False))
    launch = rng.uniform(0, 1500, size=rows.size)
    got = earliest_contact(whole.subset(rows), starts[rows], ends[rows], launch)
    want = first_contact(seg, whale[rows], vel[rows], starts[rows], ends[rows], 200.0, launch=launch)
    assert np.isfinite(want).sum() > 10
    np.testing.assert_array_equal(got, want)


def test_contacts_merge_an_orbits_chords_into_one_interval_per_particle() -> None:
    """A whale inside the orbit is in range from late on the approach leg over every chord and a closing hover
    (at rest relative to the still whale): one interval."""
    pb = PathBuilder(P, BoatState(0.0, 0.0), 0.0, (0.0, 0.0), 1e6)
    pb.fly_to((2000.0, 0.0))
    pb.orbit((2000.0, 100.0), 120.0)
    pb.hover(30.0)
    seg = pb.segments()
    whale = np.array([[2000.0, 100.0], [2030.0, 80.0], [-5000.0, 0.0]])
    c = contacts(seg, whale, np.zeros((3, 2)), 200.0)
    assert seg.t0.size > 10 and c.row.tolist() == [0, 1]
    enter = 200.0 - math.sqrt(200.0**2 - 100.0**2) / 10.0  # the leg along y = 0 enters 200 m of (2000, 100)
    assert float(c.lo_t0[0] + c.lo[0]) == pytest.approx(enter)
    assert float(c.hi_t0[0] + c.hi[0]) == pytest.approx(float(seg.t0[-1] + seg.dur[-1]))


def test_paths_keep_the_return_and_reserve_at_every_segment() -> None:
    rng = np.random.default_rng(1)
    for _ in range(50):
        battery = float(rng.uniform(120.0, 900.0))
        boat = BoatState(*rng.uniform(-200, 200, 2), *rng.uniform(-4, 4, 2))
        pb = PathBuilder(P, boat, 0.0, (boat.east, boat.north), battery)
        pb.hover(10.0)
        for _ in range(6):
            if not pb.orbit(tuple(rng.uniform(-1500, 1500, 2)), 60.0):  # type: ignore[arg-type]
                break
        used = 0.0
        seg = pb.segments()
        for k in range(seg.t0.size):
            used += float(seg.dur[k])
            end = tuple(seg.p0[k] + seg.dur[k] * seg.vel[k])
            assert battery - used >= return_s(end, used, boat, P) + P.reserve_s - 1e-6  # type: ignore[arg-type]
        land = pb.go_home()
        assert land <= battery - P.reserve_s + 1e-6


def test_grounded_surfaced_whale_near_takes_off_toward_the_heavier_candidate() -> None:
    d = decide(_state("surface", 120.0), P, np.random.default_rng(2))
    assert d.action == "takeoff"
    assert d.target == ("g1", 0)
    costs = {a.action + str(a.target): a.expected_s for a in d.alternatives}
    assert costs["takeoff('g1', 0)"] < costs["waitNone"]


def test_grounded_early_in_a_dive_waits() -> None:
    d = decide(_state("dive", 60.0), P, np.random.default_rng(3))
    assert d.action == "wait"


def test_airborne_with_little_battery_returns() -> None:
    d = decide(_state("surface", 60.0, airborne=True, remaining=110.0, uav=(800.0, 0.0)), P, np.random.default_rng(4))
    assert d.action == "return"


def test_airborne_over_a_whale_believed_met_keeps_flying() -> None:
    # every action "meets" a whale that is at the surface within the radius now: a tie must not send the UAV home
    cands = (Candidate(40.0, 60.0, 1.0, 30.0),)
    s = _state("surface", 60.0, airborne=True, remaining=500.0, uav=(0.0, 50.0), cands=cands)
    d = decide(s, P, np.random.default_rng(6))
    assert d.action == "goto" and d.target == ("g1", 0), d.reason


def test_a_new_target_must_beat_the_current_by_a_margin_growing_with_its_expected_time() -> None:
    s = replace(_state("surface", 60.0, airborne=True, remaining=500.0), current=("g1", 0))
    home = Alternative("return", None, 0.0, 0.0, 900.0, 0.5)
    cur = Alternative("goto", ("g1", 0), 700.0, 300.0, 300.0, 0.9)
    margin = P.switch_gain_s + P.switch_gain_frac * cur.expected_s
    close = Alternative("goto", ("g1", 1), -650.0, 350.0, cur.expected_s - margin + 5.0, 0.9)
    kept = _choose(s, P, [home, cur, close])
    assert kept.target == ("g1", 0)
    assert kept.reason.endswith(f"kept on its target: another must gain > {margin:.0f} s"), kept.reason
    clear = replace(close, expected_s=cur.expected_s - margin - 5.0)
    assert _choose(s, P, [home, cur, clear]).target == ("g1", 1)


def test_in_flight_going_home_must_beat_flying_on_by_the_margin() -> None:
    s = replace(_state("surface", 60.0, airborne=True, remaining=500.0), current=("g1", 0))
    cur = Alternative("goto", ("g1", 0), 700.0, 300.0, 3.0, 1.0)
    assert _choose(s, P, [Alternative("return", None, 0.0, 0.0, 1.0, 1.0), cur]).action == "goto"
    far = replace(cur, expected_s=400.0)
    margin = P.switch_gain_s + P.switch_gain_frac * far.expected_s
    on = _choose(s, P, [Alternative("return", None, 0.0, 0.0, 400.0 - margin + 1.0, 1.0), far])
    assert on.action == "goto" and on.reason.endswith(f"going home must gain > {margin:.0f} s to change the plan")
    assert _choose(s, P, [Alternative("return", None, 0.0, 0.0, 400.0 - margin - 1.0, 1.0), far]).action == "return"


def test_candidate_already_swept_is_left_for_the_other() -> None:
    # the UAV orbited candidate 0 during this surfacing and saw nothing: the mirror is next
    sweep = tuple((-100.0 + k * 10.0, 700.0 + 100 * math.cos(k / 3), 300.0 + 100 * math.sin(k / 3)) for k in range(10))
    s = _state("surface", 300.0, airborne=True, remaining=500.0, uav=(700.0, 300.0), swept=sweep)
    d = decide(s, P, np.random.default_rng(5))
    assert d.action == "goto" and d.target == ("g1", 1)


def test_round_trip_includes_climb_orbit_and_return() -> None:
    s = _state("surface", 60.0)
    rt = round_trip_s(s, (1000.0, 0.0), P)
    assert rt > P.cruise_alt_m / P.climb_mps + 1000.0 / P.speed_mps + 1000.0 / P.speed_mps


def test_same_seed_same_decision() -> None:
    s = _state("surface", 200.0)
    a = decide(s, P, np.random.default_rng(9))
    b = decide(s, P, np.random.default_rng(9))
    assert a == b
