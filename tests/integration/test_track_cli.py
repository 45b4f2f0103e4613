"""`rendezvous track` end to end on the 4 shared engineered-whale traces, scored as targets.md says.

Each trace's aoa.csv and boat track (and nothing else) are copied into a temporary folder, `rendezvous track` runs
through the real CLI, and bench/score_track.py scores the output against the ground truth it alone reads.
Floors (targets.md): median error <= 100 m and coverage >= 0.95 on every trace. ~15 s on 2 cores.
"""

from __future__ import annotations

import itertools
import json
import shutil
from pathlib import Path

import pytest
from tests.integration import bench_module

from rendezvous.cli import main

REPO = Path(__file__).resolve().parents[2]
TRACES = ["2023-11-21_trace0", "2023-11-21_trace1", "2023-11-22_trace2", "2023-11-22_trace3"]


@pytest.fixture(scope="module")
def only_allowed_files(shared_data: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("traces")
    for p in TRACES:
        for name in ("aoa.csv", "interpolated_c1_trace.csv"):
            shutil.copy(shared_data / "traces/engineered-whale-2023-11" / f"{p}{name}", d / f"{p}{name}")
    return d


@pytest.mark.parametrize("prefix", TRACES)
def test_track_meets_the_localisation_floor(
    prefix: str, only_allowed_files: Path, shared_data: Path, tmp_path: Path
) -> None:
    out = tmp_path / "out.jsonl"
    code = main(["track", str(only_allowed_files), "--name", prefix, "--out", str(out), "--vhf-angles", "enu"])
    assert code == 0
    lines = [json.loads(x) for x in out.read_text().splitlines()]
    assert all(set(s) >= {"t", "beliefs"} for s in lines)
    assert all("particles" not in b for s in lines for b in s["beliefs"])
    score = bench_module.load("score_track").score_file(out, shared_data / "traces/engineered-whale-2023-11", prefix)
    assert score["coverage"] >= 0.95, score
    assert score["median_error_m"] <= 100.0, score
    assert score["median_error_m"] < score["trivial_median_m"], score


def test_line_cadence_and_determinism(only_allowed_files: Path, tmp_path: Path) -> None:
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    for out in (a, b):
        assert main(["track", str(only_allowed_files), "--name", TRACES[1], "--out", str(out), "--seed", "5"]) == 0
    assert a.read_bytes() == b.read_bytes()
    snaps = [json.loads(x) for x in a.read_text().splitlines()]
    ts = [s["t"] for s in snaps]
    first = next(s["t"] for s in snaps if s["beliefs"])
    gaps = [t1 - t0 for t0, t1 in itertools.pairwise(ts) if t0 >= first]
    assert max(gaps) <= 10.0 + 1e-9 and ts == sorted(ts)
    for s in snaps:
        for bel in s["beliefs"]:
            assert bel["status"] in ("vocal", "silent", "surfaced")
            assert abs(sum(c["weight"] for c in bel["candidates"]) - 1.0) < 1e-6
            assert all(set(c) == {"lon", "lat", "weight", "sd_m"} for c in bel["candidates"])


def test_config_overrides_and_bad_input(
    only_allowed_files: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_text("[estimator]\nn_particles = 300\nrange_prior_m = 200.0\n")
    out = tmp_path / "o.jsonl"
    assert main(["track", str(only_allowed_files), "--name", TRACES[1], "--out", str(out), "--config", str(cfg)]) == 0
    cfg.write_text("[estimator]\nbogus = 1\n")
    assert main(["track", str(only_allowed_files), "--name", TRACES[1], "--out", str(out), "--config", str(cfg)]) == 2
    assert "unknown [estimator] key" in capsys.readouterr().err
    cfg.write_text("[estimator]\nn_particles = 3\n")
    assert main(["track", str(only_allowed_files), "--name", TRACES[1], "--out", str(out), "--config", str(cfg)]) == 2
    assert main(["track", str(only_allowed_files), "--name", "nope", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "not found" in err and "Traceback" not in err


def test_replaying_the_logged_encounter_gives_the_same_snapshots(only_allowed_files: Path) -> None:
    """The live path (events logged, consumers fed) rebuilt from the log equals `track` on the trace."""
    from rendezvous.adapters.trace_files import trace_events
    from rendezvous.app.estimator_consumer import EstimatorConsumer
    from rendezvous.app.pipeline import MemoryLog, Pipeline
    from rendezvous.commands.track import run_track
    from rendezvous.core.estimator_params import EstimatorParams

    params = EstimatorParams(n_particles=500)
    expected = run_track(only_allowed_files, TRACES[1], params, 3, "enu", 0.0)
    log = MemoryLog(keep=True)
    live = Pipeline(log, [EstimatorConsumer(params, seed=3)])
    for ty, t, payload in trace_events(only_allowed_files, TRACES[1], "enu"):
        live.submit(ty, t, payload)
    consumer = EstimatorConsumer(params, seed=3)
    emits = consumer.emits
    rebuilt = Pipeline(MemoryLog(keep=False), [consumer])
    snaps = []
    for ev in log.events:
        if ev.type in emits:
            continue  # derived events are recomputed, not re-fed
        for out in rebuilt.submit_stored(ev, record_emissions=False):
            if out.type == "belief_snapshot":
                snaps.append(
                    {
                        **out.payload,
                        "beliefs": [{k: v for k, v in b.items() if k != "particles"} for b in out.payload["beliefs"]],
                    }
                )
    assert snaps == expected
    assert consumer.view()["t"] == expected[-1]["t"]
    logged = [e for e in log.events if e.type == "belief_status"]
    assert logged and {e.payload["event"] for e in logged} >= {"created", "changed"}
    assert any(e.type == "maneuver_advice" for e in log.events)
