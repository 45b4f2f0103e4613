"""The MAVLink side of the simulated vehicle: streams, command answers and injected faults.

One loop (`VehicleLink.run`) reads every pending message, steps the `SimVehicle` by the clock's
elapsed time and sends whatever streams are due. The vehicle is system 1, component 1, MAVLink 2.
Faults: a drop rate applied both ways, a fixed latency both ways, and a link cut (nothing in or out).
"""

from __future__ import annotations

import heapq
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from rendezvous.adapters.mavlink import modes
from rendezvous.adapters.mavlink.link import open_link
from rendezvous.sim import vehicle_commands as vc
from rendezvous.sim.vehicle import SimVehicle

SYSID, COMPID = 1, 1
MSG_HEARTBEAT, MSG_SYS_STATUS, MSG_GPS_RAW_INT, MSG_ATTITUDE = 0, 1, 24, 30
MSG_GLOBAL_POSITION_INT, MSG_VFR_HUD, MSG_BATTERY_STATUS = 33, 74, 147
MSG_AUTOPILOT_VERSION, MSG_HOME_POSITION, MSG_EXTENDED_SYS_STATE = 148, 242, 245
CMD_GET_HOME_POSITION, CMD_SET_MESSAGE_INTERVAL, CMD_REQUEST_MESSAGE = 410, 511, 512
CMD_REQUEST_AUTOPILOT_CAPABILITIES = 520
DEFAULT_INTERVALS_S: dict[int, float] = {
    MSG_GLOBAL_POSITION_INT: 0.2,
    MSG_SYS_STATUS: 1.0,
    MSG_BATTERY_STATUS: 1.0,
    MSG_EXTENDED_SYS_STATE: 1.0,
    MSG_HOME_POSITION: 5.0,
    MSG_GPS_RAW_INT: 1.0,
    MSG_VFR_HUD: 0.5,
    MSG_ATTITUDE: 0.25,
}
MIN_INTERVAL_S = 0.02


class Stop(Protocol):
    """What ends VehicleLink.run: a threading.Event, or sim_vehicle's SignalStop."""

    def is_set(self) -> bool: ...


@dataclass
class Faults:
    """Injected link faults: probability of dropping each message (both ways), latency, a cut link."""

    drop_rate: float = 0.0
    delay_s: float = 0.0
    cut: bool = False
    cut_until: float = math.inf
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    drop_next: dict[int, int] = field(default_factory=dict)  # outgoing message id -> how many to drop

    def lose(self) -> bool:
        return self.cut or (self.drop_rate > 0.0 and float(self.rng.random()) < self.drop_rate)

    def lose_outgoing(self, buf: bytes) -> bool:
        """Drop this packet? Counts down `drop_next` for its message id first (deterministic tests)."""
        if self.drop_next and len(buf) > 9:
            msg_id = buf[7] | (buf[8] << 8) | (buf[9] << 16) if buf[0] == 0xFD else buf[5]
            left = self.drop_next.get(msg_id, 0)
            if left > 0:
                self.drop_next[msg_id] = left - 1
                return True
        return self.lose()


class VehicleLink:
    """Serve one `SimVehicle` on a pymavlink URL. `clock()` gives simulated seconds."""

    def __init__(
        self, vehicle: SimVehicle, url: str, faults: Faults | None = None, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.vehicle = vehicle
        self.faults = faults or Faults()
        self.clock = clock
        self.conn = open_link(url, SYSID, COMPID)
        self.conn.mav.file = self  # every packed message goes through write() below
        self.t0 = clock()
        self.intervals = dict(DEFAULT_INTERVALS_S)
        self.next_due: dict[int, float] = {}
        self._outq: list[tuple[float, int, bytes]] = []
        self._inq: list[tuple[float, int, Any]] = []
        self._n = 0
        self.control: list[Callable[[VehicleLink], None]] = []
        self._control_lock = threading.Lock()
        self.sent = 0
        self.received = 0

    # ------------------------------------------------------------ fault-aware I/O

    def write(self, buf: bytes) -> None:
        """Called by the encoder for every packed message: drop, delay or send."""
        if self.faults.lose_outgoing(buf):
            return
        if self.faults.delay_s > 0:
            self._n += 1
            heapq.heappush(self._outq, (self.clock() + self.faults.delay_s, self._n, bytes(buf)))
            return
        self._raw_write(buf)

    def _raw_write(self, buf: bytes) -> None:
        try:
            self.conn.write(buf)
            self.sent += 1
        except OSError:
            pass  # nobody listening yet (udpout before the GCS binds, a closed tcp peer)

    def _flush_delayed(self, now: float) -> None:
        while self._outq and self._outq[0][0] <= now:
            self._raw_write(heapq.heappop(self._outq)[2])
        while self._inq and self._inq[0][0] <= now:
            self._dispatch_safely(heapq.heappop(self._inq)[2])

    def _receive(self, now: float) -> None:
        for _ in range(200):
            try:
                msg = self.conn.recv_msg()
            except (OSError, ValueError):
                return
            if msg is None:
                return
            if msg.get_type() == "BAD_DATA" or self.faults.lose():
                continue
            self.received += 1
            if self.faults.delay_s > 0:
                self._n += 1
                heapq.heappush(self._inq, (now + self.faults.delay_s, self._n, msg))
            else:
                self._dispatch_safely(msg)

    def _dispatch_safely(self, msg: Any) -> None:
        """A malformed message (NaN where an integer belongs, a bad mode) must never stop the vehicle."""
        try:
            self._dispatch(msg)
        except (ValueError, ArithmeticError, KeyError, AttributeError, TypeError) as err:
            self.vehicle.say(4, f"Ignored {msg.get_type()}: {type(err).__name__}")

    # ------------------------------------------------------------ incoming messages

    def _dispatch(self, msg: Any) -> None:
        mtype = msg.get_type()
        target = getattr(msg, "target_system", SYSID)
        if target not in (0, SYSID):
            return
        if mtype == "COMMAND_LONG":
            p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
            self._command(vc.Command(msg.command, p), msg)
        elif mtype == "COMMAND_INT":
            lat = msg.x / 1e7 if msg.x not in (0, 2**31 - 1) else math.nan
            lon = msg.y / 1e7 if msg.y not in (0, 2**31 - 1) else math.nan
            p = (msg.param1, msg.param2, msg.param3, msg.param4, lat, lon, msg.z)
            self._command(vc.Command(msg.command, p, frame=msg.frame, is_int=True), msg)
        elif mtype == "SET_MODE":
            result, text = vc.set_mode(self.vehicle, int(msg.custom_mode))
            self._ack(11, result, text, msg)
        elif mtype in ("PARAM_SET", "PARAM_REQUEST_READ"):
            self._param(msg)

    def _command(self, c: vc.Command, msg: Any) -> None:
        if c.command in (
            CMD_SET_MESSAGE_INTERVAL,
            CMD_REQUEST_MESSAGE,
            CMD_GET_HOME_POSITION,
            CMD_REQUEST_AUTOPILOT_CAPABILITIES,
        ):
            try:
                result, text = self._stream_command(c)
            except (ValueError, OverflowError):
                result, text = vc.FAILED, f"Command {c.command}: bad parameters"
        else:
            result, text = vc.handle(self.vehicle, c)
            if c.command == vc.CMD_DO_SET_HOME and result == vc.ACCEPTED:
                self.next_due[MSG_HOME_POSITION] = 0.0
        self._ack(c.command, result, text, msg)

    def _stream_command(self, c: vc.Command) -> vc.Result:
        if c.command == CMD_GET_HOME_POSITION:
            self.next_due[MSG_HOME_POSITION] = 0.0
            return vc.ACCEPTED, None
        if c.command == CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            self._send_autopilot_version()
            return vc.ACCEPTED, None
        msg_id = int(c.p[0])
        if c.command == CMD_REQUEST_MESSAGE:
            if msg_id == MSG_AUTOPILOT_VERSION:
                self._send_autopilot_version()
            elif msg_id in DEFAULT_INTERVALS_S or msg_id == MSG_HEARTBEAT:
                self.next_due[msg_id] = 0.0
            else:
                return vc.DENIED, f"Request message: {msg_id} not available"
            return vc.ACCEPTED, None
        if msg_id not in DEFAULT_INTERVALS_S:
            return vc.DENIED, f"Message interval: {msg_id} not streamable"
        interval_us = c.p[1]
        if interval_us == 0:
            self.intervals[msg_id] = DEFAULT_INTERVALS_S[msg_id]
        elif interval_us < 0:
            self.intervals[msg_id] = math.inf
        else:
            self.intervals[msg_id] = max(MIN_INTERVAL_S, interval_us / 1e6)
        self.next_due[msg_id] = 0.0
        return vc.ACCEPTED, None

    def _ack(self, command: int, result: int, text: str | None, msg: Any) -> None:
        if text:
            self.vehicle.say(4 if result != vc.ACCEPTED else 6, text)
            self._send_statustexts()
        self.conn.mav.command_ack_send(command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())

    def _param(self, msg: Any) -> None:
        params = self.vehicle.state.params
        name = msg.param_id if isinstance(msg.param_id, str) else msg.param_id.decode()
        name = name.rstrip("\x00")
        if name not in params:
            return  # both autopilots ignore unknown parameters
        if msg.get_type() == "PARAM_SET" and math.isfinite(msg.param_value):
            params[name] = float(msg.param_value)
        index = sorted(params).index(name)
        self.conn.mav.param_value_send(name.encode(), params[name], 9, len(params), index)

    # ------------------------------------------------------------ outgoing streams

    def _send_statustexts(self) -> None:
        while self.vehicle.statustexts:
            severity, text = self.vehicle.statustexts.pop(0)
            self.conn.mav.statustext_send(severity, text.encode()[:50])

    def _send_autopilot_version(self) -> None:
        caps = 4 | 8 | 128 | 256 | 8192  # MISSION_FLOAT, PARAM_FLOAT, MISSION_INT, COMMAND_INT, MAVLINK2
        version = (4 << 24) | (5 << 16) if not self.vehicle.is_px4 else (1 << 24) | (15 << 16)
        self.conn.mav.autopilot_version_send(caps, version, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 1)

    def send_due(self, now: float) -> None:
        """Send the heartbeat (1 Hz, fixed) and every stream whose interval has elapsed."""
        if now >= self.next_due.get(MSG_HEARTBEAT, 0.0):
            self.next_due[MSG_HEARTBEAT] = now + 1.0
            self._heartbeat()
        for msg_id, interval in self.intervals.items():
            if math.isinf(interval) and self.next_due.get(msg_id, math.inf) != 0.0:
                continue
            if now >= self.next_due.get(msg_id, 0.0):
                self.next_due[msg_id] = now + (interval if math.isfinite(interval) else math.inf)
                self._stream(msg_id, now)
        self._send_statustexts()

    def _heartbeat(self) -> None:
        v = self.vehicle
        base = modes.MODE_FLAG_CUSTOM | 16  # custom mode + stabilize enabled
        if v.mode in ("GUIDED", "AUTO", "RTL", "LAND", "CIRCLE") or v.mode.startswith("AUTO.") or v.mode == "ORBIT":
            base |= 4 | 8  # auto + guided enabled
        if v.state.armed:
            base |= modes.MODE_FLAG_ARMED
        status = 5 if v.state.critical else (4 if v.state.armed else 3)
        self.conn.mav.heartbeat_send(2, v.autopilot, base, v.state.custom_mode, status, 3)

    def _stream(self, msg_id: int, now: float) -> None:
        from rendezvous.sim import vehicle_streams  # local: keeps this module's imports small

        vehicle_streams.send(self.conn.mav, self.vehicle, msg_id, int((now - self.t0) * 1000))

    # ------------------------------------------------------------ the loop

    def run(self, stop: Stop, tick_s: float = 0.02, time_scale: float = 1.0) -> None:
        """Serve until `stop` is set. Sleeps `tick_s` wall seconds per turn; the clock sets the pace."""
        last = self.clock()
        while not stop.is_set():
            now = self.clock()
            self._apply_control(now)
            self._receive(now)
            self._flush_delayed(now)
            self.vehicle.step(now - last)
            last = now
            self.send_due(now)
            time.sleep(tick_s)

    def post(self, action: Callable[[VehicleLink], None]) -> None:
        """Queue an action to run on the loop thread (fault injection from another thread)."""
        with self._control_lock:
            self.control.append(action)

    def _apply_control(self, now: float) -> None:
        with self._control_lock:
            actions, self.control = self.control, []
        for action in actions:
            action(self)
        if self.faults.cut and now >= self.faults.cut_until:
            self.faults.cut, self.faults.cut_until = False, math.inf

    def close(self) -> None:
        self.conn.close()
