"""One closed-loop rendezvous run (the 2025 paper's protocol), through the same pipeline as the field.

The simulator owns the truth (whale track and surfacings) and turns it into measurements: towed-array AOA batches,
boat fixes, UAV telemetry, optional VHF AOA, and the crew's "last seen diving" report. The pipeline
(MemoryLog(keep=False), [estimator, planner]) sees only those. Proposals are executed as autonomy would: at once,
if still live, through the safety check point (core.safety), on the UAV model. The crew steers the boat from the
console (beliefs and maneuver advice). Success: the UAV airborne within the radius of the whale while it is at
the surface. Positions ENU metres in a frame at the whale's start position; times trace seconds.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from geographiclib.geodesic import Geodesic

from rendezvous.app.pipeline import MemoryLog, Pipeline
from rendezvous.app.pipeline_types import Consumer, StoredEvent
from rendezvous.core.geo import LocalFrame
from rendezvous.sim.boat import Boat, BoatConfig
from rendezvous.sim.flight import FlightExecutor, UavModel
from rendezvous.sim.memo_frame import MemoFrame
from rendezvous.sim.sensors import ArrayConfig, TowedArray, VhfConfig, vhf_aoa
from rendezvous.sim.study_config import StudyConfig, run_seed
from rendezvous.sim.whale import WhaleTruth

NEAR_SLACK_M = 1.0
"""Within the radius plus this (ENU m), a fix is checked by geodesic distance (`_Run._met`)."""

ConsumerFactory = Callable[[StudyConfig, int], list[Consumer]]
UavFactory = Callable[[StudyConfig, LocalFrame, tuple[float, float]], UavModel]


def default_consumers(cfg: StudyConfig, seed: int) -> list[Consumer]:
    """The field pipeline: the estimator, then the planner."""
    from rendezvous.app.estimator_consumer import EstimatorConsumer  # the acoustic estimator (other module owner)
    from rendezvous.app.planner_consumer import PlannerConsumer
    from rendezvous.core.dive_model import SurfacingOdds
    from rendezvous.core.estimator_params import EstimatorParams

    # no display particles: nobody looks at them in a study (they do not change the estimate); the surfacing
    # logic asks the dive model whether a silence is a surfacing (core.dive_model.SurfacingOdds)
    est = EstimatorConsumer(EstimatorParams(display_particles=0), seed=seed, dive_model=SurfacingOdds())
    return [est, PlannerConsumer(cfg.planner_params(), seed=seed)]


@dataclass
class _Console:
    """What the crew and the noise study read from the pipeline's output."""

    snapshot: dict[str, Any] | None = None
    advice: dict[str, Any] | None = None
    errors: list[tuple[float, float]] = field(default_factory=list)
    proposals: int = 0


def crew_target(
    snapshot: dict[str, Any] | None, frame: LocalFrame, t: float
) -> tuple[tuple[float, float] | None, float | None]:
    """Where the crew steers: the heaviest candidate (ENU m) of the group heard most recently, and its received
    level (dB) if it was heard in the last minute; (None, None) before any belief."""
    best: tuple[float, dict[str, Any]] | None = None
    for b in (snapshot or {}).get("beliefs", []):
        if not b.get("candidates"):
            continue
        heard = b.get("last_match_t")
        key = float(heard) if isinstance(heard, (int, float)) else -math.inf
        if best is None or key > best[0]:
            best = (key, b)
    if best is None:
        return None, None
    c = max(best[1]["candidates"], key=lambda c: float(c.get("weight", 0.0)))
    e, n = frame.to_enu(float(c["lon"]), float(c["lat"]))
    level = best[1].get("amplitude_db")
    if isinstance(level, (int, float)) and t - best[0] <= 60.0:
        return (float(e), float(n)), float(level)
    return (float(e), float(n)), None


class _Run:
    """One run's world: truth, boat, array, UAV, the pipeline and what the crew reads from it."""

    def __init__(
        self, cfg: StudyConfig, whale: WhaleTruth, run: int, consumers: ConsumerFactory, uav_factory: UavFactory | None
    ) -> None:
        self.cfg, self.whale, self.run = cfg, whale, run
        self.seed = run_seed(cfg.seed, run)
        self.rng = rng = np.random.default_rng(self.seed)
        self.first_end, self.end_t, _ = whale.study_windows(cfg.first_surfacing)
        self.start_t = float(math.floor(self.first_end + rng.uniform(0.0, cfg.start_window_s)))
        lon0, lat0 = whale.position(self.start_t)
        self.frame: LocalFrame = MemoFrame(float(lon0), float(lat0))
        self._grid0: float = 0.0
        self._grid: np.ndarray[Any, np.dtype[np.float64]] | None = None
        self._tabulate()
        # the boat 0.5-1.5 km from the whale, heading roughly at it
        rb, bb = rng.uniform(*cfg.boat_range_m), math.radians(rng.uniform(0.0, 360.0))
        wp = self.w_enu(self.start_t)
        bp = (wp[0] + rb * math.sin(bb), wp[1] + rb * math.cos(bb))
        to_whale = math.degrees(math.atan2(wp[0] - bp[0], wp[1] - bp[1])) % 360.0
        self.boat = Boat(BoatConfig(**cfg.boat_overrides), bp[0], bp[1], (to_whale + rng.uniform(-60, 60)) % 360.0)
        self.array = TowedArray(ArrayConfig(noise_deg=cfg.acoustic_noise_deg, **cfg.array_overrides))
        self.array.place_behind(self.boat_pos, self.boat.heading_deg)
        self.vhf = VhfConfig(noise_deg=cfg.vhf_noise_deg) if cfg.vhf_noise_deg is not None else None
        self.pipe = Pipeline(MemoryLog(keep=False), consumers(cfg, self.seed))
        self.console = _Console()
        self.uav = (uav_factory or FlightExecutor.fast_factory)(cfg, self.frame, self.boat_pos)
        self.execu = FlightExecutor(cfg, self.frame, self.uav)
        self.uav_track: list[list[float]] = []
        self.boat_track: list[list[float]] = [[self.start_t, *self._ll7(self.boat_pos)]]
        self.first_rv: float | None = None
        self.next_vhf = self.start_t

    @property
    def boat_pos(self) -> tuple[float, float]:
        return self.boat.east, self.boat.north

    def w_enu(self, t: float) -> tuple[float, float]:
        """True whale position (ENU m) at t; whole seconds of the run come from a table built once."""
        k = t - self._grid0
        if self._grid is not None and k == int(k) and 0 <= int(k) < self._grid.shape[0]:
            return float(self._grid[int(k), 0]), float(self._grid[int(k), 1])
        lo, la = self.whale.position(t)
        e, n = self.frame.to_enu(float(lo), float(la))
        return float(e), float(n)

    def _tabulate(self) -> None:
        ts = np.arange(self.start_t, self.end_t + 1.0)
        lo, la = self.whale.position(ts)
        e, n = self.frame.to_enu(lo, la)
        self._grid0, self._grid = float(ts[0]), np.stack([e, n], axis=1)

    def lonlat(self, p: tuple[float, float]) -> tuple[float, float]:
        lo, la = self.frame.to_lonlat(p[0], p[1])
        return float(lo), float(la)

    def _ll7(self, p: tuple[float, float]) -> list[float]:
        return [round(x, 7) for x in self.lonlat(p)]

    def feed(self, type_: str, t: float, payload: dict[str, Any]) -> None:
        for ev in self.pipe.submit(type_, t, payload):
            _observe(ev, self.console, self.frame, self.w_enu, self.execu, self.boat_pos, self.boat.velocity)

    def report_fluke_up(self) -> None:
        """The crew's "last seen diving" report of the fluke-up: range +-25 %, bearing +-10 deg (uniform)."""
        c, rng, t = self.cfg, self.rng, self.start_t
        fluke = self.w_enu(self.first_end)
        dx, dy = fluke[0] - self.boat.east, fluke[1] - self.boat.north
        seen_r = max(math.hypot(dx, dy) * (1.0 + rng.uniform(-c.crew_range_err, c.crew_range_err)), 10.0)
        seen_b = (math.degrees(math.atan2(dx, dy)) + rng.uniform(-c.crew_bearing_err_deg, c.crew_bearing_err_deg)) % 360
        blon, blat = self.lonlat(self.boat_pos)
        self.feed("boat_fix", t, _boat_fix(t, self.boat, self.lonlat))
        self.feed(
            "last_seen_diving",
            t,
            {
                "type": "last_seen_diving",
                "t": t,
                "boat_lat": blat,
                "boat_lon": blon,
                "range_m": round(seen_r, 1),
                "bearing_deg": round(seen_b, 2),
                "range_sd_frac": c.crew_range_err,
                "bearing_sd_deg": c.crew_bearing_err_deg,
            },
        )

    def step(self, t: float, dt: float) -> None:
        """One simulator tick ending at t: physics, then the measurements the pipeline gets."""
        wpos, boat, uav = self.w_enu(t), self.boat, self.uav
        boat.decide(t, self.console.advice)
        est, level = crew_target(self.console.snapshot, self.frame, t)
        boat.step(t, dt, est, uav.position() if uav.returning() else None, level)
        self.array.follow(self.boat_pos)
        self.array.listen(t, dt, wpos, self.whale.vocal(t), self.rng)
        uav.step(t, dt, self.boat_pos, boat.velocity)
        up = uav.position()
        if uav.airborne():
            fix = self._ll7(up)
            self.uav_track.append([t, *fix, round(uav.alt_m(), 1)])
            near = math.dist(up, wpos) <= self.cfg.rendezvous_radius_m + NEAR_SLACK_M
            if self.first_rv is None and near and self.whale.at_surface(t) and self._met(t, fix):
                self.first_rv = t
        tick = round(t - self.start_t) % 10 == 0
        if tick:
            self.boat_track.append([t, *self._ll7(self.boat_pos)])
            self.feed("boat_fix", t, _boat_fix(t, boat, self.lonlat))
        if uav.airborne() or tick:
            self.feed("uav_telemetry", t, self.execu.telemetry(t))
        if tick:
            b = self.array.batch(t, self.lonlat((self.array.east, self.array.north)))
            if b is not None:
                self.feed("acoustic_aoa_batch", t, b)
            else:
                self.feed("clock", t, {"t": t})  # silence is noticed on the clock when no batch comes
        if self.vhf is not None and uav.airborne() and self.whale.at_surface(t) and t >= self.next_vhf:
            self.next_vhf = t + self.vhf.every_s
            v = vhf_aoa(t, self.vhf, up, self.lonlat(up), wpos, self.rng)
            if v is not None:
                self.feed("vhf_aoa", t, v)

    def _met(self, t: float, fix: list[float]) -> bool:
        """Success as an evaluation recomputes it from the output: the recorded UAV fix (lon, lat, rounded as
        written) within the radius of the truth's whale position, by WGS84 geodesic distance. The ENU distance of
        the run's frame agrees to millimetres, but a rendezvous on the radius's edge must count the same both ways."""
        wlon, wlat = self.whale.position(t)
        d = Geodesic.WGS84.Inverse(fix[1], fix[0], float(wlat), float(wlon), Geodesic.DISTANCE)["s12"]
        return bool(d <= self.cfg.rendezvous_radius_m)

    def record(self) -> dict[str, Any]:
        u = self.uav
        return {
            "run": self.run,
            "seed": self.seed,
            "start_t": self.start_t,
            "end_t": self.end_t,
            "success": self.first_rv is not None,
            "first_rendezvous_t": self.first_rv,
            "flights": u.flights(),
            "battery_empty_airborne": u.battery_empty_airborne(),
            "uav_track": self.uav_track,
            "boat_track": self.boat_track,
            "failsafe_rtl": u.failsafe_rtl(),
            "proposals": self.execu.stats(),
            "maneuvers": self.boat.maneuvers,
            "min_error_by_surfacing_m": _min_errors(self.console.errors, self.whale, self.start_t, self.end_t),
        }


def run_one(
    cfg: StudyConfig,
    whale: WhaleTruth,
    run: int,
    consumers: ConsumerFactory = default_consumers,
    uav_factory: UavFactory | None = None,
) -> dict[str, Any]:
    """Simulate run `run` (seeded from cfg.seed and run) and return its record (contracts.md run shape + extras)."""
    r = _Run(cfg, whale, run, consumers, uav_factory)
    try:
        r.report_fluke_up()
        t, dt = r.start_t, 1.0
        while t < r.end_t:
            t += dt
            r.step(t, dt)
    finally:
        r.uav.close()
    return r.record()


def _boat_fix(t: float, boat: Boat, lonlat: Callable[[tuple[float, float]], tuple[float, float]]) -> dict[str, Any]:
    lon, lat = lonlat((boat.east, boat.north))
    return {
        "type": "boat_fix",
        "source": "sim-gps",
        "t": t,
        "lat": lat,
        "lon": lon,
        "heading_deg": round(boat.heading_deg % 360.0, 3) % 360.0,
        "cog_deg": round(boat.heading_deg % 360.0, 3) % 360.0,
        "sog_mps": round(boat.speed_mps, 3),
    }


def _observe(
    ev: StoredEvent,
    console: _Console,
    frame: LocalFrame,
    w_enu: Callable[[float], tuple[float, float]],
    execu: FlightExecutor,
    boat: tuple[float, float],
    boat_v: tuple[float, float],
) -> None:
    if ev.type == "belief_snapshot":
        console.snapshot = ev.payload
        truth = w_enu(ev.t)
        errs = []
        for b in ev.payload.get("beliefs", []):
            cands = b.get("candidates") or []
            if cands:
                c = max(cands, key=lambda c: float(c.get("weight", 0.0)))
                e, n = frame.to_enu(float(c["lon"]), float(c["lat"]))
                errs.append(math.hypot(float(e) - truth[0], float(n) - truth[1]))
        if errs:
            console.errors.append((ev.t, min(errs)))
    elif ev.type == "maneuver_advice":
        console.advice = ev.payload
    elif ev.type == "proposal":
        execu.execute(ev.t, ev.payload, boat, boat_v)


def _min_errors(errors: list[tuple[float, float]], whale: WhaleTruth, t0: float, t1: float) -> list[float | None]:
    """Minimum localisation error (m) during each surfacing that starts inside [t0, t1]."""
    out: list[float | None] = []
    for s, e in whale.surface:
        if s < t0 or s > t1:
            continue
        inside = [err for t, err in errors if s <= t <= e]
        out.append(round(min(inside), 1) if inside else None)
    return out
