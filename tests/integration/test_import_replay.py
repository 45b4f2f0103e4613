"""import-trace turns a shared trace into an encounter; replay feeds it through a live server, re-stamped."""

from __future__ import annotations

import itertools
import subprocess
import time
from pathlib import Path

import httpx
import pytest
from tests.app.server_fixtures import auth
from tests.integration.server_process import BIN, ServerProcess

PREFIX = "2023-11-21_trace0"


def _all(server: ServerProcess, encounter: str) -> list[dict[str, object]]:
    out: list[dict[str, object]] = []
    since = 0
    with httpx.Client(base_url=server.base, headers=auth("science"), timeout=10) as http:
        while True:
            page = http.get("/api/v1/events", params={"encounter": encounter, "since_seq": since, "limit": 5000}).json()
            if not page["events"]:
                return out
            out += page["events"]
            since = page["next_seq"]


def _import(trace_dir: Path, data: Path) -> subprocess.CompletedProcess[str]:
    """`rendezvous import-trace` of PREFIX from trace_dir into data."""
    return subprocess.run(
        [str(BIN), "import-trace", str(trace_dir), "--name", PREFIX, "--data-dir", str(data)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_import_then_replay(shared_data: Path, tmp_path: Path) -> None:
    trace_dir = shared_data / "traces" / "engineered-whale-2023-11"
    data = tmp_path / "data"
    res = _import(trace_dir, data)
    assert res.returncode == 0, res.stderr
    assert "imported" in res.stdout
    again = _import(trace_dir, data)
    assert again.returncode == 2 and "already holds" in again.stderr and "Traceback" not in again.stderr

    server = ServerProcess(data, command="replay", args=[f"trace:{PREFIX}", "--speed", "1000", "--encounter", "rp"])
    server.start()
    try:
        source = _all(server, f"trace:{PREFIX}")
        kinds = {e["type"] for e in source}
        assert {"acoustic_aoa_batch", "boat_fix"} <= kinds
        batches = [e for e in source if e["type"] == "acoustic_aoa_batch"]
        ts = [float(e["t"]) for e in batches]  # type: ignore[arg-type]
        assert all(b - a == pytest.approx(10.0) for a, b in itertools.pairwise(ts)), "one batch per 10 s"
        deadline = time.monotonic() + 60

        def inputs() -> list[dict[str, object]]:  # the replay's own inputs, without what consumers derived
            return [e for e in _all(server, "rp") if e["type"] in kinds]

        replayed = inputs()
        while len(replayed) < len(source) and time.monotonic() < deadline:
            time.sleep(0.5)
            replayed = inputs()
        assert len(replayed) == len(source)
        while time.monotonic() < deadline and not [
            e
            for e in _all(server, "rp")
            if e["type"] == "operator_action" and e["payload"]["action"] == "replay_finished"
        ]:  # type: ignore[index,call-overload]
            time.sleep(0.2)
        done = [e["payload"] for e in _all(server, "rp") if e["type"] == "operator_action"]
        assert [(p["action"], p["detail"].get("fed")) for p in done if p["action"] == "replay_finished"] == [  # type: ignore[index,call-overload,union-attr]
            ("replay_finished", len(source))
        ], "the end of the recording is said in the log"
        dts = {round(float(r["t"]) - float(s["t"]), 6) for r, s in zip(replayed, source, strict=True)}  # type: ignore[arg-type]
        assert len(dts) == 1 and dts.pop() > 1e9, "one constant shift onto the live clock"
        for r, s in zip(replayed[:200], source[:200], strict=True):
            assert r["type"] == s["type"]
            rp, sp = dict(r["payload"]), dict(s["payload"])  # type: ignore[call-overload]
            rp.pop("t"), sp.pop("t")
            if r["type"] == "acoustic_aoa_batch":
                for d in rp["detections"] + sp["detections"]:
                    d.pop("t")
            assert rp == sp
    finally:
        server.stop()


def test_replay_of_unknown_encounter_is_a_one_line_error(tmp_path: Path) -> None:
    res = subprocess.run(
        [str(BIN), "replay", "nope", "--data-dir", str(tmp_path), "--port", "1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 2
    assert res.stderr.strip().count("\n") == 0 and "no stored encounter" in res.stderr


def _key(e: dict[str, object], dt: float) -> tuple[str, float]:
    return str(e["type"]), round(float(e["t"]) - dt, 3)  # type: ignore[arg-type]


def test_a_replay_killed_and_restarted_on_its_encounter_goes_on_where_it_stopped(
    shared_data: Path, tmp_path: Path
) -> None:
    """A walkthrough resumed a killed demo with --encounter: the trace started again from its beginning, event time
    went 5024 s backwards and two boat tracks interleaved in one encounter."""
    trace_dir = shared_data / "traces" / "engineered-whale-2023-11"
    data = tmp_path / "data"
    res = _import(trace_dir, data)
    assert res.returncode == 0, res.stderr
    args = [f"trace:{PREFIX}", "--speed", "200", "--encounter", "rp"]
    server = ServerProcess(data, command="replay", args=args)
    server.start()
    try:
        source = _all(server, f"trace:{PREFIX}")
        kinds = {e["type"] for e in source}

        def inputs() -> list[dict[str, object]]:
            return [e for e in _all(server, "rp") if e["type"] in kinds]

        deadline = time.monotonic() + 60
        while len(inputs()) < 60 and time.monotonic() < deadline:
            time.sleep(0.2)
        server.kill()
        server.start()
        first = len([e for e in source if e["type"] in kinds])
        deadline = time.monotonic() + 60
        while len(inputs()) < 160 and time.monotonic() < deadline:
            time.sleep(0.2)
        fed = inputs()
        events = _all(server, "rp")
    finally:
        server.stop()
    assert len(fed) >= 160 and first > len(fed), "the replay went on after the restart (and had not finished)"
    times = [float(e["t"]) for e in fed]  # type: ignore[arg-type]
    assert all(b >= a for a, b in itertools.pairwise(times)), "the inputs' event time never runs backwards"
    actions = [(i, e["payload"]) for i, e in enumerate(events) if e["type"] == "operator_action"]
    starts = [(i, p["detail"]) for i, p in actions if p["action"] == "replay_started"]  # type: ignore[index,call-overload]
    assert [d["resumed"] for _, d in starts] == [False, True]
    assert [p["action"] for _, p in actions if p["action"] == "server_resumed"] == ["server_resumed"]  # type: ignore[index,call-overload]
    # each run maps source time onto event time by its own constant shift; together they feed the source's
    # events in order, each once, with none left out at the restart
    keys = []
    for i, e in enumerate(events):
        if e["type"] in kinds:
            d = starts[1][1] if i > starts[1][0] else starts[0][1]
            keys.append(_key(e, float(d["t"]) - float(d["source_t"])))
    src = [_key(e, 0.0) for e in source if e["type"] in kinds]
    assert keys == src[: len(keys)]
