"""The planner in the pipeline: belief snapshots, boat fixes and UAV telemetry in, `proposal` events out.

Deterministic per seed: time comes only from event `t`, randomness from one Generator seeded at construction.
At most one decision per `decision_interval_s`; a proposal is emitted only when the decision changes what the UAV
should be doing (take off, a new or moved target, return), never for "keep going" or "wait".
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from rendezvous.app.dive_clock import surface_odds
from rendezvous.app.pipeline_types import Emission, StoredEvent
from rendezvous.contracts.proposals import BeliefRef, DecisionKind, Proposal, ProposalAlternative, ProposalCommand
from rendezvous.core import dive_model, safety
from rendezvous.core.geo import LocalFrame
from rendezvous.core.planner import PlanDecision, decide, slack_s
from rendezvous.core.planning_types import (
    READY_BATTERY_FRAC,
    BoatState,
    Candidate,
    Group,
    PlannerParams,
    PlanningState,
    TargetKey,
    UavState,
)

SWEPT_EVERY_S = 10.0
SWEPT_KEEP_S = 1800.0
NEAR_LOITER_M = 60.0
TARGET_MOVED_M = 100.0
SAME_TARGET_M = 150.0
OWN_POINT = ""  # the group id of a current target that is an operator's point near no candidate


@dataclass
class _Uav:
    t: float = -math.inf
    east: float = 0.0
    north: float = 0.0
    alt_m: float = 0.0
    airborne: bool = False
    remaining_s: float = 0.0
    landed_t: float | None = None


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class PlannerConsumer:
    """Pipeline consumer "planner" emitting `proposal` events (payload: contracts.proposals.Proposal)."""

    name = "planner"
    emits = frozenset({"proposal"})

    def __init__(
        self,
        params: PlannerParams | None = None,
        seed: int = 0,
        dive_params: dive_model.DiveParams | None = None,
    ) -> None:
        self.params = params or PlannerParams()
        self.dive = dive_params or dive_model.DEFAULT
        self.rng = np.random.default_rng(seed)
        self.frame: LocalFrame | None = None
        self.boat: tuple[float, float, float] | None = None  # (t, east, north)
        self.boat_v = (0.0, 0.0)
        self.uav = _Uav(remaining_s=self.params.flight_time_s)
        self.snapshot: dict[str, Any] | None = None
        self.snapshot_seq = 0
        self.last_seen_t: float | None = None
        self.last_decision_t = -math.inf
        self.last_sig: tuple[tuple[str, str], ...] | None = None
        self.last_decision: PlanDecision | None = None
        self.swept: deque[tuple[float, float, float]] = deque()
        self.current: tuple[str, float, float] | None = None  # (group id, east, north) of the target
        self.loitered_s = 0.0
        self.visited: list[tuple[str, float, float]] = []
        self.returning = False
        self.vehicle_returning = False
        self.held = False  # the current target is an operator's, kept until loitered
        self.last: Proposal | None = None
        self.last_withdrawn = False  # the proposal desk withdrew `last` (moot): it no longer waits for an answer
        self.count = 0

    # ------------------------------------------------------------------ events

    def handle(self, event: StoredEvent) -> list[Emission]:
        p = event.payload
        if event.type == "boat_fix":
            self._on_boat(event.t, float(p["lat"]), float(p["lon"]), p.get("sog_mps"), p.get("cog_deg"))
        elif event.type == "uav_telemetry":
            self._on_uav(event.t, p)
        elif event.type == "belief_snapshot":
            self.snapshot, self.snapshot_seq = p, event.seq
        elif event.type == "last_seen_diving":
            self.last_seen_t = event.t
        elif event.type == "uav_command":
            self._on_command(event.t, p)
            return []
        elif event.type == "proposal_resolution":
            if self.last is not None and p.get("id") == self.last.id and p.get("status") == "withdrawn":
                self.last_withdrawn = True
            return []
        elif event.type != "clock":
            return []
        return self._maybe_decide(event.t)

    def _enu(self, lat: float, lon: float) -> tuple[float, float]:
        if self.frame is None:
            self.frame = LocalFrame(lon, lat)
        e, n = self.frame.to_enu(lon, lat)
        return float(e), float(n)

    def _on_boat(self, t: float, lat: float, lon: float, sog: float | None, cog: float | None) -> None:
        e, n = self._enu(lat, lon)
        if sog is not None and cog is not None:
            r = math.radians(float(cog))
            self.boat_v = (float(sog) * math.sin(r), float(sog) * math.cos(r))
        elif self.boat is not None and t - self.boat[0] >= 2.0:
            dt = t - self.boat[0]
            self.boat_v = ((e - self.boat[1]) / dt, (n - self.boat[2]) / dt)
        if self.boat is None or t - self.boat[0] >= 2.0 or (sog is not None and cog is not None):
            self.boat = (t, e, n)

    def _on_uav(self, t: float, p: dict[str, Any]) -> None:
        u = self.uav
        dt = min(max(t - u.t, 0.0), 5.0) if math.isfinite(u.t) else 0.0
        if p.get("lat") is not None and p.get("lon") is not None:
            u.east, u.north = self._enu(float(p["lat"]), float(p["lon"]))
        u.alt_m = float(p.get("alt_m") or 0.0)
        landed = p.get("landed")
        airborne = landed in ("in_air", "taking_off", "landing") if landed not in (None, "unknown") else u.alt_m > 1.0
        self.vehicle_returning = airborne and (
            str(p.get("mode") or "").upper() in safety.RETURNING_MODES or landed == "landing"
        )
        if u.airborne and not airborne:
            u.landed_t = t
            self.returning, self.current, self.loitered_s, self.visited = False, None, 0.0, []
            self.held = False
        u.airborne = airborne
        if p.get("remaining_flight_s") is not None:
            u.remaining_s = float(p["remaining_flight_s"])
        elif p.get("battery_pct") is not None:
            u.remaining_s = float(p["battery_pct"]) / 100.0 * self.params.flight_time_s
        u.t = t
        if airborne:
            if not self.swept or t - self.swept[-1][0] >= SWEPT_EVERY_S:
                self.swept.append((t, u.east, u.north))
            while self.swept and t - self.swept[0][0] > SWEPT_KEEP_S:
                self.swept.popleft()
            self._track_loiter(dt)

    def _on_command(self, t: float, p: dict[str, Any]) -> None:
        """A flight command the planner did not propose (an operator's, or the reserve guard's RTL), once the
        vehicle acked it: what the UAV now does is what the planner plans from.

        An operator's go-to or orbit becomes the current target: the candidate near it (within `SAME_TARGET_M`), or
        the operator's own point. No other target is proposed until the UAV has loitered there `loiter_s` (then the
        next candidate, as after the planner's own), so autonomy does not overrule an operator's choice; a return
        is still proposed when the battery calls for it. An RTL or LAND is a return under way: no target proposals
        until the UAV is down or sent out again. An operator's takeoff has no target yet (one is proposed). A STOP
        changes nothing. Commands from proposals and autonomy were assumed when proposed."""
        params = p.get("params") or {}
        if p.get("stage") != "acked" or params.get("final") != "yes" or p.get("origin") not in ("operator", "safety"):
            return
        kind = p.get("kind")
        if kind in ("rtl", "land"):
            self.returning, self.current, self.loitered_s, self.held = True, None, 0.0, False
            return
        if kind == "takeoff" and p.get("origin") == "operator":
            self.current, self.loitered_s, self.held = None, 0.0, False  # not the target of a takeoff proposal
            return
        if kind not in ("goto", "orbit") or not _finite(params.get("lat")) or not _finite(params.get("lon")):
            return
        e, n = self._enu(float(params["lat"]), float(params["lon"]))
        groups = self._groups(t)
        key = self._candidate_near(groups, e, n, SAME_TARGET_M)
        if key is None or self._key_near(groups, self.current) != key:
            self.loitered_s = 0.0
        self.returning, self.held = False, True
        self.current = (OWN_POINT if key is None else key[0], e, n)

    def _track_loiter(self, dt: float) -> None:
        if self.current is None:
            return
        _gid, ce, cn = self.current
        if math.hypot(self.uav.east - ce, self.uav.north - cn) <= self.params.orbit_radius_m + NEAR_LOITER_M:
            self.loitered_s += dt
        if self.loitered_s >= self.params.loiter_s:
            self.visited.append(self.current)
            self.current, self.loitered_s, self.held = None, 0.0, False

    # ------------------------------------------------------------------ decisions

    def _groups(self, t: float) -> tuple[Group, ...]:
        out: list[Group] = []
        for b in (self.snapshot or {}).get("beliefs", []):
            cands = []
            for c in b.get("candidates", []):
                e, n = self._enu(float(c["lat"]), float(c["lon"]))
                cands.append(Candidate(e, n, float(c.get("weight", 1.0)), float(c.get("sd_m") or 0.0)))
            if not cands:
                continue
            status = str(b.get("status", "vocal"))
            clocks = (b.get("status_since_t"), b.get("last_match_t"), t, self.last_seen_t, b.get("dive_since_t"))
            phase, since, _ = dive_model.phase_start(status, *clocks)
            # a silent group may be pausing in its dive: the estimator's odds it is at the surface, and where its dive
            # stands if not (as if it still clicked). A snapshot without the odds (an older log) counts as surfaced.
            odds = surface_odds(b)
            p_up = 1.0 if odds is None else odds
            dive_since = dive_model.phase_start("vocal", *clocks)[1] if status == "silent" else since
            gid = str(b.get("id", f"g{len(out)}"))
            out.append(Group(gid, phase, max(t - since, 0.0), tuple(cands), p_up, max(t - dive_since, 0.0)))
        return tuple(out)

    def _key_near(self, groups: tuple[Group, ...], ref: tuple[str, float, float] | None) -> TargetKey | None:
        if ref is None:
            return None
        gid, e0, n0 = ref
        return self._candidate_near(tuple(g for g in groups if g.id == gid), e0, n0, SAME_TARGET_M * 2)

    @staticmethod
    def _candidate_near(groups: tuple[Group, ...], east: float, north: float, within_m: float) -> TargetKey | None:
        """The (group, candidate) of `groups` nearest (east, north), if within `within_m` (ENU m)."""
        best: tuple[float, TargetKey] | None = None
        for g in groups:
            for i, c in enumerate(g.candidates):
                d = math.hypot(c.east - east, c.north - north)
                if d <= within_m and (best is None or d < best[0]):
                    best = (d, (g.id, i))
        return best[1] if best else None

    def state(self, t: float) -> PlanningState | None:
        """The planning state at t, or None before the first snapshot and boat fix."""
        if self.snapshot is None or self.boat is None:
            return None
        groups = self._groups(t)
        u = self.uav
        full = u.remaining_s >= READY_BATTERY_FRAC * self.params.flight_time_s
        ready_in = 0.0
        if not u.airborne and not full:
            since = t - u.landed_t if u.landed_t is not None else 0.0
            ready_in = max(self.params.swap_s - since, 1.0)
        pos = (u.east, u.north) if u.airborne else (self.boat[1], self.boat[2])
        visited = frozenset(k for k in (self._key_near(groups, v) for v in self.visited) if k is not None)
        current = self._key_near(groups, self.current)
        return PlanningState(
            t=t,
            groups=groups,
            uav=UavState(pos[0], pos[1], u.airborne, u.remaining_s, ready_in, u.alt_m),
            boat=BoatState(self.boat[1], self.boat[2], *self.boat_v),
            battery_s=self.params.flight_time_s,
            visited=visited,
            current=current,
            loitered_s=self.loitered_s if current is not None else 0.0,
            swept=tuple(self.swept),
        )

    def _signature(self) -> tuple[tuple[str, str], ...] | None:
        """What a grounded decision reacts to at once: the groups, their statuses and a fresh battery (None when
        airborne)."""
        if self.uav.airborne:
            return None
        ready = str(self.uav.remaining_s >= READY_BATTERY_FRAC * self.params.flight_time_s)
        beliefs = (self.snapshot or {}).get("beliefs", [])
        return (("battery", ready), *((str(b.get("id")), str(b.get("status"))) for b in beliefs))

    def _maybe_decide(self, t: float) -> list[Emission]:
        if t - self.last_decision_t < self.params.decision_interval_s:
            return []
        sig = self._signature()
        if (
            sig is not None
            and sig == self.last_sig
            and t - self.last_decision_t < self.params.quiet_decision_interval_s
        ):
            return []  # grounded and nothing surfaced or appeared since the last decision
        st = self.state(t)
        if st is None:
            return []
        self.last_decision_t, self.last_sig = t, sig
        if self.returning and st.uav.airborne and (self.vehicle_returning or self._last_live(t)):
            return []  # a return, once under way, is kept until the UAV is on the deck
        d = self._blind(st) or decide(st, self.params, self.rng, self.dive)
        self.last_decision = d
        kind = self._wanted_kind(st, d)
        if kind is None:
            return []
        prop = self._proposal(st, d, kind)
        self.last, self.last_withdrawn = prop, False
        if kind == "return":
            self.returning = True
        elif d.target is not None and d.east is not None and d.north is not None:
            if self.current is None or self._key_near(st.groups, self.current) != d.target:
                self.loitered_s = 0.0
            self.current = (d.target[0], d.east, d.north)
        return [Emission("proposal", t, prop.model_dump(mode="json"))]

    def _last_live(self, t: float) -> bool:
        """The last proposal still waits for an answer: not expired, not withdrawn. (A rejected one stays live to its
        expiry, so the same advice is not offered again at once; an approved one is being flown.)"""
        return self.last is not None and self.last.is_live(t) and not self.last_withdrawn

    def _blind(self, st: PlanningState) -> PlanDecision | None:
        """The decision when there is nothing to plan on, else None: the UAV grounded off the deck (it came down at
        sea), or beliefs older than `max_belief_age_s` (the input stopped: a recorded encounter that ended, a dead
        sensor link). Then no flight is proposed, and an airborne UAV is sent home."""
        age = st.t - float((self.snapshot or {}).get("t", st.t))
        off_deck = math.hypot(self.uav.east - st.boat.east, self.uav.north - st.boat.north)
        if not st.uav.airborne and math.isfinite(self.uav.t) and off_deck > self.limits().deck_m:
            why = f"the UAV is down {off_deck:.0f} m from the boat, off the deck: no takeoff"
        elif age > self.params.max_belief_age_s:
            why = f"the beliefs are {age:.0f} s old (no acoustic batch or clock since): nothing to fly to"
        else:
            return None
        return PlanDecision(st.t, "return" if st.uav.airborne else "wait", None, None, None, None, why, ())

    def _wanted_kind(self, st: PlanningState, d: PlanDecision) -> DecisionKind | None:
        """Which proposal (if any) the decision calls for, given what was already proposed."""
        live = self._last_live(st.t)
        if d.action == "takeoff" and not st.uav.airborne and d.east is not None and d.north is not None:
            if live and self.last is not None and self.last.kind == "takeoff" and self.current is not None:
                if math.hypot(self.current[1] - d.east, self.current[2] - d.north) <= SAME_TARGET_M:
                    return None
            return "takeoff"
        if d.action == "goto" and st.uav.airborne and d.east is not None and d.north is not None:
            if self.held:
                return None  # the operator's choice, until loitered
            if self.current is None or self._key_near(st.groups, self.current) != d.target:
                return "target"
            moved = math.hypot(self.current[1] - d.east, self.current[2] - d.north)
            return "target" if moved > TARGET_MOVED_M else None
        if d.action == "return" and st.uav.airborne:
            return "return" if not (self.returning and (live or self.vehicle_returning)) else None
        return None

    def limits(self) -> safety.Limits:
        """The check point's limits as this planner assumes them (same reserve, speeds and altitudes)."""
        p = self.params
        return safety.Limits(
            reserve_s=p.reserve_s,
            cruise_mps=p.speed_mps,
            climb_mps=p.climb_mps,
            descent_mps=p.descent_mps,
            return_alt_m=p.cruise_alt_m,
            min_flight_s=min(60.0, 0.2 * p.flight_time_s),
        )

    def _dwell_s(self, st: PlanningState, d: PlanDecision) -> float:
        """The longest orbit time, up to `loiter_s`, that the check point will still accept (s, to 0.1 s below):
        its own mission estimate (core.safety) of the orbit with that dwell, plus the reserve and the decision
        slack, within the battery left. A dwell costs more than itself, since the boat steams on meanwhile and
        the way back grows; the estimate grows with the dwell, so the longest dwell is found by bisection."""
        p = self.params
        assert d.east is not None and d.north is not None
        lon, lat = self._lonlat(d.east, d.north)
        ulon, ulat = self._lonlat(st.uav.east, st.uav.north)
        blon, blat = self._lonlat(st.boat.east, st.boat.north)
        uav = safety.UavState(
            ulat, ulon, st.uav.alt_m if st.uav.airborne else 0.0, None, st.uav.remaining_s, True, True
        )
        boat = safety.BoatState(blat, blon, st.boat.v_east, st.boat.v_north)
        limits, budget = self.limits(), st.uav.remaining_s - p.reserve_s - slack_s(p)

        def fits(dwell: float) -> bool:
            target = safety.Target(lat, lon, p.cruise_alt_m, p.orbit_radius_m, dwell)
            return safety.mission_time_s(target, uav, boat, limits) <= budget

        if fits(p.loiter_s):
            return p.loiter_s
        lo, hi = 0.0, p.loiter_s
        if not fits(lo):
            return 0.0
        while hi - lo > 0.05:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if fits(mid) else (lo, mid)
        return math.floor(lo * 10.0) / 10.0

    def _lonlat(self, e: float, n: float) -> tuple[float, float]:
        assert self.frame is not None
        lon, lat = self.frame.to_lonlat(e, n)
        return float(lon), float(lat)

    def _proposal(self, st: PlanningState, d: PlanDecision, kind: DecisionKind) -> Proposal:
        """The proposal payload for decision d."""
        p = self.params
        self.count += 1
        if kind == "return":
            lon, lat = self._lonlat(st.boat.east, st.boat.north)
            cmds = [ProposalCommand(kind="rtl", lat=lat, lon=lon, follow_boat=True)]
        else:
            assert d.east is not None and d.north is not None
            lon, lat = self._lonlat(d.east, d.north)
            cmds = [
                ProposalCommand(kind="goto", lat=lat, lon=lon, alt_m=p.cruise_alt_m),
                ProposalCommand(
                    kind="orbit",
                    lat=lat,
                    lon=lon,
                    alt_m=p.cruise_alt_m,
                    radius_m=p.orbit_radius_m,
                    duration_s=self._dwell_s(st, d),
                ),
            ]
            if kind == "takeoff":
                cmds.insert(0, ProposalCommand(kind="takeoff", alt_m=p.cruise_alt_m))
        alts = []
        chosen_found = False
        for a in d.alternatives:
            alon, alat = self._lonlat(a.east, a.north) if a.east is not None and a.north is not None else (None, None)
            chosen = not chosen_found and a.action == d.action and a.target == d.target
            chosen_found |= chosen
            alts.append(
                ProposalAlternative(
                    action=a.action,
                    group_id=a.target[0] if a.target else None,
                    candidate=a.target[1] if a.target else None,
                    lat=alat,
                    lon=alon,
                    expected_time_to_rendezvous_s=a.expected_s,
                    p_rendezvous=a.p_success,
                    round_trip_s=a.round_trip_s,
                    chosen=chosen,
                )
            )
        chosen_alt = next((a for a in alts if a.chosen), None)
        prev = self.last.id if self.last is not None and self._last_live(st.t) else None
        return Proposal(
            id=f"plan-{self.count:05d}",
            kind=kind,
            action="goto" if kind == "target" else kind,
            commands=cmds,
            target_lat=lat,
            target_lon=lon,
            group_id=d.target[0] if d.target and kind != "return" else None,
            candidate=d.target[1] if d.target and kind != "return" else None,
            reason=d.reason[:500] or kind,
            expected_time_to_rendezvous_s=chosen_alt.expected_time_to_rendezvous_s if chosen_alt else 0.0,
            alternatives=alts,
            belief=BeliefRef(t=float((self.snapshot or {}).get("t", st.t)), seq=max(self.snapshot_seq, 0)),
            remaining_flight_s=st.uav.remaining_s,
            round_trip_s=d.round_trip_s,
            reserve_s=p.reserve_s,
            created_t=st.t,
            expires_t=st.t + p.proposal_ttl_s,
            supersedes=prev,
        )

    def view(self) -> dict[str, Any]:
        d = self.last_decision
        return {
            "last_decision": None if d is None else {**asdict(d), "alternatives": [asdict(a) for a in d.alternatives]},
            "last_proposal": None if self.last is None else self.last.model_dump(mode="json"),
            "returning": self.returning,
            "operator_target": self.held,
        }
