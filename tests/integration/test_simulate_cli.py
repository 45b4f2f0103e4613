"""`rendezvous simulate` end to end: contract output shape, determinism per seed, success recomputed from tracks.

Runs the real pipeline (estimator + planner) on a short whale-day fixture (tests/fixtures/dswp_short: a real
DSWP track with a compressed surfacing schedule), two runs, then run 0 again alone on one worker.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import pytest
from geographiclib.geodesic import Geodesic

from rendezvous.cli import main
from rendezvous.sim.whale import WhaleTruth

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "dswp_short"
RUN_KEYS = {
    "run",
    "seed",
    "start_t",
    "end_t",
    "success",
    "first_rendezvous_t",
    "flights",
    "battery_empty_airborne",
    "uav_track",
    "boat_track",
}


def _simulate(out: Path, runs: int, workers: int, *extra: str) -> dict[str, Any]:
    code = main(
        [
            "simulate",
            str(FIXTURE),
            "--name",
            "short_",
            "--flight-time-min",
            "5",
            "--runs",
            str(runs),
            "--seed",
            "7",
            "--out",
            str(out),
            "--workers",
            str(workers),
            *extra,
        ]
    )
    assert code == 0
    return json.loads(out.read_text())  # type: ignore[no-any-return]


def _recomputed(run: dict[str, Any], whale: WhaleTruth, radius: float) -> float | None:
    """First UAV track time within radius of the true whale while it is at the surface (WGS84 geodesic metres)."""
    for t, lon, lat, _alt in run["uav_track"]:
        if not whale.at_surface(t):
            continue
        wlon, wlat = whale.position(t)
        if Geodesic.WGS84.Inverse(lat, lon, float(wlat), float(wlon), Geodesic.DISTANCE)["s12"] <= radius:
            return float(t)
    return None


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], dict[str, Any]]:
    d = tmp_path_factory.mktemp("sim")
    both = _simulate(d / "both.json", 2, 2)
    alone = _simulate(d / "alone.json", 1, 1)
    return both, alone


def test_output_shape_is_the_contract(study: tuple[dict[str, Any], dict[str, Any]]) -> None:
    out, _ = study
    assert set(out) == {"config", "runs", "summary"}
    cfg = out["config"]
    for key in (
        "flight_time_min",
        "runs",
        "seed",
        "acoustic_noise_deg",
        "vhf_noise_deg",
        "rendezvous_radius_m",
        "planner",
        "boat",
        "array",
        "uav",
    ):
        assert key in cfg
    assert cfg["acoustic_noise_deg"] == 5.0 and cfg["rendezvous_radius_m"] == 200.0 and cfg["vhf_noise_deg"] is None
    assert [r["run"] for r in out["runs"]] == [0, 1]
    for r in out["runs"]:
        assert RUN_KEYS <= set(r)
        assert 0.0 <= r["start_t"] - 0.0 <= 300.0 and r["end_t"] == 1400.0
        assert all(len(p) == 4 for p in r["uav_track"]) and all(len(p) == 3 for p in r["boat_track"])
        bt = [p[0] for p in r["boat_track"]]
        assert bt[0] == r["start_t"] and max(b - a for a, b in itertools.pairwise(bt)) <= 10.0
        ut = [p[0] for p in r["uav_track"]]
        gaps = [b - a for a, b in itertools.pairwise(ut)]
        assert all(g >= 1.0 - 1e-9 for g in gaps)  # 1 Hz while airborne, breaks only between flights
        assert all(p[3] > 0.0 for p in r["uav_track"])
        assert r["battery_empty_airborne"] is False
    s = out["summary"]
    assert s["runs"] == 2 and s["success_rate"] == sum(r["success"] for r in out["runs"]) / 2


def test_success_recomputed_from_the_tracks(study: tuple[dict[str, Any], dict[str, Any]]) -> None:
    out, _ = study
    whale = WhaleTruth.load(FIXTURE, "short_")
    for r in out["runs"]:
        first = _recomputed(r, whale, 200.0)
        assert r["success"] is (first is not None)
        if first is not None:
            assert r["first_rendezvous_t"] == pytest.approx(first)


def test_deterministic_per_seed_whatever_the_workers(study: tuple[dict[str, Any], dict[str, Any]]) -> None:
    both, alone = study
    assert alone["runs"][0] == both["runs"][0]


def test_bad_input_is_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(
        [
            "simulate",
            str(tmp_path),
            "--name",
            "nope",
            "--flight-time-min",
            "5",
            "--runs",
            "1",
            "--seed",
            "1",
            "--out",
            str(tmp_path / "o.json"),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    code = main(
        [
            "simulate",
            str(FIXTURE),
            "--name",
            "short_",
            "--flight-time-min",
            "0",
            "--runs",
            "1",
            "--seed",
            "1",
            "--out",
            str(tmp_path / "o.json"),
        ]
    )
    assert code == 2
