"""The planning belief: m joint particles, each holding for every whale group a position, drift and surface schedule.

Row r of every array is one (group, particle) pair, group-major: rows [g*m, (g+1)*m) belong to group g. Positions
ENU metres at the decision time, drift in m/s, schedule times in seconds from the decision time. The UAV state is
known (telemetry), so it is shared by all particles rather than stored per particle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rendezvous.core import dive_model
from rendezvous.core.planning_types import Group, PlannerParams

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True, slots=True)
class PlanningBelief:
    """G*M particle rows: whale (N, 2), whale_v (N, 2), candidate index (N,), surface windows starts/ends (N, K)
    and the time each window's surfacing is detected, detect (N, K) (0 for a surfacing already detected)."""

    n_groups: int
    m: int
    whale: FloatArray
    whale_v: FloatArray
    candidate: IntArray
    starts: FloatArray
    ends: FloatArray
    detect: FloatArray


def sample_belief(
    groups: tuple[Group, ...],
    params: PlannerParams,
    rng: np.random.Generator,
    dive: dive_model.DiveParams = dive_model.DEFAULT,
    m: int | None = None,
    swept: FloatArray | None = None,
) -> PlanningBelief:
    """Sample m joint particles, each a whale per group: a candidate by weight, a position around it (its sd_m per
    axis, floored at `min_sd_m`), an isotropic drift velocity, and a surface schedule from the dive model given the
    phase. By default m = M / (number of groups), at least `min_group_particles`, so a decision's cost stays
    bounded however many groups the estimator tracks. A group in the surface phase is at the surface in a share
    `p_surface` of its particles; the others are still diving (`dive_elapsed_s` in) and get a dive's schedule.

    swept (P, 3): (t relative to now (<= 0) s, east m, north m) of UAV positions where no whale was seen. For a
    group at the surface, particles at the surface whose whale (drifted back to t) lay within `seen_radius_frac` of
    the rendezvous radius of such a point after the surfacing began are rejected (negative information).
    """
    if m is None:  # M samples in all: joint particles (one whale per group each) = M / groups, floored
        m = max(params.min_group_particles, params.n_particles // max(len(groups), 1))
    k = params.n_windows
    whale, vel, cand, starts, ends, detect = [], [], [], [], [], []
    for g in groups:
        w = np.array([max(c.weight, 0.0) for c in g.candidates], dtype=np.float64)
        w = w / w.sum() if w.sum() > 0 else np.full(len(g.candidates), 1.0 / len(g.candidates))
        pts = _relevant(swept, g)
        draw = m if pts is None else 2 * m
        idx = rng.choice(len(g.candidates), size=draw, p=w)
        mean = np.array([[c.east, c.north] for c in g.candidates], dtype=np.float64)[idx]
        sd = np.array([max(c.sd_m, params.min_sd_m) for c in g.candidates], dtype=np.float64)[idx]
        pos = mean + rng.normal(size=(draw, 2)) * sd[:, None]
        v = rng.normal(size=(draw, 2)) * params.whale_speed_sd_mps
        up = _at_surface(g, draw, rng)
        if pts is not None:
            sel = _unseen(pos, v, pts, params.seen_radius_frac * params.rendezvous_radius_m, m, rng, up)
            idx, pos, v, up = idx[sel], pos[sel], v[sel], up[sel]
        whale.append(pos)
        vel.append(v)
        cand.append(idx.astype(np.int64))
        s, e = dive_model.sample_schedules(g.phase, g.elapsed_s, m, k, rng, dive)
        d = s + params.detect_delay_s
        if g.phase == "surface":
            d[:, 0] = 0.0  # the current surfacing is what the estimator reported
        if not up.all():  # a silence that is a pause: the dive goes on, its surfacing is still to be detected
            down = ~up
            s_dive, e_dive = dive_model.sample_schedules("dive", g.dive_elapsed_s, m, k, rng, dive)
            s[down], e[down] = s_dive[down], e_dive[down]
            d[down] = s_dive[down] + params.detect_delay_s
        starts.append(np.maximum(s, 0.0))
        ends.append(e)
        detect.append(d)
    if not groups:
        z2, zk = np.zeros((0, 2)), np.zeros((0, k))
        return PlanningBelief(0, m, z2, z2, np.zeros(0, dtype=np.int64), zk, zk, zk)
    return PlanningBelief(
        len(groups),
        m,
        np.concatenate(whale),
        np.concatenate(vel),
        np.concatenate(cand),
        np.concatenate(starts),
        np.concatenate(ends),
        np.concatenate(detect),
    )


def _at_surface(g: Group, n: int, rng: np.random.Generator) -> NDArray[np.bool_]:
    """Which of n particles of group g are at the surface: all of a surface-phase group the estimator is sure of
    (no random draw then), a share `p_surface` of one that may be pausing in its dive, none of a diving group."""
    if g.phase != "surface":
        return np.zeros(n, dtype=bool)
    if g.p_surface >= 1.0:
        return np.ones(n, dtype=bool)
    return rng.random(n) < g.p_surface


def _relevant(swept: FloatArray | None, g: Group) -> FloatArray | None:
    """The swept points that can inform group g (it is at the surface, points after its surfacing began)."""
    if swept is None or swept.size == 0 or g.phase != "surface":
        return None
    pts = swept[swept[:, 0] >= -g.elapsed_s]
    return pts if pts.size else None


def _unseen(
    pos: FloatArray,
    v: FloatArray,
    pts: FloatArray,
    radius: float,
    m: int,
    rng: np.random.Generator,
    up: NDArray[np.bool_],
) -> IntArray:
    """Indices of m particles (of 2m drawn) not within radius of any swept point at its time (only those at the
    surface, `up`, could be seen); resampled with replacement from the unseen ones when fewer than m survive, all
    drawn ones if none does."""
    seen = np.zeros(pos.shape[0], dtype=bool)
    for chunk in range(0, pts.shape[0], 64):
        p = pts[chunk : chunk + 64]
        ex = pos[:, None, 0] + v[:, None, 0] * p[None, :, 0] - p[None, :, 1]
        ny = pos[:, None, 1] + v[:, None, 1] * p[None, :, 0] - p[None, :, 2]
        seen |= np.any(ex * ex + ny * ny < radius * radius, axis=1)
    seen &= up
    keep = np.flatnonzero(~seen)
    if keep.size >= m:
        return keep[:m].astype(np.int64)
    if keep.size == 0:
        return np.arange(m, dtype=np.int64)
    return rng.choice(keep, size=m, replace=True).astype(np.int64)
