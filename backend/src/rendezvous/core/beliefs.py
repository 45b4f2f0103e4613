"""Bimodal particle filter for one whale group (a "belief"), in local ENU metres.

State per particle: position (east, north) m and velocity m/s. A towed linear array cannot tell left from right,
so a new belief holds two mirror hypotheses, labelled A (heading + angle) and B (heading - angle). While the belief
is unresolved the two halves are kept exact mirror images of each other whenever the geometry is symmetric:
B's process noise is A's reflected about the array axis and both halves are resampled with one systematic comb, so
a hypothesis only gains weight from evidence (a boat turn, a VHF bearing), never from resampling noise. A label's
total weight is its candidate weight; below ``resolve_weight`` the label is eliminated and the belief is resolved.

Motion ("followed whale"): the crew steers the boat after the group, so the whale's displacement is the boat's
plus a zero-mean Ornstein-Uhlenbeck relative velocity (std ``relative_speed_sd_mps``, correlation
``relative_tau_s``), its world speed capped at ``max_speed_mps``; and its log-range from the array relaxes toward
the prior median on ``station_keeping_s`` (a stationary log-normal range prior: range is hardly observable from
bearings while the boat follows).

Measurement: axis angle (0..180, mirror-invariant) with a robust Gaussian + uniform-outlier likelihood; VHF: an
unambiguous world bearing. Weights are kept as logs; resampling is systematic, triggered by the effective sample
size. Randomness only from the `numpy.random.Generator` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
_LOG_UNIFORM_AXIS = -np.log(180.0)
_LOG_UNIFORM_CIRCLE = -np.log(360.0)


@dataclass(slots=True)
class Motion:
    """Motion-model constants for `predict` (see module docstring; SI units)."""

    rel_sd: float
    rel_tau: float
    max_speed: float
    range_median: float
    keep_tau: float
    max_step: float
    follow: float = 1.0


@dataclass(slots=True)
class Cloud:
    """Particles of one belief. ``label`` 0 = hypothesis A, 1 = B; ``paired``: B[i] mirrors A[i]."""

    pos: FloatArray
    vel: FloatArray
    logw: FloatArray
    label: NDArray[np.int8]
    t: float
    paired: bool
    held: NDArray[np.bool_] | None = None
    """Particles of the current "whale elsewhere" hypothesis (core/vhf_fix.py), else None."""
    held_until: float = math.inf
    """When that hypothesis ends (s)."""
    held_keep: bool = False
    """Whether its particles then stay, as ordinary ones (a hypothesis of two bearings or more), or are dropped."""
    frame_v: tuple[float, float] | None = None
    """While an advised turn holds a followed cloud in the world frame (core/estimator.py): the boat velocity (m/s)
    added to its velocities, which are otherwise relative to the boat."""

    @property
    def n(self) -> int:
        return int(self.logw.size)

    def weights(self) -> FloatArray:
        """Normalised weights (sum 1)."""
        w = np.exp(self.logw - np.max(self.logw))
        return np.asarray(w / np.sum(w), dtype=np.float64)

    def label_weights(self) -> tuple[float, float]:
        """Total weight of hypotheses A and B."""
        w = self.weights()
        wa = float(np.sum(w[self.label == 0]))
        return wa, 1.0 - wa


def _unit(heading_deg: float) -> FloatArray:
    r = np.radians(heading_deg)
    return np.array([np.sin(r), np.cos(r)])


def _reflect(v: FloatArray, axis: FloatArray) -> FloatArray:
    """Reflect vectors (N, 2) about the line along unit vector ``axis``."""
    return 2.0 * (v @ axis)[:, None] * axis[None, :] - v


def init_cloud(
    rng: np.random.Generator,
    n: int,
    t: float,
    array_en: FloatArray,
    heading_deg: float,
    axis_deg: float,
    sigma_deg: float,
    range_median: float,
    range_log_sd: float,
    rel_sd: float,
) -> Cloud:
    """Particles on BOTH mirror bearings heading +- axis_deg (ENU m), at log-normal ranges, mirror-paired."""
    half = max(1, n // 2)
    bearing = heading_deg + axis_deg + sigma_deg * rng.standard_normal(half)
    rng_m = range_median * np.exp(range_log_sd * rng.standard_normal(half))
    br = np.radians(bearing)
    pa = array_en[None, :] + rng_m[:, None] * np.stack([np.sin(br), np.cos(br)], axis=1)
    va = rel_sd * rng.standard_normal((half, 2))
    ax = _unit(heading_deg)
    pb = array_en[None, :] + _reflect(pa - array_en[None, :], ax)
    vb = _reflect(va, ax)
    label = np.concatenate([np.zeros(half, np.int8), np.ones(half, np.int8)])
    return Cloud(np.vstack([pa, pb]), np.vstack([va, vb]), np.zeros(2 * half), label, t, True)


def predict(
    cloud: Cloud,
    t: float,
    array_from: FloatArray,
    array_to: FloatArray,
    follow_disp: FloatArray,
    heading_deg: float,
    m: Motion,
    rng: np.random.Generator,
) -> None:
    """Move particles to time t (s) under the followed-whale model; sub-steps of at most ``m.max_step``.

    ``array_from``/``array_to``: array position (ENU m) at the cloud's time and at t (station keeping is about the
    array); ``follow_disp``: displacement (m) of the boat the crew steers after the whale over the same interval.
    ``cloud.vel`` holds each particle's velocity relative to that boat (m/s).
    """
    total = t - cloud.t
    if total <= 0.0:
        return
    steps = max(1, int(np.ceil(total / m.max_step)))  # a subnormal interval divides to 0 steps
    dt = total / steps
    a = np.exp(-dt / m.rel_tau)
    q = m.rel_sd * np.sqrt(1.0 - a * a)
    keep = 1.0 - np.exp(-dt / m.keep_tau)
    ax = _unit(heading_deg)
    log_med = np.log(m.range_median)
    v_follow = m.follow * follow_disp / total
    vmax2 = m.max_speed * m.max_speed
    for k in range(steps):
        u = cloud.vel * a
        u += _noise(cloud, rng, ax) * q
        world = u + v_follow
        speed2 = np.einsum("ij,ij->i", world, world)
        over = speed2 > vmax2
        if np.any(over):
            world[over] *= (m.max_speed / np.sqrt(speed2[over]))[:, None]
            u = world - v_follow
        cloud.vel = u
        here = array_from + (array_to - array_from) * ((k + 1) / steps)
        rel = cloud.pos + world * dt
        rel -= here
        r2 = np.maximum(np.einsum("ij,ij->i", rel, rel), 1.0)
        # log-range relaxes toward log_med: r_new / r = exp(keep * (log_med - ln r))
        scale = np.exp(keep * (log_med - 0.5 * np.log(r2)))
        rel *= scale[:, None]
        rel += here
        cloud.pos = rel
    cloud.t = t


def _noise(cloud: Cloud, rng: np.random.Generator, axis: FloatArray) -> FloatArray:
    if not cloud.paired:
        return rng.standard_normal((cloud.n, 2))
    half = cloud.n // 2
    na = rng.standard_normal((half, 2))
    return np.vstack([na, _reflect(na, axis)])


def axis_angles(cloud: Cloud, array_en: FloatArray, heading_deg: float) -> FloatArray:
    """Predicted axis angle (0..180 deg) of every particle seen from the array at ``array_en``."""
    d = cloud.pos - array_en[None, :]
    beta = np.degrees(np.arctan2(d[:, 0], d[:, 1]))
    return np.asarray(np.abs((beta - heading_deg + 180.0) % 360.0 - 180.0), dtype=np.float64)


def _robust_loglik(err_deg: FloatArray, sigma_deg: float, outlier: float, log_uniform: float) -> FloatArray:
    g = -0.5 * (err_deg / sigma_deg) ** 2 - np.log(sigma_deg * np.sqrt(2.0 * np.pi))
    if outlier <= 0.0:
        return np.asarray(g, dtype=np.float64)
    return np.asarray(np.logaddexp(np.log1p(-outlier) + g, np.log(outlier) + log_uniform), dtype=np.float64)


def update_axis(
    cloud: Cloud,
    array_en: FloatArray,
    heading_deg: float,
    axis_deg: float,
    sigma_deg: float,
    outlier: float,
    side_evidence: float = 1.0,
    side_sigma_deg: float = 0.0,
) -> float:
    """Weight by an axis-angle measurement (degrees); returns the log marginal likelihood of the measurement.

    Within each hypothesis the update is exact. Between the two hypotheses of an unresolved belief, weight moves
    by each hypothesis' Gaussian-approximated marginal likelihood, with ``side_sigma_deg`` of extra std (the
    array axis is only known to a few degrees, so mirror evidence below that is not evidence) and raised to the
    power ``side_evidence`` in (0, 1] (consecutive batches share their errors).
    """
    alpha = axis_angles(cloud, array_en, heading_deg)
    ll = _robust_loglik(alpha - axis_deg, sigma_deg, outlier, _LOG_UNIFORM_AXIS)
    if cloud.paired and (side_evidence < 1.0 or side_sigma_deg > 0.0):
        for lab in (0, 1):
            m = cloud.label == lab
            lw = cloud.logw[m]
            w = np.exp(lw - np.max(lw))
            w /= np.sum(w)
            exact = float(np.log(np.sum(w * np.exp(ll[m] - np.max(ll[m])))) + np.max(ll[m]))
            mu = float(w @ alpha[m])
            var = float(w @ (alpha[m] - mu) ** 2)
            sd = float(np.sqrt(sigma_deg**2 + var + side_sigma_deg**2))
            approx = float(_robust_loglik(np.array([mu - axis_deg]), sd, outlier, _LOG_UNIFORM_AXIS)[0])
            ll[m] += side_evidence * approx - exact
    return _apply(cloud, ll)


def _bearing_errors(pos: FloatArray, origin_en: FloatArray, bearing_deg: float) -> FloatArray:
    """Each position's compass bearing from ``origin_en`` minus ``bearing_deg``, wrapped to -180..180 deg."""
    d = pos - origin_en[None, :]
    beta = np.degrees(np.arctan2(d[:, 0], d[:, 1]))
    return np.asarray((beta - bearing_deg + 180.0) % 360.0 - 180.0, dtype=np.float64)


def bearing_loglik(
    pos: FloatArray, origin_en: FloatArray, bearing_deg: float, sigma_deg: float, outlier: float
) -> FloatArray:
    """Log-likelihood (per degree) of a world bearing (compass deg) from ``origin_en`` for whales at positions (N, 2):
    Gaussian in the bearing error, mixed with a uniform outlier density ``outlier`` / 360."""
    return _robust_loglik(_bearing_errors(pos, origin_en, bearing_deg), sigma_deg, outlier, _LOG_UNIFORM_CIRCLE)


def update_bearing(cloud: Cloud, origin_en: FloatArray, bearing_deg: float, sigma_deg: float, outlier: float) -> float:
    """Weight by an unambiguous world bearing (compass deg) from ``origin_en`` (e.g. VHF from the UAV); returns the
    log marginal likelihood (per degree) of the bearing under the cloud."""
    return _apply(cloud, bearing_loglik(cloud.pos, origin_en, bearing_deg, sigma_deg, outlier))


def bearing_inlier_log_odds(
    cloud: Cloud, origin_en: FloatArray, bearing_deg: float, sigma_deg: float, outlier: float
) -> float:
    """log(P(inlier) / P(outlier)) of a world bearing (compass deg, std deg) under the robust likelihood of
    ``update_bearing``: the cloud's predicted density of the bearing, (1 - outlier) N(err; 0, sigma^2) averaged over
    the particles by weight, against the outlier density outlier / 360 (both per degree). Negative when the cloud
    could take the bearing only as an outlier, which leaves its weights as they were: the bearing is then no
    evidence about this belief's particles, whatever its gate says. +inf with outlier = 0. Changes nothing."""
    if outlier <= 0.0:
        return math.inf
    z = _bearing_errors(cloud.pos, origin_en, bearing_deg) / sigma_deg
    w = cloud.weights()
    inlier = float(np.sum(w * np.exp(-0.5 * z * z))) * (1.0 - outlier) / (sigma_deg * math.sqrt(2.0 * math.pi))
    return math.log(inlier) - math.log(outlier / 360.0) if inlier > 0.0 else -math.inf


def _apply(cloud: Cloud, ll: FloatArray) -> float:
    w = cloud.weights()
    mx = float(np.max(ll))
    marginal = float(np.log(np.sum(w * np.exp(ll - mx))) + mx)
    cloud.logw = cloud.logw + ll
    cloud.logw -= np.max(cloud.logw)
    return marginal


def ess(cloud: Cloud) -> float:
    """Effective sample size 1 / sum(w^2)."""
    w = cloud.weights()
    return float(1.0 / np.sum(w * w))


def _systematic(w: FloatArray, m: int, u0: float) -> NDArray[np.intp]:
    c = np.cumsum(w)
    c /= c[-1]
    idx = np.searchsorted(c, (u0 + np.arange(m)) / m)
    return np.minimum(idx, w.size - 1)


def resample(cloud: Cloud, rng: np.random.Generator) -> None:
    """Systematic resampling. Unresolved beliefs resample each label with one comb and keep label weights."""
    w = cloud.weights()
    u0 = float(rng.random())
    if not cloud.paired:
        idx = _systematic(w, cloud.n, u0)
        cloud.pos, cloud.vel, cloud.label = cloud.pos[idx], cloud.vel[idx], cloud.label[idx]
        cloud.logw = np.zeros(cloud.n)
        _carry_held(cloud, idx)
        return
    half = cloud.n // 2
    wa, wb = w[:half], w[half:]
    sa, sb = float(np.sum(wa)), float(np.sum(wb))
    ia = _systematic(wa, half, u0)
    ib = half + _systematic(wb, half, u0)
    idx = np.concatenate([ia, ib])
    cloud.pos, cloud.vel = cloud.pos[idx], cloud.vel[idx]
    _carry_held(cloud, idx)
    cloud.logw = np.concatenate([np.full(half, np.log(max(sa, 1e-300))), np.full(half, np.log(max(sb, 1e-300)))])
    cloud.logw -= np.max(cloud.logw)


def eliminate(cloud: Cloud, label: int, rng: np.random.Generator) -> None:
    """Drop hypothesis ``label``: resample every particle from the other one; the belief becomes unimodal."""
    keep = cloud.label != label
    w = cloud.weights() * keep
    if not np.any(w > 0):
        return
    idx = _systematic(w / np.sum(w), cloud.n, float(rng.random()))
    cloud.pos, cloud.vel, cloud.label = cloud.pos[idx], cloud.vel[idx], cloud.label[idx]
    cloud.logw = np.zeros(cloud.n)
    cloud.paired = False
    _carry_held(cloud, idx)


def clear_held(cloud: Cloud) -> None:
    """No "whale elsewhere" hypothesis any more: every particle is an ordinary one."""
    cloud.held, cloud.held_until, cloud.held_keep = None, math.inf, False


def _carry_held(cloud: Cloud, idx: NDArray[np.intp]) -> None:
    """Resampled particles keep their "held" mark; none left marked, no hypothesis left."""
    if cloud.held is not None:
        cloud.held = cloud.held[idx]
        if not np.any(cloud.held):
            clear_held(cloud)


def maybe_resample(cloud: Cloud, rng: np.random.Generator, ess_fraction: float, resolve_weight: float) -> None:
    """Eliminate a negligible hypothesis, then resample when the ESS is low."""
    if cloud.paired:
        wa, wb = cloud.label_weights()
        if min(wa, wb) < resolve_weight:
            eliminate(cloud, 0 if wa < wb else 1, rng)
            return
    if ess(cloud) < ess_fraction * cloud.n:
        resample(cloud, rng)


@dataclass(frozen=True, slots=True)
class Candidate:
    """One hypothesis of a belief: weight, mean ENU position (m) and position std (m, sqrt of var_e + var_n)."""

    label: int
    weight: float
    east: float
    north: float
    sd_m: float


def candidates(cloud: Cloud, min_weight: float = 0.0) -> list[Candidate]:
    """Weighted mean and spread of each hypothesis, heaviest first; weights renormalised to sum 1."""
    w = cloud.weights()
    out: list[Candidate] = []
    for lab in (0, 1):
        m = cloud.label == lab
        wl = w[m]
        s = float(np.sum(wl))
        if s <= 0.0 or s < min_weight:
            continue
        p = cloud.pos[m]
        mean = (wl @ p) / s
        var = (wl @ ((p - mean) ** 2)) / s
        out.append(Candidate(lab, s, float(mean[0]), float(mean[1]), float(np.sqrt(np.sum(var)))))
    tot = sum(c.weight for c in out)
    out = [Candidate(c.label, c.weight / tot, c.east, c.north, c.sd_m) for c in out]
    return sorted(out, key=lambda c: -c.weight)


def subsample(cloud: Cloud, k: int) -> tuple[FloatArray, FloatArray]:
    """Up to k particles (positions (k, 2), weights) picked by a fixed systematic comb, for display (no RNG)."""
    if k <= 0:
        return np.zeros((0, 2)), np.zeros(0)
    w = cloud.weights()
    if cloud.n <= k:
        return cloud.pos.copy(), w
    idx = _systematic(w, k, 0.5)
    return cloud.pos[idx], np.full(k, 1.0 / k)
