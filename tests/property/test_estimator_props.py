"""Property tests of the estimator (hypothesis): weights, mirror symmetry, Hungarian optimality, JSON snapshots,
VHF re-seeding."""

from __future__ import annotations

import itertools
import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rendezvous.core import beliefs as bf
from rendezvous.core.estimator import Estimator, EstimatorParams, sighted_motion
from rendezvous.core.geo import LocalFrame
from rendezvous.core.matching import assign, objective
from rendezvous.core.vhf_fix import HeldBearing, ray_points, reseed_elsewhere, track_bearing

SWIM = sighted_motion(EstimatorParams())
"""The estimator's swim model of a tagged whale located by its VHF bearings (world frame)."""

FRAME = LocalFrame(-61.41, 15.27)
angles = st.floats(min_value=0.0, max_value=180.0, allow_nan=False)
stds = st.one_of(st.none(), st.floats(min_value=0.0, max_value=60.0, allow_nan=False))
batch = st.lists(st.tuples(angles, stds), min_size=0, max_size=12)


def _drive(batches: list[list[tuple[float, float | None]]], heading: float, seed: int) -> list[dict]:
    est = Estimator(EstimatorParams(n_particles=200, display_particles=20), np.random.default_rng(seed))
    snaps = []
    ue, un = np.sin(np.radians(heading)), np.cos(np.radians(heading))
    for k, dets in enumerate(batches, start=1):
        t = 10.0 * k
        for s in range(10):
            bt = t - 10.0 + s + 1.0
            lon, lat = FRAME.to_lonlat(2.0 * bt * ue, 2.0 * bt * un)
            est.on_boat_fix(bt, float(lon), float(lat))
        lon, lat = FRAME.to_lonlat((2.0 * t - 100.0) * ue, (2.0 * t - 100.0) * un)
        est.on_batch(t, float(lon), float(lat), heading, [(t - 5.0, a, s, None) for a, s in dets])
        snaps.append(est.snapshot(t))
    return snaps


@settings(max_examples=25, deadline=None)
@given(st.lists(batch, min_size=1, max_size=8), st.floats(0.0, 359.0), st.integers(0, 2**16))
def test_candidate_weights_sum_to_one(batches: list, heading: float, seed: int) -> None:
    for snap in _drive(batches, heading, seed):
        for b in snap["beliefs"]:
            w = [c["weight"] for c in b["candidates"]]
            assert 1 <= len(w) <= 2
            assert abs(sum(w) - 1.0) < 1e-6 and all(0.0 <= x <= 1.0 for x in w)


@settings(max_examples=25, deadline=None)
@given(st.lists(batch, min_size=1, max_size=6), st.floats(0.0, 359.0), st.integers(0, 2**16))
def test_snapshots_round_trip_through_json(batches: list, heading: float, seed: int) -> None:
    for snap in _drive(batches, heading, seed):
        assert json.loads(json.dumps(snap, allow_nan=False)) == snap


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(angles, st.floats(0.5, 20.0)), min_size=1, max_size=25),
    st.floats(0.0, 359.0),
    st.floats(0.0, 4.0),
    st.integers(0, 2**16),
)
def test_mirror_symmetry_holds_while_the_heading_is_constant(
    meas: list[tuple[float, float]], heading: float, speed: float, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    axis = np.array([np.sin(np.radians(heading)), np.cos(np.radians(heading))])
    cloud = bf.init_cloud(rng, 300, 0.0, np.zeros(2), heading, meas[0][0], 3.0, 150.0, 0.5, 0.3)
    motion = bf.Motion(0.3, 40.0, 4.0, 150.0, 600.0, 30.0)
    for k, (a, sigma) in enumerate(meas, start=1):
        t0, t1 = 10.0 * (k - 1), 10.0 * k
        bf.predict(cloud, t1, axis * speed * t0, axis * speed * t1, axis * speed * 10.0, heading, motion, rng)
        bf.update_axis(cloud, axis * speed * t1, heading, a, sigma, 0.05, 0.25)
        bf.maybe_resample(cloud, rng, 0.5, 0.02)
    wa, _ = cloud.label_weights()
    assert abs(wa - 0.5) < 1e-6
    half = cloud.n // 2
    here = axis * speed * 10.0 * len(meas)
    rel_a, rel_b = cloud.pos[:half] - here, cloud.pos[half:] - here
    mirrored = 2.0 * (rel_a @ axis)[:, None] * axis[None, :] - rel_a
    assert np.max(np.abs(mirrored - rel_b)) < 1e-6 * max(1.0, float(np.max(np.abs(rel_a))))


def _brute(cost: np.ndarray, miss: float) -> float:
    nc, nb = cost.shape
    best = 0.0
    for m in range(1, min(nc, nb) + 1):
        for rows in itertools.combinations(range(nc), m):
            for cols in itertools.permutations(range(nb), m):
                val = sum(cost[r, c] - miss for r, c in zip(rows, cols, strict=True) if cost[r, c] < miss)
                best = min(best, val)
    return best


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 4), st.integers(0, 4), st.integers(0, 2**16), st.floats(0.2, 3.0))
def test_hungarian_equals_brute_force(nc: int, nb: int, seed: int, miss: float) -> None:
    cost = np.random.default_rng(seed).uniform(0.0, 3.0, (nc, nb))
    res = assign(cost, miss_cost=miss)
    assert abs(objective(cost, res.pairs, miss) - _brute(cost, miss)) < 1e-9
    assert len({r for r, _ in res.pairs}) == len(res.pairs) == len({c for _, c in res.pairs})
    assert all(cost[r, c] < miss for r, c in res.pairs)


@settings(max_examples=50, deadline=None)
@given(
    st.integers(2, 400),
    st.floats(0.0, 1.0, allow_nan=False),
    st.floats(0.0, 359.9),
    st.floats(0.1, 45.0),
    st.integers(0, 2**16),
)
def test_a_reseed_gives_the_ray_exactly_its_share(
    n: int, share: float, bearing: float, sigma: float, seed: int
) -> None:
    """core/vhf_fix.reseed_elsewhere: finite weights, the re-drawn particles hold `share` of the weight, the rest
    keep their relative weights, and every re-drawn particle is one of the source's (here within range of the
    receiver)."""
    rng = np.random.default_rng(seed)
    pos = 500.0 * rng.standard_normal((n, 2))
    logw = rng.normal(0.0, 2.0, n)
    cloud = bf.Cloud(pos.copy(), np.zeros((n, 2)), logw.copy(), np.zeros(n, np.int8), 0.0, False)
    before = cloud.weights()
    source = ray_points(rng, 1000, np.zeros(2), bearing, sigma, 2000.0)  # a fresh track: its first ray
    k = reseed_elsewhere(rng, cloud, share, source, 0.5, 100.0)
    w = cloud.weights()
    assert np.all(np.isfinite(cloud.logw)) and np.all(np.isfinite(cloud.pos)) and abs(float(np.sum(w)) - 1.0) < 1e-9
    moved = np.any(cloud.pos != pos, axis=1)
    assert int(np.sum(moved)) <= k <= n - 1
    if k == 0:
        assert np.array_equal(cloud.pos, pos) and np.allclose(w, before)
        return
    assert np.all(np.hypot(cloud.pos[moved, 0], cloud.pos[moved, 1]) <= 2000.0 + 1e-6)
    kept = ~moved
    if share < 1.0 - 1e-9 and np.any(kept) and float(np.sum(before[kept])) > 1e-12:
        ratio = w[kept] / before[kept]
        assert np.allclose(ratio, ratio[0], rtol=1e-6)  # the others' relative weights unchanged
    if share > 1e-9 and share < 1.0 - 1e-9:
        # a re-drawn particle can land on its own old position only by chance (never, with continuous draws)
        assert abs(float(np.sum(w[moved])) - share) < 1e-6


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(0.0, 400.0),  # seconds since the bearing before
            st.floats(-1500.0, 1500.0),
            st.floats(-1500.0, 1500.0),
            st.floats(0.0, 359.9),
            st.floats(0.1, 45.0),
            st.sampled_from([148.7, 150.1, None]),
        ),
        min_size=1,
        max_size=6,
    ),
    st.integers(0, 2**16),
)
def test_a_vhf_track_stays_finite_and_counts_its_run_of_bearings(
    bearings: list[tuple[float, float, float, float, float, float | None]], seed: int
) -> None:
    """core/vhf_fix.track_bearing, any run of bearings: n finite points within range of the first receiver plus the
    swims since, a finite predicted density, and a count that grows by one or starts again at 1 (new serial)."""
    rng = np.random.default_rng(seed)
    track, t = None, 0.0
    for k, (gap, e, n, brg, sigma, tag) in enumerate(bearings):
        t += gap
        new, log_d = track_bearing(
            rng, track, HeldBearing(t, np.array([e, n]), brg, sigma, tag), 300, 2000.0, SWIM, 0.05, 180.0, k + 1
        )
        assert new.pos.shape == (300, 2) and np.all(np.isfinite(new.pos)) and np.isfinite(log_d)
        if track is not None and new.n_bearings == track.n_bearings + 1:
            assert new.serial == track.serial and new.tag == tag and gap <= 180.0
        else:
            assert new.n_bearings == 1 and new.serial == k + 1 and log_d == -np.log(360.0)
        track = new
