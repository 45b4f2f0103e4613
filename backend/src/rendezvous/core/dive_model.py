"""Sperm-whale dive cycle: surface and dive durations, and the next surfacing window.

Model (the one the Dominica publishers used): a surface duration S and a dive duration D are independent
Gaussians floored at `floor_sigmas` standard deviations, ``D = max(X, floor_sigmas * sd)`` with
``X ~ N(mean, sd)`` (defaults: surface 9 +- 3 min, dive 34 +- 19 min, floored at one sigma). The floor is a point
mass: a draw below it becomes the floor. The cycle alternates dive, surface, dive, ...

Conditioning on the time e since the last observed transition (seconds in the current phase) gives the
remaining duration R = D - e given D > e. All times here are seconds; "from now" times are relative to the
caller's `now` (negative = already in the past).

API used by the estimator's surfacing logic and by the planner (all pure, vectorised where noted):

- ``phase_of_status(status)``: belief status (vocal/silent/surfaced) -> "dive" | "surface".
- ``survival(phase, d_s)``: P(duration > d).
- ``prob_transition_within(phase, elapsed_s, within_s)``: P(the phase ends within `within_s` | it lasted `elapsed_s`).
- ``remaining_quantile(phase, elapsed_s, q)``: quantile of the remaining duration.
- ``next_surfacing_window(phase, elapsed_s)``: quantiles and means of the next (or current) surface window.
- ``sample_remaining`` / ``sample_durations`` / ``sample_schedules``: draws with a caller's Generator.
- ``SurfacingOdds(params).p_surfacing(silent_for_s, vocal_for_s)``: the estimator's `DiveModel` protocol
  (core/surfacing.py): probability that a silence is a surfacing rather than a pause in the dive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr, ndtri

FloatArray = NDArray[np.float64]
Phase = Literal["dive", "surface"]


@dataclass(frozen=True)
class DiveParams:
    """Dive-cycle durations (Dominica defaults). Seconds throughout."""

    surface_mean_s: float = field(
        default=540.0, metadata={"unit": "s", "gt": 0.0, "le": 7200.0, "doc": "mean surface duration"}
    )
    surface_sd_s: float = field(
        default=180.0, metadata={"unit": "s", "gt": 0.0, "le": 3600.0, "doc": "surface duration standard deviation"}
    )
    dive_mean_s: float = field(
        default=2040.0, metadata={"unit": "s", "gt": 0.0, "le": 14400.0, "doc": "mean dive duration"}
    )
    dive_sd_s: float = field(
        default=1140.0, metadata={"unit": "s", "gt": 0.0, "le": 7200.0, "doc": "dive duration standard deviation"}
    )
    pause_mean_s: float = field(
        default=30.0,
        metadata={"unit": "s", "gt": 0.0, "le": 1800.0, "doc": "mean length of a pause in clicking within a dive"},
    )
    end_window_s: float = field(
        default=300.0,
        metadata={"unit": "s", "gt": 0.0, "le": 3600.0, "doc": "a silence is a dive end if the dive ends within this"},
    )
    min_end_prob: float = field(
        default=0.05,
        metadata={"unit": "", "ge": 0.0, "le": 1.0, "doc": "floor on the prior that a silence is a dive end"},
    )
    floor_sigmas: float = field(
        default=1.0,
        metadata={"unit": "", "ge": 0.0, "le": 5.0, "doc": "durations are floored at this many standard deviations"},
    )


DEFAULT = DiveParams()


def phase_of_status(status: str) -> Phase:
    """Belief status -> dive phase: vocal = diving (clicking); silent and surfaced = at the surface."""
    return "dive" if status == "vocal" else "surface"


SEEN_DIVING_WINDOW_S = 900.0
"""A dive whose clicks began at most this long (s) after the crew's "last seen diving" sighting began at it."""


def phase_start(
    status: str,
    status_since_t: float | None,
    last_match_t: float | None,
    t: float,
    last_seen_t: float | None,
    dive_since_t: float | None = None,
) -> tuple[Phase, float, str]:
    """(phase, start time s, basis) of a snapshot belief at time t: a vocal group's dive began when its clicks did
    (the estimator's ``dive_since_t`` when the snapshot has it: pauses and re-acquisitions do not restart a dive;
    else when it became vocal), or at the crew's sighting when that came at most `SEEN_DIVING_WINDOW_S` before; a
    silent one has been at the surface since its clicks stopped (the earlier of its status change and its last
    match). Basis: "clicks_began", "seen_diving" or "clicks_stopped"."""
    phase = phase_of_status(status)
    since = float(status_since_t) if status_since_t is not None else t
    if phase == "dive":
        if dive_since_t is not None:
            since = min(since, float(dive_since_t))
        if last_seen_t is not None and 0.0 <= since - last_seen_t <= SEEN_DIVING_WINDOW_S:
            return phase, last_seen_t, "seen_diving"
        return phase, since, "clicks_began"
    if last_match_t is not None:
        since = min(since, float(last_match_t))
    return phase, since, "clicks_stopped"


def _moments(phase: Phase, p: DiveParams) -> tuple[float, float, float]:
    """(mean, sd, floor) in seconds of the phase's duration."""
    if phase == "dive":
        return p.dive_mean_s, p.dive_sd_s, p.floor_sigmas * p.dive_sd_s
    return p.surface_mean_s, p.surface_sd_s, p.floor_sigmas * p.surface_sd_s


def survival(phase: Phase, d_s: ArrayLike, params: DiveParams = DEFAULT) -> FloatArray:
    """P(duration > d), d in seconds (vectorised). 1 below the floor (the floor itself carries a point mass)."""
    mu, sd, floor = _moments(phase, params)
    d = np.asarray(d_s, dtype=np.float64)
    out: FloatArray = np.where(d < floor, 1.0, ndtr(-(d - mu) / sd))
    return out


def prob_transition_within(
    phase: Phase, elapsed_s: ArrayLike, within_s: ArrayLike, params: DiveParams = DEFAULT
) -> FloatArray:
    """P(the current phase ends within `within_s` more seconds | it has lasted `elapsed_s` seconds)."""
    e = np.maximum(np.asarray(elapsed_s, dtype=np.float64), 0.0)
    w = np.maximum(np.asarray(within_s, dtype=np.float64), 0.0)
    s0 = survival(phase, e, params)
    s1 = survival(phase, e + w, params)
    out: FloatArray = np.where(s0 > 1e-300, 1.0 - s1 / np.maximum(s0, 1e-300), 1.0)
    return out


def remaining_quantile(phase: Phase, elapsed_s: float, q: float, params: DiveParams = DEFAULT) -> float:
    """Quantile q in (0, 1) of the remaining duration (s) of a phase that has lasted `elapsed_s` seconds."""
    mu, sd, floor = _moments(phase, params)
    e = max(float(elapsed_s), 0.0)
    s_e = float(survival(phase, e, params))
    target = (1.0 - q) * s_e
    lo = max(e, floor)
    if target >= float(ndtr(-(lo - mu) / sd)):
        return lo - e  # inside the point mass at the floor (or right now)
    if target <= 1e-300:
        return _tail_mean(e, mu, sd)
    return max(mu - sd * float(ndtri(target)) - e, 0.0)


def _tail_mean(e: float, mu: float, sd: float) -> float:
    """Mean excess over e of a normal far in its upper tail (Mills-ratio approximation), seconds."""
    return sd * sd / max(e - mu, sd)


def sample_durations(phase: Phase, n: int, rng: np.random.Generator, params: DiveParams = DEFAULT) -> FloatArray:
    """n full phase durations (s), floored normal."""
    mu, sd, floor = _moments(phase, params)
    out: FloatArray = np.maximum(rng.normal(mu, sd, size=n), floor)
    return out


def sample_remaining(
    phase: Phase, elapsed_s: ArrayLike, n: int, rng: np.random.Generator, params: DiveParams = DEFAULT
) -> FloatArray:
    """n draws (s) of the remaining duration given `elapsed_s` (scalar or shape (n,)) already spent in the phase.

    Inverse-CDF sampling of the floored normal conditioned on D > e, exact in the tail.
    """
    mu, sd, floor = _moments(phase, params)
    e = np.broadcast_to(np.maximum(np.asarray(elapsed_s, dtype=np.float64), 0.0), (n,))
    u = rng.random(n)
    lo = np.maximum(e, floor)
    s_e = survival(phase, e, params)
    s_lo = ndtr(-(lo - mu) / sd)
    # P(D == floor | D > e) is (s_e - s_lo) / s_e when e < floor (the point mass), else 0.
    p_floor = np.where(s_e > 0.0, (s_e - s_lo) / np.maximum(s_e, 1e-300), 0.0)
    v = np.clip((u - p_floor) / np.maximum(1.0 - p_floor, 1e-300), 1e-12, 1.0)  # uniform on the continuous part
    tail = v * s_lo
    with np.errstate(divide="ignore"):
        x = mu - sd * ndtri(np.maximum(tail, 1e-300))
    deep = s_lo < 1e-250
    if np.any(deep):
        scale = sd * sd / np.maximum(lo - mu, sd)
        x = np.where(deep, lo - scale * np.log(np.maximum(v, 1e-300)), x)
    x = np.maximum(x, lo)
    out: FloatArray = np.where(u < p_floor, floor, x) - e
    return np.maximum(out, 0.0)


def sample_schedules(
    phase: Phase,
    elapsed_s: float,
    n: int,
    n_windows: int,
    rng: np.random.Generator,
    params: DiveParams = DEFAULT,
) -> tuple[FloatArray, FloatArray]:
    """n sampled surface schedules: (starts, ends), each shape (n, n_windows), seconds from now.

    In the surface phase the first window is the current one (start = -elapsed_s). Windows are disjoint and
    increasing; each is followed by a floored-normal dive.
    """
    starts = np.empty((n, n_windows))
    ends = np.empty((n, n_windows))
    if phase == "surface":
        t = np.full(n, -max(float(elapsed_s), 0.0))
        end = sample_remaining("surface", elapsed_s, n, rng, params)
    else:
        t = sample_remaining("dive", elapsed_s, n, rng, params)
        end = t + sample_durations("surface", n, rng, params)
    for k in range(n_windows):
        starts[:, k] = t
        ends[:, k] = end
        if k + 1 < n_windows:
            t = end + sample_durations("dive", n, rng, params)
            end = t + sample_durations("surface", n, rng, params)
    return starts, ends


@dataclass(frozen=True, slots=True)
class SurfacingWindow:
    """The next surface window (the current one if at the surface), seconds from now.

    ``start_q``/``end_q`` are the (5 %, 50 %, 95 %) quantiles; means are expectations.
    """

    at_surface: bool
    start_q: tuple[float, float, float]
    end_q: tuple[float, float, float]
    start_mean_s: float
    end_mean_s: float


def _remaining_pmf(phase: Phase, elapsed_s: float, grid: FloatArray, params: DiveParams) -> FloatArray:
    """Probability mass of the remaining duration on a uniform grid of seconds (bin [g_i, g_i+1))."""
    e = max(elapsed_s, 0.0)
    s_e = max(float(survival(phase, e, params)), 1e-300)
    step = float(grid[1] - grid[0])
    cdf = 1.0 - survival(phase, e + grid + step, params) / s_e
    pmf = np.diff(np.concatenate([[0.0], cdf]))
    total = float(pmf.sum())
    if total < 1e-9:  # beyond the modelled tail: put the mass at the approximate tail mean
        mu, sd, _ = _moments(phase, params)
        pmf = np.zeros_like(grid)
        pmf[min(int(_tail_mean(e, mu, sd) / step), grid.size - 1)] = 1.0
        return pmf
    out: FloatArray = pmf / total
    return out


def _quantiles(grid: FloatArray, pmf: FloatArray, shift: float) -> tuple[float, float, float]:
    cdf = np.cumsum(pmf)
    idx = [min(int(np.searchsorted(cdf, q)), grid.size - 1) for q in (0.05, 0.5, 0.95)]
    return (float(grid[idx[0]] + shift), float(grid[idx[1]] + shift), float(grid[idx[2]] + shift))


def next_surfacing_window(
    phase: Phase, elapsed_s: float, params: DiveParams = DEFAULT, step_s: float = 5.0
) -> SurfacingWindow:
    """Distribution of the next surface window given the phase and the time since its start (deterministic).

    Diving: start = remaining dive, end = start + surface duration (a convolution on a `step_s` grid).
    At the surface: start = -elapsed_s, end = remaining surface duration.
    """
    span = max(params.dive_mean_s + 8.0 * params.dive_sd_s, params.surface_mean_s + 8.0 * params.surface_sd_s)
    grid = np.arange(0.0, span + max(elapsed_s, 0.0), step_s)
    if phase == "surface":
        pmf = _remaining_pmf("surface", elapsed_s, grid, params)
        start = -max(float(elapsed_s), 0.0)
        return SurfacingWindow(True, (start, start, start), _quantiles(grid, pmf, 0.0), start, float(grid @ pmf))
    pmf_start = _remaining_pmf("dive", elapsed_s, grid, params)
    pmf_surf = _remaining_pmf("surface", 0.0, grid, params)
    pmf_end = np.convolve(pmf_start, pmf_surf)[: grid.size]
    pmf_end = pmf_end / max(float(pmf_end.sum()), 1e-300)
    return SurfacingWindow(
        False,
        _quantiles(grid, pmf_start, 0.0),
        _quantiles(grid, pmf_end, 0.0),
        float(grid @ pmf_start),
        float(grid @ pmf_end),
    )


@dataclass(frozen=True, slots=True)
class SurfacingOdds:
    """The estimator's dive model (core/surfacing.py `DiveModel` protocol), from the dive-cycle durations.

    A silence that began after `vocal_for_s` of clicking is either the end of the dive (the whale surfaces; it stays
    silent for its surface duration) or a pause within the dive (pauses last Exp(`pause_mean_s`)). Prior that it is
    the end: the probability the dive ends within `end_window_s` given it has lasted `vocal_for_s`, floored at
    `min_end_prob` (real dives shorter than the model's floor happen). Evidence after `silent_for_s` of silence:
    P(surface duration > s) against exp(-s / pause_mean_s). Returns the posterior probability of a surfacing.
    """

    params: DiveParams = DEFAULT

    def p_surfacing(self, silent_for_s: float, vocal_for_s: float) -> float:
        p = self.params
        s = max(float(silent_for_s), 0.0)
        prior = float(prob_transition_within("dive", max(float(vocal_for_s), 0.0), p.end_window_s, p))
        prior = min(max(prior, p.min_end_prob), 1.0)
        if prior >= 1.0:
            return 1.0
        like_end = float(survival("surface", s, p)) if s >= p.floor_sigmas * p.surface_sd_s else 1.0
        like_pause = math.exp(-s / p.pause_mean_s)
        num = prior * like_end
        den = num + (1.0 - prior) * like_pause
        return num / den if den > 0.0 else 1.0
