"""The study's UAV flown as the MAVLink simulated vehicle, through the ground-station client, over loopback UDP.

The vehicle (`rendezvous.sim.vehicle` behind `vehicle_link`) runs on a thread on a simulated clock that this
model advances one study tick at a time; the client (`adapters.mavlink.client.GroundStation`) sees that same clock.
Commands go to a worker thread, as the bridge serialises them (takeoff = GUIDED + arm + NAV_TAKEOFF, goto =
DO_REPOSITION, orbit = CIRCLE/DO_ORBIT, rtl with DO_SET_HOME kept on the moving boat). Each tick waits until the
vehicle has stepped and the client has its new position, so runs are repeatable, and about 50-100x real time.
ENU metres in the study frame at the interface, WGS84 on the link, seconds.
"""

from __future__ import annotations

import math
import queue
import socket
import threading
import time
from typing import Any

from rendezvous.adapters.mavlink.client import GroundStation
from rendezvous.core.geo import LocalFrame
from rendezvous.core.safety import RETURNING_MODES
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.vehicle import Personality, SimVehicle, VehicleConfig
from rendezvous.sim.vehicle_link import Faults, VehicleLink

HOME_EVERY_S = 1.0  # boat GPS forwarded as the vehicle's home at 1 Hz while it comes back
WAIT_S = 2.0
BUSY_WAIT_S = 0.25


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class MavlinkUavModel:
    """UavModel over the MAVLink simulated vehicle (ArduCopter personality by default)."""

    def __init__(
        self, cfg: StudyConfig, frame: LocalFrame, start: tuple[float, float], personality: Personality = "arducopter"
    ) -> None:
        self.cfg, self.frame = cfg, frame
        lon, lat = frame.to_lonlat(*start)
        vcfg = VehicleConfig(
            personality=personality,
            home_lat=float(lat),
            home_lon=float(lon),
            max_speed_mps=cfg.uav_speed_mps,
            flight_time_min=cfg.flight_time_min,
            rtl_alt_m=cfg.planner_params().cruise_alt_m,
            battery_swap_s=cfg.battery_swap_s,
        )
        self.sim_t = 0.0
        port = _free_udp_port()
        self.link = VehicleLink(SimVehicle(vcfg), f"udpout:127.0.0.1:{port}", Faults(), clock=lambda: self.sim_t)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self.link.run, args=(self._stop, 0.001), daemon=True)
        self._thread.start()
        self.gs = GroundStation(f"udpin:127.0.0.1:{port}", clock=lambda: self.sim_t, ack_timeout_s=0.5).start()
        self._jobs: queue.Queue[tuple[str, dict[str, Any]] | None] = queue.Queue()
        self._idle = threading.Event()
        self._idle.set()
        self._worker = threading.Thread(target=self._work, daemon=True)
        self._worker.start()
        self._airborne = False
        self._flights = 0
        self._empty = False
        self._returning = False
        self._takeoff_t = -math.inf
        self._next_home = 0.0
        self._boat = start
        self._boat_v = (0.0, 0.0)
        self.refusals: list[str] = []
        deadline = time.monotonic() + 10.0
        while not self.gs.wait_connected(0.05) and time.monotonic() < deadline:
            self._tick(0.2)

    # ------------------------------------------------------------ clock

    def _tick(self, dt: float) -> None:
        """Advance the shared clock by dt and wait until the vehicle stepped and the client heard of it.

        Commands first get the chance to finish their exchanges (mode, arm, command, ACK) on the frozen clock;
        one that waits for the vehicle to move (a takeoff waits for the climb) is let go after BUSY_WAIT_S."""
        self._idle.wait(BUSY_WAIT_S)
        self.sim_t += dt
        done = threading.Event()
        self.link.post(lambda _lk: done.set())
        done.wait(WAIT_S)
        target = self.sim_t
        self.gs.wait_for(lambda v: v.last_position_t is not None and v.last_position_t >= target, WAIT_S)

    # ------------------------------------------------------------ commands

    def _work(self) -> None:
        while True:
            job = self._jobs.get()
            if job is None:
                return
            kind, p = job
            self._idle.clear()
            try:
                r = self._send(kind, p)
            except (OSError, ValueError, RuntimeError) as err:
                self.refusals.append(f"{kind}: {err}")
                continue
            finally:
                if self._jobs.empty():
                    self._idle.set()
            if r is not None and not r.ok:
                self.refusals.append(f"{kind}: {r.reason}")

    def _send(self, kind: str, p: dict[str, Any]) -> Any:
        alt = self.cfg.planner_params().cruise_alt_m
        if kind == "home":
            self._set_home()
            return None
        if kind == "takeoff":
            return self.gs.takeoff(alt)
        if kind in ("goto", "orbit"):
            lon, lat = self.frame.to_lonlat(float(p["east"]), float(p["north"]))
            if kind == "orbit" and (p.get("radius_m") or 0.0) > 1.0:
                return self.gs.orbit(float(lat), float(lon), alt, float(p["radius_m"]), self.cfg.uav_speed_mps)
            return self.gs.goto(float(lat), float(lon), alt)
        if kind == "rtl":
            self._set_home()
            return self.gs.rtl()
        if kind == "land":
            return self.gs.land()
        return None

    def _set_home(self) -> None:
        """Home = the boat, led by one update interval (so the vehicle descends onto where the deck will be)."""
        lead = HOME_EVERY_S if self._returning else 0.0
        lon, lat = self.frame.to_lonlat(self._boat[0] + self._boat_v[0] * lead, self._boat[1] + self._boat_v[1] * lead)
        self.gs.set_home(float(lat), float(lon))

    def command(self, t: float, kind: str, params: dict[str, Any]) -> tuple[bool, str]:
        v = self.gs.snapshot()
        if kind == "takeoff" and v.airborne:
            return False, "already airborne"
        if kind in ("goto", "orbit") and not (v.airborne or self._takeoff_pending()):
            return False, "not airborne"
        if kind in ("rtl", "land"):
            self._returning = True
        if kind == "takeoff":
            self._takeoff_t = self.sim_t
        self._idle.clear()
        self._jobs.put((kind, dict(params)))
        return True, "queued"

    def _takeoff_pending(self) -> bool:
        """A takeoff was asked for in the last 30 s (the legs after it are queued behind it)."""
        return self.sim_t - self._takeoff_t <= 30.0

    # ------------------------------------------------------------ UavModel

    def step(self, t: float, dt: float, boat: tuple[float, float], boat_v: tuple[float, float]) -> None:
        self._boat, self._boat_v = boat, boat_v
        if t >= self._next_home:  # home follows the boat (faster while the vehicle comes back to it)
            self._next_home = t + (HOME_EVERY_S if self._returning else 5.0 * HOME_EVERY_S)
            self._idle.clear()
            self._jobs.put(("home", {}))
        self._tick(dt)
        v = self.gs.snapshot()
        air = v.airborne
        if air and not self._airborne:
            self._flights += 1
        if not air and self._airborne:
            self._returning = False
        if air and v.remaining_flight_s is not None and v.remaining_flight_s <= 0.0:
            self._empty = True
        if air and (v.mode or "").upper() in RETURNING_MODES:
            self._returning = True
        self._airborne = air

    def position(self) -> tuple[float, float]:
        v = self.gs.snapshot()
        if v.lat is None or v.lon is None or not self._airborne:
            return self._boat
        e, n = self.frame.to_enu(v.lon, v.lat)
        return float(e), float(n)

    def alt_m(self) -> float:
        return float(self.gs.snapshot().alt_m or 0.0)

    def airborne(self) -> bool:
        return self._airborne

    def returning(self) -> bool:
        return self._returning and self._airborne

    def telemetry_fields(self) -> dict[str, Any]:
        v = self.gs.snapshot()
        rem = v.remaining_flight_s
        return {
            "alt_m": round(max(float(v.alt_m or 0.0), -500.0), 2),
            "landed": v.landed if v.landed in ("on_ground", "in_air", "taking_off", "landing") else "unknown",
            "armed": bool(v.armed),
            "mode": (v.mode or "UNKNOWN")[:32],
            "remaining_flight_s": None if rem is None or not math.isfinite(rem) else max(float(rem), 0.0),
            "battery_pct": None if v.battery_pct is None else max(0.0, min(100.0, float(v.battery_pct))),
        }

    def flights(self) -> int:
        return self._flights

    def battery_empty_airborne(self) -> bool:
        return self._empty

    def failsafe_rtl(self) -> int:
        return sum(1 for _t, _s, text in self.gs.snapshot().statustexts if "battery critical" in text.lower())

    def close(self) -> None:
        self._jobs.put(None)
        self._worker.join(timeout=2.0)
        self.gs.close()
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.link.close()
