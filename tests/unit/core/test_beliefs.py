"""Bimodal particle filter (core/beliefs.py)."""

from __future__ import annotations

import numpy as np
import pytest

from rendezvous.core import beliefs as bf

ARRAY = np.array([0.0, 0.0])
NORTH = 0.0


def _cloud(seed: int = 0, n: int = 1000, axis: float = 60.0) -> bf.Cloud:
    return bf.init_cloud(np.random.default_rng(seed), n, 0.0, ARRAY, NORTH, axis, 3.0, 150.0, 0.5, 0.2)


def _motion(**kw: float) -> bf.Motion:
    base = {"rel_sd": 0.2, "rel_tau": 40.0, "max_speed": 4.0, "range_median": 150.0, "keep_tau": 600.0}
    base["max_step"] = 30.0
    base.update(kw)
    return bf.Motion(**base)


def test_init_puts_both_mirrors_at_prior_ranges() -> None:
    c = _cloud()
    assert c.paired and c.n == 1000
    wa, wb = c.label_weights()
    assert wa == pytest.approx(0.5) and wb == pytest.approx(0.5)
    cands = bf.candidates(c)
    assert len(cands) == 2
    brg = sorted(float(np.degrees(np.arctan2(k.east, k.north))) % 360.0 for k in cands)
    assert brg[0] == pytest.approx(60.0, abs=2.0) and brg[1] == pytest.approx(300.0, abs=2.0)
    r = np.hypot(c.pos[:, 0], c.pos[:, 1])
    assert 120.0 < float(np.median(r)) < 180.0
    # exact mirrors about the axis (north): east flips sign, north equal
    half = c.n // 2
    assert np.allclose(c.pos[:half, 0], -c.pos[half:, 0]) and np.allclose(c.pos[:half, 1], c.pos[half:, 1])


def test_prediction_follows_the_boat_and_keeps_station() -> None:
    rng = np.random.default_rng(1)
    c = _cloud()
    start = c.pos.copy()
    v = np.array([0.0, 2.8])  # boat and array steaming north at 2.8 m/s
    for k in range(1, 61):
        t = 10.0 * k
        bf.predict(c, t, v * (t - 10.0), v * t, v * 10.0, NORTH, _motion(), rng)
    moved = np.median(c.pos[:, 1] - start[:, 1])
    assert moved == pytest.approx(2.8 * 600.0, rel=0.05)
    r = np.hypot(c.pos[:, 0], c.pos[:, 1] - 2.8 * 600.0)
    assert 110.0 < float(np.median(r)) < 200.0


def test_a_subnormal_interval_moves_the_cloud_to_its_time() -> None:
    """An interval so small that dividing it by the step gives 0 steps (5e-324 s, found by the VHF track property
    test) still takes one step: no division by zero, and the cloud reaches t with finite particles."""
    c = _cloud()
    bf.predict(c, 5e-324, ARRAY, ARRAY, np.zeros(2), NORTH, _motion(), np.random.default_rng(3))
    assert c.t == 5e-324 and np.isfinite(c.pos).all() and np.isfinite(c.vel).all()


def test_speed_is_capped() -> None:
    rng = np.random.default_rng(2)
    c = _cloud()
    c.vel[:] = 10.0
    bf.predict(c, 10.0, ARRAY, ARRAY, np.zeros(2), NORTH, _motion(max_speed=3.0), rng)
    assert float(np.max(np.hypot(c.vel[:, 0], c.vel[:, 1]))) <= 3.0 + 1e-9


def test_axis_update_keeps_mirror_weights_when_symmetric() -> None:
    c = _cloud()
    bf.update_axis(c, ARRAY, NORTH, 62.0, 5.0, 0.05, 0.25)
    wa, _ = c.label_weights()
    assert wa == pytest.approx(0.5, abs=1e-9)
    ang = bf.axis_angles(c, ARRAY, NORTH)
    w = c.weights()
    assert abs(float(w @ ang) - 61.5) < 1.5  # pulled toward the measurement


def test_vhf_bearing_resolves_the_mirror() -> None:
    rng = np.random.default_rng(3)
    c = _cloud()
    bf.update_bearing(c, np.array([0.0, -30.0]), 55.0, 8.0, 0.05)  # the true one is on the +60 side (east)
    bf.maybe_resample(c, rng, 0.5, 0.02)
    cands = bf.candidates(c)
    assert len(cands) == 1 and not c.paired
    assert cands[0].east > 0.0 and cands[0].weight == pytest.approx(1.0)


def test_bearing_inlier_log_odds_says_whether_a_bearing_is_evidence_about_the_cloud() -> None:
    c = _cloud()  # mirror candidates at compass 60 and 300 deg, ~150 m from the origin
    origin = np.array([0.0, 0.0])
    assert bf.bearing_inlier_log_odds(c, origin, 60.0, 5.0, 0.05) > 3.0  # through candidate A
    assert bf.bearing_inlier_log_odds(c, origin, 300.0, 5.0, 0.05) > 3.0  # through B: the cloud holds both
    # 30 deg off both candidates: six stds, the cloud could take it only as an outlier
    assert bf.bearing_inlier_log_odds(c, origin, 90.0, 5.0, 0.05) < 0.0
    # the same bearing is evidence when the bearings are that poor (std 20 deg)
    assert bf.bearing_inlier_log_odds(c, origin, 90.0, 20.0, 0.05) > 0.0
    assert bf.bearing_inlier_log_odds(c, origin, 180.0, 5.0, 0.0) == float("inf")
    before = c.logw.copy()
    bf.bearing_inlier_log_odds(c, origin, 90.0, 5.0, 0.05)
    assert np.array_equal(c.logw, before)  # a question, not an update


def test_resampling_keeps_label_weights_and_pairs() -> None:
    rng = np.random.default_rng(4)
    c = _cloud()
    c.logw[: c.n // 2] += np.log(3.0)  # A three times as likely as B
    ll = -0.5 * ((bf.axis_angles(c, ARRAY, NORTH) - 60.0) / 4.0) ** 2
    c.logw = c.logw + ll
    before = c.label_weights()
    bf.resample(c, rng)
    assert c.label_weights()[0] == pytest.approx(before[0], abs=1e-9)
    assert bf.ess(c) > 0.6 * c.n


def test_ess_trigger_and_elimination() -> None:
    rng = np.random.default_rng(5)
    c = _cloud()
    c.logw[c.n // 2 :] -= 20.0  # B negligible
    bf.maybe_resample(c, rng, 0.5, 0.02)
    assert not c.paired and set(np.unique(c.label).tolist()) == {0}
    c2 = _cloud()
    c2.logw[:] = 0.0
    bf.maybe_resample(c2, rng, 0.5, 0.02)
    assert c2.paired  # full ESS: nothing to do


def test_determinism_per_seed() -> None:
    def run(seed: int) -> np.ndarray:
        rng = np.random.default_rng(seed)
        c = bf.init_cloud(rng, 400, 0.0, ARRAY, NORTH, 45.0, 3.0, 150.0, 0.5, 0.2)
        for k in range(1, 20):
            bf.predict(c, 10.0 * k, ARRAY, ARRAY, np.zeros(2), NORTH, _motion(), rng)
            bf.update_axis(c, ARRAY, NORTH, 47.0, 5.0, 0.05, 0.25)
            bf.maybe_resample(c, rng, 0.5, 0.02)
        return c.pos

    assert np.array_equal(run(7), run(7))
    assert not np.array_equal(run(7), run(8))


def test_candidate_weights_sum_to_one_and_subsample() -> None:
    c = _cloud(n=600)
    c.logw[:300] += 1.0
    cands = bf.candidates(c)
    assert sum(k.weight for k in cands) == pytest.approx(1.0)
    pos, w = bf.subsample(c, 200)
    assert pos.shape == (200, 2) and w.sum() == pytest.approx(1.0)
