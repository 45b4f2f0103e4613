"""Search points: where the planning belief still puts a surfaced whale once the UAV has swept its candidates.

Negative information (planning_belief) rejects the particles of a surfaced group that a swept UAV position would
have seen, so after the candidates are orbited the survivors lie around them, further out than the orbit reached.
Their k-means centres (scikit-learn) become extra targets of the group, scored by the rollout like any candidate.
A centre is kept only if it holds at least `search_min_share` of the group's surviving surfaced particles and lies
more than `search_sep_m` from every candidate and kept centre (nearer, orbiting the candidate covers it).

Search points are drawn anew at every decision, and k-means centres of a ring of survivors turn freely between
draws. So the search point the UAV is already flying to is kept first, where it is, while at least
`search_keep_share` of the survivors lie within `search_sep_m` of it: the UAV searches there until its own sweep
has rejected them, instead of chasing each new draw.
Positions ENU metres at the decision time; no I/O.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from rendezvous.core.planning_belief import PlanningBelief
from rendezvous.core.planning_types import Candidate, Group, PlannerParams

FloatArray = NDArray[np.float64]


def with_search_points(
    groups: tuple[Group, ...],
    belief: PlanningBelief,
    informed: tuple[bool, ...],
    params: PlannerParams,
    rng: np.random.Generator,
    keep: tuple[str, float, float] | None = None,
) -> tuple[Group, ...]:
    """groups with each informed group's search points appended to its candidates (weight 0, sd 0) and counted in
    `Group.n_search`.

    informed[j]: whether swept positions constrained group j's particles (else its cloud is the candidates' own
    and there is nothing to add). The belief's candidates keep their indices; search point i of a group with n
    candidates is candidate n + i, largest share first; keep (group id, east m, north m) is the search point
    already flown to, kept first while survivors remain near it.
    """
    out = []
    for j, g in enumerate(groups):
        pts = _surviving(belief, j) if informed[j] and params.search_points > 0 else np.zeros((0, 2))
        at = keep[1:] if keep is not None and keep[0] == g.id else None
        extra = _centres(pts, g, params, rng, at) if pts.shape[0] else []
        cands = g.candidates + tuple(Candidate(e, n, 0.0, 0.0) for e, n in extra)
        out.append(replace(g, candidates=cands, n_search=g.n_search + len(extra)))
    return tuple(out)


def _surviving(b: PlanningBelief, j: int) -> FloatArray:
    """Positions now of group j's particles at the surface now (their first window has begun)."""
    rows = slice(j * b.m, (j + 1) * b.m)
    up = (b.starts[rows, 0] <= 0.0) & (b.ends[rows, 0] > 0.0)
    return b.whale[rows][up]


def _centres(
    pts: FloatArray, g: Group, p: PlannerParams, rng: np.random.Generator, at: tuple[float, float] | None
) -> list[tuple[float, float]]:
    from sklearn.cluster import KMeans  # imported on first need, as core.grouping does

    kept: list[tuple[float, float]] = []
    taken = [(c.east, c.north) for c in g.candidates]

    def offer(e: float, n: float, share: float, least: float) -> None:
        if share >= least and all(np.hypot(e - a, n - b) > p.search_sep_m for a, b in taken):
            kept.append((e, n))
            taken.append((e, n))

    if at is not None:
        near = np.hypot(pts[:, 0] - at[0], pts[:, 1] - at[1]) <= p.search_sep_m
        offer(at[0], at[1], float(near.mean()), max(p.search_keep_share, 1e-12))
    k = min(p.search_points, np.unique(pts, axis=0).shape[0])
    if k == 0:
        return kept
    km = KMeans(n_clusters=k, n_init=1, max_iter=50, random_state=int(rng.integers(2**31 - 1)))
    labels = km.fit_predict(pts)
    share = np.bincount(labels, minlength=k) / pts.shape[0]
    for i in np.argsort(-share, kind="stable"):
        if len(kept) >= p.search_points:
            break
        offer(float(km.cluster_centers_[i][0]), float(km.cluster_centers_[i][1]), float(share[i]), p.search_min_share)
    return kept
