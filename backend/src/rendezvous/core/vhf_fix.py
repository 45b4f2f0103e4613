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
hypothesis, predicted bearing density 1/360 per degree, ranges uniform along the ray as for a cross fix). Bayes
gives that hypothesis its posterior share, and that share of the particles is re-drawn along the ray
(`reseed_elsewhere`): small when the cloud predicted the bearing sharply, near ``prior`` when it predicted nothing.
The next bearing, from elsewhere, weighs those particles against the rest (sensor-resetting localisation).

Pure: positions in local ENU metres, compass degrees, seconds; randomness only from the Generator passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rendezvous.core.angles import angle_diff
from rendezvous.core.beliefs import Cloud, resample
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


def elsewhere_share(log_density_per_deg: float, prior: float) -> float:
    """Posterior probability of the "anywhere within range" hypothesis after a bearing the belief's cloud predicted
    with density exp(``log_density_per_deg``) (per degree, e.g. the marginal of ``beliefs.update_bearing``), when
    its prior probability is ``prior``."""
    if prior <= 0.0:
        return 0.0
    if not math.isfinite(log_density_per_deg):
        return 1.0 if log_density_per_deg < 0.0 else 0.0
    other = prior / 360.0
    return other / (other + (1.0 - prior) * math.exp(min(log_density_per_deg, 700.0)))


def reseed_elsewhere(
    rng: np.random.Generator,
    cloud: Cloud,
    share: float,
    origin: FloatArray,
    bearing: float,
    sigma_deg: float,
    max_range_m: float,
    vel_sd_mps: float,
    until: float,
) -> int:
    """Give ``share`` of the cloud's weight to particles re-drawn along the bearing (`ray_points`), replacing
    randomly chosen ones; each label's other particles keep their relative weights and (1 - share) of the label's
    weight. Returns how many were re-drawn (none for a share below half a particle).

    The hypothesis has no left/right label. In an unresolved cloud it is booked under the heavier label, re-drawing
    only particles of that label, so each label keeps its own particles and the two halves their sizes; later
    bearings then move weight between that label and the other, and one falls below ``resolve_weight`` as before.

    One bearing alone may be an outlier, as for a cross fix: the re-drawn particles are held until ``until`` (s),
    and `lapse_elsewhere` drops them then unless a later bearing has weighed them. Call this after weighing the
    cloud by the bearing: any particles held from an earlier bearing have now been weighed, and stay as ordinary.
    """
    cloud.held, cloud.held_until = None, math.inf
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
    cloud.pos[idx] = ray_points(rng, k, origin, bearing, sigma_deg, max_range_m)
    cloud.vel[idx] = vel_sd_mps * rng.standard_normal((k, 2))
    cloud.logw = np.log(np.maximum(w, 1e-300))
    cloud.logw -= np.max(cloud.logw)
    cloud.held, cloud.held_until = new, until
    return k


def lapse_elsewhere(cloud: Cloud, t: float, rng: np.random.Generator) -> bool:
    """At or after ``cloud.held_until``, drop the held particles of an unconfirmed hypothesis: the rest of the cloud
    (the belief as it was, conditioned on the bearing) is resampled into their places. True when it did."""
    if cloud.held is None or t < cloud.held_until:
        return False
    w = cloud.weights()
    w[cloud.held] = 0.0
    cloud.held, cloud.held_until = None, math.inf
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
