"""Science API on a real encounter: pagination, filters (type, time, bbox), beliefs at t, tracks, exports parse back."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from rendezvous.adapters.trace_files import trace_events
from rendezvous.app.auth import Tokens
from rendezvous.app.clock import ManualClock
from rendezvous.app.estimator_consumer import EstimatorConsumer
from rendezvous.app.runtime import Runtime
from rendezvous.app.science import EVENT_TYPES, PROPOSAL_STATUSES, check_types
from rendezvous.app.server import create_app
from tests.app.server_fixtures import auth, make_app, make_settings

PREFIX = "2023-11-22_trace2"


@pytest.fixture(scope="module")
def client(shared_data: Path, tmp_path_factory: pytest.TempPathFactory) -> Any:
    settings = make_settings(tmp_path_factory.mktemp("sci"))
    rt = Runtime(settings, [EstimatorConsumer(seed=1)], clock=ManualClock(), encounter="enc", ticks=False)
    rt.start()
    items = trace_events(shared_data / "traces" / "engineered-whale-2023-11", PREFIX, "enu")[:3000]
    for i in range(0, len(items), 500):
        rt.store.append_async(items[i : i + 500], "enc", notify=True).result()
    assert rt.drain(120)
    app = create_app(rt, Tokens.from_settings(settings.auth), frontend_dir=None, udp=False)
    with TestClient(app, headers=auth("science")) as c:
        yield c
    rt.stop()


def _pages(client: Any, url: str, **params: Any) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    since = 0
    while True:
        page = client.get(url, params={**params, "since_seq": since}).json()
        if not page["events"]:
            return out
        assert all(e["seq"] > since for e in page["events"])
        out += page["events"]
        since = page["next_seq"]


def test_pagination_covers_every_event_once(client: Any) -> None:
    everything = _pages(client, "/api/v1/events", limit=700, encounter="enc")
    seqs = [e["seq"] for e in everything]
    assert seqs == sorted(set(seqs)) and len(seqs) > 3000
    fixes = _pages(client, "/api/v1/events", type="boat_fix", limit=333)
    assert len(fixes) == sum(1 for e in everything if e["type"] == "boat_fix")


def test_time_and_bbox_filters(client: Any) -> None:
    fixes = _pages(client, "/api/v1/events", type="boat_fix", limit=1000)
    t0, t1 = fixes[10]["t"], fixes[50]["t"]
    window = _pages(client, "/api/v1/events", type="boat_fix", t_from=t0, t_to=t1)
    assert [e["t"] for e in window] == [e["t"] for e in fixes if t0 <= e["t"] <= t1]
    lon, lat = fixes[0]["payload"]["lon"], fixes[0]["payload"]["lat"]
    box = f"{lon - 0.001},{lat - 0.001},{lon + 0.001},{lat + 0.001}"
    inside = _pages(client, "/api/v1/events", type="boat_fix", bbox=box, limit=50)
    assert inside and all(abs(e["payload"]["lon"] - lon) <= 0.001 for e in inside)
    assert len(inside) < len(fixes)
    assert client.get("/api/v1/events", params={"bbox": "1,2,3"}).status_code == 422


def test_beliefs_paged_and_at_time(client: Any) -> None:
    snaps = _pages(client, "/api/v1/encounters/enc/beliefs", limit=50)
    assert snaps and all(e["type"] == "belief_snapshot" for e in snaps)
    mid = snaps[len(snaps) // 2]
    at = client.get("/api/v1/encounters/enc/beliefs/at", params={"t": mid["t"] + 0.5}).json()
    assert at["seq"] == mid["seq"] and at["snapshot"] == mid["payload"]
    assert client.get("/api/v1/encounters/enc/beliefs/at", params={"t": -1e9}).status_code == 404


def test_decisions_are_only_decision_types(client: Any) -> None:
    evs = _pages(client, "/api/v1/encounters/enc/decisions")
    assert {e["type"] for e in evs} <= {
        "belief_status",
        "maneuver_advice",
        "proposal",
        "proposal_resolution",
        "uav_command",
        "operator_action",
        "last_seen_diving",
    }
    assert client.get("/api/v1/encounters/enc/decisions", params={"type": "boat_fix"}).status_code == 422


def test_tracks_in_three_formats_agree(client: Any) -> None:
    js = client.get("/api/v1/encounters/enc/tracks/boat").json()["points"]
    gj = client.get("/api/v1/encounters/enc/tracks/boat", params={"format": "geojson"}).json()
    rows = list(
        csv.DictReader(io.StringIO(client.get("/api/v1/encounters/enc/tracks/boat", params={"format": "csv"}).text))
    )
    assert len(js) == len(rows) == len(gj["features"][0]["geometry"]["coordinates"]) > 100
    assert float(rows[5]["lon"]) == js[5][1] and gj["features"][0]["geometry"]["coordinates"][5] == [js[5][1], js[5][2]]


def test_exports_parse_back(client: Any) -> None:
    r = client.get("/api/v1/encounters/enc/export", params={"type": "acoustic_aoa_batch", "format": "csv"})
    assert r.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(r.text)))
    api = _pages(client, "/api/v1/events", type="acoustic_aoa_batch")
    assert [int(x["seq"]) for x in rows] == [e["seq"] for e in api]
    assert float(rows[0]["payload.array.heading_deg"]) == api[0]["payload"]["array"]["heading_deg"]
    gj = client.get("/api/v1/encounters/enc/export", params={"type": "belief_snapshot", "format": "geojson"}).json()
    assert gj["type"] == "FeatureCollection" and gj["features"]
    f = gj["features"][0]
    assert f["geometry"]["type"] == "Point" and 0.0 <= f["properties"]["weight"] <= 1.0
    assert client.get("/api/v1/encounters/enc/export").status_code == 422
    assert client.get("/api/v1/encounters/nope/export", params={"type": "boat_fix"}).status_code == 404


def test_a_since_seq_beyond_the_store_is_a_client_error(client: Any) -> None:
    """Found by the OpenAPI fuzzer: 2**63 overflowed SQLite's INTEGER and answered 500."""
    assert client.get("/api/v1/events", params={"since_seq": 2**63}).status_code == 422
    assert client.get("/api/v1/events", params={"since_seq": 2**63 - 1}).json()["events"] == []


def _csv_header(client: Any, **params: Any) -> tuple[list[str], int]:
    r = client.get("/api/v1/encounters/enc/export", params={"format": "csv", **params})
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(r.text)))
    return rows[0], len(rows) - 1


@pytest.mark.parametrize(
    "ty", ["boat_fix", "acoustic_aoa_batch", "belief_snapshot", "belief_status", "maneuver_advice"]
)
def test_an_empty_csv_export_has_the_header_of_a_full_one(client: Any, ty: str) -> None:
    full, n = _csv_header(client, type=ty)
    empty, none = _csv_header(client, type=ty, t_from=-2e9, t_to=-1e9)  # before the trace
    assert n > 0 and none == 0
    assert empty == full and full[:4] == ["seq", "type", "t", "encounter"] and len(full) > 5


def test_an_empty_csv_export_of_types_not_in_the_encounter_has_their_columns(client: Any) -> None:
    cols, n = _csv_header(client, type=["uav_command", "proposal_resolution"])
    assert n == 0
    assert cols[:4] == ["seq", "type", "t", "encounter"]
    assert {"payload.kind", "payload.stage", "payload.origin", "payload.command_id"} <= set(cols)
    assert {"payload.id", "payload.status", "payload.resolved_by", "payload.note"} <= set(cols)
    fix, status = _csv_header(client, type="boat_fix")[0], _csv_header(client, type="belief_status")[0]
    both, _ = _csv_header(client, type=["boat_fix", "belief_status"], t_from=-2e9, t_to=-1e9)
    assert both == fix + [c for c in status if c not in fix]  # each type's columns in the order asked


def test_unknown_type_filters_are_refused_naming_the_allowed_ones(client: Any) -> None:
    r = client.get("/api/v1/encounters/enc/export", params={"type": ["boat_fix", "bogus"]})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert "bogus" in detail and all(t in detail for t in ("boat_fix", "belief_snapshot", "proposal_resolution"))
    r = client.get("/api/v1/encounters/enc/decisions", params={"type": ["proposal", "bogus"]})
    assert r.status_code == 422 and "decision types are" in r.json()["detail"] and "bogus" in r.json()["detail"]
    assert client.get("/api/v1/encounters/enc/decisions", params={"type": "boat_fix"}).status_code == 422
    ok = client.get("/api/v1/encounters/enc/decisions", params={"type": ["belief_status", "maneuver_advice"]})
    assert ok.status_code == 200 and {e["type"] for e in ok.json()["events"]} == {"belief_status", "maneuver_advice"}
    # the walkthrough's other two: the events list and the proposals list took unknown values as empty 200s
    r = client.get("/api/v1/events", params={"type": ["boat_fix", "bogus"]})
    assert r.status_code == 422 and "event types are" in r.json()["detail"] and "bogus" in r.json()["detail"]
    assert client.get("/api/v1/events", params={"type": "boat_fix"}).status_code == 200
    r = client.get("/api/v1/proposals", params={"status": "bogus"})
    assert r.status_code == 422 and "proposal statuses are" in r.json()["detail"] and "withdrawn" in r.json()["detail"]
    assert client.get("/api/v1/proposals", params={"status": "withdrawn"}).status_code == 200


def test_every_type_in_the_log_is_a_known_type(client: Any) -> None:
    seen = {e["type"] for e in _pages(client, "/api/v1/events", limit=5000)}
    assert seen and seen <= set(EVENT_TYPES)
    check_types(["withdrawn", "pending"], PROPOSAL_STATUSES, "proposal statuses")
    with pytest.raises(ValueError, match="proposal statuses are pending, approved"):
        check_types(["bogus"], PROPOSAL_STATUSES, "proposal statuses")


def _command(t: float, kind: str, stage: str = "acked") -> tuple[str, float, dict[str, Any]]:
    payload = {"type": "uav_command", "t": t, "command_id": f"c{t:g}", "kind": kind, "origin": "operator"}
    return "uav_command", t, {**payload, "stage": stage, "reason": None, "params": {}}


def test_decisions_leave_out_home_updates_unless_asked(tmp_path: Path) -> None:
    """Home follows the boat every few seconds: 40 set_home records around 4 real decisions, pages of 3."""
    items = [_command(100.0 + i, "set_home", "sent") for i in range(40)]
    items[5] = _command(105.0, "takeoff")
    items[17] = ("operator_action", 117.0, {"type": "operator_action", "t": 117.0, "role": "operator", "action": "x"})
    items[30] = _command(130.0, "goto")
    items[39] = _command(139.0, "rtl")
    app = make_app(tmp_path)
    with TestClient(app, headers=auth("science")) as c:
        app.state.runtime.store.append_async(items, "test", notify=True).result()
        url = "/api/v1/encounters/test/decisions"
        pages = [c.get(url, params={"limit": 3}).json()]
        while pages[-1]["events"]:
            pages.append(c.get(url, params={"limit": 3, "since_seq": pages[-1]["next_seq"]}).json())
        assert [len(p["events"]) for p in pages] == [3, 1, 0]  # full pages though most rows are left out
        shown = [e["t"] for p in pages for e in p["events"]]
        assert shown == [105.0, 117.0, 130.0, 139.0]
        every = _pages(c, url, include_set_home="true", limit=7)
        assert [e["t"] for e in every] == [t for _, t, _ in items]
        only = _pages(c, url, type="uav_command", limit=2)
        assert [e["payload"]["kind"] for e in only] == ["takeoff", "goto", "rtl"]
        doc = c.get("/openapi.json").json()["paths"]["/api/v1/encounters/{name}/decisions"]["get"]
        assert "set_home" in doc["description"] and "include_set_home" in {p["name"] for p in doc["parameters"]}
    app.state.runtime.stop()
