"""Dive clocks for the console: per belief, time since its last fluke-up or loss of clicks, and the next surfacing
window of the dive model (core/dive_model.py), conditioned on the belief's status and the time since it began.

Same reading of a belief as the planner (`core.dive_model.phase_start`): `vocal` = diving since its clicks began
(or since the crew's `last_seen_diving` sighting just before); `silent` / `surfaced` = at the surface since the
clicks stopped (a silent one only with the estimator's odds `p_surface`, passed on: it may be a pause).
Window times are absolute (the snapshot's time base: trace or UTC seconds), so the console can count down against the
server clock between snapshots. Pure function of the snapshot; display only (`rendezvous track` never calls it).

Two views of the window: `opens_t` / `overdue_t` are the 5 % / 95 % times of the whole dive (or surface stay) from
`since_t` - fixed for one dive, so "the window opened" is an event that stays true (a conditioned 5 % quantile would
always lie in the future and keep moving away); `start_t` / `end_t` are (5, 50, 95 %) quantiles conditioned on the
time already spent, for "likely in N-M min".
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

from rendezvous.core import dive_model
from rendezvous.core.dive_model import DiveParams

#: grid step (s) of the window distribution: coarse enough to be cheap on the hub's loop, fine for a clock
STEP_S = 10.0


def _r(x: float) -> float:
    return round(float(x), 1)


@lru_cache(maxsize=16)
def _fresh(phase: dive_model.Phase, params: DiveParams) -> dive_model.SurfacingWindow:
    """The window seen from the start of the phase (elapsed 0)."""
    return dive_model.next_surfacing_window(phase, 0.0, params, STEP_S)


def dive_clock(
    belief: dict[str, Any], t: float, params: DiveParams = dive_model.DEFAULT, last_seen_t: float | None = None
) -> dict[str, Any]:
    """The dive clock of one snapshot belief at snapshot time `t` (seconds)."""
    status = str(belief.get("status", "vocal"))
    phase, since, basis = dive_model.phase_start(
        status, belief.get("status_since_t"), belief.get("last_match_t"), t, last_seen_t, belief.get("dive_since_t")
    )
    elapsed = max(t - since, 0.0)
    w = dive_model.next_surfacing_window(phase, elapsed, params, STEP_S)
    start = [_r(t + q) for q in w.start_q]
    end = [_r(t + q) for q in w.end_q]
    fresh = _fresh(phase, params)
    if phase == "dive":
        opens, overdue = since + fresh.start_q[0], since + fresh.start_q[2]
    else:  # at the surface since `since`; overdue once the stay outlasts 95 % of surface durations
        opens, overdue = since, since + fresh.end_q[2]
    return {
        "id": belief.get("id"),
        "status": status,
        "phase": phase,
        "basis": basis,
        "since_t": _r(since),
        "elapsed_s": _r(elapsed),
        "t": t,
        "at_surface": w.at_surface,
        "opens_t": _r(opens),
        "overdue_t": _r(overdue),
        "start_t": start,
        "end_t": end,
        "start_mean_t": _r(t + w.start_mean_s),
        "end_mean_t": _r(t + w.end_mean_s),
        "p_surface": None if (odds := surface_odds(belief)) is None else round(odds, 3),
    }


def surface_odds(belief: dict[str, Any]) -> float | None:
    """The estimator's odds (0..1) that a silent snapshot belief is at the surface, not pausing in its dive; None
    for any other status or when the snapshot has none (an older log)."""
    p = belief.get("p_surface")
    if belief.get("status") != "silent" or not isinstance(p, (int, float)) or not math.isfinite(p):
        return None
    return min(max(float(p), 0.0), 1.0)


def dive_clocks(
    snapshot: dict[str, Any] | None, params: DiveParams = dive_model.DEFAULT, last_seen_t: float | None = None
) -> list[dict[str, Any]]:
    """Dive clocks of every belief of a `belief_snapshot` payload (empty without one)."""
    if not snapshot or snapshot.get("t") is None:
        return []
    t = float(snapshot["t"])
    return [dive_clock(b, t, params, last_seen_t) for b in snapshot.get("beliefs", []) if isinstance(b, dict)]
