"""bench/transform_days.py. On the short whale-day fixture (tests/fixtures/dswp_short): a moved day keeps every
distance and the dive schedule, turns the headings, really crosses the antimeridian off Fiji, and the closed-loop
study runs on it with the success it reports recomputable from its tracks and the moved truth. On the shared
engineered-whale trace 2023-11-21 trace0 (read from ../shared/data): a moved trace keeps its bearings' errors."""

from __future__ import annotations

import csv
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from geographiclib.geodesic import Geodesic
from tests.integration import bench_module

from rendezvous.commands.simulate import run_study
from rendezvous.sim.study_config import StudyConfig
from rendezvous.sim.whale import WhaleTruth

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "dswp_short"
G = Geodesic.WGS84


def _steps_m(w: WhaleTruth) -> list[float]:
    return [G.Inverse(w.lat[i], w.lon[i], w.lat[i + 1], w.lon[i + 1])["s12"] for i in range(0, w.t.size - 1, 97)]


def _travel_azimuth(w: WhaleTruth) -> float:
    return float(G.Inverse(w.lat[0], w.lon[0], w.lat[-1], w.lon[-1])["azi1"])


@pytest.mark.parametrize("index", range(4))
def test_a_moved_day_keeps_distances_and_schedule_and_turns_headings(tmp_path: Path, index: int) -> None:
    tf = bench_module.load("transform_days")
    move = tf.MOVES[index]
    name = tf.transform_day(FIXTURE, "short_", tmp_path, move)
    src, dst = WhaleTruth.load(FIXTURE, "short_"), WhaleTruth.load(tmp_path, name)
    assert np.array_equal(dst.t, src.t + move.shift_s)
    assert np.array_equal(dst.surface, src.surface + move.shift_s)
    assert np.array_equal(dst.silence, src.silence + move.shift_s)
    assert np.max(np.abs(np.subtract(_steps_m(dst), _steps_m(src)))) < 0.01  # metres: 1 cm, every 97th 1 s step
    assert float(dst.lat[0]) == pytest.approx(move.lat0, abs=1e-9)
    assert math.cos(math.radians(float(dst.lon[0]) - move.lon0)) == pytest.approx(1.0, abs=1e-12)
    want = ((-1.0 if move.mirror else 1.0) * _travel_azimuth(src) + move.rotate_deg) % 360.0
    assert _travel_azimuth(dst) % 360.0 == pytest.approx(want, abs=0.05)  # 3 km: the local plane's azimuth
    assert np.all((dst.lon >= -180.0) & (dst.lon < 180.0))
    headings = (tmp_path / f"{name}surface_interval.csv").read_text().split()
    assert headings[2].endswith(",None")  # a missing fluke heading stays missing
    turned = float(headings[0].split(",")[2])
    assert turned == pytest.approx(((-128.9 if move.mirror else 128.9) + move.rotate_deg) % 360.0)


def test_the_fiji_day_crosses_the_antimeridian_and_the_study_runs_on_it(tmp_path: Path) -> None:
    tf = bench_module.load("transform_days")
    # the fixture's whale travels 0.6 km east once turned like the Fiji day: start it 200 m short of 180 deg
    move = replace(next(m for m in tf.MOVES if "antimeridian" in m.name), lon0=179.998)
    name = tf.transform_day(FIXTURE, "short_", tmp_path, move)
    w = WhaleTruth.load(tmp_path, name)
    assert np.any(w.lon > 179.9) and np.any(w.lon < -179.9)  # fixes on both sides of 180 deg
    out = run_study(StudyConfig(tmp_path, name, flight_time_min=5.0, runs=1, seed=4), workers=1)
    run = out["runs"][0]
    for track in (run["boat_track"], run["uav_track"]):
        lons = [p[1] for p in track]
        assert len(lons) > 50 and all(-180.0 <= x < 180.0 for x in lons)
        assert min(lons) < -179.9 and max(lons) > 179.9  # seed 4: the boat and the UAV both cross the line
    # the check point measures the way home the short way: before, a boat and target either side of 180 deg were
    # 40,000 km apart and the go-to "needed" millions of seconds of battery (seed 4: two such refusals)
    needed = [int(x) for why in run["proposals"]["refusals"] for x in re.findall(r"(\d+) s needed", why)]
    assert all(n < 3600 for n in needed), run["proposals"]["refusals"]
    sim = bench_module.load("bench_simulate")
    assert sim.recompute(run, w, 200.0) == run["success"]
    assert run["flights"] >= 1 and not run["battery_empty_airborne"]


def _bearing_errors(trace_dir: Path, prefix: str) -> tuple[list[float], int]:
    """Per valid bearing row: its error against the truth (deg; acoustic: the nearer of the mirror pair; VHF:
    counter-clockwise from east, as the engineered traces write it), and the number of rows without a bearing."""
    truth = np.array([[float(x) for x in r[:3]] for r in csv.reader((trace_dir / f"{prefix}ground_truth.csv").open())])
    lon_u = np.unwrap(truth[:, 1], period=360.0)
    errs, blank = [], 0
    for r in csv.reader((trace_dir / f"{prefix}aoa.csv").open()):
        t, lon, lat = float(r[0]), float(r[1]), float(r[2])
        c1, c2 = (float(x) if x.strip() else math.nan for x in r[4:6])
        if not (math.isfinite(c1) and math.isfinite(c2) and math.isfinite(lon)):
            blank += 1
            continue
        az = G.Inverse(lat, lon, np.interp(t, truth[:, 0], truth[:, 2]), np.interp(t, truth[:, 0], lon_u))["azi1"]
        offs = [abs((b - az + 180.0) % 360.0 - 180.0) for b in ((90.0 - c1,) if r[7] == "vhf" else (c1, c2))]
        errs.append(min(offs))
    return errs, blank


@pytest.mark.parametrize("index", [1, 3])  # Andenes mirrored, Fiji across the antimeridian
def test_a_moved_engineered_trace_keeps_its_bearing_errors(shared_data: Path, tmp_path: Path, index: int) -> None:
    tf = bench_module.load("transform_days")
    src = shared_data / "traces" / "engineered-whale-2023-11"
    name = tf.transform_day(src, "2023-11-21_trace0", tmp_path, tf.MOVES[index], with_aoa=True)
    before, blank_before = _bearing_errors(src, "2023-11-21_trace0")
    after, blank_after = _bearing_errors(tmp_path, name)
    assert blank_after == blank_before > 0 and len(after) == len(before) > 3000
    # the same errors, to the meridians' convergence over the VHF ranges at 69 N
    assert np.max(np.abs(np.subtract(after, before))) < 0.15
    assert (tmp_path / f"{name}interpolated_c1_trace.csv").read_text().startswith("interpolated_c1_times,")
