"""The single check point every UAV command passes, whoever asked for it.

Order of checks: who may ask (an operator with an operator token; an approved
proposal; or the planner itself when the operator has set that decision kind to
autonomous and no pilot takeover is pending), then the vehicle link, then the
safety limits (`core.safety`: battery reserve for the way back to the moving
boat, operating area, altitude), and only then the vehicle. Every outcome is a
`uav_command` event in the log, refusals included, with the reason.
"""

from __future__ import annotations

import itertools
import math
import threading
from typing import Any, Protocol

from rendezvous.contracts.api import CommandOutcome
from rendezvous.contracts.events import UavCommandRecord
from rendezvous.core import safety

#: Which operator decision kind governs each UAV command kind.
DECISION_OF = {"takeoff": "takeoff", "goto": "target", "orbit": "target", "rtl": "return", "land": "return"}


class Vehicle(Protocol):
    """What the check point needs from a UAV link (the MAVLink bridge)."""

    def execute(
        self, kind: str, params: dict[str, Any], *, origin: str = "operator", command_id: str | None = None
    ) -> Any:
        """Send the command and wait for the autopilot's answer."""
        ...

    def state(self) -> dict[str, Any]: ...


def limits_from_settings(cfg: Any) -> safety.Limits:
    """core.safety.Limits from the [safety] settings section."""
    area = safety.OperatingArea(
        centre_lat=cfg.area_centre_lat,
        centre_lon=cfg.area_centre_lon,
        radius_m=cfg.area_radius_m,
        polygon=tuple((float(p[0]), float(p[1])) for p in cfg.area_polygon),
    )
    return safety.Limits(
        reserve_s=cfg.reserve_s,
        cruise_mps=cfg.cruise_mps,
        climb_mps=cfg.climb_mps,
        descent_mps=cfg.descent_mps,
        return_alt_m=cfg.return_alt_m,
        max_alt_m=cfg.max_alt_m,
        min_alt_m=cfg.min_alt_m,
        min_flight_s=cfg.min_flight_s,
        deck_m=cfg.deck_m,
        area=area,
    )


def uav_state_for_safety(st: dict[str, Any]) -> safety.UavState:
    pos = st.get("position") or {}
    return safety.UavState(
        lat=pos.get("lat"),
        lon=pos.get("lon"),
        alt_m=float(pos.get("alt_m") or 0.0),
        battery_pct=(st.get("battery") or {}).get("pct"),
        remaining_flight_s=st.get("remaining_flight_s"),
        link_ok=st.get("link") == "ok",
        airborne=bool(st.get("airborne")),
    )


def boat_state(boat: dict[str, Any] | None) -> safety.BoatState | None:
    """The boat's position and velocity (from SOG/COG when the fix has them) for the return estimate."""
    if not boat or boat.get("lat") is None:
        return None
    sog, cog = boat.get("sog_mps"), boat.get("cog_deg")
    ve = vn = 0.0
    if sog is not None and cog is not None:
        ve, vn = sog * math.sin(math.radians(cog)), sog * math.cos(math.radians(cog))
    return safety.BoatState(lat=boat["lat"], lon=boat["lon"], vel_east_mps=ve, vel_north_mps=vn)


class CheckPoint:
    def __init__(self, runtime: Any, vehicle: Vehicle | None = None, limits: safety.Limits | None = None) -> None:
        self.runtime = runtime
        self.vehicle = vehicle
        self.limits = limits or limits_from_settings(runtime.settings.safety)
        self._ids = itertools.count(1)
        self._lock = threading.Lock()

    def _record(self, cid: str, kind: str, origin: str, stage: str, reason: str | None, params: dict[str, Any]) -> None:
        rec = UavCommandRecord(
            t=self.runtime.clock.now(),
            command_id=cid,
            kind=kind,  # type: ignore[arg-type]
            origin=origin,  # type: ignore[arg-type]
            stage=stage,  # type: ignore[arg-type]
            reason=reason,
            params={k: v for k, v in params.items() if isinstance(v, (int, float, str)) and not isinstance(v, bool)},
        )
        self.runtime.ingest_blocking(rec)

    def submit(self, origin: str, kind: str, params: dict[str, Any], authorised_by: str) -> CommandOutcome:
        """Run every check and, if all pass, the command; blocking (call from a worker thread)."""
        with self._lock:
            cid = f"c{self.runtime.clock.now():.0f}-{next(self._ids)}"
        if kind == "takeoff" and params.get("alt_m") is None:
            params = {**params, "alt_m": self.runtime.settings.safety.takeoff_alt_m}
        if kind not in ("takeoff", "goto", "orbit", "rtl", "land", "stop") or origin not in (
            "operator",
            "proposal",
            "autonomy",
            "safety",
        ):
            # Only code can get here (the API validates both): refuse without a record of an impossible command.
            reason = f"unknown command kind {kind!r} or origin {origin!r}"
            return CommandOutcome(command_id=cid, kind="stop", accepted=False, stage="refused", reason=reason)
        refusal = self._refusal(origin, kind, params, authorised_by)
        if refusal is not None:
            self._record(cid, kind, origin, "refused", refusal, params)
            return CommandOutcome(command_id=cid, kind=kind, accepted=False, stage="refused", reason=refusal)  # type: ignore[arg-type]
        assert self.vehicle is not None
        self._record(cid, kind, origin, "checked", None, params)
        try:
            result = self.vehicle.execute(kind, params, origin=origin, command_id=cid)
        except Exception as err:  # noqa: BLE001 - bad params or a link failure: the operator hears why
            self._record(cid, kind, origin, "failed", str(err)[:400], params)
            return CommandOutcome(command_id=cid, kind=kind, accepted=False, stage="failed", reason=str(err)[:400])  # type: ignore[arg-type]
        ok = bool(getattr(result, "ok", False))
        stage: Any = "acked" if ok else str(getattr(result, "stage", "failed"))
        if stage not in ("acked", "denied", "timeout", "failed"):
            stage = "failed"
        outcome_kind: Any = kind
        return CommandOutcome(
            command_id=cid, kind=outcome_kind, accepted=ok, stage=stage, reason=getattr(result, "reason", None)
        )

    def _refusal(self, origin: str, kind: str, params: dict[str, Any], authorised_by: str) -> str | None:
        who = self._authorisation(origin, kind, authorised_by)
        if who is not None:
            return who
        if kind in ("goto", "orbit") and (params.get("lat") is None or params.get("lon") is None):
            return f"{kind} needs lat and lon"
        if self.vehicle is None:
            return "no UAV connected (start the server with --mavlink URL)"
        st = self.vehicle.state()
        if st.get("link") != "ok":
            return f"UAV link is {st.get('link', 'down')}"
        target = safety.Target(
            lat=params.get("lat"),
            lon=params.get("lon"),
            alt_m=params.get("alt_m"),
            radius_m=float(params.get("radius_m") or (30.0 if kind == "orbit" else 0.0)),
            dwell_s=float(params.get("dwell_s") or 0.0),
        )
        verdict = safety.check(kind, target, uav_state_for_safety(st), boat_state(self.runtime.view.boat), self.limits)
        return None if verdict.allowed else verdict.reason

    def _authorisation(self, origin: str, kind: str, authorised_by: str) -> str | None:
        if origin == "operator":
            return None if authorised_by == "operator" else "only an operator token may command the UAV"
        if origin == "proposal":
            return None if authorised_by == "operator" else "a proposal needs an operator's approval"
        if origin == "autonomy":
            if kind == "stop":
                return None
            decision = DECISION_OF.get(kind)
            mode = self.runtime.view.modes.get(decision) if decision else None
            if mode != "autonomous":
                return f"{decision or kind} decisions are not autonomous (mode {mode})"
            if self.runtime.view.autonomy_suspended:
                return "autonomy suspended after a mode change Rendezvous did not command; an operator must resume it"
            return None
        if origin == "safety":  # the reserve guard (app/reserve_guard.py): it may only send the UAV home
            return None if kind == "rtl" else f"the reserve guard may only send rtl, not {kind}"
        return f"unknown command origin {origin!r}"
