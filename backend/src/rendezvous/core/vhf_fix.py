"""VHF bearings that say a belief is wrong: two unexplained ones that cross place a tagged whale the array has lost;
one a belief explains gives the "whale elsewhere" hypothesis its share.

A VHF AOA outside every belief's gate says a tagged whale is at the surface somewhere along that bearing, out to the
tag's detection range, and that the belief meant to be it is wrong. One such bearing may also be an outlier
(multipath, a wrong lobe of the yaw profile), so it is only held. A second one of the same tag within ``pair_s``
whose ray crosses a held one (within both bearings' errors, widened by how far a whale swims in between) places the
whale: particles along the new ray, weighted by the held bearing and resampled.

A VHF bearing a belief does explain may still say the belief is elsewhere than the whale: from a receiver inside
the cloud (the UAV sent to the belief) every direction fits, and a bearing carries no range. So the belief's prior
is a mixture: with probability ``prior`` the tagged whale is anywhere within the tag's range instead (an isotropic
hypothesis). What that hypothesis says is the tag's `VhfTrack`: the whale located by the VHF bearings alone, from
the first of a run of bearings with gaps of at most ``pair_s`` (ranges uniform along the first ray, as for a cross
fix, then weighed by each later bearing from wherever the UAV flew). Bayes gives the hypothesis its posterior share
over that run (`elsewhere_odds`): before each bearing a belief still right may go wrong with probability ``prior``
(it rides with the boat while the whale is silent), and each bearing multiplies the odds by the track's predicted
density of it (1/360 per degree for the first) over the cloud's. That share of the particles is re-drawn from the
track (`reseed_elsewhere`): small when the cloud predicted the bearings sharply, near ``prior`` when it predicted
nothing, and near 1 when the bearings cross where the cloud is not (sensor-resetting localisation).

Pure: positions in local ENU metres, compass degrees, seconds; randomness only from the Generator passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rendezvous.core.angles import angle_diff
from rendezvous.core.beliefs import Cloud, Motion, bearing_loglik, clear_held, predict, resample
from rendezvous.core.geo import bearing_deg, destination

FloatArray = NDArray[np.float64]

MIN_RANGE_M = 10.0
"""Nearest range (m) along a ray: the receiver is never on top of the tag it hears."""


@dataclass(frozen=True, slots=True)
class HeldBearing:
    """An unexplained VHF bearing: time (s), receiver position (ENU m), bearing and std (deg), tag (MHz or None)."""

    t: float
    origin: FloatArray
    bearing_deg: float
    sigma_deg: float
    tag: float | None


def ray_points(
    rng: np.random.Generator, n: int, origin: FloatArray, bearing: float, sigma_deg: float, max_range_m: float
) -> FloatArray:
    """n positions (ENU m) along a bearing: ranges uniform out to ``max_range_m``, bearing errors Gaussian."""
    r = rng.uniform(MIN_RANGE_M, max(max_range_m, 2.0 * MIN_RANGE_M), n)
    e, north = destination(origin[0], origin[1], bearing + sigma_deg * rng.standard_normal(n), r)
    return np.stack([e, north], axis=1)


LOG_ISOTROPIC = -math.log(360.0)
"""Log density (per degree) of a bearing to a whale that may be anywhere around the receiver."""


@dataclass(frozen=True, slots=True)
class VhfTrack:
    """A tagged whale located by its VHF bearings alone: equally weighted positions (ENU m) and world velocities
    (m/s) at the time ``t`` (s) of the latest of ``n_bearings`` bearings, none more than ``pair_s`` after the one
    before. ``serial`` names the run of bearings (a belief's odds of the "elsewhere" hypothesis belong to one run)."""

    serial: int
    tag: float | None
    pos: FloatArray
    vel: FloatArray
    t: float
    n_bearings: int


def _swim(rng: np.random.Generator, track: VhfTrack, t: float, motion: Motion) -> tuple[FloatArray, FloatArray]:
    """The track's points moved to t (s) by `beliefs.predict` under a world-frame ``motion`` (no boat to follow, no
    station keeping: `estimator.sighted_motion`), each keeping its own velocity (an Ornstein-Uhlenbeck process): a
    whale at the surface swims on at a steady speed and heading, so bearings from one flight locate where it is
    going, not only where it was."""
    still = np.zeros(2)
    n = track.pos.shape[0]
    c = Cloud(track.pos.copy(), track.vel.copy(), np.zeros(n), np.zeros(n, np.int8), track.t, False)
    predict(c, max(t, track.t), still, still, still, 0.0, motion, rng)
    return c.pos, c.vel


def track_bearing(
    rng: np.random.Generator,
    track: VhfTrack | None,
    v: HeldBearing,
    n: int,
    max_range_m: float,
    motion: Motion,
    outlier: float,
    pair_s: float,
    serial: int,
) -> tuple[VhfTrack, float]:
    """The tag's track after bearing ``v``, and the log density (per degree) it predicted for ``v``.

    A track of another tag, none, or one whose latest bearing is over ``pair_s`` old starts again as ``n`` points
    along the ray (`ray_points`) with velocities from ``motion``'s stationary law (``rel_sd`` per axis), named
    ``serial``; it predicted ``LOG_ISOTROPIC``. Otherwise its points swim (`_swim`: ``motion`` a world-frame one,
    ``rel_sd`` and ``rel_tau`` the whale's speed std per axis and its correlation time, capped at ``max_speed``)
    and are weighed by the bearing, mixed with the chance ``outlier`` that the whale is not where the earlier
    bearings put it (fresh points along the ray), and resampled. When that chance wins, the earlier bearings are
    taken as wrong and the track starts again."""
    fresh = ray_points(rng, n, v.origin, v.bearing_deg, v.sigma_deg, max_range_m)
    fresh_vel = motion.rel_sd * rng.standard_normal((n, 2))
    if track is None or track.tag != v.tag or v.t - track.t > pair_s:
        return VhfTrack(serial, v.tag, fresh, fresh_vel, v.t, 1), LOG_ISOTROPIC
    moved, vel = _swim(rng, track, v.t, motion)
    # each moved point has prior weight (1 - outlier) / m; each fresh one, drawn from this bearing's own likelihood
    # around the receiver, the isotropic prediction: outlier / (360 n)
    m = moved.shape[0]
    lw = np.concatenate(
        [
            math.log1p(-outlier) - math.log(m) + bearing_loglik(moved, v.origin, v.bearing_deg, v.sigma_deg, 0.0),
            np.full(n, (math.log(outlier) if outlier > 0.0 else -math.inf) + LOG_ISOTROPIC - math.log(n)),
        ]
    )
    top = float(np.max(lw))
    w = np.exp(lw - top)
    log_d = math.log(float(np.sum(w))) + top
    if float(np.sum(w[m:])) > float(np.sum(w[:m])):  # the earlier bearings are more likely wrong than right
        return VhfTrack(serial, v.tag, fresh, fresh_vel, v.t, 1), LOG_ISOTROPIC
    idx = rng.choice(m + n, size=n, p=w / np.sum(w))
    pos, vels = np.vstack([moved, fresh])[idx], np.vstack([vel, fresh_vel])[idx]
    return VhfTrack(track.serial, v.tag, pos, vels, v.t, track.n_bearings + 1), log_d


def elsewhere_odds(
    log_density_per_deg: float, prior: float, log_else_per_deg: float = LOG_ISOTROPIC, before: float | None = None
) -> float:
    """Log posterior odds of the "whale elsewhere" hypothesis against the belief after one more bearing, which the
    belief's cloud predicted with density exp(``log_density_per_deg``) (per degree, e.g. the marginal of
    ``beliefs.update_bearing``) and the hypothesis with exp(``log_else_per_deg``).

    A belief can go wrong between any two bearings (it rides with the boat while the whale is silent). So before
    each bearing, a belief that was still right goes wrong with probability ``prior``: P(elsewhere) = 1 - (1 -
    prior)(1 - P_before), where P_before comes from the odds ``before`` after the earlier bearings of the same track
    (None: the first, P_before = 0). Those prior odds are then multiplied by the ratio of the two densities."""
    if prior <= 0.0:
        return -math.inf
    if not math.isfinite(log_density_per_deg):
        return math.inf if log_density_per_deg < 0.0 else -math.inf
    log_right = math.log1p(-prior) - (0.0 if before is None else float(np.logaddexp(0.0, before)))
    lo = math.log(-math.expm1(log_right)) - log_right  # log P(elsewhere) - log P(right)
    return lo + log_else_per_deg - log_density_per_deg


def share_of(log_odds: float) -> float:
    """Probability from log odds."""
    if log_odds >= 0.0:
        return 1.0 / (1.0 + math.exp(-log_odds))
    return math.exp(log_odds) / (1.0 + math.exp(log_odds))


def reseed_elsewhere(
    rng: np.random.Generator,
    cloud: Cloud,
    share: float,
    source: FloatArray,
    vel_sd_mps: float,
    until: float,
    confirmed: bool = False,
) -> int:
    """Give ``share`` of the cloud's weight to particles re-drawn from ``source`` (equally weighted positions, ENU m:
    the tag's `VhfTrack`), replacing randomly chosen ones; each label's other particles keep their relative weights
    and (1 - share) of the label's weight. Returns how many were re-drawn (none for a share below half a particle).

    The hypothesis has no left/right label. In an unresolved cloud it is booked under the heavier label, re-drawing
    only particles of that label, so each label keeps its own particles and the two halves their sizes; later
    bearings then move weight between that label and the other, and one falls below ``resolve_weight`` as before.

    One bearing alone may be an outlier, as for a cross fix: the re-drawn particles are held until ``until`` (s).
    Unless ``confirmed`` (the track holds two bearings or more), `lapse_elsewhere` drops them then; confirmed ones
    become ordinary particles. Call `drop_held` before weighing the cloud by the bearing: the hypothesis re-drawn
    here replaces the one of the bearing before.
    """
    clear_held(cloud)
    k = round(share * cloud.n)
    if k <= 0:
        return 0
    pool = np.arange(cloud.n)
    if cloud.paired:
        wa, wb = cloud.label_weights()
        pool = pool[cloud.label == (0 if wa >= wb else 1)]
    k = min(k, pool.size - 1)
    if k <= 0:
        return 0
    idx = rng.choice(pool, size=k, replace=False)
    new = np.zeros(cloud.n, dtype=bool)
    new[idx] = True
    w = cloud.weights()
    for lab in (0, 1):  # each label keeps (1 - share) of its weight, whichever of its particles were re-drawn
        m = cloud.label == lab
        kept = float(np.sum(w[m & ~new]))
        w[m] *= (1.0 - share) * float(np.sum(w[m])) / max(kept, 1e-300)
    w[new] = share / k
    cloud.pos[idx] = source[rng.choice(source.shape[0], size=k, replace=k > source.shape[0])]
    cloud.vel[idx] = vel_sd_mps * rng.standard_normal((k, 2))
    cloud.logw = np.log(np.maximum(w, 1e-300))
    cloud.logw -= np.max(cloud.logw)
    cloud.held, cloud.held_until, cloud.held_keep = new, until, confirmed
    return k


def lapse_elsewhere(cloud: Cloud, t: float, rng: np.random.Generator) -> bool:
    """At or after ``cloud.held_until``, end the hypothesis: confirmed held particles become ordinary ones; those of
    an unconfirmed one are dropped (`drop_held`). True when particles were dropped."""
    if cloud.held is None or t < cloud.held_until:
        return False
    if cloud.held_keep:
        clear_held(cloud)
        return False
    return drop_held(cloud, rng)


def drop_held(cloud: Cloud, rng: np.random.Generator) -> bool:
    """Drop the held particles: the rest of the cloud (the belief as it was, conditioned on the bearings) is
    resampled into their places. True when it did."""
    if cloud.held is None:
        return False
    w = cloud.weights()
    w[cloud.held] = 0.0
    clear_held(cloud)
    if not np.any(w > 0.0) or (cloud.paired and min(float(np.sum(w[cloud.label == lab])) for lab in (0, 1)) <= 0.0):
        return False  # nothing else to keep (a hypothesis booked as the whole cloud, or a whole label): keep it
    cloud.logw = np.log(np.maximum(w, 1e-300))
    cloud.logw[w <= 0.0] = -np.inf
    resample(cloud, rng)
    return True


def _fit(pos: FloatArray, held: HeldBearing, t: float, swim_mps: float) -> tuple[FloatArray, float]:
    """Log-likelihood of positions under a held bearing (std widened by a swim of ``swim_mps`` since it was
    taken), and the smallest error in stds."""
    d = pos - held.origin[None, :]
    r = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1.0)
    err = angle_diff(bearing_deg(d[:, 0], d[:, 1]), held.bearing_deg)
    sigma = np.hypot(held.sigma_deg, np.degrees(swim_mps * max(t - held.t, 0.0) / r))
    z = err / sigma
    return np.asarray(-0.5 * z * z - np.log(sigma), dtype=np.float64), float(np.min(np.abs(z)))


def cross_fix(
    rng: np.random.Generator,
    n: int,
    new: HeldBearing,
    held: list[HeldBearing],
    max_range_m: float,
    swim_mps: float,
    max_z: float = 2.0,
) -> FloatArray | None:
    """n positions (ENU m) of the whale both ``new`` and the latest crossing held bearing of its tag point at, or
    None when no held bearing crosses it within ``max_z`` stds."""
    pos = ray_points(rng, n, new.origin, new.bearing_deg, new.sigma_deg, max_range_m)
    for h in sorted(held, key=lambda h: -h.t):
        if h.tag != new.tag:
            continue
        ll, best = _fit(pos, h, new.t, swim_mps)
        if best > max_z:
            continue
        w = np.exp(ll - np.max(ll))
        return np.asarray(pos[rng.choice(n, size=n, p=w / np.sum(w))], dtype=np.float64)
    return None
