"""The estimator facade on synthetic encounters with known truth (core/estimator.py)."""

from __future__ import annotations

import copy
from collections.abc import Callable

import numpy as np
import pytest

from rendezvous.core.beliefs import candidates
from rendezvous.core.dive_model import SurfacingOdds
from rendezvous.core.estimator import Estimator, EstimatorParams, sighted_motion
from rendezvous.core.geo import LocalFrame
from rendezvous.core.grouping import Cluster

FRAME = LocalFrame(-61.41, 15.27)
TOW = 100.0


def boat_path(t: float) -> np.ndarray:
    """North at 2.5 m/s for 600 s, then east (a sharp 90-degree turn)."""
    if t <= 600.0:
        return np.array([0.0, 2.5 * t])
    return np.array([2.5 * (t - 600.0), 1500.0])


def array_pose(t: float) -> tuple[np.ndarray, float]:
    """Array TOW metres back along the boat's path; heading from it toward the boat."""
    s = 2.5 * t - TOW
    p = np.array([0.0, s]) if s <= 1500.0 else np.array([s - 1500.0, 1500.0])
    d = boat_path(t) - p
    return p, float(np.degrees(np.arctan2(d[0], d[1])) % 360.0)


def true_axis(whale: Callable[[float], np.ndarray], t: float) -> float:
    """The whale's true axis angle (deg, 0..180) from the array at t."""
    p, h = array_pose(t)
    w = whale(t) - p
    return float(abs((np.degrees(np.arctan2(w[0], w[1])) - h + 180.0) % 360.0 - 180.0))


def run(
    whale: Callable[[float], np.ndarray],
    t_end: float = 1500.0,
    seed: int = 0,
    noise_deg: float = 2.0,
    silent: tuple[float, float] | None = None,
    extra: Callable[[Estimator, float], None] | None = None,
    params: EstimatorParams | None = None,
    det_std: float = 1.0,
    other: tuple[Callable[[float], np.ndarray], float] | None = None,
) -> tuple[Estimator, list[tuple[str, dict]]]:
    """Batches every 10 s of clicks every 2 s from `whale` (none inside `silent`), and from `other` = (a second
    source, from when it clicks) if given."""
    est = Estimator(params or EstimatorParams(), np.random.default_rng(seed))
    rng = np.random.default_rng(100 + seed)
    events: list[tuple[str, dict]] = []
    sources: list[tuple[Callable[[float], np.ndarray], Callable[[float], bool]]] = [
        (whale, lambda td: not (silent and silent[0] <= td <= silent[1]))
    ]
    if other:
        second, since = other
        sources.append((second, lambda td: td >= since))
    for k in range(int(t_end) + 1):
        t = float(k)
        b = boat_path(t)
        lon, lat = FRAME.to_lonlat(b[0], b[1])
        est.on_boat_fix(t, float(lon), float(lat))
        if k % 10 == 0 and k > 0:
            dets = []
            for source, clicking in sources:  # each source's clicks in turn
                for td in np.arange(t - 8.0, t + 0.5, 2.0):
                    if clicking(float(td)):
                        axis = true_axis(source, float(td)) + noise_deg * rng.standard_normal()
                        dets.append((float(td), float(np.clip(axis, 0, 180)), det_std, None))
            p, h = array_pose(t)
            alon, alat = FRAME.to_lonlat(p[0], p[1])
            events += est.on_batch(t, float(alon), float(alat), h, dets)
            if extra:
                extra(est, t)
    return est, events


def best_error(est: Estimator, t: float, whale: Callable[[float], np.ndarray]) -> float:
    snap = est.snapshot(t, particles=False)
    truth = whale(t)
    errs = []
    for b in snap["beliefs"]:
        top = max(b["candidates"], key=lambda c: c["weight"])
        e, n = FRAME.to_enu(top["lon"], top["lat"])
        errs.append(float(np.hypot(e - truth[0], n - truth[1])))
    return min(errs)


def followed(t: float) -> np.ndarray:
    """A whale the crew keeps 120 m east and 40 m north of the boat."""
    return boat_path(t) + np.array([120.0, 40.0])


def test_turn_resolves_the_mirror_and_localises() -> None:
    est, events = run(followed)
    snap = est.snapshot(1500.0)
    assert len(snap["beliefs"]) == 1
    b = snap["beliefs"][0]
    assert b["status"] == "vocal" and b["id"] == "g1"
    top = max(b["candidates"], key=lambda c: c["weight"])
    assert top["weight"] > 0.9
    assert best_error(est, 1500.0, followed) < 80.0
    assert any(ty == "belief_status" and p["event"] == "created" for ty, p in events)
    assert len(b["particles"]) == EstimatorParams().display_particles


def test_before_the_turn_the_belief_stays_bimodal() -> None:
    est, _ = run(followed, t_end=550.0)
    b = est.snapshot(550.0)["beliefs"][0]
    assert len(b["candidates"]) == 2
    assert all(0.3 < c["weight"] < 0.7 for c in b["candidates"])


def test_bearings_each_noisier_than_the_start_limit_still_start_a_belief_together() -> None:
    """Five 12-degree bearings per batch agree on the axis angle to about 5.4 deg (their mean), within the start
    limit of 10 deg with the 5 deg batch-common error; each alone (hypot(5, 12) = 13 deg) is not."""
    est, events = run(followed, noise_deg=12.0, det_std=12.0)
    assert any(ty == "belief_status" and p["event"] == "created" for ty, p in events)
    assert best_error(est, 1500.0, followed) < 250.0


def test_a_lone_noisy_bearing_starts_nothing() -> None:
    est = Estimator(EstimatorParams(), np.random.default_rng(0))
    for k in range(1, 40):
        t = float(k * 10)
        b = boat_path(t)
        est.on_boat_fix(t, *map(float, FRAME.to_lonlat(b[0], b[1])))
        p, h = array_pose(t)
        est.on_batch(t, *map(float, FRAME.to_lonlat(p[0], p[1])), h, [(t - 1.0, 60.0, 12.0, None)])
    assert est.snapshot(400.0, particles=False)["beliefs"] == []


def test_silence_then_surfaced_then_vocal_again() -> None:
    est, events = run(followed, silent=(300.0, 700.0))
    changes = [(p["previous"], p["status"]) for ty, p in events if ty == "belief_status" and p["event"] == "changed"]
    assert ("vocal", "silent") in changes and ("silent", "surfaced") in changes and ("surfaced", "vocal") in changes
    assert best_error(est, 1500.0, followed) < 120.0


def test_vhf_bearing_resolves_before_any_turn() -> None:
    events: list[tuple[str, dict]] = []

    def vhf(est: Estimator, t: float) -> None:
        if t == 400.0:
            uav = boat_path(t) + np.array([-20.0, 0.0])
            w = followed(t) - uav
            lon, lat = FRAME.to_lonlat(uav[0], uav[1])
            events.extend(est.on_vhf(t, float(lon), float(lat), float(np.degrees(np.arctan2(w[0], w[1])) % 360.0), 8.0))

    est, _ = run(followed, t_end=550.0, extra=vhf)
    b = est.snapshot(550.0)["beliefs"][0]
    top = max(b["candidates"], key=lambda c: c["weight"])
    assert top["weight"] > 0.95
    assert best_error(est, 550.0, followed) < 80.0
    assert any(ty == "belief_status" and p["status"] == "surfaced" for ty, p in events)


def test_two_groups_give_two_beliefs() -> None:
    """Two whales on the same side at very different axis angles (ahead and abeam)."""

    def ahead(t: float) -> np.ndarray:
        return boat_path(t) + np.array([30.0, 150.0])

    est = Estimator(EstimatorParams(), np.random.default_rng(0))
    rng = np.random.default_rng(5)
    for k in range(0, 401):
        t = float(k)
        b = boat_path(t)
        est.on_boat_fix(t, *map(float, FRAME.to_lonlat(b[0], b[1])))
        if k % 10 == 0 and k:
            dets = []
            for td in np.arange(t - 8.0, t + 0.5, 2.0):
                for whale in (ahead, followed):
                    axis = true_axis(whale, float(td))
                    dets.append((float(td), float(axis + 1.5 * rng.standard_normal()), 1.0, None))
            p, h = array_pose(t)
            est.on_batch(t, *map(float, FRAME.to_lonlat(p[0], p[1])), h, dets)
    snap = est.snapshot(400.0)
    assert len(snap["beliefs"]) == 2
    assert len(snap["clusters"]) == 2


def test_last_seen_diving_seeds_a_resolved_belief() -> None:
    est = Estimator(EstimatorParams(), np.random.default_rng(0))
    lon, lat = FRAME.to_lonlat(0.0, 0.0)
    events = est.on_last_seen(0.0, float(lon), float(lat), 400.0, 45.0, 0.25, 10.0)
    snap = est.snapshot(0.0)
    assert events[0][1]["event"] == "created" and snap["beliefs"][0]["status"] == "silent"
    cand = snap["beliefs"][0]["candidates"]
    assert len(cand) == 1
    e, n = FRAME.to_enu(cand[0]["lon"], cand[0]["lat"])
    assert float(np.hypot(e - 283.0, n - 283.0)) < 60.0


def test_a_whale_seen_diving_is_diving_until_its_silence_says_otherwise() -> None:
    est = Estimator(EstimatorParams(), np.random.default_rng(0), dive_model=SurfacingOdds())
    lon, lat = FRAME.to_lonlat(0.0, 0.0)
    est.on_last_seen(100.0, float(lon), float(lat), 400.0, 45.0, 0.25, 10.0)
    (b,) = est.snapshot(110.0, particles=False)["beliefs"]
    assert b["status"] == "silent" and b["dive_since_t"] == 100.0  # its dive began at the sighting
    assert b["p_surface"] < 0.1  # no click yet, but ten seconds are no evidence of a surfacing
    est.on_clock(400.0)  # five minutes and no click: the dive model calls it a surfacing after all
    (b,) = est.snapshot(400.0, particles=False)["beliefs"]
    assert b["status"] == "surfaced" and b["p_surface"] == 1.0


def test_the_odds_of_a_silent_group_at_the_surface_grow_with_its_silence() -> None:
    odds = SurfacingOdds()
    p = EstimatorParams()
    est, _ = run(followed, silent=(300.0, 2000.0), t_end=370.0, params=p)
    est.dive = odds
    (b,) = est.beliefs
    assert b.state.status == "silent"
    vocal_for = b.state.last_match_t - b.state.vocal_since_t
    got = [est.p_surface(b, t) for t in (370.0, 380.0, 390.0)]
    assert got == [odds.p_surfacing(t - b.state.last_match_t, vocal_for) for t in (370.0, 380.0, 390.0)]
    assert got[0] < p.surfacing_probability < got[2]  # the estimator's own call would flip in between
    assert got[0] < got[1] < got[2]
    (snap,) = est.snapshot(380.0, particles=False)["beliefs"]
    assert snap["p_surface"] == round(got[1], 4)
    b.state.status = "vocal"
    assert est.p_surface(b, 380.0) == 0.0


def _reacquired(world_frame: bool) -> list[float]:
    """Candidate weights of the followed whale's belief, resolved by the turn, re-acquired on its true axis after a
    silence; as a belief that follows the boat, or as one placed in the world frame (a sighting, a cross fix)."""
    est, _ = run(followed, t_end=1000.0)
    (b,) = est.beliefs
    assert max(k.weight for k in candidates(b.cloud)) > 0.9  # the turn resolved the mirror
    if world_frame:
        b.motion = sighted_motion(est.p)
    b.state.status = "silent"
    p, h = array_pose(1010.0)
    axis = true_axis(followed, 1010.0)
    c = Cluster(axis, 1.0, 1.0, 1010.0, float(p[0]), float(p[1]), h, ((h + axis) % 360, (h - axis) % 360), None, 4)
    est._reopen(b, c)
    return [k.weight for k in candidates(b.cloud)]


def test_a_belief_heard_again_after_a_silence_restarts_both_mirrors_weighted_by_its_coast() -> None:
    assert max(_reacquired(world_frame=False)) > 0.8  # the outlier term (0.2) caps it


def test_a_world_frame_belief_heard_again_restarts_both_mirrors_at_equal_weight() -> None:
    assert _reacquired(world_frame=True) == pytest.approx([0.5, 0.5], abs=1e-9)


def test_sighted_belief_is_not_dragged_by_the_boat_approaching_it() -> None:
    """A sighting is a world position: the boat driving 1 km toward it must not carry the belief along."""
    est = Estimator(EstimatorParams(), np.random.default_rng(0))
    for t in range(0, 401, 10):
        lon, lat = FRAME.to_lonlat(0.0, 2.5 * t)
        est.on_boat_fix(float(t), float(lon), float(lat))
    lon, lat = FRAME.to_lonlat(0.0, 0.0)
    est.on_last_seen(0.0, float(lon), float(lat), 1500.0, 0.0, 0.25, 10.0)
    est.on_clock(400.0)
    e, n = FRAME.to_enu(*(lambda c: (c["lon"], c["lat"]))(est.snapshot(400.0)["beliefs"][0]["candidates"][0]))
    # the boat moved 1000 m north; a followed-whale model would have moved the belief ~1000 m too
    assert float(np.hypot(e - 0.0, n - 1500.0)) < 250.0


def test_the_same_group_tracked_twice_loses_its_duplicate() -> None:
    """Two beliefs on one group: each batch goes to one of them; the one left out for duplicate_retire_s goes."""

    def clone(est: Estimator, t: float) -> None:
        if t == 300.0:
            twin = copy.deepcopy(est.beliefs[0])
            twin.id, twin.key, twin.created_t = "g9", 99, t
            est.beliefs.append(twin)

    est, events = run(followed, t_end=600.0, extra=clone)
    dup = [e for e in events if e[0] == "belief_status" and e[1].get("reason") == "duplicate of a group heard"]
    assert len(dup) == 1 and 310.0 + EstimatorParams().duplicate_retire_s <= dup[0][1]["t"] <= 450.0
    assert len(est.snapshot(600.0)["beliefs"]) == 1
    assert best_error(est, 600.0, followed) < 150.0


def test_a_belief_shadowed_by_a_tentative_belief_that_is_dropped_is_not_retired_as_its_duplicate() -> None:
    """A cluster inside a belief's gate starts a tentative belief, never confirmed, so dropped a minute later. The
    first belief duplicates nothing: it stays (issue 4: the only belief of a surfaced whale was retired this way
    two minutes into the surfacing, "duplicate of a group heard" with no group left, and the UAV stayed on deck)."""
    p = EstimatorParams()
    est, _ = run(followed, t_end=300.0)
    (b,) = est.beliefs
    t = 310.0
    twin = copy.deepcopy(b)
    twin.id, twin.key, twin.created_t, twin.n_matches = None, 99, t, 1  # tentative: not published
    est.beliefs.append(twin)
    est._mark_shadowed({0: 1}, np.ones((1, 2), dtype=bool), t)
    assert b.shadowed_since == t and b.shadowed_by == 99
    est.on_clock(t + p.tentative_retire_s + 1.0)
    assert [x.key for x in est.beliefs] == [b.key] and b.shadowed_since is None
    events = est.on_clock(t + p.duplicate_retire_s + 10.0)
    assert not [e for e in events if e[1].get("event") == "retired"]
    assert [x.id for x in est.beliefs] == ["g1"]


def test_a_group_re_acquired_mid_dive_keeps_the_dive_start() -> None:
    """A belief started while another is still diving takes the other's dive start: its dive clock does not
    restart (a fragment of the same group); and the duplicate's winner keeps the earlier start too."""

    def clone(est: Estimator, t: float) -> None:
        if t == 300.0:  # the same group, tracked again from a later start
            twin = copy.deepcopy(est.beliefs[0])
            twin.id, twin.key, twin.created_t = "g9", 99, t
            twin.state.dive_since_t = 300.0
            est.beliefs.append(twin)

    est, _ = run(followed, t_end=600.0, extra=clone)
    (b,) = est.snapshot(600.0, particles=False)["beliefs"]
    assert b["dive_since_t"] == 6.0  # the first cluster (mean time of the first batch's bearings)
    assert est._dive_in_progress(600.0) == 6.0
    # the twin that takes the cluster from the original inherits its start (whichever of the two survives above)
    est.beliefs.append(copy.deepcopy(est.beliefs[0]))
    est.beliefs[1].state.dive_since_t = 590.0
    est._carry_dive_starts({0: 1}, np.ones((1, 2), dtype=bool))
    assert est.beliefs[1].state.dive_since_t == 6.0


def test_after_a_surfacing_a_new_dive_starts_at_its_first_clicks() -> None:
    est, _ = run(followed, silent=(300.0, 700.0), t_end=900.0)
    (b,) = est.snapshot(900.0, particles=False)["beliefs"]
    assert b["status"] == "vocal" and 700.0 < b["dive_since_t"] <= 720.0
    est.beliefs[0].state.status = "surfaced"
    assert est._dive_in_progress(950.0) == 950.0  # nobody is diving: a group heard now dived now


def test_a_silence_whose_clicks_went_to_a_new_belief_is_not_a_surfacing() -> None:
    """The group's clicks go to a belief started during its silence: it stays silent (no false surfacing) while that
    one clicks, and may be judged surfaced once it stops."""

    def fragment(est: Estimator, t: float) -> None:
        if t == 340.0:  # the group is silent by now (no clicks since 260 s)
            twin = copy.deepcopy(est.beliefs[0])
            twin.id, twin.key, twin.created_t = "g9", 99, t
            twin.state.status, twin.continues = "vocal", frozenset({est.beliefs[0].key})
            est.beliefs.append(twin)
        for b in est.beliefs:
            if b.key == 99:
                b.state.last_match_t = t  # it keeps clicking

    est, events = run(followed, silent=(260.0, 2000.0), t_end=800.0, extra=fragment)
    (a,) = [b for b in est.beliefs if b.key != 99]
    assert a.state.status == "silent"  # 540 s of silence: a surfacing after 180 s, were it not explained
    # nor is the silence evidence for the planner: the odds it is at the surface are the dive model's prior
    assert est.p_surface(a, 800.0) == est.dive.p_surfacing(0.0, 800.0 - a.state.vocal_since_t)
    assert not any(p.get("status") == "surfaced" for ty, p in events if ty == "belief_status")
    est.on_clock(900.0)  # the fragment falls silent too (its last click at 800 s)
    est.on_clock(910.0)
    assert a.state.status == "silent"  # the group's silence counts from the fragment's last click: 110 s
    assert est.p_surface(a, 910.0) == est.dive.p_surfacing(110.0, 800.0 - a.state.vocal_since_t)
    est.on_clock(990.0)  # 190 s after it: a surfacing, for both on one clock
    assert a.state.status == "surfaced" and est.beliefs[-1].state.status == "surfaced"


def astern(t: float) -> np.ndarray:
    """A source 300 m west and 300 m south of the boat (axis angle about 124 deg against `followed`'s 41 deg): far
    outside the gate of a belief on `followed`."""
    return boat_path(t) + np.array([-300.0, -300.0])


def test_clicks_that_start_a_belief_in_the_first_batch_a_group_misses_explain_its_silence() -> None:
    """A duplicate most often starts in the first batch its group's clicks miss its gate, a minute before the group
    is labelled silent: it explains that silence too (no false surfacing while it clicks)."""
    # the group's last clicks are in the batch at 270 s; the batch at 280 s hears only the other source
    est, events = run(followed, silent=(271.0, 2000.0), t_end=590.0, other=(astern, 272.0))
    a = est.beliefs[0]
    (other,) = [b for b in est.beliefs if b.key != a.key]
    assert a.key in other.continues and other.created_t > a.state.last_match_t
    assert a.state.status == "silent"  # 320 s of silence: a surfacing after 180 s, were it not explained
    assert not any(p.get("status") == "surfaced" for ty, p in events if ty == "belief_status")


def test_a_group_heard_in_the_same_batch_as_a_new_one_still_surfaces() -> None:
    """A second group first heard in a batch that also heard the first is a group of its own: the first one's later
    silence is evidence as before."""
    est, events = run(followed, silent=(271.0, 2000.0), t_end=590.0, other=(astern, 262.0))
    a = est.beliefs[0]
    (other,) = [b for b in est.beliefs if b.key != a.key]
    assert a.key not in other.continues
    assert a.state.status == "surfaced"
    assert any(p.get("id") == a.id and p.get("status") == "surfaced" for ty, p in events if ty == "belief_status")


def test_a_belief_started_before_a_group_clicks_again_does_not_explain_its_next_silence() -> None:
    """The explanation holds for the silence the new belief started in: once the group clicks again, a belief started
    earlier is no longer its clicks gone elsewhere."""
    est, _ = run(followed, silent=(271.0, 2000.0), t_end=300.0, other=(astern, 272.0))
    a = est.beliefs[0]
    (other,) = [b for b in est.beliefs if b.key != a.key]
    assert est._silence_explained(a)
    a.state.last_match_t = other.created_t + 10.0  # it clicked again after the other started
    assert not est._silence_explained(a)


def _vhf_toward(est: Estimator, t: float, origin: tuple[float, float], target: tuple[float, float]) -> list:
    lon, lat = FRAME.to_lonlat(*origin)
    brg = float(np.degrees(np.arctan2(target[0] - origin[0], target[1] - origin[1])) % 360.0)
    return est.on_vhf(t, float(lon), float(lat), brg, 2.0, 148.7)


def _top(est: Estimator, t: float) -> tuple[str, str, np.ndarray]:
    (b,) = est.snapshot(t, particles=False)["beliefs"]
    c = b["candidates"][0]
    return b["id"], b["status"], np.array(FRAME.to_enu(c["lon"], c["lat"]))


def _tagged_belief_300_m_north() -> Estimator:
    """One belief: a sighting 300 m north of the boat at the origin, tagged by a VHF bearing at 10 s."""
    est = Estimator(EstimatorParams(), np.random.default_rng(0))
    lon, lat = FRAME.to_lonlat(0.0, 0.0)
    est.on_boat_fix(0.0, float(lon), float(lat))
    est.on_last_seen(0.0, float(lon), float(lat), 300.0, 0.0, 0.1, 2.0)
    _vhf_toward(est, 10.0, (0.0, 0.0), (0.0, 300.0))
    return est


def test_vhf_bearings_that_cross_away_from_the_tagged_belief_move_it() -> None:
    """The tagged group's belief is 500 m off: one bearing elsewhere is held (it may be an outlier); a second that
    crosses it moves the belief there, same id."""
    est = _tagged_belief_300_m_north()
    whale = (500.0, 400.0)
    _vhf_toward(est, 50.0, (0.0, 0.0), whale)
    gid, status, p = _top(est, 50.0)
    assert gid == "g1" and status == "surfaced" and float(np.hypot(*(p - np.array([0.0, 300.0])))) < 60.0
    _vhf_toward(est, 90.0, (500.0, 0.0), whale)  # 59 deg off the belief, outside the gate
    gid, status, p = _top(est, 90.0)
    assert gid == "g1" and status == "surfaced" and float(np.hypot(*(p - np.array(whale)))) < 60.0
    _vhf_toward(est, 130.0, (900.0, 0.0), whale)  # the next bearing fits the moved belief and sharpens it
    assert float(np.hypot(*(_top(est, 130.0)[2] - np.array(whale)))) < 40.0


def test_vhf_bearings_inside_the_gate_that_miss_the_whole_cloud_are_held_and_cross_fix_the_whale() -> None:
    """Each bearing is 27-37 deg off the tagged belief, inside the geometric gate (30 deg + 2 std + its spread), but
    many stds off nearly every particle: the cloud could take it only as an outlier (no change), so it is held like a
    bearing outside the gate, and the second one, crossing it, moves the belief to the whale (issue 4: a belief left
    near the boat while the UAV heard the whale ~1 km away, bearing after bearing "explained" and ignored)."""
    est = _tagged_belief_300_m_north()
    whale = (300.0, 400.0)
    _vhf_toward(est, 50.0, (0.0, 0.0), whale)  # 37 deg off the belief (std 3 deg: the floor)
    assert est._vhf_held and float(np.hypot(*(_top(est, 50.0)[2] - np.array([0.0, 300.0])))) < 60.0
    _vhf_toward(est, 90.0, (600.0, 0.0), whale)  # 27 deg off the belief seen from there
    gid, status, p = _top(est, 90.0)
    assert gid == "g1" and status == "surfaced" and float(np.hypot(*(p - np.array(whale)))) < 60.0


def test_vhf_bearings_from_a_uav_sent_to_a_wrong_belief_pull_it_out_to_the_whale() -> None:
    """The UAV flies to the tagged belief, but the whale is 1 km further on: every bearing, taken from inside the
    cloud, "fits" it. The bearings say where along the ray the whale is only once some of the belief is out there
    (core/vhf_fix.py: a share of the particles re-drawn from the tag's VHF-only track, the share growing as the track
    predicts the bearings better than the belief), so the belief reaches the whale in a few bearings instead of
    creeping ~100 m per bearing (with no hypothesis: 547 m off after six; with one re-drawn along each lone bearing:
    208 / 69 / 96 m after the fourth to the sixth)."""
    est = _tagged_belief_300_m_north()
    whale = np.array([200.0, 1300.0])
    errors = []
    for k in range(6):
        t = 50.0 + 40.0 * k
        uav = _top(est, t - 1.0)[2]
        lon, lat = FRAME.to_lonlat(*uav)
        d = whale - uav
        est.on_vhf(t, float(lon), float(lat), float(np.degrees(np.arctan2(d[0], d[1])) % 360.0), 15.0, 148.7)
        errors.append(float(np.hypot(*(_top(est, t)[2] - whale))))
    assert errors[0] > 700.0 and max(errors[3:]) < 100.0, errors


def test_a_lone_vhf_bearing_from_inside_the_belief_lapses_unconfirmed() -> None:
    """One bearing from the UAV over the belief (it says nothing of range): its re-drawn "elsewhere" particles wait
    vhf_pair_s for a second bearing; none comes, and they are gone, leaving the belief as it would be without the
    hypothesis (the engineered traces' UAV bearings come one per flight: each had moved the belief 45-110 m out along
    it for 5-10 min; now for 3)."""
    est, plain = _tagged_belief_300_m_north(), _tagged_belief_300_m_north()
    plain.p = plain.p.replace(vhf_elsewhere_prob=0.0)  # the same belief without the hypothesis
    lon, lat = FRAME.to_lonlat(0.0, 300.0)
    t = 10.0 + EstimatorParams().vhf_pair_s + 40.0  # the tagging bearing's own hypothesis has lapsed
    for e in (est, plain):
        e.on_vhf(t, float(lon), float(lat), 20.0, 15.0, 148.7)
    (b,) = est.beliefs
    assert b.cloud.held is not None and int(np.sum(b.cloud.held)) > 0

    def far_on_ray(e: Estimator) -> int:  # particles out along this bearing, 800 m and more from the UAV
        d = e.beliefs[0].cloud.pos - np.array([0.0, 300.0])
        brg = np.degrees(np.arctan2(d[:, 0], d[:, 1]))
        return int(np.sum((np.hypot(d[:, 0], d[:, 1]) > 800.0) & (np.abs(brg - 20.0) < 10.0)))

    assert far_on_ray(est) > 20 and far_on_ray(plain) == 0
    t_end = t + EstimatorParams().vhf_pair_s + 10.0
    for e in (est, plain):
        e.on_clock(t_end)
    assert b.cloud.held is None  # lapsed: what is left is the belief without the hypothesis
    assert float(np.hypot(*(_top(est, t_end)[2] - _top(plain, t_end)[2]))) < 10.0


def test_crossing_vhf_bearings_with_no_belief_start_one() -> None:
    est = Estimator(EstimatorParams(), np.random.default_rng(0))
    lon, lat = FRAME.to_lonlat(0.0, 0.0)
    est.on_boat_fix(0.0, float(lon), float(lat))
    assert _vhf_toward(est, 10.0, (0.0, 0.0), (300.0, 600.0)) == []
    events = _vhf_toward(est, 50.0, (700.0, 0.0), (300.0, 600.0))
    assert [p["event"] for ty, p in events if ty == "belief_status"] == ["created"]
    _, status, p = _top(est, 50.0)
    assert status == "surfaced" and float(np.hypot(*(p - np.array([300.0, 600.0])))) < 60.0


def test_maneuver_advice_every_interval() -> None:
    est, _ = run(followed, t_end=120.0)
    first = est.advice_due(120.0)
    assert first is not None and first["action"] in ("turn", "keep_heading", "follow_bearing")
    assert est.advice_due(130.0) is None
    assert est.advice_due(120.0 + EstimatorParams().maneuver_interval_s) is not None


def test_a_silent_unresolved_belief_gets_no_turn_advice() -> None:
    """Still bimodal on the straight leg: a turn while it clicks, none once it is silent (no bearing to separate)."""
    clicking, _ = run(followed, t_end=500.0)
    assert (clicking.advice_due(500.0) or {}).get("action") == "turn"
    quiet, _ = run(followed, t_end=500.0, silent=(380.0, 500.0))
    assert quiet.snapshot(500.0, particles=False)["beliefs"][0]["status"] != "vocal"
    advice = quiet.advice_due(500.0) or {}
    assert advice.get("action") == "keep_heading" and "silent" in advice.get("reason", "")


def test_young_belief_retires_old_belief_stays() -> None:
    p = EstimatorParams()
    est, _ = run(followed, t_end=60.0, params=p)
    events = est.on_clock(60.0 + p.young_retire_s + 20.0)
    assert any(ev[1]["event"] == "retired" for ev in events)
    assert est.snapshot(700.0)["beliefs"] == []


def test_deterministic_per_seed() -> None:
    a, _ = run(followed, t_end=300.0, seed=3)
    b, _ = run(followed, t_end=300.0, seed=3)
    assert a.snapshot(300.0) == b.snapshot(300.0)


@pytest.mark.parametrize("bad", [[(1.0, 45.0, None, None)], [(1.0, 45.0, 0.0, None)], [(1.0, 45.0, 500.0, None)]])
def test_missing_zero_or_huge_std_do_not_crash(bad: list) -> None:
    est = Estimator(EstimatorParams(), np.random.default_rng(0))
    lon, lat = FRAME.to_lonlat(0.0, 0.0)
    for t in (10.0, 20.0, 30.0):
        est.on_batch(t, float(lon), float(lat), 0.0, [(t - 1.0, *bad[0][1:])] * 3)
    assert isinstance(est.snapshot(30.0)["beliefs"], list)


def _batch_at(est: Estimator, t: float, axes: list[float]) -> list[tuple[str, dict]]:
    """One batch at t: four bearings at each axis angle offset (deg) from the followed whale's true one."""
    true = true_axis(followed, t)
    dets = [(t - 6.0 + 2.0 * k, float(np.clip(true + off, 0.0, 180.0)), 1.0, None) for off in axes for k in range(4)]
    p, h = array_pose(t)
    lon, lat = FRAME.to_lonlat(p[0], p[1])
    return est.on_batch(t, float(lon), float(lat), h, dets)


def test_a_second_cluster_of_a_group_heard_in_the_same_batch_starts_nothing() -> None:
    est, _ = run(followed, t_end=300.0)
    _batch_at(est, 305.0, [0.0, EstimatorParams().gate_deg])
    assert len(est.beliefs) == 1


def test_a_cluster_inside_a_clicking_beliefs_gate_starts_nothing_even_when_it_explains_it_poorly() -> None:
    """A deliberate choice (docs/estimator.md section 3): a cluster inside the gate of a vocal belief is that group
    heard again, not a new one, even when the belief would not take it. Letting such clusters start tentative beliefs
    recovered them on the engineered traces, but in closed loop the extra beliefs, started while the boat overran
    the whale, settled near the array and took its clicks: 15 min success fell from 40/40 to 37/40 (issue 4)."""
    est, _ = run(followed, t_end=300.0)
    assert len(est.beliefs) == 1
    _batch_at(est, 305.0, [EstimatorParams().gate_deg])
    assert len(est.beliefs) == 1


def _advise_at(when: float, out: list[dict]) -> Callable[[Estimator, float], None]:
    """An `extra` hook: ask for maneuver advice at `when` (s) and keep it."""

    def hook(est: Estimator, t: float) -> None:
        if t == when:
            out.append(est.advice_due(t) or {})

    return hook


def test_a_belief_does_not_follow_the_boat_through_an_advised_turn() -> None:
    """The crew turns east onto the advised heading at 600 s; the whale, silent from then on, keeps swimming north.
    Through the turn the boat goes where the maneuver takes it, so the belief keeps the group's own velocity (the
    boat's before the turn); without the advice the same turn is taken to be the crew following the group."""

    def whale(t: float) -> np.ndarray:
        return followed(t) if t <= 600.0 else followed(600.0) + np.array([0.0, 2.5 * (t - 600.0)])

    advice: list[dict] = []
    est, _ = run(whale, t_end=700.0, silent=(600.0, 700.0), extra=_advise_at(590.0, advice))
    assert advice[0]["action"] == "turn" and advice[0]["heading_deg"] == pytest.approx(90.0, abs=1.0)
    assert advice[0]["hold_s"] == EstimatorParams().maneuver_hold_s
    (m,) = est.maneuvers
    assert 600.0 <= m.start <= 610.0 and m.end == m.start + EstimatorParams().maneuver_hold_s
    assert m.v[1] == pytest.approx(2.5, abs=0.3) and abs(m.v[0]) < 0.3  # the boat's (and the group's) course north
    plain, _ = run(whale, t_end=700.0, silent=(600.0, 700.0))
    assert plain.maneuvers == []
    assert best_error(est, 700.0, whale) < 100.0 < 250.0 < best_error(plain, 700.0, whale)


def test_a_turn_the_crew_does_not_make_is_no_maneuver() -> None:
    """Advice at 200 s to turn west (the heavier candidate lies west then) while the crew keeps north, and turns
    east only at 600 s, after the next advice was due: no maneuver, and the advice lapses."""
    advice: list[dict] = []
    est, _ = run(followed, t_end=200.0, extra=_advise_at(200.0, advice))
    assert advice[0]["action"] == "turn" and advice[0]["heading_deg"] == pytest.approx(270.0, abs=1.0)
    for k in range(201, 1000):
        b = boat_path(float(k))
        est.on_boat_fix(float(k), *map(float, FRAME.to_lonlat(b[0], b[1])))
    assert est.maneuvers == [] and est._turn_advised is None
