"""`rendezvous demo`: the console on a recorded encounter replayed live (what `make run` starts).

It imports the configured shared trace (engineered-whale trace0 by default) once,
then replays it into a fresh demo encounter, starting shortly before the first
bearing so a newcomer sees the boat and bearing fans move within seconds. With
`--encounter` naming an earlier demo encounter, the replay goes on where it
stopped (event time from its last event, the trace from where it had got to;
the simulated UAV starts again on the boat's deck there).
Unless the config sets an operating area, the demo's is a circle around the
trace's boat track grown by AREA_MARGIN_M (the check point enforces it, the
console draws it), so the simulated UAV can fly anywhere near the encounter.
"""

from __future__ import annotations

import argparse
import math
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from rendezvous.adapters.store import EventStore
from rendezvous.commands.import_trace import import_trace
from rendezvous.commands.replay import replay_clock, resume_point, start_replay
from rendezvous.commands.serve import REPLAYED_ENCOUNTER_HELP, add_server_arguments, serve, settings_from_args
from rendezvous.core.geo import lon_delta_deg
from rendezvous.errors import InputError

NAME = "demo"
HELP = "Serve the console with a simulated encounter: a shared trace replayed live (and a simulated UAV)."
REPO = Path(__file__).resolve().parents[4]
LEAD_IN_S = 30.0
AREA_MARGIN_M = 4000.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_server_arguments(p, REPLAYED_ENCOUNTER_HELP)
    p.add_argument("--trace-dir", type=Path, help="trace folder (default: the shared engineered-whale traces)")
    p.add_argument("--name", dest="prefix", help="trace prefix (default 2023-11-21_trace0)")
    p.add_argument("--speed", type=float, help="replay speed, trace seconds per wall second (default from config)")


def resolve_trace_dir(path: Path) -> Path:
    """A relative trace folder is looked up from the working directory, then from the checkout."""
    for cand in (path, REPO / path):
        if cand.is_dir():
            return cand.resolve()
    raise InputError(f"demo trace folder not found: {path} (set [demo] trace_dir or --trace-dir)")


def first_bearing_offset(store: EventStore, encounter: str) -> float:
    """Trace seconds from the start of the encounter to LEAD_IN_S before its first detection."""
    t_first = store.query(encounter=encounter, limit=1)[0].t
    for ev in store.iter_encounter(encounter):
        if ev.type == "acoustic_aoa_batch" and ev.payload.get("detections"):
            return max(0.0, ev.t - t_first - LEAD_IN_S)
    return 0.0


def first_boat_fix(store: EventStore, encounter: str, after_t: float) -> tuple[float, float] | None:
    """(lat, lon) of the encounter's first boat fix at or after `after_t`."""
    for ev in store.iter_encounter(encounter):
        if ev.type == "boat_fix" and ev.t >= after_t:
            return float(ev.payload["lat"]), float(ev.payload["lon"])
    return None


def last_boat_fix(store: EventStore, encounter: str) -> tuple[float, float] | None:
    """(lat, lon) of the encounter's last boat fix."""
    last = store.query(encounter=encounter, types=["boat_fix"], limit=1, descending=True)
    return (float(last[0].payload["lat"]), float(last[0].payload["lon"])) if last else None


def boat_area(store: EventStore, encounter: str, margin_m: float = AREA_MARGIN_M) -> tuple[float, float, float] | None:
    """(lat, lon, radius_m): a circle about the centre of the boat fixes' bounding box through the farthest fix,
    grown by `margin_m` and rounded up to 500 m (flat earth, fine over tens of km). Longitudes are taken relative
    to the first fix, so a track across 180 deg has its box there too."""
    fixes = [
        (float(ev.payload["lat"]), float(ev.payload["lon"]))
        for ev in store.iter_encounter(encounter)
        if ev.type == "boat_fix"
    ]
    if not fixes:
        return None
    ref = fixes[0][1]
    pts = [(la, lon_delta_deg(lo, ref)) for la, lo in fixes]
    lat0 = (min(p[0] for p in pts) + max(p[0] for p in pts)) / 2.0
    dlon0 = (min(p[1] for p in pts) + max(p[1] for p in pts)) / 2.0
    k = math.cos(math.radians(lat0))
    far = max(math.hypot(la - lat0, (dlo - dlon0) * k) for la, dlo in pts) * math.radians(1.0) * 6378137.0
    lon0 = lon_delta_deg(ref + dlon0, 0.0)  # wrapped into [-180, 180)
    return round(lat0, 6), round(lon0, 6), math.ceil((far + margin_m) / 500.0) * 500.0


def start_sim_vehicle(
    home: tuple[float, float], time_scale: float, data_dir: Path, flight_time_s: float = 900.0
) -> tuple[subprocess.Popen[bytes], str]:
    """A simulated ArduCopter on the boat, as a separate process; returns it and the URL to listen on.
    ``flight_time_s``: its battery, the planner's configured one (so a full battery means the same to both)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = (data_dir / "sim-vehicle.log").open("ab")
    cmd = [
        sys.executable,
        "-m",
        "rendezvous.cli",
        "sim-vehicle",
        "--personality",
        "arducopter",
        "--connect",
        f"udpout:127.0.0.1:{port}",
        "--home-lat",
        f"{home[0]:.7f}",
        "--home-lon",
        f"{home[1]:.7f}",
        "--time-scale",
        f"{time_scale:g}",
        "--flight-time-min",
        f"{flight_time_s / 60.0:g}",
    ]
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, preexec_fn=_die_with_parent)
    return proc, f"udpin:127.0.0.1:{port}"


def _die_with_parent() -> None:
    """In the vehicle's process before exec: Linux sends it SIGTERM when the demo dies, however it dies (the
    `finally` below does not run on SIGKILL), so no simulated vehicle outlives its demo. No-op elsewhere."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def prepare(settings: Any, encounter: str) -> tuple[str, float, tuple[float, float] | None, tuple[float, float] | None]:
    """Import the demo trace if needed; returns its encounter, the replay start offset, the boat's first fix of
    the replay (where the simulated UAV starts) and, for an `encounter` to be resumed, its `resume_point`.

    Sets the demo operating area (see the module docstring) when the settings have none."""
    demo = settings.demo
    trace_dir = resolve_trace_dir(demo.trace_dir)
    source = f"trace:{demo.prefix}"
    store = EventStore(settings.server.data_dir, settings.store.synchronous)
    try:
        if not any(e["name"] == source and e["events"] for e in store.list_encounters()):
            n = import_trace(store, trace_dir, demo.prefix, source)
            print(f"imported {n} events of {demo.prefix} from {trace_dir}", flush=True)
        skip = first_bearing_offset(store, source)
        t0 = store.query(encounter=source, limit=1)[0].t
        resume = resume_point(store, encounter, source)
        home = first_boat_fix(store, source, t0 + skip if resume is None else resume[1])
        if home is None:  # resumed after the recording had ended: the UAV starts where the boat was last
            home = last_boat_fix(store, source)
        safety = settings.safety
        area = boat_area(store, source)
        if area is not None and safety.area_centre_lat is None and not safety.area_polygon:
            safety.area_centre_lat, safety.area_centre_lon, safety.area_radius_m = area
    finally:
        store.close()
    return source, skip, home, resume


def run(args: argparse.Namespace) -> int:
    extra: dict[str, Any] = {"demo": {}}
    if args.trace_dir:
        extra["demo"]["trace_dir"] = args.trace_dir
    if args.prefix:
        extra["demo"]["prefix"] = args.prefix
    if args.speed:
        extra["demo"]["speed"] = args.speed
    settings = settings_from_args(args, extra)
    name = args.encounter or f"demo-{time.strftime('%Y%m%dT%H%M%S', time.gmtime())}"
    source, skip, home, resume = prepare(settings, name)
    speed = float(settings.demo.speed)
    # Proposals expire in trace time, which runs `speed` times faster than the crew's: keep >= 30 wall seconds.
    settings.planner.proposal_ttl_s = min(3600.0, max(settings.planner.proposal_ttl_s, 30.0 * speed))
    vehicle = None
    if settings.demo.sim_uav and not settings.mavlink.url and home is not None:
        vehicle, url = start_sim_vehicle(home, speed, Path(settings.server.data_dir), settings.planner.flight_time_s)
        settings.mavlink.url = url
        print(f"demo: simulated ArduCopter on the boat, MAVLink at {url}", flush=True)
    # Resumed, event time goes on from the encounter's last event and the trace from where it had got to.
    clock = replay_clock(speed, resume)
    how = "resuming" if resume is not None else "into"
    print(f"demo: replaying {source} at {speed:g}x {how} encounter {name!r}", flush=True)
    try:
        return serve(
            settings,
            name,
            args.seed,
            clock=clock,
            encounter_kind="demo",
            ticks=False,
            on_started=lambda rt: start_replay(rt, source, speed, skip, clock, resume),
        )
    finally:
        if vehicle is not None:
            vehicle.terminate()
            try:
                vehicle.wait(timeout=5)
            except subprocess.TimeoutExpired:
                vehicle.kill()
