"""`rendezvous sim-vehicle`: a simulated multirotor speaking real MAVLink 2 (system 1, component 1).

Beyond the contract's flags it takes optional fault and pacing flags (--delay-ms, --refuse,
--time-scale, --cut-link-at/--cut-link-for) and, with --control-stdin, JSON lines on stdin:
  {"cut_s": 4}            cut the link both ways for 4 s       {"restore": true}   end a cut now
  {"mode": "LOITER"}      the pilot switches mode on the RC     {"refuse": ["arm"]} forced refusals
  {"drop_rate": 0.2}      change the drop rate                  {"delay_ms": 150}   change the latency
  {"battery_pct": 20}     set the remaining charge
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import signal
import sys
import threading
import time
from typing import Any

import numpy as np

from rendezvous.adapters.mavlink.link import check_url
from rendezvous.errors import InputError
from rendezvous.sim.vehicle import SimVehicle, VehicleConfig
from rendezvous.sim.vehicle_link import Faults, VehicleLink

NAME = "sim-vehicle"
HELP = "Run a simulated multirotor (ArduCopter or PX4 personality) speaking MAVLink on a pymavlink URL."
REFUSABLE = ("arm", "takeoff", "goto", "orbit", "mode")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--personality", choices=("arducopter", "px4"), required=True)
    p.add_argument("--connect", required=True, metavar="URL", help="pymavlink URL, e.g. udpout:127.0.0.1:14550")
    p.add_argument("--home-lat", type=float, default=15.30, metavar="LAT", help="start/home latitude, degrees")
    p.add_argument("--home-lon", type=float, default=-61.40, metavar="LON", help="start/home longitude, degrees")
    p.add_argument("--home-alt-m", type=float, default=2.0, help="home altitude AMSL, metres (deck height)")
    p.add_argument("--max-speed-mps", type=float, default=10.0, help="horizontal speed limit, m/s")
    p.add_argument("--flight-time-min", type=float, default=15.0, help="minutes of flight on a full battery")
    p.add_argument("--drop-rate", type=float, default=0.0, help="fraction of messages dropped, both ways")
    p.add_argument("--seed", type=int, default=0, help="seed of the fault generator")
    p.add_argument("--delay-ms", type=float, default=0.0, help="latency added both ways, milliseconds")
    p.add_argument("--refuse", action="append", choices=REFUSABLE, default=[], help="always refuse this command")
    p.add_argument("--rtl-alt-m", type=float, default=15.0, help="return altitude above home, metres")
    p.add_argument("--battery-swap-s", type=float, default=180.0, help="seconds disarmed on deck, then a full battery")
    p.add_argument("--time-scale", type=float, default=1.0, help="simulated seconds per wall second (tests)")
    p.add_argument("--cut-link-at", type=float, default=None, help="cut the link this many seconds after start")
    p.add_argument("--cut-link-for", type=float, default=5.0, help="length of the scripted link cut, seconds")
    p.add_argument("--control-stdin", action="store_true", help="read fault/pilot JSON lines on stdin")


def _validate(a: argparse.Namespace) -> None:
    check_url(a.connect)
    if not (-90 <= a.home_lat <= 90 and -180 <= a.home_lon <= 180):
        raise InputError("--home-lat/--home-lon out of range")
    if not 0.5 <= a.max_speed_mps <= 50:
        raise InputError("--max-speed-mps must be in 0.5..50")
    if not 0.5 <= a.flight_time_min <= 120:
        raise InputError("--flight-time-min must be in 0.5..120")
    if not 0.0 <= a.drop_rate < 1.0:
        raise InputError("--drop-rate must be in 0..1")
    if not 0.01 <= a.time_scale <= 100:
        raise InputError("--time-scale must be in 0.01..100")
    if a.delay_ms < 0 or a.rtl_alt_m < 1 or a.battery_swap_s < 0:
        raise InputError("--delay-ms, --battery-swap-s must be >= 0 and --rtl-alt-m >= 1")


def apply_control(link: VehicleLink, cmd: dict[str, Any]) -> None:
    """Apply one control line (see the module docstring) on the loop thread."""
    v, f = link.vehicle, link.faults
    if "cut_s" in cmd:
        f.cut, f.cut_until = True, link.clock() + float(cmd["cut_s"])
    if cmd.get("restore"):
        f.cut, f.cut_until = False, math.inf
    if "mode" in cmd:
        v.state.custom_mode = v.mode_number(str(cmd["mode"]))
        v.set_nav_for_mode()
        v.say(6, f"Mode {cmd['mode']} (RC)")
    if "refuse" in cmd:
        v.config.refuse = frozenset(str(k) for k in cmd["refuse"])
    if "drop_rate" in cmd:
        f.drop_rate = float(cmd["drop_rate"])
    if "delay_ms" in cmd:
        f.delay_s = float(cmd["delay_ms"]) / 1000.0
    if "battery_pct" in cmd:
        v.state.battery_pct = float(cmd["battery_pct"])


def _apply_posted(cmd: dict[str, Any], link: VehicleLink) -> None:
    apply_control(link, cmd)


def _read_stdin(link: VehicleLink) -> None:
    for line in sys.stdin:
        line = line.strip()
        if not line:
            continue
        try:
            cmd = json.loads(line)
            if not isinstance(cmd, dict):
                raise ValueError("not an object")
        except ValueError as err:
            sys.stderr.write(f"sim-vehicle: ignored control line ({err})\n")
            continue
        link.post(functools.partial(_apply_posted, cmd))


class SignalStop:
    """The vehicle's stop flag, set by SIGTERM: a plain attribute, no lock. The demo ends its vehicle with
    terminate() and Linux sends another SIGTERM when the demo dies (PR_SET_PDEATHSIG). A handler calling
    threading.Event.set() deadlocked when the second signal ran it again while the first held the event's lock: the
    vehicle then outlived its demo, asleep for good (seen once, a gdb backtrace of an orphan left by a test run)."""

    def __init__(self) -> None:
        self.flag = False

    def on_signal(self, signum: int, frame: object) -> None:
        """Signal handler: safe to run again while it runs (it only stores True)."""
        self.flag = True

    def is_set(self) -> bool:
        return self.flag


def run(args: argparse.Namespace) -> int:
    _validate(args)
    config = VehicleConfig(
        personality=args.personality,
        home_lat=args.home_lat,
        home_lon=args.home_lon,
        home_alt_amsl=args.home_alt_m,
        max_speed_mps=args.max_speed_mps,
        flight_time_min=args.flight_time_min,
        rtl_alt_m=args.rtl_alt_m,
        battery_swap_s=args.battery_swap_s,
        refuse=frozenset(args.refuse),
    )
    faults = Faults(drop_rate=args.drop_rate, delay_s=args.delay_ms / 1000.0, rng=np.random.default_rng(args.seed))
    wall0, scale = time.monotonic(), args.time_scale
    try:
        link = VehicleLink(SimVehicle(config), args.connect, faults, clock=lambda: (time.monotonic() - wall0) * scale)
    except OSError as err:
        raise InputError(f"cannot open {args.connect}: {err.strerror or err}") from err
    if args.cut_link_at is not None:
        length = args.cut_link_for * scale  # the cut is timed on the simulated clock
        timer = threading.Timer(args.cut_link_at, lambda: link.post(lambda lk: apply_control(lk, {"cut_s": length})))
        timer.daemon = True
        timer.start()
    stop = SignalStop()
    signal.signal(signal.SIGTERM, stop.on_signal)
    if args.control_stdin:
        threading.Thread(target=_read_stdin, args=(link,), daemon=True).start()
    print(f"sim-vehicle {args.personality} on {args.connect} (system 1, component 1, MAVLink 2)", flush=True)
    try:
        link.run(stop)
    finally:
        link.close()
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run this command alone (`python -m rendezvous.commands.sim_vehicle ...`), without the full CLI."""
    parser = argparse.ArgumentParser(prog=f"rendezvous {NAME}", description=HELP)
    add_arguments(parser)
    try:
        return run(parser.parse_args(argv))
    except InputError as err:
        sys.stderr.write(f"rendezvous {NAME}: error: {err}\n")
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
