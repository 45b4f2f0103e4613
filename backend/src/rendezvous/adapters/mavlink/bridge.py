"""The server's MAVLink bridge: one vehicle link on background threads, events out, commands in.

    bridge = MavlinkBridge("udpin:0.0.0.0:14550", emit, forward=["udpout:10.0.0.5:14550"], tlog_path="var/x.tlog")
    result = bridge.execute("goto", {"lat": 15.31, "lon": -61.41, "alt_m": 30})   # blocks until ACK/timeout
    bridge.state()                                                            # dict for /api/v1/uav/state
    bridge.set_tlog("var/next-encounter.tlog")                                # new log, same link
    bridge.close()

`emit(model)` receives every `UavTelemetry` (at `telemetry_hz`, and at once on a change of link, mode,
armed or landed state) and one `UavCommandRecord` per send and per outcome of every MAVLink command
inside a flight command (stages sent/acked/denied/timeout/failed; `params["step"]` names the MAVLink step
and `params["final"] == "yes"` marks the command's outcome). `emit` is called from the bridge's threads.
This layer does no permission or safety checks: the server's single check point runs before `execute`.
"""

from __future__ import annotations

import math
import threading
import time
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from rendezvous.adapters.mavlink.client import AckResult, GroundStation, StepEvent
from rendezvous.adapters.mavlink.client_state import telemetry_fields
from rendezvous.adapters.mavlink.link import TlogWriter, open_link
from rendezvous.contracts.events import UavCommandRecord, UavTelemetry
from rendezvous.errors import InputError

KINDS = ("takeoff", "goto", "orbit", "rtl", "land", "stop", "set_home")
RECORDED_KINDS = KINDS  # every send and ack is an event (UavCommandRecord.kind)


@dataclass(frozen=True)
class CommandResult:
    """What `execute` returns: ok, final stage (acked/denied/timeout/failed), a reason for the operator."""

    ok: bool
    stage: str
    reason: str | None
    command_id: str
    kind: str
    attempts: int = 0
    steps: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _num(params: Mapping[str, Any], key: str, lo: float, hi: float, default: float | None = None) -> float:
    value = params.get(key, default)
    if value is None:
        raise InputError(f"{key} is required")
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise InputError(f"{key} must be a number") from err
    if not math.isfinite(number) or not lo <= number <= hi:
        raise InputError(f"{key} must be in {lo}..{hi}")
    return number


class MavlinkBridge:
    """Runs a `GroundStation` for the server (see module docstring)."""

    def __init__(
        self,
        url: str,
        emit: Callable[[BaseModel], None],
        *,
        forward: Sequence[str] = (),
        tlog_path: str | Path | None = None,
        telemetry_hz: float = 2.0,
        on_pilot_override: Callable[[dict[str, Any]], None] | None = None,
        clock: Callable[[], float] = time.time,
        source: str = "mavlink",
        **client_options: Any,
    ) -> None:
        self.url, self.emit, self.clock, self.source = url, emit, clock, source
        self.telemetry_hz = telemetry_hz
        self.on_pilot_override = on_pilot_override
        self.pilot_override: dict[str, Any] | None = None
        self._lock = threading.Lock()
        self._exec_lock = threading.Lock()
        self._stop = threading.Event()
        self._last_key: tuple[Any, ...] | None = None
        self.tlog = TlogWriter(tlog_path, clock) if tlog_path else None
        self.gs = GroundStation(url, clock=clock, **client_options)
        self.forward = list(forward)
        self.outputs = [open_link(out, 255, 191) for out in self.forward]
        self.gs.on_message.append(self._on_vehicle_message)
        self.gs.on_sent.append(self._log_packet)
        self.gs.on_link.append(lambda _state: self._emit_telemetry(force=True))
        self.gs.on_mode_change.append(self._on_mode_change)
        self.gs.start()
        self._threads = [threading.Thread(target=self._telemetry_loop, name="mav-telemetry", daemon=True)]
        if self.outputs:
            self._threads.append(threading.Thread(target=self._forward_loop, name="mav-forward", daemon=True))
        for t in self._threads:
            t.start()

    # ------------------------------------------------------------ commands

    def execute(
        self,
        kind: str,
        params: Mapping[str, Any] | None = None,
        *,
        origin: str = "operator",
        command_id: str | None = None,
    ) -> CommandResult:
        """Run one flight command to its outcome (blocking, thread-safe: commands run one at a time).

        kinds and params (altitudes metres above home unless said otherwise, speeds m/s):
        takeoff {alt_m}; goto {lat, lon, alt_m, speed_mps?}; orbit {lat, lon, alt_m, radius_m=30,
        speed_mps=3, clockwise=true}; rtl; land; stop; set_home {lat, lon, alt_amsl_m?} (the boat's fix).
        Bad kind or params raise `InputError`.
        """
        p = dict(params or {})
        if kind not in KINDS:
            raise InputError(f"unknown UAV command kind {kind!r}")
        if origin not in ("operator", "proposal", "autonomy", "safety"):
            raise InputError(f"unknown command origin {origin!r}")
        cid = command_id or uuid.uuid4().hex[:16]
        call = self._call(kind, p)
        recorded = {k: v for k, v in p.items() if isinstance(v, (int, float, str)) and not isinstance(v, bool)}

        def on_step(ev: StepEvent) -> None:
            self._record(cid, kind, origin, ev.stage, ev.reason, recorded, ev, final=False)

        with self._exec_lock:  # a flight command's steps never interleave with another's
            result = call(on_step)
        self._record(cid, kind, origin, result.stage, result.reason, recorded, None, final=True)
        steps = [asdict(ev) for ev in result.steps]
        return CommandResult(result.ok, result.stage, result.reason, cid, kind, result.attempts, steps)

    def _call(self, kind: str, p: dict[str, Any]) -> Callable[[Callable[[StepEvent], None]], AckResult]:
        gs = self.gs
        if kind == "takeoff":
            alt = _num(p, "alt_m", 1.0, 500.0)
            return lambda cb: gs.takeoff(alt, cb)
        if kind in ("rtl", "land", "stop"):
            method: Callable[[Callable[[StepEvent], None]], AckResult] = getattr(gs, kind)
            return method
        lat, lon = _num(p, "lat", -90.0, 90.0), _num(p, "lon", -180.0, 180.0)
        if kind == "set_home":
            alt_amsl = _num(p, "alt_amsl_m", -500.0, 10_000.0) if p.get("alt_amsl_m") is not None else None
            return lambda cb: gs.set_home(lat, lon, alt_amsl, cb)
        alt = _num(p, "alt_m", 1.0, 500.0)
        if kind == "goto":
            speed = _num(p, "speed_mps", 0.1, 50.0) if p.get("speed_mps") is not None else None
            return lambda cb: gs.goto(lat, lon, alt, speed, cb)
        radius = _num(p, "radius_m", 1.0, 1000.0, 30.0)
        speed_o = _num(p, "speed_mps", 0.1, 50.0, 3.0)
        clockwise = p.get("clockwise", True) not in (False, 0, "false", "False", "0", "ccw")
        return lambda cb: gs.orbit(lat, lon, alt, radius, speed_o, clockwise, cb)

    def _record(
        self,
        cid: str,
        kind: str,
        origin: str,
        stage: str,
        reason: str | None,
        params: dict[str, Any],
        ev: StepEvent | None,
        final: bool,
    ) -> None:
        if kind not in RECORDED_KINDS:
            return
        if ev is not None:
            stage_params = {**params, "step": ev.step, "mav_cmd": float(ev.command), "attempt": float(ev.attempt)}
        else:
            stage_params = {**params, "final": "yes"}
        self.emit(
            UavCommandRecord(
                t=self.clock(),
                command_id=cid,
                kind=kind,  # type: ignore[arg-type]
                origin=origin,  # type: ignore[arg-type]
                stage=stage,  # type: ignore[arg-type]
                reason=reason[:500] if reason else None,
                params=stage_params,
            )
        )

    # ------------------------------------------------------------ state

    def state(self) -> dict[str, Any]:
        """Connection, link (ok/lost/connecting, since when), autopilot, mode, armed, landed, position, battery..."""
        v = self.gs.snapshot()
        hb_age = (self.clock() - v.last_heartbeat_t) if v.last_heartbeat_t is not None else None
        texts = [{"t": t, "severity": s, "text": x} for (t, s, x) in v.statustexts[-5:]]
        return {
            "connection": self.url,
            "link": self.gs.link,
            "link_since": self.gs.link_since,
            "heartbeat_age_s": hb_age,
            "autopilot": v.autopilot,
            "mode": v.mode,
            "armed": v.armed,
            "landed": v.landed,
            "airborne": v.airborne,
            "position": {
                "lat": v.lat,
                "lon": v.lon,
                "alt_m": v.alt_m,
                "alt_frame": "relative_home",
                "alt_amsl_m": v.alt_amsl,
                "heading_deg": v.heading_deg,
                "groundspeed_mps": v.groundspeed_mps,
            },
            "home": {"lat": v.home_lat, "lon": v.home_lon, "alt_amsl_m": v.home_alt_amsl},
            "battery": {"pct": v.battery_pct, "voltage_v": v.battery_v},
            "remaining_flight_s": v.remaining_flight_s,
            "statustext": texts,
            "pilot_override": self.pilot_override,
            "forward": list(self.forward),
        }

    def clear_pilot_override(self) -> None:
        """An operator resumed: forget the last external mode change."""
        with self._lock:
            self.pilot_override = None

    def _on_mode_change(self, old: str | None, new: str, commanded: bool) -> None:
        self._emit_telemetry(force=True)
        if commanded:
            return
        texts = self.gs.snapshot().statustexts
        info = {"t": self.clock(), "from": old, "to": new, "statustext": texts[-1][2] if texts else None}
        with self._lock:
            self.pilot_override = info
        if self.on_pilot_override is not None:
            self.on_pilot_override(info)

    # ------------------------------------------------------------ telemetry, forwarding, tlog

    def set_tlog(self, path: str | Path | None) -> None:
        """Start a new .tlog (a new encounter) or stop logging, without touching the link."""
        new = TlogWriter(path, self.clock) if path else None
        with self._lock:
            old, self.tlog = self.tlog, new
        if old is not None:
            old.close()

    def _log_packet(self, buf: bytes) -> None:
        tlog = self.tlog
        if tlog is not None:
            tlog.write(buf)

    def _on_vehicle_message(self, msg: Any) -> None:
        buf = msg.get_msgbuf()
        self._log_packet(buf)
        for out in self.outputs:
            try:
                out.write(buf)
            except OSError:
                pass
        if msg.get_type() in ("HEARTBEAT", "EXTENDED_SYS_STATE"):
            self._emit_telemetry(force=False)

    def telemetry(self) -> UavTelemetry:
        """The current state as a UavTelemetry event."""
        v = self.gs.snapshot()
        return UavTelemetry(
            t=self.clock(), source=self.source, link="ok" if self.gs.link == "ok" else "lost", **telemetry_fields(v)
        )

    def _emit_telemetry(self, force: bool) -> None:
        v = self.gs.snapshot()
        key = (self.gs.link, v.mode, v.armed, v.landed)
        with self._lock:
            if not force and key == self._last_key:
                return
            self._last_key = key
        if v.last_heartbeat_t is None and self.gs.link == "connecting":
            return
        self.emit(self.telemetry())

    def _telemetry_loop(self) -> None:
        period = 1.0 / self.telemetry_hz if self.telemetry_hz > 0 else math.inf
        while not self._stop.wait(period if math.isfinite(period) else 1.0):
            if math.isfinite(period):
                self._emit_telemetry(force=True)

    def _forward_loop(self) -> None:
        while not self._stop.is_set():
            idle = True
            for out in self.outputs:
                try:
                    msg = out.recv_msg()
                except (OSError, ValueError):
                    continue
                if msg is not None and msg.get_type() != "BAD_DATA":
                    idle = False
                    self.gs.write_raw(msg.get_msgbuf())
            if idle:
                time.sleep(0.01)

    def close(self) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(timeout=2.0)
        self.gs.close()
        for out in self.outputs:
            try:
                out.close()
            except OSError:
                pass
        if self.tlog is not None:
            self.tlog.close()
