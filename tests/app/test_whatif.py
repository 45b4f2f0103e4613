"""What-if replay and the replay timeline on a real encounter (engineered-whale trace0, estimator + planner).

The recorded encounter is built by the live runtime (build_consumers, seed 0); a what-if with no change must
rebuild the very snapshots it logged (same code path), and a change of delta_silent_s must change the statuses.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from rendezvous.adapters.trace_files import trace_events
from rendezvous.app.auth import Tokens
from rendezvous.app.clock import ManualClock
from rendezvous.app.consumers import build_consumers
from rendezvous.app.replay_whatif import WhatIfBusy, WhatIfDesk, WhatIfRun, compute
from rendezvous.app.runtime import Runtime
from rendezvous.app.server import create_app
from tests.app.server_fixtures import auth, make_settings

PREFIX = "2023-11-21_trace0"
N_EVENTS = 2500


@pytest.fixture(scope="module")
def client(shared_data: Path, tmp_path_factory: pytest.TempPathFactory) -> Any:
    settings = make_settings(tmp_path_factory.mktemp("whatif"))
    rt = Runtime(settings, build_consumers(settings, 0), clock=ManualClock(), encounter="enc", ticks=False)
    rt.start()
    items = trace_events(shared_data / "traces" / "engineered-whale-2023-11", PREFIX, "compass")[:N_EVENTS]
    for i in range(0, len(items), 500):
        rt.store.append_async(items[i : i + 500], "enc", notify=True).result()
    assert rt.drain(120)
    rt.store.ensure_encounter("empty")
    app = create_app(rt, Tokens.from_settings(settings.auth), frontend_dir=None, udp=False)
    with TestClient(app, headers=auth("observer")) as c:
        yield c
    rt.stop()


def _wait(client: Any, url: str, timeout_s: float = 120.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        body = client.get(url).json()
        if body["status"] in ("done", "failed"):
            return dict(body)
        time.sleep(0.1)
    raise AssertionError(f"what-if {url} not done after {timeout_s} s")


def _run(client: Any, body: dict[str, Any]) -> dict[str, Any]:
    r = client.post("/api/v1/encounters/enc/whatif", json=body)
    assert r.status_code in (200, 202), r.text
    return _wait(client, f"/api/v1/encounters/enc/whatif/{r.json()['id']}")


def _recorded(client: Any) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    since = 0
    while page := client.get("/api/v1/encounters/enc/beliefs", params={"since_seq": since, "limit": 500}).json()[
        "events"
    ]:
        out += page
        since = page[-1]["seq"]
    return out


def test_timeline_lists_status_changes_and_every_snapshot(client: Any) -> None:
    tl = client.get("/api/v1/encounters/enc/timeline").json()
    recorded = _recorded(client)
    assert [s[1] for s in tl["snapshots"]] == [e["seq"] for e in recorded]
    assert [s[0] for s in tl["snapshots"]] == [e["t"] for e in recorded]
    status = [m for m in tl["marks"] if m["kind"] == "status"]
    assert len(status) >= 2 and all(m["belief"] for m in status)
    assert {b["id"] for b in tl["beliefs"]} == {m["belief"] for m in status}
    assert [m["seq"] for m in tl["marks"]] == sorted(m["seq"] for m in tl["marks"])
    assert tl["t_min"] <= tl["marks"][0]["t"] <= tl["t_max"]
    half = (tl["t_min"] + tl["t_max"]) / 2
    early = client.get("/api/v1/encounters/enc/timeline", params={"t_to": half}).json()
    assert 0 < len(early["snapshots"]) < len(tl["snapshots"]) and all(m["t"] <= half for m in early["marks"])
    assert client.get("/api/v1/encounters/nope/timeline").status_code == 404


def test_unchanged_whatif_rebuilds_the_recorded_snapshots(client: Any) -> None:
    run = _run(client, {})
    assert run["status"] == "done" and run["truncated"] is None and run["progress"] == 1.0
    recorded = _recorded(client)
    assert run["counts"]["snapshots"] == len(recorded) > 50
    assert [s[0] for s in run["snapshots"]] == [e["t"] for e in recorded]
    for e in recorded[:: max(1, len(recorded) // 12)]:
        got = client.get(f"/api/v1/encounters/enc/whatif/{run['id']}/beliefs/at", params={"t": e["t"]}).json()
        assert got["t"] == e["t"]
        assert got["snapshot"] == e["payload"]
    tl = client.get("/api/v1/encounters/enc/timeline").json()
    recorded_marks = [(m["t"], m["label"]) for m in tl["marks"] if m["kind"] in ("status", "proposal", "advice")]
    assert [(m["t"], m["label"]) for m in run["marks"]] == recorded_marks
    again = client.post("/api/v1/encounters/enc/whatif", json={"seed": 0, "planner": True})
    assert again.status_code == 200 and again.json()["id"] == run["id"], "the same request is served from the cache"


def test_a_longer_silence_threshold_changes_the_statuses(client: Any) -> None:
    base = _run(client, {"planner": False})
    slow = _run(client, {"planner": False, "settings": {"estimator": {"delta_silent_s": 900.0}}})
    assert slow["changed"] == {"estimator": {"delta_silent_s": 900.0}}
    assert base["id"] != slow["id"]

    def silences(run: dict[str, Any]) -> list[float]:
        return [m["t"] for m in run["marks"] if m["kind"] == "status" and "→ silent" in m["label"]]

    assert silences(base), "the default 60 s threshold sees the group fall silent"
    assert len(silences(slow)) < len(silences(base))
    assert not any(m["kind"] == "proposal" for m in slow["marks"]), "planner off: no proposals"
    t = silences(base)[0]  # the moment the default threshold declares a silence: the slow one still hears clicks
    a = client.get(f"/api/v1/encounters/enc/whatif/{base['id']}/beliefs/at", params={"t": t}).json()
    b = client.get(f"/api/v1/encounters/enc/whatif/{slow['id']}/beliefs/at", params={"t": t}).json()
    assert a["t"] == b["t"] == t
    assert "silent" in [x["status"] for x in a["snapshot"]["beliefs"]]
    assert "silent" not in [x["status"] for x in b["snapshot"]["beliefs"]]


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ({"settings": {"estimator": {"delta_silent_s": -5}}}, "estimator.delta_silent_s"),
        ({"settings": {"estimator": {"no_such_knob": 1}}}, "unknown estimator setting"),
        ({"settings": {"server": {"port": 1}}}, "only estimator, dive_model, planner"),
        ({"settings": {"estimator": {"n_particles": 90_000}}}, "more than a what-if may use"),
        ({"settings": {"planner": {"n_particles": "many"}}}, ""),
        ({"settings": {"dive_model": {"dive_mean_s": 0}}}, "dive_model.dive_mean_s"),
        ({"seed": -1}, ""),
        ({"bogus": 1}, ""),
    ],
)
def test_bad_settings_are_422_with_a_reason(client: Any, body: dict[str, Any], words: str) -> None:
    r = client.post("/api/v1/encounters/enc/whatif", json=body)
    assert r.status_code == 422, r.text
    assert words in json.dumps(r.json()["detail"])


def test_missing_things_are_404_and_empty_encounters_422(client: Any) -> None:
    assert client.post("/api/v1/encounters/nope/whatif", json={}).status_code == 404
    assert client.post("/api/v1/encounters/empty/whatif", json={}).status_code == 422
    assert client.get("/api/v1/encounters/enc/whatif/wdeadbeef").status_code == 404
    assert client.get("/api/v1/encounters/enc/whatif/wdeadbeef/beliefs/at", params={"t": 1.0}).status_code == 404
    assert client.get("/api/v1/encounters/enc/whatif/bad-id!").status_code == 422


def test_settings_catalogue_and_replay_redirect(client: Any) -> None:
    cat = client.get("/api/v1/whatif/settings").json()["sections"]
    est = {f["name"]: f for f in cat["estimator"]}
    assert est["delta_silent_s"]["value"] == 60.0 and est["delta_silent_s"]["unit"] == "s"
    assert est["delta_silent_s"]["bounds"] == {"gt": 0.0, "le": 3600.0}
    assert est["n_particles"]["type"] == "int" and {"dive_model", "planner"} <= set(cat)
    r = client.get("/replay", follow_redirects=False)
    assert r.status_code == 307 and r.headers["location"] == "/#replay"


def test_time_budget_truncates_and_the_queue_is_bounded(client: Any) -> None:
    rt = client.app.state.runtime
    run = WhatIfRun("wtest", "enc", rt.store.last_seq(), rt.settings, 0, False, None, {})
    compute(run, lambda: rt.store.iter_encounter("enc"), max_wall_s=0.0)
    assert run.status == "done" and run.truncated is not None and run.inputs_done == 0

    class Stalled:
        def list_encounters(self) -> list[dict[str, Any]]:
            return [{"name": "enc", "events": 10}]

        def iter_encounter(self, encounter: str, page: int = 0) -> Any:
            time.sleep(30)
            return iter(())

    desk = WhatIfDesk(Stalled())
    for i in range(2):
        desk.submit(WhatIfRun(f"w{i}", "enc", 1, rt.settings, 0, False, None, {}))
    with pytest.raises(WhatIfBusy):
        desk.submit(WhatIfRun("w9", "enc", 1, rt.settings, 0, False, None, {}))
    assert desk.submit(WhatIfRun("w0", "enc", 1, rt.settings, 0, False, None, {})).id == "w0", "same key: same run"
