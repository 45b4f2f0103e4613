"""The server bridge: events out, commands in, pilot override, forwarding and .tlog (ports 14640-14659)."""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

import pytest
from pydantic import BaseModel
from pymavlink import mavutil
from tests.adapters.mavlink.inproc import vehicle_thread

from rendezvous.adapters.mavlink.bridge import MavlinkBridge
from rendezvous.adapters.mavlink.link import open_link
from rendezvous.contracts.events import UavCommandRecord, UavTelemetry
from rendezvous.errors import InputError


class Sink:
    def __init__(self) -> None:
        self.events: list[BaseModel] = []
        self.lock = threading.Lock()

    def __call__(self, model: BaseModel) -> None:
        with self.lock:
            self.events.append(model)

    def of(self, kind: type[Any]) -> list[Any]:
        with self.lock:
            return [e for e in self.events if isinstance(e, kind)]


def wait(predicate: Any, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def test_takeoff_records_every_send_and_ack_and_telemetry_flows(tmp_path: Path) -> None:
    sink = Sink()
    tlog = tmp_path / "flight.tlog"
    with vehicle_thread(14640, "arducopter", time_scale=2.0):
        bridge = MavlinkBridge("udpin:127.0.0.1:14640", sink, tlog_path=tlog, telemetry_hz=4.0)
        try:
            assert wait(lambda: bridge.state()["link"] == "ok" and bridge.state()["autopilot"] == "ardupilot", 5)
            result = bridge.execute("takeoff", {"alt_m": 4.0}, origin="autonomy", command_id="c1")
            assert result.ok and result.stage == "acked" and result.command_id == "c1"
            records = [r for r in sink.of(UavCommandRecord) if r.command_id == "c1"]
            assert [(r.params.get("step"), r.stage) for r in records] == [
                ("mode GUIDED", "sent"),
                ("mode GUIDED", "acked"),
                ("arm", "sent"),
                ("arm", "acked"),
                ("takeoff", "sent"),
                ("takeoff", "acked"),
                (None, "acked"),
            ]
            assert records[-1].params == {"alt_m": 4.0, "final": "yes"} and records[0].origin == "autonomy"
            assert wait(lambda: (bridge.state()["position"]["alt_m"] or 0) > 3.9, 5)
            state = bridge.state()
            assert state["mode"] == "GUIDED" and state["armed"] is True and state["pilot_override"] is None
            assert state["battery"]["pct"] is not None and state["remaining_flight_s"] > 800
            telemetry = sink.of(UavTelemetry)
            assert len(telemetry) >= 4 and telemetry[-1].alt_frame == "relative_home"
            assert {t.mode for t in telemetry} >= {"STABILIZE", "GUIDED"}
            with pytest.raises(InputError):
                bridge.execute("goto", {"lat": 95.0, "lon": 0.0, "alt_m": 5.0})
            with pytest.raises(InputError):
                bridge.execute("barrel-roll", {})
            bridge.set_tlog(tmp_path / "next.tlog")
            time.sleep(1.2)
        finally:
            bridge.close()
    assert (tmp_path / "next.tlog").stat().st_size > 100
    replay = mavutil.mavlink_connection(str(tlog))
    types: dict[tuple[int, str], int] = {}
    while (msg := replay.recv_match()) is not None:
        key = (msg.get_srcSystem(), msg.get_type())
        types[key] = types.get(key, 0) + 1
    assert types[(1, "HEARTBEAT")] >= 2 and types[(1, "COMMAND_ACK")] >= 3
    assert types[(255, "COMMAND_LONG")] >= 3 and types[(255, "HEARTBEAT")] >= 1


def test_pilot_mode_change_on_the_rc_is_flagged_and_ours_are_not() -> None:
    sink, seen = Sink(), []
    with vehicle_thread(14641, "px4", time_scale=2.0) as link:
        bridge = MavlinkBridge("udpin:127.0.0.1:14641", sink, on_pilot_override=seen.append)
        try:
            assert wait(lambda: bridge.state()["link"] == "ok", 5)
            assert bridge.execute("takeoff", {"alt_m": 3.0}).ok
            assert wait(lambda: bridge.state()["mode"] == "AUTO.LOITER" and bridge.state()["landed"] == "in_air", 6)
            assert bridge.execute("stop").ok and bridge.pilot_override is None and seen == []
            from rendezvous.commands.sim_vehicle import apply_control

            link.post(lambda lk: apply_control(lk, {"mode": "POSCTL"}))
            assert wait(lambda: bridge.pilot_override is not None, 3)
            assert seen[0]["from"] == "AUTO.LOITER" and seen[0]["to"] == "POSCTL"
            assert bridge.state()["pilot_override"]["to"] == "POSCTL"
            bridge.clear_pilot_override()
            assert bridge.state()["pilot_override"] is None
        finally:
            bridge.close()


def test_forward_output_lets_another_gcs_watch_and_command(tmp_path: Path) -> None:
    qgc = open_link("udpin:127.0.0.1:14643", 254, 190)  # a second ground station, as QGroundControl would be
    with vehicle_thread(14642, "arducopter"):
        bridge = MavlinkBridge("udpin:127.0.0.1:14642", Sink(), forward=["udpout:127.0.0.1:14643"])
        try:
            hb = qgc.recv_match(type="HEARTBEAT", blocking=True, timeout=5)
            assert hb is not None and hb.get_srcSystem() == 1 and hb.autopilot == 3
            ours, version = None, None
            for _ in range(10):  # the bridge forwards raw bytes both ways; it sees every ACK, as MAVProxy outputs do
                qgc.mav.command_long_send(1, 1, 512, 0, 148, 0, 0, 0, 0, 0, 0)
                deadline = time.monotonic() + 0.5
                while ours is None and time.monotonic() < deadline:
                    msg = qgc.recv_match(type=["COMMAND_ACK", "AUTOPILOT_VERSION"], blocking=True, timeout=0.1)
                    if msg is not None and msg.get_type() == "AUTOPILOT_VERSION":
                        version = msg
                    elif msg is not None and msg.target_system == 254:
                        ours = msg
                if ours is not None:
                    break
            assert ours is not None and ours.command == 512 and ours.result == 0
            assert version is not None and version.capabilities & 8192  # MAVLINK2
        finally:
            bridge.close()
            qgc.close()
