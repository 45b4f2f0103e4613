"""A silent group is at the surface only with the estimator's odds (`Group.p_surface`): a pause in its dive
otherwise. The planning belief, the grounded shortcut and the planner consumer's reading of a snapshot."""

from __future__ import annotations

from typing import Any

import numpy as np

from rendezvous.app.planner_consumer import PlannerConsumer
from rendezvous.core import dive_model
from rendezvous.core.planner import decide
from rendezvous.core.planning_belief import sample_belief
from rendezvous.core.planning_types import BoatState, Candidate, Group, PlannerParams, PlanningState, UavState

P = PlannerParams(n_particles=2000, flight_time_s=600.0)
CANDS = (Candidate(700.0, 300.0, 0.7, 80.0), Candidate(-650.0, 350.0, 0.3, 80.0))
# the floor of a dive (19 min by default): no dive ends before it
FLOOR_S = dive_model.DEFAULT.floor_sigmas * dive_model.DEFAULT.dive_sd_s


def _silent(p_surface: float, elapsed: float = 60.0, dive_elapsed: float = 120.0) -> Group:
    return Group("g1", "surface", elapsed, CANDS, p_surface, dive_elapsed)


def _up_now(starts: np.ndarray) -> np.ndarray:
    """Particles whose first window has begun (at the surface now)."""
    return starts[:, 0] <= 0.0


def test_a_share_p_surface_of_the_particles_is_at_the_surface_the_rest_dive_on() -> None:
    b = sample_belief((_silent(0.3),), P, np.random.default_rng(1))
    up = _up_now(b.starts)
    assert abs(up.mean() - 0.3) < 0.04
    # the others are still in the dive that began 120 s ago: no surfacing before the dive's floor
    assert np.all(b.starts[~up, 0] >= FLOOR_S - 120.0 - 1e-6)
    # their surfacing is still to be detected; the current one (at the surface) was reported already
    assert np.allclose(b.detect[~up, 0], b.starts[~up, 0] + P.detect_delay_s)
    assert np.all(b.detect[up, 0] == 0.0)


def test_a_group_known_at_the_surface_draws_the_same_belief_as_before() -> None:
    # p_surface = 1 makes no extra random draw: the same seed gives the same belief as a group without the odds
    a = sample_belief((Group("g1", "surface", 60.0, CANDS),), P, np.random.default_rng(4))
    b = sample_belief((_silent(1.0),), P, np.random.default_rng(4))
    assert np.array_equal(a.whale, b.whale) and np.array_equal(a.starts, b.starts)
    assert _up_now(a.starts).all()


def test_sweeping_the_candidates_rejects_only_particles_at_the_surface() -> None:
    # the UAV has orbited both candidates since the silence began and seen nothing: the whale is not at the
    # surface there, so what is left is mostly the pause hypothesis (an underwater whale cannot be seen)
    sweep = [
        (-50.0 + k, x + 150.0 * np.cos(k / 4.0), y + 150.0 * np.sin(k / 4.0))
        for k in range(50)
        for x, y in ((700.0, 300.0), (-650.0, 350.0))
    ]
    swept = np.array(sweep, dtype=np.float64)
    plain = sample_belief((_silent(0.5),), P, np.random.default_rng(2))
    seen = sample_belief((_silent(0.5),), P, np.random.default_rng(2), swept=swept)
    assert abs(_up_now(plain.starts).mean() - 0.5) < 0.05
    assert _up_now(seen.starts).mean() < 0.3


def _grounded(g: Group) -> PlanningState:
    return PlanningState(0.0, (g,), UavState(0.0, 0.0, False, 600.0), BoatState(0.0, 0.0, 1.0, 0.0), 600.0)


def test_grounded_a_silence_that_is_almost_surely_a_pause_early_in_a_dive_waits_without_a_rollout() -> None:
    d = decide(_grounded(_silent(0.01)), P, np.random.default_rng(3))
    assert d.action == "wait" and d.alternatives == ()
    assert "no surfacing likely" in d.reason


def test_grounded_a_silent_group_likely_at_the_surface_is_scored() -> None:
    d = decide(_grounded(_silent(0.9)), P, np.random.default_rng(3))
    assert d.alternatives  # the rollout ran: takeoff alternatives against waiting
    assert d.action == "takeoff"


def _consumer_groups(belief: dict[str, Any], t: float) -> tuple[Group, ...]:
    pc = PlannerConsumer(P, seed=0)
    pc.snapshot = {"t": t, "beliefs": [belief]}
    return pc._groups(t)


def _belief(status: str, **extra: Any) -> dict[str, Any]:
    b = {
        "id": "g1",
        "status": status,
        "status_since_t": 1060.0,
        "last_match_t": 1000.0,
        "dive_since_t": 400.0,
        "candidates": [{"lon": -61.395, "lat": 15.302, "weight": 1.0, "sd_m": 50.0}],
    }
    return b | extra


def test_the_consumer_reads_the_estimators_odds_and_the_dive_clock_of_a_silent_group() -> None:
    (g,) = _consumer_groups(_belief("silent", p_surface=0.2), 1100.0)
    assert g.phase == "surface" and g.elapsed_s == 100.0  # at the surface since the clicks stopped, if at all
    assert g.p_surface == 0.2
    assert g.dive_elapsed_s == 700.0  # else 700 s into the dive that began at 400 s


def test_a_snapshot_without_the_odds_counts_a_silent_group_as_surfaced() -> None:
    (g,) = _consumer_groups(_belief("silent"), 1100.0)
    assert g.p_surface == 1.0
    (g,) = _consumer_groups(_belief("silent", p_surface=float("nan")), 1100.0)
    assert g.p_surface == 1.0
    (g,) = _consumer_groups(_belief("surfaced", p_surface=0.3), 1100.0)
    assert g.p_surface == 1.0  # the estimator judged it surfaced: its status decides
