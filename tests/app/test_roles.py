"""Every route is checked on the server with each role: 401 without a token, 403 without the role."""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import pytest
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient

from rendezvous.app import auth as auth_module
from tests.app.server_fixtures import NOW, TOKENS, auth, batch, make_app

READ = {"operator", "observer", "science"}
INGEST = {"operator", "ingest"}
OPERATOR = {"operator"}
ANY = set(TOKENS)

# (method, path) -> roles allowed. A route missing here fails the test: new routes must be classified.
ALLOWED: dict[tuple[str, str], set[str]] = {
    ("GET", "/api/v1/whoami"): ANY,
    ("POST", "/api/ingest/acoustic"): INGEST,
    ("POST", "/api/ingest/vhf"): INGEST,
    ("POST", "/api/ingest/nmea"): INGEST,
    ("POST", "/api/v1/operator/last-seen"): OPERATOR,
    ("GET", "/api/v1/events"): READ,
    ("GET", "/api/v1/encounters"): READ,
    ("GET", "/api/v1/encounters/{name}"): READ,
    ("GET", "/api/v1/encounters/{name}/beliefs"): READ,
    ("GET", "/api/v1/encounters/{name}/beliefs/at"): READ,
    ("GET", "/api/v1/encounters/{name}/decisions"): READ,
    ("GET", "/api/v1/encounters/{name}/tracks/{kind}"): READ,
    ("GET", "/api/v1/encounters/{name}/export"): READ,
    ("GET", "/api/v1/encounters/{name}/timeline"): READ,
    # what-if replay writes nothing to the log: every read role may run one (bounded, queued, cached)
    ("GET", "/api/v1/whatif/settings"): READ,
    ("POST", "/api/v1/encounters/{name}/whatif"): READ,
    ("GET", "/api/v1/encounters/{name}/whatif/{run_id}"): READ,
    ("GET", "/api/v1/encounters/{name}/whatif/{run_id}/beliefs/at"): READ,
    ("GET", "/api/v1/beliefs/latest"): READ,
    ("GET", "/api/v1/uav/state"): READ,
    ("POST", "/api/v1/uav/commands"): OPERATOR,
    ("POST", "/api/v1/uav/resume-autonomy"): OPERATOR,
    ("GET", "/api/v1/modes"): READ,
    ("POST", "/api/v1/modes"): OPERATOR,
    ("GET", "/api/v1/proposals"): READ,
    ("POST", "/api/v1/proposals/{pid}/approve"): OPERATOR,
    ("POST", "/api/v1/proposals/{pid}/reject"): OPERATOR,
}
PUBLIC = {("GET", "/api/health"), ("GET", "/"), ("GET", "/replay")}

BODIES: dict[str, Any] = {
    "/api/ingest/acoustic": batch(),
    "/api/ingest/vhf": {
        "type": "vhf_pulse",
        "source": "mast",
        "t": NOW,
        "freq_mhz": 148.7,
        "snr_db": 20.0,
        "receiver": "mast",
    },
    "/api/v1/operator/last-seen": {
        "t": NOW,
        "boat_lat": 15.6,
        "boat_lon": -61.5,
        "range_m": 800.0,
        "bearing_deg": 120.0,
    },
    "/api/v1/uav/commands": {"kind": "stop"},
    "/api/v1/modes": {"kind": "takeoff", "mode": "approve"},
}


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Any:
    app = make_app(Path(tmp_path_factory.mktemp("roles")))
    with TestClient(app) as c:
        yield c
    app.state.runtime.stop()


def _routes(client: Any) -> list[tuple[str, str]]:
    out = []
    for r in client.app.routes:
        if isinstance(r, APIRoute):
            out += [(m, r.path) for m in sorted(r.methods)]
    return out


def test_every_route_is_classified(client: Any) -> None:
    unknown = [r for r in _routes(client) if r not in ALLOWED and r not in PUBLIC]
    assert unknown == [], f"classify these routes in ALLOWED: {unknown}"


def _call(client: Any, method: str, path: str, headers: dict[str, str]) -> int:
    url = (
        path.replace("{pid}", "p-none").replace("{name}", "test").replace("{kind}", "boat").replace("{run_id}", "wnone")
    )
    if path == "/api/ingest/nmea":
        return int(client.request(method, url, content=b"$GPGGA*00", headers=headers).status_code)
    return int(client.request(method, url, json=BODIES.get(path), headers=headers).status_code)


@pytest.mark.parametrize(("method", "path"), sorted(ALLOWED))
def test_no_token_is_401(client: Any, method: str, path: str) -> None:
    assert _call(client, method, path, {}) == 401
    assert _call(client, method, path, {"Authorization": "Bearer not-a-token"}) == 401


@pytest.mark.parametrize("role", sorted(TOKENS))
@pytest.mark.parametrize(("method", "path"), sorted(ALLOWED))
def test_role_matrix(client: Any, method: str, path: str, role: str) -> None:
    code = _call(client, method, path, auth(role))
    if role in ALLOWED[(method, path)]:
        assert code not in (401, 403), f"{role} refused on {method} {path}"
    else:
        assert code == 403, f"{role} got {code} on {method} {path}"


def test_health_needs_no_token(client: Any) -> None:
    r = client.get("/api/health")
    assert r.status_code == 200 and r.json()["status"] == "ok"


def test_websocket_refuses_bad_tokens(client: Any) -> None:
    from starlette.websockets import WebSocketDisconnect

    for tok in ("", "nope", TOKENS["ingest"]):
        with pytest.raises(WebSocketDisconnect), client.websocket_connect(f"/ws?token={tok}") as ws:
            ws.receive_json()
    with client.websocket_connect(f"/ws?token={TOKENS['observer']}") as ws:
        assert ws.receive_json()["type"] == "snapshot"


def test_role_checks_run_on_the_event_loop_not_in_the_thread_pool() -> None:
    """FastAPI runs a plain-function dependency in its thread pool: one thread hop per request, measured as ~25 %
    of the HTTP ingest rate under a burst (bench/bench_ingest.py). Every role check must stay a coroutine."""
    for alias in (auth_module.ReadRole, auth_module.IngestRole, auth_module.OperatorRole, auth_module.AnyRole):
        dep = alias.__metadata__[0].dependency
        assert inspect.iscoroutinefunction(dep), alias
