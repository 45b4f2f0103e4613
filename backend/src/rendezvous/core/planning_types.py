"""Planner inputs and tunables: the state the rollout planner decides from, in a local ENU frame.

Positions are ENU metres in one local frame chosen by the caller; times are seconds (event time, the caller's
`now`); durations are seconds; speeds m/s. Nothing here reads clocks or files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal


def _f(default: float, unit: str, doc: str, **bounds: float) -> float:
    return field(default=default, metadata={"unit": unit, "doc": doc, **bounds})


def _i(default: int, unit: str, doc: str, **bounds: float) -> int:
    return field(default=default, metadata={"unit": unit, "doc": doc, **bounds})


READY_BATTERY_FRAC = 0.95
"""A grounded UAV whose battery holds at least this share of a full one flies again without a swap."""


@dataclass(frozen=True)
class PlannerParams:
    """Rollout planner tunables (UAV kinematics, battery policy, search pattern, belief size)."""

    flight_time_s: float = _f(600.0, "s", "flight time of a full battery", gt=0.0, le=7200.0)
    n_particles: int = _i(1000, "", "planning belief size M: whale-position samples over all groups", ge=10, le=100_000)
    min_group_particles: int = _i(200, "", "joint particles kept when M is split over many groups", ge=10, le=100_000)
    n_windows: int = _i(3, "", "surface windows sampled per particle", ge=1, le=10)
    decision_interval_s: float = _f(10.0, "s", "at most one decision per this interval", gt=0.0, le=600.0)
    quiet_decision_interval_s: float = _f(
        30.0,
        "s",
        "decision spacing while grounded and no belief changed status (a change decides at once)",
        gt=0.0,
        le=600.0,
    )
    speed_mps: float = _f(10.0, "m/s", "UAV horizontal cruise speed", gt=0.0, le=40.0)
    cruise_alt_m: float = _f(30.0, "m", "UAV flight altitude above the boat", gt=0.0, le=500.0)
    climb_mps: float = _f(3.0, "m/s", "UAV climb rate at takeoff", gt=0.0, le=20.0)
    descent_mps: float = _f(2.0, "m/s", "UAV descent rate when landing", gt=0.0, le=20.0)
    reserve_s: float = _f(
        40.0,
        "s",
        "battery reserve never planned to be spent (the server uses the larger of this and [safety] reserve_s)",
        ge=0.0,
        le=1800.0,
    )
    return_margin: float = _f(0.15, "", "fractional margin on every return-flight estimate", ge=0.0, le=2.0)
    swap_s: float = _f(180.0, "s", "battery swap time after landing", ge=0.0, le=3600.0)
    loiter_s: float = _f(60.0, "s", "time spent orbiting each candidate before the next", gt=0.0, le=1800.0)
    orbit_radius_m: float = _f(100.0, "m", "orbit radius around a candidate (0 = hover)", ge=0.0, le=1000.0)
    orbit_chords: int = _i(8, "", "straight chords modelling one orbit in the rollout", ge=3, le=64)
    rendezvous_radius_m: float = _f(200.0, "m", "UAV-whale horizontal distance that counts as rendezvous", gt=0.0)
    detect_delay_s: float = _f(90.0, "s", "surfacing to its detection by the estimator (base policy)", ge=0.0)
    horizon_s: float = _f(7200.0, "s", "rollout horizon; later rendezvous count as failures", gt=0.0, le=86_400.0)
    fail_cost_s: float = _f(3600.0, "s", "cost added to the horizon for a particle never met", ge=0.0)
    whale_speed_sd_mps: float = _f(0.5, "m/s", "per-axis std of the whale drift velocity per particle", ge=0.0)
    min_sd_m: float = _f(30.0, "m", "floor on a candidate's position std", ge=0.0)
    seen_radius_frac: float = _f(
        0.75, "", "UAV passes within this share of the radius would have seen a whale", ge=0.0, le=1.0
    )
    max_cycles: int = _i(3, "", "tours repeat the candidate list at most this often", ge=1, le=20)
    base_flights: int = _i(3, "", "flights the grounded base policy may make per rollout", ge=1, le=10)
    takeoff_gain_s: float = _f(5.0, "s", "takeoff must beat waiting by this much expected time", ge=0.0)
    flight_cost_s: float = _f(60.0, "s", "cost of launching a flight, in seconds of rendezvous time", ge=0.0)
    switch_gain_s: float = _f(
        10.0, "s", "in flight, a new target or going home must beat flying on to the current one by this much", ge=0.0
    )
    switch_gain_frac: float = _f(
        0.2,
        "",
        "that margin also grows by this share of the current target's expected time (rollout noise grows with it)",
        ge=0.0,
        le=1.0,
    )
    proposal_ttl_s: float = _f(30.0, "s", "proposals expire this long after they are made", gt=0.0, le=3600.0)
    max_belief_age_s: float = _f(
        120.0,
        "s",
        "beliefs older than this at a decision (no batch or clock since) are stale: no flight, the UAV is sent home",
        gt=0.0,
        le=86_400.0,
    )


@dataclass(frozen=True, slots=True)
class Candidate:
    """One belief candidate: mean position (ENU m), weight (sums to 1 in a group), position std (m)."""

    east: float
    north: float
    weight: float
    sd_m: float


@dataclass(frozen=True, slots=True)
class Group:
    """A whale group: dive phase, seconds spent in it so far, candidates.

    A group in the surface phase is there with probability `p_surface` (the estimator's odds for a silence: the end
    of the dive, or a pause in it); otherwise it is still diving, `dive_elapsed_s` into its dive.
    """

    id: str
    phase: Literal["dive", "surface"]
    elapsed_s: float
    candidates: tuple[Candidate, ...]
    p_surface: float = 1.0
    dive_elapsed_s: float = 0.0


@dataclass(frozen=True, slots=True)
class UavState:
    """UAV: ENU position (m), airborne flag, remaining flight time (s), seconds until ready when grounded."""

    east: float
    north: float
    airborne: bool
    remaining_s: float
    ready_in_s: float = 0.0
    alt_m: float = 0.0


@dataclass(frozen=True, slots=True)
class BoatState:
    """Boat: ENU position (m) and velocity (m/s)."""

    east: float
    north: float
    v_east: float = 0.0
    v_north: float = 0.0


TargetKey = tuple[str, int]
"""(group id, candidate index) of a belief candidate."""


@dataclass(frozen=True, slots=True)
class PlanningState:
    """Everything a decision depends on at time `t` (s).

    `battery_s`: a full battery's flight time. `visited`: candidates already orbited for `loiter_s` in this
    flight. `current`: the candidate the UAV is flying to or orbiting; `loitered_s`: how long it has orbited it.
    `swept`: recent airborne UAV positions (t s absolute, east m, north m) where no whale was seen: particles of a
    surfaced group that would have been within the seen radius of one of them after its surfacing are dropped.
    """

    t: float
    groups: tuple[Group, ...]
    uav: UavState
    boat: BoatState
    battery_s: float
    visited: frozenset[TargetKey] = frozenset()
    current: TargetKey | None = None
    loitered_s: float = 0.0
    swept: tuple[tuple[float, float, float], ...] = ()
