"""The reserve guard against the simulated vehicle over MAVLink: a UAV left orbiting far out comes home in time.

The vehicle's clock runs 20x (a 5 min battery drains in 15 wall seconds), ports 14645-14646.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from tests.adapters.mavlink.inproc import vehicle_thread
from tests.adapters.mavlink.test_bridge import wait
from tests.app.server_fixtures import make_settings

from rendezvous.adapters.mavlink.bridge import MavlinkBridge
from rendezvous.app.checkpoint import CheckPoint
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.reserve_guard import ReserveGuard
from rendezvous.app.runtime import Runtime
from rendezvous.core import safety

HOME = (15.30, -61.40)


def test_a_uav_left_orbiting_far_out_is_sent_home_and_lands_on_the_deck_with_its_reserve(tmp_path: Path) -> None:
    rt = Runtime(make_settings(tmp_path), [], encounter="guard", ticks=False)
    rt.start()
    now = time.time()
    boat = {"t": now, "lat": HOME[0], "lon": HOME[1], "heading_deg": 0.0, "cog_deg": 0.0, "sog_mps": 0.0}
    rt.view.apply(StoredEvent(1, "boat_fix", now, boat, "guard"))
    with vehicle_thread(14645, "arducopter", time_scale=20.0, flight_time_min=5.0):
        bridge = MavlinkBridge("udpin:127.0.0.1:14645", rt.ingest_nowait, telemetry_hz=4.0)
        try:
            cp = CheckPoint(rt, bridge)
            guard = ReserveGuard(rt, cp, lead_s=10.0)
            assert wait(lambda: bridge.state()["link"] == "ok" and bridge.state()["remaining_flight_s"], 5)
            assert cp.submit("operator", "takeoff", {"alt_m": 30.0}, "operator").accepted
            assert wait(lambda: bridge.state()["airborne"], 5)
            out_lat = HOME[0] + math.degrees(700.0 / safety.EARTH_R)
            orbit = {"lat": out_lat, "lon": HOME[1], "alt_m": 30.0, "radius_m": 40.0}
            assert cp.submit("operator", "orbit", orbit, "operator").accepted  # then nobody does anything
            fired = None
            deadline = time.monotonic() + 30.0
            while fired is None and time.monotonic() < deadline:
                fired = guard.step()
                time.sleep(0.05)
            assert fired is not None and fired["accepted"], fired
            left_then = bridge.state()["remaining_flight_s"]
            assert wait(lambda: bridge.state()["mode"] == "RTL", 3)
            assert wait(lambda: not bridge.state()["airborne"], 30)
            st = bridge.state()
            pos = st["position"]
            east, north = safety.to_enu(pos["lat"], pos["lon"], *HOME)
            assert math.hypot(east, north) < 30.0, "on the deck"
            reserve = cp.limits.reserve_s
            # 127 s of 120 here; 15 s of slack for a loaded machine (half a wall second at 20x)
            assert st["remaining_flight_s"] >= reserve - 15.0, (left_then, st["remaining_flight_s"])
        finally:
            bridge.close()
            rt.stop()
