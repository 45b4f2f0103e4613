"""VHF bearings that say a belief is wrong (core/vhf_fix.py): two unexplained ones that cross place a tagged whale;
explained ones give the "whale elsewhere" hypothesis, the tag's VHF-only track, its share."""

from __future__ import annotations

import numpy as np

from rendezvous.core import beliefs as bf
from rendezvous.core.estimator import EstimatorParams, sighted_motion
from rendezvous.core.vhf_fix import (
    LOG_ISOTROPIC,
    HeldBearing,
    VhfTrack,
    cross_fix,
    drop_held,
    elsewhere_odds,
    lapse_elsewhere,
    ray_points,
    reseed_elsewhere,
    share_of,
    track_bearing,
)

WHALE = np.array([400.0, 300.0])
SWIM = sighted_motion(EstimatorParams())
"""The estimator's swim model of a tagged whale located by its VHF bearings (world frame)."""


def toward(origin: tuple[float, float], t: float, tag: float | None = 148.7, off_deg: float = 0.0) -> HeldBearing:
    o = np.array(origin)
    d = WHALE - o
    return HeldBearing(t, o, float(np.degrees(np.arctan2(d[0], d[1])) % 360.0) + off_deg, 3.0, tag)


def test_points_lie_along_the_bearing_out_to_the_range() -> None:
    pts = ray_points(np.random.default_rng(0), 2000, np.zeros(2), 90.0, 1.0, 2000.0)
    r = np.hypot(pts[:, 0], pts[:, 1])
    assert 10.0 <= r.min() and r.max() <= 2000.0 and abs(float(np.median(r)) - 1000.0) < 60.0
    assert abs(float(np.median(np.degrees(np.arctan2(pts[:, 0], pts[:, 1])))) - 90.0) < 0.2


def test_two_crossing_bearings_place_the_whale() -> None:
    """Bearings 3 deg good from two points 800 m apart (they cross at ~106 deg, 500 m out): a fix to ~50 m."""
    pos = cross_fix(np.random.default_rng(1), 4000, toward((800.0, 0.0), 40.0), [toward((0.0, 0.0), 0.0)], 2000.0, 0.7)
    assert pos is not None
    assert float(np.hypot(*(np.mean(pos, axis=0) - WHALE))) < 50.0
    assert float(np.sqrt(np.sum(np.var(pos, axis=0)))) < 120.0
    # nearly the same place twice: the bearing is confirmed, the range stays as open as the ray
    ray = cross_fix(np.random.default_rng(1), 4000, toward((10.0, 0.0), 40.0), [toward((0.0, 0.0), 0.0)], 2000.0, 0.7)
    assert ray is not None and float(np.ptp(np.hypot(ray[:, 0], ray[:, 1]))) > 1000.0


def test_a_bearing_that_crosses_nothing_held_places_nothing() -> None:
    rng = np.random.default_rng(2)
    away = toward((0.0, 0.0), 0.0, off_deg=180.0)  # points away from where the second one looks
    assert cross_fix(rng, 2000, toward((0.0, -200.0), 40.0), [away], 2000.0, 0.7) is None
    other_tag = toward((0.0, 0.0), 0.0, tag=150.1)
    assert cross_fix(rng, 2000, toward((0.0, -200.0), 40.0), [other_tag], 2000.0, 0.7) is None
    assert cross_fix(rng, 2000, toward((0.0, -200.0), 40.0), [], 2000.0, 0.7) is None


def test_the_elsewhere_share_is_small_after_a_sharp_prediction_and_the_prior_after_none() -> None:
    """A lone bearing (the first of its track, predicted 1/360 per degree by the hypothesis)."""

    def share(log_density: float, prior: float) -> float:
        return share_of(elsewhere_odds(log_density, prior))

    flat = float(np.log(1.0 / 360.0))  # a cloud around the receiver: every direction equally likely
    assert abs(share(flat, 0.05) - 0.05) < 1e-12
    sharp = float(np.log(1.0 / (15.0 * np.sqrt(2.0 * np.pi))))  # a 15 deg bearing right on a compact cloud
    assert 0.0 < share(sharp, 0.05) < 0.01
    assert share(sharp, 0.0) == 0.0
    assert share(-np.inf, 0.05) == 1.0 and share(np.inf, 0.05) == 0.0


def test_reseeding_gives_the_share_to_particles_along_the_ray() -> None:
    rng = np.random.default_rng(3)
    n = 2000
    pos = np.array([0.0, 300.0]) + 30.0 * rng.standard_normal((n, 2))
    cloud = bf.Cloud(pos, np.zeros((n, 2)), np.zeros(n), np.zeros(n, np.int8), 0.0, False)
    k = reseed_elsewhere(rng, cloud, 0.1, ray_points(rng, 2000, np.zeros(2), 0.0, 5.0, 2000.0), 0.5, 100.0)
    assert k == 200
    far = np.hypot(cloud.pos[:, 0], cloud.pos[:, 1] - 300.0) > 150.0
    w = cloud.weights()
    assert 0.08 < float(np.sum(w[far])) < 0.1  # the ray's share, less the part of it that falls inside the cloud
    assert np.all(np.abs(np.degrees(np.arctan2(cloud.pos[far, 0], cloud.pos[far, 1]))) < 25.0)
    assert reseed_elsewhere(rng, cloud, 1e-5, cloud.pos, 0.5, 100.0) == 0


def test_an_unresolved_cloud_books_the_ray_under_its_heavier_label() -> None:
    """Left/right unresolved, B a little heavier: only B's particles are re-drawn, A keeps all of its own, and B's
    weight becomes 0.9 x its own + the ray's 0.1."""
    rng = np.random.default_rng(4)
    cloud = bf.init_cloud(rng, 2000, 0.0, np.zeros(2), 0.0, 45.0, 2.0, 500.0, 0.3, 0.5)
    cloud.logw[cloud.label == 1] += np.log(1.5)  # A 0.4, B 0.6
    before = cloud.pos.copy()
    k = reseed_elsewhere(rng, cloud, 0.1, ray_points(rng, 2000, np.zeros(2), 200.0, 5.0, 2000.0), 0.5, 100.0)
    moved = np.any(cloud.pos != before, axis=1)
    assert k == 200 and int(np.sum(moved)) == 200 and np.all(cloud.label[moved] == 1)
    assert cloud.paired and int(np.sum(cloud.label == 0)) == int(np.sum(cloud.label == 1)) == 1000
    wa, wb = cloud.label_weights()
    assert abs(wa - 0.9 * 0.4) < 1e-9 and abs(wb - (0.9 * 0.6 + 0.1)) < 1e-9


def _held_cloud(rng: np.random.Generator, confirmed: bool = False) -> tuple[bf.Cloud, list[bf.Candidate]]:
    """A compact resolved cloud 300 m north, a 10 % elsewhere share re-drawn along a bearing east, held until 100 s."""
    n = 2000
    pos = np.array([0.0, 300.0]) + 30.0 * rng.standard_normal((n, 2))
    cloud = bf.Cloud(pos, np.zeros((n, 2)), np.zeros(n), np.zeros(n, np.int8), 0.0, False)
    before = bf.candidates(cloud)
    ray = ray_points(rng, n, np.array([0.0, 300.0]), 90.0, 5.0, 2000.0)
    assert reseed_elsewhere(rng, cloud, 0.1, ray, 0.5, 100.0, confirmed) == 200
    return cloud, before


def test_a_held_hypothesis_lapses_unconfirmed() -> None:
    rng = np.random.default_rng(5)
    cloud, before = _held_cloud(rng)
    (full,) = bf.candidates(cloud)
    assert full.east > 50.0  # while held, the ray (mean ~1 km east) pulls the mean: the UAV may go and look
    bf.resample(cloud, rng)  # resampling carries the mark with the particles
    assert cloud.held is not None and np.all(cloud.pos[cloud.held, 0] > 0.0)
    assert not lapse_elsewhere(cloud, 99.0, rng) and cloud.held is not None
    assert lapse_elsewhere(cloud, 100.0, rng) and cloud.held is None
    assert float(np.max(np.hypot(cloud.pos[:, 0], cloud.pos[:, 1] - 300.0))) < 200.0  # no ray particle left
    (after,) = bf.candidates(cloud)
    assert abs(after.east - before[0].east) < 5.0 and abs(after.north - before[0].north) < 5.0


def test_a_confirmed_hypothesis_stays_when_its_hold_ends() -> None:
    """Held particles re-drawn from a track of two bearings or more become ordinary particles at the end of the hold;
    `drop_held` (what the next bearing does first) removes them whatever they are."""
    rng = np.random.default_rng(6)
    cloud, _ = _held_cloud(rng, confirmed=True)
    (held,) = bf.candidates(cloud)
    assert not lapse_elsewhere(cloud, 100.0, rng) and cloud.held is None
    (after,) = bf.candidates(cloud)
    assert after.east == held.east and after.north == held.north
    cloud, before = _held_cloud(rng, confirmed=True)
    assert drop_held(cloud, rng) and cloud.held is None
    (k,) = bf.candidates(cloud)
    assert abs(k.east - before[0].east) < 5.0 and abs(k.north - before[0].north) < 5.0


def _along(origin: tuple[float, float], t: float, sigma: float = 3.0, tag: float | None = 148.7) -> HeldBearing:
    v = toward(origin, t, tag)
    return HeldBearing(v.t, v.origin, v.bearing_deg, sigma, tag)


def _track(*bearings: HeldBearing, seed: int = 7, pair_s: float = 180.0) -> tuple[VhfTrack, list[float]]:
    rng = np.random.default_rng(seed)
    track: VhfTrack | None = None
    logs: list[float] = []
    for k, v in enumerate(bearings):
        track, log_d = track_bearing(rng, track, v, 4000, 2000.0, SWIM, 0.05, pair_s, k + 1)
        logs.append(log_d)
    assert track is not None
    return track, logs


def test_a_track_starts_as_the_ray_and_crossing_bearings_locate_the_whale() -> None:
    """First bearing: points all along its ray, predicted as from anywhere (1/360 per degree). Bearings from 300 m
    and 600 m east, 40 and 80 s later, cross at the whale: the track locates it to a few tens of metres, and
    predicted each of them better than 1/360: the second as a ray seen side-on, the third sharply."""
    track, logs = _track(_along((0.0, 0.0), 0.0))
    r = np.hypot(track.pos[:, 0], track.pos[:, 1])
    assert track.n_bearings == 1 and logs == [LOG_ISOTROPIC] and float(np.ptp(r)) > 1500.0
    track, logs = _track(_along((0.0, 0.0), 0.0), _along((300.0, 0.0), 40.0), _along((600.0, 0.0), 80.0))
    assert track.n_bearings == 3 and track.serial == 1 and track.t == 80.0
    assert float(np.hypot(*(np.mean(track.pos, axis=0) - WHALE))) < 30.0
    assert logs[1] > LOG_ISOTROPIC + 0.5 and logs[2] > logs[1] + 1.0, logs


def test_a_track_follows_a_whale_that_swims_on_at_the_surface() -> None:
    """A whale at the surface swims on at a steady speed and heading (the DSWP surfacings: 0.2-2 m/s, nearly
    straight). Here 1.5 m/s east, bearings every 40 s from 250 m around it: the track keeps each point's velocity,
    so from the fifth bearing on it stays within 30 m. A random walk without velocities (the track before) was up
    to 112-193 m off over the same bearings (seeds 0-4)."""
    rng = np.random.default_rng(0)
    track: VhfTrack | None = None
    errors = []
    for k in range(10):
        t = 40.0 * k
        whale = WHALE + np.array([1.5 * t, 0.0])
        a = np.radians(72.0 * k)
        origin = whale + 250.0 * np.array([np.sin(a), np.cos(a)])
        d = whale - origin
        v = HeldBearing(t, origin, float(np.degrees(np.arctan2(d[0], d[1])) % 360.0), 3.0, 148.7)
        track, _ = track_bearing(rng, track, v, 4000, 2000.0, SWIM, 0.05, 180.0, 1)
        errors.append(float(np.hypot(*(np.mean(track.pos, axis=0) - whale))))
    assert track is not None and track.n_bearings == 10
    assert max(errors[4:]) < 30.0, errors
    speed = np.hypot(*np.mean(track.vel, axis=0))
    assert 1.0 < speed < 2.0, speed


def test_a_track_starts_again_after_a_gap_another_tag_or_a_bearing_it_cannot_explain() -> None:
    late, _ = _track(_along((0.0, 0.0), 0.0), _along((300.0, 0.0), 200.0))
    assert late.n_bearings == 1 and late.serial == 2  # 200 s > pair_s: the first bearing is forgotten
    other, logs = _track(_along((0.0, 0.0), 0.0), _along((300.0, 0.0), 40.0, tag=150.1))
    assert other.n_bearings == 1 and other.serial == 2 and logs[1] == LOG_ISOTROPIC
    away = toward((300.0, 0.0), 40.0, off_deg=180.0)  # points away from where the first one looks
    wrong, logs = _track(_along((0.0, 0.0), 0.0), away)
    assert wrong.n_bearings == 1 and wrong.serial == 2 and logs[1] == LOG_ISOTROPIC


def test_the_elsewhere_odds_add_up_over_a_track() -> None:
    """First bearing: the prior odds times the density ratio. Each later one: the belief still right may go wrong
    first (P(elsewhere) = 1 - (1 - prior)(1 - P_before)), then the ratio again. No prior, no hypothesis."""
    d0, d1 = float(np.log(0.002)), float(np.log(0.02))
    first = elsewhere_odds(d0, 0.05)
    assert abs(first - (np.log(0.05 / 0.95) + LOG_ISOTROPIC - d0)) < 1e-12
    second = elsewhere_odds(d0, 0.05, d1, first)
    p = 1.0 - 0.95 * (1.0 - share_of(first))
    assert abs(second - (np.log(p / (1.0 - p)) + d1 - d0)) < 1e-9
    assert abs(elsewhere_odds(d0, 0.05, d1, -800.0) - (first - LOG_ISOTROPIC + d1)) < 1e-9  # right before: the prior
    assert elsewhere_odds(d0, 0.05, d1, 800.0) > 700.0  # certainly elsewhere before: it stays so
    assert abs(share_of(second) - 1.0 / (1.0 + np.exp(-second))) < 1e-12
    assert share_of(-800.0) == 0.0 and share_of(800.0) == 1.0
    assert elsewhere_odds(d0, 0.0, d1, first) == -np.inf
