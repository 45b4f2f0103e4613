"""A MAVLink ground-station client: heartbeats both ways, telemetry, commands with ACK and retries.

`GroundStation(url)` talks to one vehicle (system 1, component 1 by default) over any pymavlink URL.
Threads: one reads the link and decodes; one sends our GCS heartbeat at 1 Hz, watches the vehicle's
heartbeat (link lost after `heartbeat_timeout_s`) and reopens the link while it is lost; one worker
runs follow-up jobs (message-rate requests after (re)connection, ArduCopter's circle on arrival).
Commands are serialised: `command_long` / `command_int` block until COMMAND_ACK or retries run out.
The high-level flight commands (takeoff, goto, orbit, rtl, land, stop, set_home) live in
`client_flight` and are exposed here as methods.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any, Literal

from rendezvous.adapters.mavlink import client_flight, modes
from rendezvous.adapters.mavlink.client_protocol import AckResult, CommandProtocol, StepCallback, StepEvent
from rendezvous.adapters.mavlink.client_state import VehicleView, apply
from rendezvous.adapters.mavlink.link import open_link

__all__ = ["AckResult", "GroundStation", "StepCallback", "StepEvent"]

GCS_SYSID, GCS_COMPID = 255, 190  # MAV_COMP_ID_MISSIONPLANNER
CMD_SET_MESSAGE_INTERVAL, CMD_REQUEST_MESSAGE = 511, 512
DEFAULT_RATES_HZ = {33: 5.0, 1: 1.0, 147: 1.0, 245: 1.0, 242: 0.5}
COMMANDED_MODE_GRACE_S = 5.0  # a commanded mode whose heartbeat comes this late is still ours


class GroundStation(CommandProtocol):
    """Ground-station side of one MAVLink link (see module docstring)."""

    def __init__(
        self,
        url: str,
        *,
        sysid: int = GCS_SYSID,
        compid: int = GCS_COMPID,
        target_system: int = 1,
        target_component: int = 1,
        heartbeat_timeout_s: float = 2.0,
        ack_timeout_s: float = 1.0,
        retries: int = 4,
        reopen_after_s: float = 3.0,
        clock: Callable[[], float] = time.time,
        rates_hz: dict[int, float] | None = None,
    ) -> None:
        self.url = url
        self.sysid, self.compid = sysid, compid
        self.target_system, self.target_component = target_system, target_component
        self.heartbeat_timeout_s, self.ack_timeout_s, self.retries = heartbeat_timeout_s, ack_timeout_s, retries
        self.reopen_after_s = reopen_after_s
        self.clock = clock
        self.rates_hz = dict(DEFAULT_RATES_HZ if rates_hz is None else rates_hz)
        self.view = VehicleView()
        self.link: Literal["connecting", "ok", "lost"] = "connecting"
        self.link_since = clock()
        self.expected_modes: set[str] = set()
        # modes we asked for (monotonic s): a change to one of them is ours even when its heartbeat comes after the
        # next command has set other expectations (an orbit's CIRCLE switch overtaken by the next go-to)
        self.commanded_modes: dict[str, float] = {}
        self.flight_gen = 0  # bumped by every flight command: a deferred step of an older one must not run
        self.on_message: list[Callable[[Any], None]] = []  # every vehicle message, raw (forwarding, tlog)
        self.on_sent: list[Callable[[bytes], None]] = []  # every packet we send (tlog)
        self.on_link: list[Callable[[str], None]] = []
        self.on_mode_change: list[Callable[[str | None, str, bool], None]] = []  # old, new, commanded
        self.pending_circle: tuple[float, float, float, StepCallback | None] | None = None
        self._lock = threading.RLock()  # view, link state
        self._wlock = threading.Lock()  # the encoder and the socket
        self._cmd_lock = threading.Lock()  # one command at a time
        self._acks: dict[int, queue.Queue[Any]] = {}
        self._params: dict[str, queue.Queue[float]] = {}
        self._jobs: queue.Queue[Callable[[], None] | None] = queue.Queue()
        self._stop = threading.Event()
        self._conn: Any = open_link(url, sysid, compid)
        self._conn.mav.file = self
        self._threads: list[threading.Thread] = []
        self._last_rx = 0.0
        self._state_mono = time.monotonic()

    # ------------------------------------------------------------ lifecycle

    def start(self) -> GroundStation:
        for target, name in ((self._rx_loop, "mav-rx"), (self._hb_loop, "mav-hb"), (self._job_loop, "mav-jobs")):
            t = threading.Thread(target=target, name=name, daemon=True)
            t.start()
            self._threads.append(t)
        return self

    def close(self) -> None:
        self._stop.set()
        self._jobs.put(None)
        for t in self._threads:
            t.join(timeout=2.0)
        with self._wlock:
            try:
                self._conn.close()
            except OSError:
                pass

    def wait_for(self, predicate: Callable[[VehicleView], bool], timeout_s: float) -> bool:
        """Poll until predicate(view) holds (wall clock); True if it did."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if predicate(self.view):
                    return True
            time.sleep(0.02)
        return False

    def wait_connected(self, timeout_s: float = 10.0) -> bool:
        return self.wait_for(lambda v: self.link == "ok" and v.autopilot is not None, timeout_s)

    # ------------------------------------------------------------ raw I/O

    def write(self, buf: bytes) -> None:
        """Encoder sink: every packet we pack goes to the link (and to on_sent listeners)."""
        try:
            self._conn.write(buf)
        except OSError:
            return
        for cb in self.on_sent:
            cb(bytes(buf))

    def write_raw(self, buf: bytes) -> None:
        """Send an already packed packet (forwarded from another ground station)."""
        with self._wlock:
            self.write(buf)

    def send(self, build: Callable[[Any], None]) -> None:
        """Send a message built with the encoder: `gs.send(lambda mav: mav.xxx_send(...))`."""
        with self._wlock:
            build(self._conn.mav)

    def _rx_loop(self) -> None:
        while not self._stop.is_set():
            try:
                with self._wlock:
                    conn = self._conn
                msg = conn.recv_msg()
            except (OSError, ValueError, AttributeError):
                time.sleep(0.05)
                continue
            if msg is None:
                try:
                    conn.select(0.05)
                except (OSError, ValueError):
                    time.sleep(0.05)
                continue
            if msg.get_type() != "BAD_DATA":
                self._handle(msg)

    def _handle(self, msg: Any) -> None:
        if msg.get_srcSystem() != self.target_system:
            return
        for cb in self.on_message:
            cb(msg)
        mtype, now = msg.get_type(), self.clock()
        if mtype == "COMMAND_ACK":
            if getattr(msg, "target_system", 0) in (0, self.sysid) and getattr(msg, "target_component", 0) in (
                0,
                self.compid,
            ):
                q = self._acks.get(int(msg.command))
                if q is not None:
                    q.put(msg)
            return
        if mtype == "PARAM_VALUE":
            q2 = self._params.get(str(msg.param_id).rstrip("\x00"))
            if q2 is not None:
                q2.put(float(msg.param_value))
            return
        if mtype == "HEARTBEAT" and (msg.get_srcComponent() != self.target_component or msg.type == 6):
            return
        with self._lock:
            old = self.view.mode
            changed = apply(self.view, msg, now)
            if mtype == "HEARTBEAT":
                self._last_rx = time.monotonic()
                if self.link != "ok":
                    self._set_link("ok")
        if changed is not None:
            commanded = old is None or changed in self.expected_modes or self.recently_commanded(changed)
            for cb2 in self.on_mode_change:
                cb2(old, changed, commanded)
        if mtype == "GLOBAL_POSITION_INT" and self.pending_circle is not None:
            client_flight.check_circle_arrival(self)

    def _set_link(self, state: Literal["ok", "lost"]) -> None:
        self.link, self.link_since, self._state_mono = state, self.clock(), time.monotonic()
        for cb in self.on_link:
            cb(state)
        if state == "ok":
            self._jobs.put(self.request_rates)

    def _hb_loop(self) -> None:
        next_hb = 0.0
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_hb:
                next_hb = now + 1.0
                self.send(lambda mav: mav.heartbeat_send(6, 8, 0, 0, 4, 3))  # GCS, autopilot INVALID, ACTIVE
            with self._lock:
                silent = now - self._last_rx if self._last_rx else None
                if self.link == "ok" and silent is not None and silent > self.heartbeat_timeout_s:
                    self._set_link("lost")
                reopen = self.link == "lost" and now - self._state_mono > self.reopen_after_s
            if reopen:
                self._reopen()
            time.sleep(0.1)

    def _reopen(self) -> None:
        """Close and reopen the link (serial unplugged, TCP peer restarted); a UDP peer just resumes."""
        with self._wlock:
            try:
                self._conn.close()
            except OSError:
                pass
            try:
                self._conn = open_link(self.url, self.sysid, self.compid)
                self._conn.mav.file = self
            except OSError:
                pass
        with self._lock:
            self._state_mono = time.monotonic()  # next reopen attempt after another reopen_after_s

    def _job_loop(self) -> None:
        while True:
            job = self._jobs.get()
            if job is None or self._stop.is_set():
                return
            try:
                job()
            except Exception:  # noqa: BLE001 - a follow-up job must never kill the worker
                pass

    def post_job(self, job: Callable[[], None]) -> None:
        self._jobs.put(job)

    # ------------------------------------------------------------ helpers used by flight commands

    def snapshot(self) -> VehicleView:
        """A copy of the current view (safe to read without the lock)."""
        with self._lock:
            return replace(self.view, statustexts=list(self.view.statustexts))

    def set_mode(self, name: str, on_step: StepCallback | None = None) -> AckResult:
        """DO_SET_MODE to a named mode of the detected autopilot."""
        view = self.snapshot()
        if view.autopilot_id is None:
            return AckResult(False, "failed", "no vehicle heartbeat yet")
        try:
            p = modes.set_mode_params(view.autopilot_id, name)
        except KeyError:
            return AckResult(False, "failed", f"mode {name} unknown for this autopilot")
        self.expected_modes.add(name)
        self.commanded_modes[name] = time.monotonic()
        return self.command(176, p, step=f"mode {name}", done=lambda v: v.mode == name, on_step=on_step)

    def recently_commanded(self, name: str) -> bool:
        """We asked for mode `name` within COMMANDED_MODE_GRACE_S."""
        t = self.commanded_modes.get(name)
        return t is not None and time.monotonic() - t <= COMMANDED_MODE_GRACE_S

    def other_mode_in_flight(self, name: str) -> bool:
        """The latest mode we asked for, within the grace, is not `name`: the cached mode may not show it yet."""
        if not self.commanded_modes:
            return False
        last, t = max(self.commanded_modes.items(), key=lambda kv: kv[1])
        return last != name and time.monotonic() - t <= COMMANDED_MODE_GRACE_S

    def arm(self, on_step: StepCallback | None = None) -> AckResult:
        return self.command(400, (1.0,), step="arm", done=lambda v: bool(v.armed), on_step=on_step)

    def disarm(self, on_step: StepCallback | None = None) -> AckResult:
        return self.command(400, (0.0,), step="disarm", done=lambda v: v.armed is False, on_step=on_step)

    def request_rates(self) -> None:
        """SET_MESSAGE_INTERVAL for every stream we want, then ask for HOME_POSITION once."""
        for msg_id, hz in self.rates_hz.items():
            self.command(
                CMD_SET_MESSAGE_INTERVAL, (float(msg_id), 1e6 / hz if hz > 0 else -1.0), step=f"interval {msg_id}"
            )
        self.command(CMD_REQUEST_MESSAGE, (242.0,), step="request HOME_POSITION")

    # ------------------------------------------------------------ flight commands

    def takeoff(self, alt_m: float, on_step: StepCallback | None = None) -> AckResult:
        return client_flight.takeoff(self, alt_m, on_step)

    def goto(
        self, lat: float, lon: float, alt_m: float, speed_mps: float | None = None, on_step: StepCallback | None = None
    ) -> AckResult:
        return client_flight.goto(self, lat, lon, alt_m, speed_mps, on_step)

    def orbit(
        self,
        lat: float,
        lon: float,
        alt_m: float,
        radius_m: float = 30.0,
        speed_mps: float = 3.0,
        clockwise: bool = True,
        on_step: StepCallback | None = None,
    ) -> AckResult:
        return client_flight.orbit(self, lat, lon, alt_m, radius_m, speed_mps, clockwise, on_step)

    def rtl(self, on_step: StepCallback | None = None) -> AckResult:
        return client_flight.rtl(self, on_step)

    def land(self, on_step: StepCallback | None = None) -> AckResult:
        return client_flight.land(self, on_step)

    def stop(self, on_step: StepCallback | None = None) -> AckResult:
        return client_flight.stop(self, on_step)

    def set_home(
        self, lat: float, lon: float, alt_amsl: float | None = None, on_step: StepCallback | None = None
    ) -> AckResult:
        return client_flight.set_home(self, lat, lon, alt_amsl, on_step)
