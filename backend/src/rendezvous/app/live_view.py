"""The live console state: a reducer over logged events.

It holds what a tablet needs on connect (recent boat track, recent acoustic
bearing pairs, the latest beliefs, UAV state, pending proposals, advice). It
only reflects real events: with no estimator output there are no beliefs.
Dive clocks (app/dive_clock.py) are derived from the latest beliefs on demand
(never during a rebuild), with `dive_params` (the runtime may set the configured
[dive_model]; default: the core defaults). Used on one thread (the websocket
hub's event loop).
"""

from __future__ import annotations

from collections import deque
from typing import Any

from rendezvous.app.dive_clock import dive_clocks
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.core.dive_model import DEFAULT as DEFAULT_DIVE
from rendezvous.core.dive_model import DiveParams

_TRACK_DECIMATE_S = 5.0


class LiveView:
    def __init__(self, track_window_s: float = 7200.0, acoustic_window_s: float = 600.0) -> None:
        self.track_window_s = track_window_s
        self.acoustic_window_s = acoustic_window_s
        self.encounter: dict[str, Any] | None = None
        self.boat_track: deque[list[float]] = deque()
        self.boat: dict[str, Any] | None = None
        self.acoustic: deque[dict[str, Any]] = deque()
        self.beliefs: dict[str, Any] | None = None
        self.uav: dict[str, Any] | None = None
        self.proposals: dict[str, dict[str, Any]] = {}
        self.advice: dict[str, Any] | None = None
        self.statuses: deque[dict[str, Any]] = deque(maxlen=50)
        self.commands: deque[dict[str, Any]] = deque(maxlen=50)
        self.last_seq = 0
        self.last_t: float | None = None
        self.modes: dict[str, str] = {"takeoff": "approve", "target": "approve", "return": "approve"}
        self.uav_track: deque[list[float]] = deque()
        self.safety: dict[str, Any] = {}  # the check point's limits (set by the runtime from settings)
        self.autonomy_suspended: dict[str, Any] | None = None
        self.safety_return: dict[str, Any] | None = None  # the reserve guard's RTL of this flight (until landed)
        self.dive_params: DiveParams = DEFAULT_DIVE
        self.last_seen_t: float | None = None  # the crew's latest "last seen diving" sighting
        self._dive: tuple[Any, list[dict[str, Any]]] = (None, [])

    def apply(self, ev: StoredEvent) -> None:
        """Fold one event into the view."""
        self.last_seq = max(self.last_seq, ev.seq)
        self.last_t = ev.t if self.last_t is None else max(self.last_t, ev.t)
        if self.encounter is None or self.encounter.get("name") != ev.encounter:
            self.encounter = {"name": ev.encounter, "started_t": ev.t}
        handler = getattr(self, f"_on_{ev.type}", None)
        if handler is not None:
            handler(ev)
        self._expire(ev.t)

    def _on_boat_fix(self, ev: StoredEvent) -> None:
        p = ev.payload
        self.boat = {k: p.get(k) for k in ("t", "lat", "lon", "heading_deg", "cog_deg", "sog_mps")}
        if not self.boat_track or ev.t - self.boat_track[-1][0] >= _TRACK_DECIMATE_S:
            self.boat_track.append([ev.t, p["lon"], p["lat"]])
        while self.boat_track and ev.t - self.boat_track[0][0] > self.track_window_s:
            self.boat_track.popleft()

    def _on_acoustic_aoa_batch(self, ev: StoredEvent) -> None:
        self.acoustic.append(acoustic_fan(ev))
        while self.acoustic and ev.t - self.acoustic[0]["t"] > self.acoustic_window_s:
            self.acoustic.popleft()

    def _on_belief_snapshot(self, ev: StoredEvent) -> None:
        self.beliefs = ev.payload

    def _on_last_seen_diving(self, ev: StoredEvent) -> None:
        self.last_seen_t = ev.t

    def dive_clocks(self) -> list[dict[str, Any]]:
        """Dive clocks of the latest beliefs (computed once per snapshot)."""
        if self._dive[0] is not self.beliefs:
            self._dive = (self.beliefs, dive_clocks(self.beliefs, self.dive_params, self.last_seen_t))
        return self._dive[1]

    def _on_belief_status(self, ev: StoredEvent) -> None:
        self.statuses.append(ev.payload)

    def _on_maneuver_advice(self, ev: StoredEvent) -> None:
        self.advice = ev.payload

    def _on_uav_telemetry(self, ev: StoredEvent) -> None:
        p = ev.payload
        self.uav = {**(self.uav or {}), **{k: v for k, v in p.items() if v is not None}}
        if p.get("landed") == "on_ground":
            self.safety_return = None
        if p.get("lat") is not None and p.get("lon") is not None and p.get("landed") not in ("on_ground", None):
            if not self.uav_track or ev.t - self.uav_track[-1][0] >= 1.0:
                self.uav_track.append([ev.t, p["lon"], p["lat"], p.get("alt_m") or 0.0])
        while self.uav_track and ev.t - self.uav_track[0][0] > self.track_window_s:
            self.uav_track.popleft()

    def _on_uav_command(self, ev: StoredEvent) -> None:
        if ev.payload.get("kind") != "set_home":  # the home following the boat would crowd out the flight commands
            self.commands.append(ev.payload)

    def _on_proposal(self, ev: StoredEvent) -> None:
        pid = str(ev.payload.get("id", ev.seq))
        self.proposals[pid] = {**ev.payload, "seq": ev.seq, "status": "pending"}
        old = ev.payload.get("supersedes")
        if old and old in self.proposals and self.proposals[old]["status"] == "pending":
            self.proposals[old] = {**self.proposals[old], "status": "superseded", "superseded_by": pid}
        while len(self.proposals) > 500:  # keep the recent history; the log has all of it
            self.proposals.pop(next(iter(self.proposals)))

    def _on_operator_action(self, ev: StoredEvent) -> None:
        p = ev.payload
        detail = p.get("detail") or {}
        if p.get("action") == "set_mode" and detail.get("kind") in self.modes:
            self.modes[detail["kind"]] = str(detail.get("mode"))
        elif p.get("action") == "autonomy_suspended":
            self.autonomy_suspended = {"t": ev.t, **detail}
        elif p.get("action") == "autonomy_resumed":
            self.autonomy_suspended = None
        elif p.get("action") == "safety_return":
            self.safety_return = {"t": ev.t, **detail}

    def _expire(self, t: float) -> None:
        """Pending proposals whose expiry has passed (in event time) are expired: they can no longer be approved."""
        for pid, p in self.proposals.items():
            if p.get("status") == "pending" and p.get("expires_t") is not None and t >= float(p["expires_t"]):
                self.proposals[pid] = {**p, "status": "expired"}

    def _on_proposal_resolution(self, ev: StoredEvent) -> None:
        pid = str(ev.payload.get("id"))
        if pid in self.proposals:
            self.proposals[pid] = {**self.proposals[pid], **ev.payload}

    def snapshot_state(self, health: dict[str, Any]) -> dict[str, Any]:
        """The full state for a (re)connecting client (JSON data)."""
        return {
            "encounter": self.encounter,
            "boat_track": list(self.boat_track),
            "boat": self.boat,
            "acoustic": list(self.acoustic),
            "beliefs": self.beliefs,
            "dive_clocks": self.dive_clocks(),
            "uav": self.uav,
            "uav_track": list(self.uav_track),
            "safety": self.safety,
            "proposals": [p for p in self.proposals.values() if p.get("status") == "pending"],
            "recent_proposals": [p for p in list(self.proposals.values())[-20:] if p.get("status") != "pending"],
            "advice": self.advice,
            "modes": dict(self.modes),
            "autonomy_suspended": self.autonomy_suspended,
            "safety_return": self.safety_return,
            "statuses": list(self.statuses),
            "commands": list(self.commands),
            "health": health,
        }


def acoustic_fan(ev: StoredEvent) -> dict[str, Any]:
    """An acoustic batch as drawable mirror pairs: [[b1, b2, std, amp], ...] from the array position."""
    p = ev.payload
    h = float(p["array"]["heading_deg"])
    bearings = [
        [(h + d["angle_deg"]) % 360.0, (h - d["angle_deg"]) % 360.0, d.get("std_deg"), d.get("amplitude_db")]
        for d in p.get("detections", [])
    ]
    return {"seq": ev.seq, "t": ev.t, "array": p["array"], "bearings": bearings}
