"""Rollout planner: UAV takeoff / wait / go-to-candidate / go-home, by one-step lookahead on a particle belief.

For each admissible action u the planner rolls out, on every particle b^m of the planning belief, the action
followed by the base policy, and scores the particle mean of g(b^m, u) + J(F(b^m, u)): the time from now until
the UAV is first within the rendezvous radius of the particle's whale while it is at the surface (capped at the
horizon, plus a failure cost). The action with the lowest mean wins (with a small hysteresis).

Base policy (system.md step 10), the same for every particle and blind to which particle is true:
- in flight: orbit the target candidate for `loiter_s`, then the next candidates (nearest first, the target's
  group first), repeating while a return to the moving boat plus the reserve still fits the battery; then home;
- grounded (after landing and a battery swap): take off when a surfacing is detected (surface start +
  `detect_delay_s`) if a rendezvous is still possible in that surfacing (else wait for the next), then fly the
  group's candidates nearest first.

Every flight segment is admitted only if the return from its end (intercepting the boat on its current velocity,
with `return_margin`) plus `reserve_s` and the decision slack (two decision intervals) fits the battery.
Times are seconds relative to the decision (`state.t`); positions ENU metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from rendezvous.core import dive_model
from rendezvous.core.planning_belief import PlanningBelief, sample_belief
from rendezvous.core.planning_paths import (
    Contacts,
    PathBuilder,
    Point,
    Segments,
    contacts,
    earliest_contact,
    first_contact,
    return_s,
)
from rendezvous.core.planning_types import BoatState, Group, PlannerParams, PlanningState, TargetKey

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Action = Literal["takeoff", "wait", "goto", "return"]


@dataclass(frozen=True, slots=True)
class Alternative:
    """One evaluated action: expected time to rendezvous (s, capped + failure cost), share of particles met."""

    action: Action
    target: TargetKey | None
    east: float | None
    north: float | None
    expected_s: float
    p_success: float
    round_trip_s: float | None = None


@dataclass(frozen=True, slots=True)
class PlanDecision:
    """The chosen action, why, and every alternative considered."""

    t: float
    action: Action
    target: TargetKey | None
    east: float | None
    north: float | None
    round_trip_s: float | None
    reason: str
    alternatives: tuple[Alternative, ...]


def slack_s(params: PlannerParams) -> float:
    """Battery kept beyond the reserve so a return decided at the next decision is still in time (s)."""
    return 2.0 * params.decision_interval_s


def climb_s(params: PlannerParams) -> float:
    """Takeoff climb to cruise altitude (s)."""
    return params.cruise_alt_m / params.climb_mps


def round_trip_s(state: PlanningState, target: Point, params: PlannerParams) -> float:
    """Flight time (s) to reach target from the UAV (climbing first if grounded), reach the far side of its orbit
    and return onto the boat (pure pursuit, with the margin)."""
    u = state.uav
    climb = 0.0 if u.airborne else climb_s(params)
    out = math.hypot(target[0] - u.east, target[1] - u.north) / params.speed_mps
    far = 2.0 * params.orbit_radius_m / params.speed_mps  # the orbit may end on its far side
    return climb + out + far + return_s(target, climb + out, state.boat, params)


def battery_ok(state: PlanningState, flight_s: float, params: PlannerParams) -> bool:
    """Whether a flight of flight_s seconds keeps the reserve and the decision slack."""
    return flight_s <= state.uav.remaining_s - params.reserve_s - slack_s(params)


class _Rollout:
    """Evaluates actions on one sampled belief (common random numbers across actions)."""

    def __init__(self, state: PlanningState, groups: tuple[Group, ...], belief: PlanningBelief, p: PlannerParams):
        self.state, self.groups, self.b, self.p = state, groups, belief, p
        self.keys: list[TargetKey] = [(g.id, i) for g in groups for i in range(len(g.candidates))]
        self.pos: dict[TargetKey, Point] = {
            (g.id, i): (c.east, c.north) for g in groups for i, c in enumerate(g.candidates)
        }
        self.gidx = {g.id: j for j, g in enumerate(groups)}
        self._tours: dict[tuple[int, int], tuple[Segments, float, float]] = {}
        self._orders: dict[int, list[TargetKey]] = {}
        self._free_cache: dict[int, tuple[FloatArray, FloatArray, FloatArray]] = {}
        self._contacts_cache: dict[tuple[int, int], tuple[NDArray[np.bool_], Contacts | None]] = {}

    def _planning_reserve(self) -> PlannerParams:
        return replace(self.p, reserve_s=self.p.reserve_s + slack_s(self.p))

    def _order(self, start: Point, keys: list[TargetKey]) -> list[TargetKey]:
        out, left, here = [], list(keys), start
        while left:
            nxt = min(left, key=lambda k: (self.pos[k][0] - here[0]) ** 2 + (self.pos[k][1] - here[1]) ** 2)
            out.append(nxt)
            left.remove(nxt)
            here = self.pos[nxt]
        return out

    def _tour(self, pb: PathBuilder, first: list[TargetKey], pool: list[TargetKey], loiter_first: float) -> None:
        """Orbit `first` then `pool` (nearest first), then cycle over every candidate, then go home."""
        start = self.pos[first[-1]] if first else pb.pos
        seq = first + self._order(start, [k for k in pool if k not in first])
        for cycle in range(self.p.max_cycles):
            if cycle > 0:
                seq = self._order(pb.pos, list(self.keys))
            for i, key in enumerate(seq):
                dur = loiter_first if (cycle == 0 and i == 0 and first) else self.p.loiter_s
                if not pb.orbit(self.pos[key], dur):
                    pb.go_home()
                    return
        pb.go_home()

    def _base_order(self, j: int) -> list[TargetKey]:
        """Group j's candidates nearest the boat first: base tour i starts at the i-th (cached)."""
        if j not in self._orders:
            home = (self.state.boat.east, self.state.boat.north)
            self._orders[j] = self._order(home, [k for k in self.keys if k[0] == self.groups[j].id])
        return self._orders[j]

    def _n_tours(self, j: int) -> int:
        return min(len(self._base_order(j)), self.p.base_flights)

    def _base_tour(self, j: int, i: int) -> tuple[Segments, float, float]:
        """Reactive relaunch tour i of group j from the boat, starting at its i-th candidate (nearest first), then
        the next ones: (segments, first arrival s, flight s). Flight i of the base policy flies tour i. Built on
        first use and cached."""
        if (j, i) not in self._tours:
            s = self.state
            still = BoatState(s.boat.east, s.boat.north)
            home = (s.boat.east, s.boat.north)
            keys = self._base_order(j)
            pb = PathBuilder(self._planning_reserve(), still, 0.0, home, s.battery_s)
            pb.hover(climb_s(self.p))
            arrival = climb_s(self.p) + math.dist(home, self.pos[keys[i]]) / self.p.speed_mps
            self._tour(pb, [keys[i]], keys[i:] + keys[:i], self.p.loiter_s)
            self._tours[j, i] = (pb.segments(), arrival, pb.t)
        return self._tours[j, i]

    def _base_chain(self, j: int, rows: IntArray, ready: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The grounded base policy for rows of group j, ready to launch at `ready` (s): (first contact s or inf,
        flights launched, first launch s or inf)."""
        b, p, n_tours = self.b, self.p, self._n_tours(j)
        met = np.full(rows.size, np.inf)
        launches = np.zeros(rows.size)
        first = np.full(rows.size, np.inf)
        live = np.arange(rows.size)
        for i in range(p.base_flights):
            if live.size == 0 or not n_tours:
                break
            bseg, arrival, flight = self._base_tour(j, i % n_tours)
            r = rows[live]
            lk = np.maximum(ready[live][:, None], b.detect[r])
            ok = lk + arrival < b.ends[r]
            anyk = ok.any(axis=1)
            live, r, lk, ok = live[anyk], r[anyk], lk[anyk], ok[anyk]
            if live.size == 0 or bseg.t0.size == 0:
                break
            launch = lk[np.arange(live.size), ok.argmax(axis=1)]
            if i == 0:
                first[live] = launch
            # a relaunch flies the tour on a belief as fresh as today's: the geometry does not depend on the
            # launch time, so it is computed once per tour and decision (_tour_contacts); only the windows shift
            c = self._tour_contacts(j, i % n_tours, r - j * b.m)
            hit = earliest_contact(c, b.starts[r], b.ends[r], launch)
            met[live] = hit
            launches[live] += 1.0
            miss = ~np.isfinite(hit)
            live = live[miss]
            ready = ready.copy()
            ready[live] = launch[miss] + flight + p.swap_s
        return met, launches, first

    def _tour_contacts(self, j: int, i: int, rows: IntArray) -> Contacts:
        """Where base tour i of group j comes within the radius of the group's particles `rows` (increasing, the
        group's own numbering). Cached per tour; later relaunches are computed only for the particles asked for,
        being needed by few (those the earlier flights missed)."""
        m = self.b.m
        if (j, i) not in self._contacts_cache:
            self._contacts_cache[j, i] = (np.zeros(m, dtype=bool), None)
        done, have = self._contacts_cache[j, i]
        # the first flight is asked for by nearly every particle: all at once
        missing = np.arange(m) if i == 0 and not done.any() else rows[~done[rows]]
        if missing.size or have is None:
            at = j * m + missing
            seg = self._base_tour(j, i)[0]
            new = contacts(seg, self.b.whale[at], self.b.whale_v[at], self.p.rendezvous_radius_m).renumbered(missing, m)
            have = new if have is None else have.union(new)
            done[missing] = True
            self._contacts_cache[j, i] = (done, have)
        return have.subset(rows)

    def _free(self, j: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The base chain of group j with no readiness constraint, computed once per decision: any alternative
        ready before a row's first launch gets exactly this outcome for that row."""
        if j not in self._free_cache:
            rows = np.arange(j * self.b.m, (j + 1) * self.b.m)
            self._free_cache[j] = self._base_chain(j, rows, np.full(rows.size, -np.inf))
        return self._free_cache[j]

    def cost(self, seg: Segments | None, ready_s: float, takeoff: bool = False) -> tuple[float, float]:
        """(mean cost s, share met within the horizon) of flying seg now (a new flight if `takeoff`), then the
        grounded base from ready_s. Cost = time to rendezvous + `flight_cost_s` per flight launched on the way."""
        b, p = self.b, self.p
        n = b.whale.shape[0]
        met = np.full(n, np.inf)
        launches = np.full(n, 1.0 if takeoff else 0.0)
        if seg is not None and seg.t0.size:
            met = first_contact(seg, b.whale, b.whale_v, b.starts, b.ends, p.rendezvous_radius_m)
        for j in range(b.n_groups):
            rows = np.arange(j * b.m, (j + 1) * b.m)
            f_met, f_launch, f_first = self._free(j)
            need = ~np.isfinite(met[rows])
            reuse = need & (f_first >= ready_s)
            met[rows[reuse]] = f_met[reuse]
            launches[rows[reuse]] += f_launch[reuse]
            redo = np.flatnonzero(need & ~reuse)
            if redo.size:
                r_met, r_launch, _ = self._base_chain(j, rows[redo], np.full(redo.size, ready_s))
                met[rows[redo]] = r_met
                launches[rows[redo]] += r_launch
        grid = met.reshape(b.n_groups, b.m)
        best = grid.argmin(axis=0)
        cols = np.arange(b.m)
        per = grid[best, cols]
        flights = launches.reshape(b.n_groups, b.m)[best, cols]
        inside = per <= p.horizon_s
        cost = np.where(inside, per, p.horizon_s + p.fail_cost_s) + p.flight_cost_s * flights
        return float(cost.mean()), float(inside.mean())

    def fly(self, key: TargetKey | None, takeoff: bool) -> tuple[Segments, float]:
        """Path of `goto key` (or going home when key is None) from the UAV now, and its landing time (s)."""
        s, p = self.state, self.p
        start = (s.boat.east, s.boat.north) if takeoff else (s.uav.east, s.uav.north)
        pb = PathBuilder(self._planning_reserve(), s.boat, 0.0, start, s.uav.remaining_s)
        if takeoff:
            pb.hover(climb_s(p))
        if key is None:
            pb.go_home()
        else:
            loiter = p.loiter_s - (s.loitered_s if s.current == key else 0.0)
            pool = [k for k in self.keys if k[0] == key[0]] + [k for k in self.keys if k[0] != key[0]]
            pool = [k for k in pool if k not in s.visited] or pool
            self._tour(pb, [key], pool, max(loiter, 1.0))
        landed = pb.landed_t if pb.landed_t is not None else pb.t
        return pb.segments(), landed


def eligible_targets(state: PlanningState, groups: tuple[Group, ...]) -> list[TargetKey]:
    """Candidates not yet orbited in this flight (all of them again once every one has been)."""
    keys = [(g.id, i) for g in groups for i in range(len(g.candidates))]
    left = [k for k in keys if k not in state.visited]
    return left or keys


def decide(
    state: PlanningState,
    params: PlannerParams,
    rng: np.random.Generator,
    dive: dive_model.DiveParams = dive_model.DEFAULT,
) -> PlanDecision:
    """Choose the UAV action at state.t (see the module docstring)."""
    groups = tuple(g for g in state.groups if g.candidates)
    u = state.uav
    if not groups:
        act: Action = "return" if u.airborne else "wait"
        return PlanDecision(state.t, act, None, None, None, None, "no belief to fly to", ())
    swept = np.array([(ts - state.t, e, n) for ts, e, n in state.swept], dtype=np.float64).reshape(-1, 3)
    if not u.airborne and u.ready_in_s > 0.0:
        # nothing can launch before the swap ends, so waiting is the only action: no rollout to score it
        why = f"battery swap in progress: ready in {u.ready_in_s:.0f} s"
        return PlanDecision(state.t, "wait", None, None, None, None, why, ())
    if not u.airborne and _nothing_soon(groups, state, params, dive):
        why = "wait: no surfacing likely within one battery"
        return PlanDecision(state.t, "wait", None, None, None, None, why, ())
    ro = _Rollout(state, groups, sample_belief(groups, params, rng, dive, swept=swept), params)
    alts: list[Alternative] = []
    if u.airborne:
        seg, landed = ro.fly(None, takeoff=False)
        alts.append(
            Alternative("return", None, state.boat.east, state.boat.north, *ro.cost(seg, landed + params.swap_s))
        )
    else:
        alts.append(Alternative("wait", None, None, None, *ro.cost(None, params.decision_interval_s)))
    for key in eligible_targets(state, groups):
        pos = ro.pos[key]
        trip = round_trip_s(state, pos, params)
        if not battery_ok(state, trip, params):
            continue
        seg, landed = ro.fly(key, takeoff=not u.airborne)
        mean, share = ro.cost(seg, landed + params.swap_s, takeoff=not u.airborne)
        alts.append(Alternative("goto" if u.airborne else "takeoff", key, pos[0], pos[1], mean, share, trip))
    return _choose(state, params, alts)


def _nothing_soon(
    groups: tuple[Group, ...], state: PlanningState, p: PlannerParams, dive: dive_model.DiveParams
) -> bool:
    """Grounded shortcut: every group is unlikely (< 2 %) to be at the surface, or to surface, within one battery's
    flight: diving, or silent in what is most likely a pause in its dive (`Group.p_surface`)."""
    horizon = state.battery_s + state.uav.ready_in_s

    def p_soon(g: Group) -> float:
        up = g.p_surface if g.phase == "surface" else 0.0
        if up >= 1.0:
            return 1.0
        elapsed = g.dive_elapsed_s if g.phase == "surface" else g.elapsed_s
        return up + (1.0 - up) * float(dive_model.prob_transition_within("dive", elapsed, horizon, dive))

    return all(p_soon(g) < 0.02 for g in groups)


def _choose(state: PlanningState, params: PlannerParams, alts: list[Alternative]) -> PlanDecision:
    base = alts[0]  # return (airborne) or wait (grounded)
    flights = alts[1:]
    home_s = return_s((state.uav.east, state.uav.north), 0.0, state.boat, params)
    if state.uav.airborne and not battery_ok(state, home_s, params):
        return _decision(state, base, alts, f"battery: {state.uav.remaining_s:.0f} s left, return needs {home_s:.0f} s")
    if not flights:
        return _decision(state, base, alts, "no candidate within a round trip")
    best = min(flights, key=lambda a: a.expected_s)
    kept = ""
    if state.uav.airborne and state.current is not None:
        cur = next((a for a in flights if a.target == state.current), None)
        if cur is not None and best.expected_s > cur.expected_s - _switch_margin(params, cur):
            if best is not cur:
                kept = f"; kept on its target: another must gain > {_switch_margin(params, cur):.0f} s"
            best = cur
    # grounded, a takeoff must beat waiting by takeoff_gain_s. Airborne, going home is a change of plan like a new
    # target: it must beat flying on by the same margin (a tie - a whale the belief says is met now is met by
    # every action - keeps flying, since going home would leave it)
    if state.uav.airborne:
        fly = base.expected_s >= best.expected_s - _switch_margin(params, best)
    else:
        fly = best.expected_s < base.expected_s - params.takeoff_gain_s
    if fly:
        why = (f"{best.action} {best.target[0]}#{best.target[1]}" if best.target else best.action) + (
            f": E[T]={best.expected_s:.0f} s, met {best.p_success:.0%} vs {base.action} {base.expected_s:.0f} s"
        )
        if state.uav.airborne and base.expected_s < best.expected_s:
            kept += f"; going home must gain > {_switch_margin(params, best):.0f} s to change the plan"
        return _decision(state, best, alts, why + kept)
    return _decision(
        state, base, alts, f"{base.action}: E[T]={base.expected_s:.0f} s, best flight {best.expected_s:.0f} s"
    )


def _switch_margin(params: PlannerParams, current: Alternative) -> float:
    """How much (s) another action must beat flying on to `current`: rollout noise grows with its expected time."""
    return params.switch_gain_s + params.switch_gain_frac * current.expected_s


def _decision(state: PlanningState, a: Alternative, alts: list[Alternative], reason: str) -> PlanDecision:
    return PlanDecision(state.t, a.action, a.target, a.east, a.north, a.round_trip_s, reason, tuple(alts))
