"""Flight commands of the ground-station client, per autopilot.

ArduCopter: takeoff = GUIDED, arm, NAV_TAKEOFF (altitude above home); goto = GUIDED then DO_REPOSITION as
COMMAND_INT in GLOBAL_RELATIVE_ALT_INT; orbit = CIRCLE_RADIUS/RATE/OPTIONS, DO_REPOSITION to the centre,
then CIRCLE mode on arrival (CIRCLE_OPTIONS bit 2: circle about the current position); rtl = RTL;
land = LAND; stop = BRAKE.
PX4: takeoff = (AUTO.LOITER if the mode cannot arm), arm, NAV_TAKEOFF (altitude AMSL); goto =
DO_REPOSITION as COMMAND_INT in GLOBAL_INT (AMSL) with the change-mode flag; orbit = DO_ORBIT as
COMMAND_INT; rtl = NAV_RETURN_TO_LAUNCH; land = NAV_LAND; stop = AUTO.LOITER (hold).
Both: set_home = DO_SET_HOME as COMMAND_INT with the boat's position (home follows the boat); a takeoff
refused as TEMPORARILY_REJECTED (as after an on-deck auto-disarm) arms again and is repeated once, unless the
mode changed meanwhile (a takeover).
Altitudes given to these functions are metres above home unless named `_amsl`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from rendezvous.adapters.mavlink.client_protocol import AckResult, StepCallback
from rendezvous.adapters.mavlink.client_state import VehicleView
from rendezvous.core.geo import lon_delta_deg

if TYPE_CHECKING:
    from rendezvous.adapters.mavlink.client import GroundStation

CMD_NAV_RTL, CMD_NAV_LAND, CMD_NAV_TAKEOFF, CMD_DO_ORBIT = 20, 21, 22, 34
CMD_DO_SET_HOME, CMD_DO_REPOSITION = 179, 192
FRAME_GLOBAL_INT, FRAME_GLOBAL_RELATIVE_ALT_INT = 5, 6
TEMP_REJECTED = 1  # MAV_RESULT_TEMPORARILY_REJECTED
HEARTBEAT_WAIT_S = 2.5  # two heartbeats at the usual 1 Hz
PX4_ARMABLE = {"MANUAL", "ALTCTL", "POSCTL", "AUTO.LOITER", "AUTO.TAKEOFF", "STABILIZED", "ACRO"}
ARRIVED_M, ARRIVED_ALT_M = 3.0, 2.0
EARTH_R = 6378137.0


def _fail(reason: str) -> AckResult:
    return AckResult(False, "failed", reason)


def _chain(results: list[AckResult], last: AckResult) -> AckResult:
    """One result for a multi-step command: the last step's outcome, every step's events."""
    steps = tuple(ev for r in [*results, last] for ev in r.steps)
    return AckResult(last.ok, last.stage, last.reason, last.attempts, last.result, steps)


def _ready(gs: GroundStation) -> tuple[VehicleView, str | None]:
    view = gs.snapshot()
    if gs.link != "ok":
        return view, f"link {gs.link}"
    if view.autopilot is None:
        return view, "no vehicle heartbeat yet"
    return view, None


def _amsl(view: VehicleView, alt_m: float) -> float | None:
    home = view.home_alt()
    return None if home is None else home + alt_m


def _expect(gs: GroundStation, *names: str) -> None:
    gs.pending_circle = None
    gs.expected_modes = set(names)
    gs.flight_gen += 1


def takeoff(gs: GroundStation, alt_m: float, on_step: StepCallback | None) -> AckResult:
    """Take off to alt_m above home."""
    view, why = _ready(gs)
    if why:
        return _fail(f"takeoff: {why}")
    done: list[AckResult] = []

    def climbing(v: VehicleView) -> bool:
        return v.landed in ("taking_off", "in_air") or (v.alt_m or 0.0) > 0.5

    steps: list[Callable[[], AckResult]]
    if view.autopilot == "ardupilot":
        _expect(gs, "GUIDED")
        steps = [lambda: gs.set_mode("GUIDED", on_step), lambda: gs.arm(on_step)]
        params: tuple[float, ...] = (0, 0, 0, math.nan, math.nan, math.nan, alt_m)
    else:
        _expect(gs, "AUTO.TAKEOFF", "AUTO.LOITER")
        steps = [lambda: gs.arm(on_step)]
        if view.mode not in PX4_ARMABLE and view.autopilot == "px4":
            steps.insert(0, lambda: gs.set_mode("AUTO.LOITER", on_step))
        amsl = _amsl(view, alt_m)
        params = (-1, 0, 0, math.nan, math.nan, math.nan, amsl if amsl is not None else math.nan)
    for step in steps:
        r = step()
        if not r.ok:
            return _chain(done, r)
        done.append(r)
    last = gs.command(CMD_NAV_TAKEOFF, params, step="takeoff", done=climbing, on_step=on_step)
    if last.result == TEMP_REJECTED and _disarmed_in_our_mode(gs):
        # Lost ACKs can spend the autopilot's disarm delay (10 s on deck) between arm and takeoff, and it
        # disarms: arm once more and repeat the takeoff, once.
        done.append(last)
        again = gs.arm(on_step)
        if not again.ok:
            return _chain(done, again)
        done.append(again)
        last = gs.command(CMD_NAV_TAKEOFF, params, step="takeoff", done=climbing, on_step=on_step)
    return _chain(done, last)


def _disarmed_in_our_mode(gs: GroundStation) -> bool:
    """After a refused takeoff: a heartbeat newer than the refusal shows the vehicle disarmed and still in a mode
    this takeoff set. A mode changed meanwhile is an operator (or a failsafe) taking over, never undone from here;
    no fresh heartbeat within HEARTBEAT_WAIT_S means no retry either."""
    since = gs.clock()
    fresh = gs.wait_for(lambda v: (v.last_heartbeat_t or -math.inf) > since, HEARTBEAT_WAIT_S)
    view = gs.snapshot()
    return fresh and view.armed is False and view.mode in gs.expected_modes


def _reposition(
    gs: GroundStation,
    view: VehicleView,
    lat: float,
    lon: float,
    alt_m: float,
    speed_mps: float | None,
    on_step: StepCallback | None,
    step: str,
) -> AckResult:
    speed = speed_mps if speed_mps and speed_mps > 0 else -1.0
    if view.autopilot == "ardupilot":
        return gs.command(
            CMD_DO_REPOSITION,
            (speed, 0, 0, math.nan, lat, lon, alt_m),
            frame=FRAME_GLOBAL_RELATIVE_ALT_INT,
            step=step,
            on_step=on_step,
        )
    amsl = _amsl(view, alt_m)
    if amsl is None:
        return _fail(f"{step}: home altitude unknown")
    return gs.command(
        CMD_DO_REPOSITION, (speed, 1, 0, math.nan, lat, lon, amsl), frame=FRAME_GLOBAL_INT, step=step, on_step=on_step
    )


def goto(
    gs: GroundStation, lat: float, lon: float, alt_m: float, speed_mps: float | None, on_step: StepCallback | None
) -> AckResult:
    """Fly to (lat, lon) at alt_m above home and hold there."""
    view, why = _ready(gs)
    if why:
        return _fail(f"goto: {why}")
    done: list[AckResult] = []
    if view.autopilot == "ardupilot":
        _expect(gs, "GUIDED")
        if view.mode != "GUIDED" or gs.other_mode_in_flight("GUIDED"):  # an orbit's CIRCLE may not show yet
            r = gs.set_mode("GUIDED", on_step)
            if not r.ok:
                return r
            done.append(r)
    else:
        _expect(gs, "AUTO.LOITER")
    return _chain(done, _reposition(gs, view, lat, lon, alt_m, speed_mps, on_step, "reposition"))


def orbit(
    gs: GroundStation,
    lat: float,
    lon: float,
    alt_m: float,
    radius_m: float,
    speed_mps: float,
    clockwise: bool,
    on_step: StepCallback | None,
) -> AckResult:
    """Circle (lat, lon) at radius_m, alt_m above home, speed_mps along the circle."""
    view, why = _ready(gs)
    if why:
        return _fail(f"orbit: {why}")
    if view.autopilot != "ardupilot":
        _expect(gs, "ORBIT")
        amsl = _amsl(view, alt_m)
        if amsl is None:
            return _fail("orbit: home altitude unknown")
        radius = abs(radius_m) if clockwise else -abs(radius_m)
        return gs.command(
            CMD_DO_ORBIT,
            (radius, abs(speed_mps), 0, 0, lat, lon, amsl),
            frame=FRAME_GLOBAL_INT,
            step="orbit",
            on_step=on_step,
        )
    rate = math.degrees(abs(speed_mps) / max(abs(radius_m), 1.0)) * (1 if clockwise else -1)
    for name, value in (
        ("CIRCLE_RADIUS", abs(radius_m) * 100.0),
        ("CIRCLE_RATE", max(-90.0, min(90.0, rate))),
        ("CIRCLE_OPTIONS", 4.0),
    ):
        if not gs.set_param(name, value):
            return _fail(f"orbit: parameter {name} not confirmed by the vehicle")
    r = goto(gs, lat, lon, alt_m, None, on_step)
    if r.ok:
        _expect(gs, "GUIDED", "CIRCLE")
        gs.pending_circle = (lat, lon, alt_m, on_step)
        check_circle_arrival(gs)
    return r


def check_circle_arrival(gs: GroundStation) -> None:
    """ArduCopter orbit: once at the centre, switch to CIRCLE (on the worker thread)."""
    pending = gs.pending_circle
    if pending is None:
        return
    lat, lon, alt_m, on_step = pending
    view = gs.snapshot()
    if view.lat is None or view.lon is None or view.alt_m is None:
        return
    dn = math.radians(view.lat - lat) * EARTH_R
    de = math.radians(lon_delta_deg(view.lon, lon)) * EARTH_R * math.cos(math.radians(lat))
    if math.hypot(dn, de) <= ARRIVED_M and abs(view.alt_m - alt_m) <= ARRIVED_ALT_M:
        gs.pending_circle = None
        gen = gs.flight_gen

        def circle() -> None:
            if gs.flight_gen == gen:  # not overtaken by another flight command while queued
                gs.set_mode("CIRCLE", on_step)

        gs.post_job(circle)


def rtl(gs: GroundStation, on_step: StepCallback | None) -> AckResult:
    view, why = _ready(gs)
    if why:
        return _fail(f"rtl: {why}")
    if view.autopilot == "ardupilot":
        _expect(gs, "RTL", "LAND")
        return gs.set_mode("RTL", on_step)
    _expect(gs, "AUTO.RTL", "AUTO.LAND")
    return gs.command(CMD_NAV_RTL, (), step="rtl", done=lambda v: v.mode == "AUTO.RTL", on_step=on_step)


def land(gs: GroundStation, on_step: StepCallback | None) -> AckResult:
    view, why = _ready(gs)
    if why:
        return _fail(f"land: {why}")
    if view.autopilot == "ardupilot":
        _expect(gs, "LAND")
        return gs.set_mode("LAND", on_step)
    _expect(gs, "AUTO.LAND")
    return gs.command(
        CMD_NAV_LAND,
        (0, 0, 0, math.nan, math.nan, math.nan, math.nan),
        step="land",
        done=lambda v: v.mode == "AUTO.LAND",
        on_step=on_step,
    )


def stop(gs: GroundStation, on_step: StepCallback | None) -> AckResult:
    """Hold position where the vehicle is."""
    view, why = _ready(gs)
    if why:
        return _fail(f"stop: {why}")
    name = "BRAKE" if view.autopilot == "ardupilot" else "AUTO.LOITER"
    _expect(gs, name)
    return gs.set_mode(name, on_step)


def set_home(
    gs: GroundStation, lat: float, lon: float, alt_amsl: float | None, on_step: StepCallback | None
) -> AckResult:
    """Move home to (lat, lon, alt_amsl): the boat's latest fix. Altitude defaults to the current home's."""
    view, why = _ready(gs)
    if why:
        return _fail(f"set_home: {why}")
    alt = alt_amsl if alt_amsl is not None else view.home_alt()
    return gs.command(
        CMD_DO_SET_HOME,
        (0, 0, 0, math.nan, lat, lon, alt if alt is not None else math.nan),
        frame=FRAME_GLOBAL_INT,
        step="set_home",
        on_step=on_step,
    )
