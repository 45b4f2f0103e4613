"""Simulator models: truth loaders, the fast UAV, the towed array, the boat, the proposal executor."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from rendezvous.contracts.events import AcousticAoaBatch, VhfAoa
from rendezvous.core.geo import LocalFrame
from rendezvous.core.planning_types import READY_BATTERY_FRAC
from rendezvous.errors import InputError
from rendezvous.sim.boat import Boat, BoatConfig, advised_heading
from rendezvous.sim.flight import FastUavModel, FlightExecutor
from rendezvous.sim.sensors import ArrayConfig, TowedArray, VhfConfig, vhf_aoa
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.uav_fast import FastUav, UavConfig
from rendezvous.sim.whale import WhaleTruth, load_intervals

# ---------------------------------------------------------------- truth


def test_interval_loader_sorts_merges_and_skips_junk(tmp_path: Path) -> None:
    f = tmp_path / "x.csv"
    f.write_text("start,end,heading\n2343,3075,113.0\n-707,0,None\n920,1320,\n\n1300,1400,None\nfoo,bar,1\n")
    iv = load_intervals(f)
    assert iv.tolist() == [[-707.0, 0.0], [920.0, 1400.0], [2343.0, 3075.0]]


def test_truth_from_shared_dswp_day(shared_data: Path) -> None:
    w = WhaleTruth.load(shared_data / "traces/dswp", "2008-3-26_5723")
    assert w.t[0] == -757.0 and w.at_surface(1500.0) and not w.at_surface(1000.0)
    assert not w.vocal(1500.0) and w.vocal(1000.0)
    assert w.study_windows() == (0.0, 5380.0, 5085.0)
    lon, lat = w.position(-757.0)
    assert float(lon) == pytest.approx(-61.56554645694268) and float(lat) == pytest.approx(15.222852634724012)


def test_missing_or_short_traces_are_input_errors(tmp_path: Path, shared_data: Path) -> None:
    with pytest.raises(InputError):
        WhaleTruth.load(tmp_path, "nope")
    (tmp_path / "aground_truth.csv").write_text("0,-61.5,15.2,,,\n1,-61.5,15.2,,,\n")
    (tmp_path / "asurface_interval.csv").write_text("-10,0,None\n")
    w = WhaleTruth.load(tmp_path, "a")
    with pytest.raises(InputError, match="three consecutive surfacings"):
        w.study_windows()


def test_truth_interpolates_across_the_antimeridian(tmp_path: Path) -> None:
    """A whale swimming east over 180 deg: between two fixes either side, the position is between them."""
    (tmp_path / "fground_truth.csv").write_text("0,179.9999,-16.8,,,\n1,-179.9999,-16.8,,,\n2,-179.9997,-16.8,,,\n")
    (tmp_path / "fsurface_interval.csv").write_text("-10,0,None\n")
    w = WhaleTruth.load(tmp_path, "f")
    lon, lat = w.position(np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.5]))
    assert lon == pytest.approx([179.9999, 179.99995, -180.0, -179.99995, -179.9999, -179.9998])
    assert float(lat[2]) == pytest.approx(-16.8)
    assert float(w.position(1.0)[0]) == pytest.approx(-179.9999, abs=1e-9)  # a fix comes back as read, to 1e-9 deg


# ---------------------------------------------------------------- UAV


def _fly(
    u: FastUav, t0: float, secs: int, boat: tuple[float, float] = (0.0, 0.0), bv: tuple[float, float] = (0.0, 0.0)
) -> float:
    t = t0
    for _ in range(secs):
        t += 1.0
        boat = (boat[0] + bv[0], boat[1] + bv[1])
        u.step(t, 1.0, boat, bv)
    return t


def test_fast_uav_flies_orbits_returns_to_a_moving_boat_and_swaps() -> None:
    u = FastUav(UavConfig(flight_time_s=300.0))
    assert u.command(0.0, "takeoff", {})[0]
    assert u.command(0.0, "orbit", {"east": 500.0, "north": 0.0, "radius_m": 100.0})[0]
    t = _fly(u, 0.0, 10)
    assert u.alt_m == pytest.approx(30.0) and u.mode == "orbit"
    t = _fly(u, t, 60)
    assert math.hypot(u.east - 500.0, u.north) == pytest.approx(100.0, abs=10.1)
    assert u.command(t, "rtl", {})[0]
    boat = (0.0 + 3.0 * 70, 0.0)
    while u.airborne and t < 400:
        t += 1.0
        boat = (boat[0] + 3.0, boat[1])
        u.step(t, 1.0, boat, (3.0, 0.0))
    assert not u.airborne and math.hypot(u.east - boat[0], u.north - boat[1]) < 1e-6
    assert not u.battery_empty_airborne and u.failsafe_rtl == 0
    assert not u.command(t + 10.0, "takeoff", {})[0]  # swapping
    u.step(t + 181.0, 1.0, boat, (0.0, 0.0))
    assert u.ready(t + 181.0) and u.battery_s == 300.0


def test_fast_uav_flies_again_at_once_after_a_short_hop() -> None:
    """A battery still >= READY_BATTERY_FRAC full is not swapped (the planner counts it ready)."""
    u = FastUav(UavConfig(flight_time_s=600.0))
    assert u.command(0.0, "takeoff", {})[0]
    t = _fly(u, 0.0, 11)
    assert u.command(t, "rtl", {})[0]
    while u.airborne and t < 100:
        t += 1.0
        u.step(t, 1.0, (0.0, 0.0), (0.0, 0.0))
    assert not u.airborne and u.battery_s >= READY_BATTERY_FRAC * 600.0
    assert u.ready(t + 1.0) and u.command(t + 1.0, "takeoff", {})[0]


def test_fast_uav_failsafe_returns_before_empty() -> None:
    u = FastUav(UavConfig(flight_time_s=120.0))
    u.command(0.0, "takeoff", {})
    u.command(0.0, "goto", {"east": 3000.0, "north": 0.0})
    _fly(u, 0.0, 150)
    assert u.failsafe_rtl == 1 and not u.battery_empty_airborne and not u.airborne


# ---------------------------------------------------------------- sensors


def test_towed_array_mirror_pair_contains_the_truth_and_batches_validate() -> None:
    rng = np.random.default_rng(0)
    arr = TowedArray(ArrayConfig(noise_deg=0.5, clicks_per_batch=20.0))
    arr.place_behind((0.0, 0.0), 45.0)
    whale = (800.0, -300.0)
    for k in range(10):
        arr.listen(float(k + 1), 1.0, whale, True, rng)
    b = arr.batch(10.0, (-61.4, 15.3))
    assert b is not None
    batch = AcousticAoaBatch.model_validate(b)
    true = math.degrees(math.atan2(whale[0] - arr.east, whale[1] - arr.north)) % 360.0
    for pair in batch.world_bearings():
        assert min(abs((x - true + 180) % 360 - 180) for x in pair) < 3.0
    arr.listen(11.0, 1.0, whale, False, rng)
    assert arr.batch(20.0, (-61.4, 15.3)) is None


def test_array_follows_the_boat_on_a_taut_cable() -> None:
    arr = TowedArray(ArrayConfig())
    arr.place_behind((0.0, 0.0), 0.0)
    for k in range(200):
        arr.follow((0.0 + 4.0 * k, 100.0 * 0 + 0.0))
    assert math.hypot(arr.east - 796.0, arr.north) == pytest.approx(100.0, abs=0.5)
    assert arr.heading_deg == pytest.approx(90.0, abs=1.0)


def test_array_stays_on_the_wake_through_a_turn() -> None:
    """In a turn the array is on the path the boat took (not on the chord) and its axis is the wake's direction."""
    arr = TowedArray(ArrayConfig())
    arr.place_behind((0.0, 0.0), 90.0)
    for k in range(1, 201):
        arr.follow((2.0 * k, 0.0))  # 400 m east
    for k in range(1, 158):  # then a half circle of radius 100 m to the north (2 m/s)
        a = math.radians(k * 2.0 / 100.0 * 180.0 / math.pi)
        arr.follow((400.0 + 100.0 * math.sin(a), 100.0 - 100.0 * math.cos(a)))
    # the boat has gone ~314 m round the half circle; 100 m back along it is 1 rad into the turn
    a = (314.0 - 100.0) / 100.0
    assert math.hypot(arr.east - (400.0 + 100.0 * math.sin(a)), arr.north - (100.0 - 100.0 * math.cos(a))) < 5.0
    tangent = (90.0 - math.degrees(a)) % 360.0
    assert abs((arr.heading_deg - tangent + 180.0) % 360.0 - 180.0) < 5.0


def test_vhf_bearing_unambiguous_and_valid() -> None:
    v = vhf_aoa(5.0, VhfConfig(noise_deg=0.0), (0.0, 0.0), (-61.4, 15.3), (100.0, 100.0), np.random.default_rng(1))
    assert v is not None and VhfAoa.model_validate(v).bearing_deg == pytest.approx(45.0)
    assert vhf_aoa(5.0, VhfConfig(), (0.0, 0.0), (-61.4, 15.3), (5000.0, 0.0), np.random.default_rng(1)) is None


# ---------------------------------------------------------------- boat


def test_boat_speed_and_turn_limits_and_advice() -> None:
    b = Boat(BoatConfig(), 0.0, 0.0, 0.0)
    assert advised_heading({"action": "turn", "heading_deg": 90.0}) == 90.0
    assert advised_heading({"action": "keep_heading", "heading_deg": 10.0}) is None
    b.decide(0.0, {"action": "turn", "heading_deg": 90.0})
    headings = []
    for k in range(60):
        b.step(float(k + 1), 1.0, (0.0, 5000.0), None)
        headings.append(b.heading_deg)
        assert 2.0 <= b.speed_mps <= 6.0
    assert max(abs((h2 - h1 + 180) % 360 - 180) for h1, h2 in itertools.pairwise(headings)) <= 4.0 + 1e-9
    assert headings[-1] == pytest.approx(90.0)
    b.decide(100.0, {"action": "turn", "heading_deg": 270.0})  # within 5 min of the last decision: ignored
    assert b.advice_heading == 90.0
    assert b.advice_until == BoatConfig().advice_hold_s  # no hold in the advice: the crew's own


def test_boat_holds_an_advised_turn_as_long_as_the_advice_says() -> None:
    b = Boat(BoatConfig(), 0.0, 0.0, 0.0)
    b.decide(10.0, {"action": "turn", "heading_deg": 90.0, "hold_s": 45.0})
    assert (b.advice_heading, b.advice_until) == (90.0, 55.0)
    for bad in (-5.0, float("nan"), "long"):  # unusable: the crew's own hold
        c = Boat(BoatConfig(), 0.0, 0.0, 0.0)
        c.decide(10.0, {"action": "turn", "heading_deg": 90.0, "hold_s": bad})
        assert c.advice_until == 10.0 + BoatConfig().advice_hold_s


# ---------------------------------------------------------------- proposals -> commands


def _proposal(pid: str, t: float, ttl: float = 30.0, supersedes: str | None = None) -> dict[str, object]:
    return {
        "id": pid,
        "kind": "takeoff",
        "action": "takeoff",
        "commands": [{"kind": "takeoff", "alt_m": 30.0}, {"kind": "goto", "lat": 15.302, "lon": -61.4, "alt_m": 30.0}],
        "target_lat": 15.302,
        "target_lon": -61.4,
        "reason": "test",
        "expected_time_to_rendezvous_s": 100.0,
        "alternatives": [],
        "belief": {"t": t, "seq": 1},
        "remaining_flight_s": 600.0,
        "reserve_s": 40.0,
        "created_t": t,
        "expires_t": t + ttl,
        "supersedes": supersedes,
    }


def test_executor_runs_live_proposals_once_and_never_expired_or_superseded(tmp_path: Path) -> None:
    cfg = StudyConfig(tmp_path, "x", flight_time_min=10.0)
    frame = LocalFrame(-61.4, 15.3)
    uav = FastUavModel(cfg, (0.0, 0.0))
    ex = FlightExecutor(cfg, frame, uav)
    assert not ex.execute(100.0, _proposal("a", 50.0), (0.0, 0.0), (0.0, 0.0))  # expired
    assert not uav.airborne()
    assert ex.execute(100.0, _proposal("b", 95.0, supersedes="c"), (0.0, 0.0), (0.0, 0.0))
    assert uav.airborne() and uav.flights() == 1
    assert not ex.execute(101.0, _proposal("c", 100.0), (0.0, 0.0), (0.0, 0.0))  # superseded by b
    assert ex.counts == {"received": 3, "executed": 1, "expired": 1, "superseded": 1, "refused": 0, "invalid": 0}
    assert uav.flights() == 1


def test_memo_frame_gives_the_frames_very_numbers() -> None:
    from rendezvous.core.geo import LocalFrame
    from rendezvous.sim import memo_frame
    from rendezvous.sim.memo_frame import MemoFrame

    plain, memo = LocalFrame(-61.4, 15.3), MemoFrame(-61.4, 15.3)
    rng = np.random.default_rng(5)
    pts = [tuple(map(float, p)) for p in rng.uniform(-5000.0, 5000.0, (memo_frame.MEMO_SIZE + 50, 2))]
    for e, n in pts + pts[:10] + pts[-10:]:  # misses, a refill after the table filled, and hits
        assert tuple(map(float, memo.to_lonlat(e, n))) == tuple(map(float, plain.to_lonlat(e, n)))
        lo, la = map(float, plain.to_lonlat(e, n))
        assert tuple(map(float, memo.to_enu(lo, la))) == tuple(map(float, plain.to_enu(lo, la)))
    assert len(memo._ll) <= memo_frame.MEMO_SIZE
    arr = rng.uniform(-100.0, 100.0, (3, 2))
    np.testing.assert_array_equal(memo.to_lonlat(arr[:, 0], arr[:, 1]), plain.to_lonlat(arr[:, 0], arr[:, 1]))
