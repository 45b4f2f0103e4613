"""The sensor-input fast path (app/fast_ingest.py) answers exactly as the FastAPI routes it stands in front of."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from fastapi.testclient import TestClient

from rendezvous.app import fast_ingest
from rendezvous.app.fast_ingest import FastIngest
from rendezvous.app.routes import ingest as ingest_routes
from tests.app.server_fixtures import NOW, auth, batch, make_app

PULSE = {"type": "vhf_pulse", "source": "mast", "t": NOW, "freq_mhz": 148.7, "snr_db": 20.0, "receiver": "mast"}
LIMIT = 65_507  # [ingest] max_datagram_bytes, the default

# (path, body bytes, headers): good inputs, every kind of refusal, and callers the routes turn away
CASES: list[tuple[str, bytes, dict[str, str]]] = [
    ("/api/ingest/acoustic", json.dumps(batch()).encode(), auth("ingest")),
    ("/api/ingest/acoustic", json.dumps(batch(angle=12.0)).encode(), auth("operator")),
    ("/api/ingest/vhf", json.dumps(PULSE).encode(), auth("ingest")),
    ("/api/ingest/acoustic", json.dumps(PULSE).encode(), auth("ingest")),  # wrong type
    ("/api/ingest/vhf", json.dumps(batch()).encode(), auth("ingest")),
    ("/api/ingest/acoustic", json.dumps(batch()).replace("71.3", "NaN").encode(), auth("ingest")),
    ("/api/ingest/acoustic", json.dumps(batch(angle=181.0)).encode(), auth("ingest")),
    ("/api/ingest/acoustic", json.dumps(batch(t=NOW + 10 * 86400)).encode(), auth("ingest")),
    ("/api/ingest/acoustic", json.dumps(batch()).encode()[:40], auth("ingest")),  # truncated
    ("/api/ingest/acoustic", b"\xff\xfe garbage", auth("ingest")),
    ("/api/ingest/acoustic", b" " * (LIMIT + 1), auth("ingest")),
    ("/api/ingest/acoustic", json.dumps(batch()).encode(), {}),
    ("/api/ingest/acoustic", json.dumps(batch()).encode(), {"Authorization": "Bearer nope"}),
    ("/api/ingest/acoustic", json.dumps(batch()).encode(), {"Authorization": "Basic ing-token-123456"}),
    ("/api/ingest/vhf", json.dumps(PULSE).encode(), auth("observer")),
    ("/api/ingest/vhf", json.dumps(PULSE).encode(), auth("science")),
]


def _answers(data_dir: Path, fast: bool) -> tuple[list[tuple[int, Any, str, str | None]], dict[str, Any], list[Any]]:
    app = make_app(data_dir, fast_ingest=fast)
    with TestClient(app) as client:
        answers = []
        for path, body, headers in CASES:
            r = client.post(path, content=body, headers={"Content-Type": "application/json", **headers})
            answers.append((r.status_code, r.json(), r.headers["content-type"], r.headers.get("www-authenticate")))
        runtime = app.state.runtime
        assert runtime.drain()
        logged = [(ev.type, ev.payload) for ev in runtime.store.iter_encounter(runtime.encounter)]
        return answers, runtime.input_health.as_dict(), logged


def test_the_fast_path_answers_as_the_routes_do(tmp_path: Path) -> None:
    fast, fast_health, fast_log = _answers(tmp_path / "fast", fast=True)
    slow, slow_health, slow_log = _answers(tmp_path / "slow", fast=False)
    for case, a, b in zip(CASES, fast, slow, strict=True):
        assert a == b, case[:1]
    assert fast_health == slow_health
    assert fast_log == slow_log
    statuses = [a[0] for a in fast]
    assert statuses == [201, 201, 201] + [422] * 8 + [401, 401, 401, 403, 403]
    assert fast[-6][1]["detail"] == {"reason": "too large", "detail": f"{LIMIT + 1} bytes > {LIMIT}"}
    assert fast_health["total"] == 8 and fast_health["accepted"] == {"http_acoustic": 2, "http_vhf": 1}


def test_an_authorised_input_never_reaches_the_route(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    async def refuse(*_: Any) -> None:
        raise AssertionError("the route ran")

    monkeypatch.setattr(ingest_routes, "_accept", refuse)
    with TestClient(make_app(tmp_path)) as client:
        r = client.post("/api/ingest/acoustic", json=batch(), headers=auth("ingest"))
        assert r.status_code == 201 and r.json() == {"seq": 1, "durable": True}
        assert client.get("/api/ingest/acoustic", headers=auth("ingest")).status_code == 405  # others pass on


class _Runtime:
    """Enough of a Runtime for the middleware alone: keeps what would be logged or refused."""

    settings = SimpleNamespace(ingest=SimpleNamespace(max_datagram_bytes=600))
    input_health = SimpleNamespace(accept=lambda source: None)

    def __init__(self) -> None:
        self.rejected: list[tuple[str, str, bytes]] = []
        self.admitted: list[bytes] = []

    def reject(self, source: str, reason: str, sample: bytes) -> None:
        self.rejected.append((source, reason, sample))

    def admit(self, source: str, parse: Any, raw: bytes) -> Any:
        self.admitted.append(raw)
        return object()

    async def ingest(self, model: Any) -> int:
        return 7


class _Tokens:
    @staticmethod
    def role_of(token: str | None) -> str | None:
        return "ingest" if token == "t" else None


def _call(chunks: list[dict[str, Any]]) -> tuple[_Runtime, list[dict[str, Any]]]:
    """Drive the middleware with these receive() messages; returns the runtime stand-in and what was sent."""
    rt, sent, queue = _Runtime(), [], list(chunks)

    async def receive() -> dict[str, Any]:
        return queue.pop(0)

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    async def inner(*_: Any) -> None:
        raise AssertionError("passed on")

    scope = {
        "type": "http",
        "method": "POST",
        "path": "/api/ingest/acoustic",
        "headers": [(b"authorization", b"Bearer t")],
    }
    asyncio.run(FastIngest(inner, rt, _Tokens())(scope, receive, send))  # type: ignore[arg-type]
    return rt, sent


def _chunk(body: bytes, more: bool) -> dict[str, Any]:
    return {"type": "http.request", "body": body, "more_body": more}


def test_a_body_in_chunks_is_put_together() -> None:
    rt, sent = _call([_chunk(b'{"a":', True), _chunk(b"", True), _chunk(b" 1}", False)])
    assert rt.admitted == [b'{"a": 1}']
    assert sent[0]["status"] == 201 and json.loads(sent[1]["body"]) == {"seq": 7, "durable": True}


def test_an_oversized_body_is_refused_without_keeping_it() -> None:
    rt, sent = _call([_chunk(b"x" * 500, True), _chunk(b"y" * 500, True), _chunk(b"z" * 500, False)])
    assert rt.admitted == []
    assert rt.rejected == [("http_acoustic", "too large", b"x" * 200)]
    assert sent[0]["status"] == 422
    assert json.loads(sent[1]["body"]) == {"detail": {"reason": "too large", "detail": "1500 bytes > 600"}}


def test_a_client_gone_mid_body_logs_nothing_and_gets_no_answer() -> None:
    rt, sent = _call([_chunk(b'{"a":', True), {"type": "http.disconnect"}])
    assert rt.admitted == [] and rt.rejected == [] and sent == []


def test_the_body_reader_keeps_one_byte_past_the_limit() -> None:
    queue = [_chunk(b"a" * 10, True), _chunk(b"b" * 10, False)]

    async def receive() -> dict[str, Any]:
        return queue.pop(0)

    assert asyncio.run(fast_ingest._body(receive, 14)) == (b"a" * 10 + b"b" * 5, 20)  # type: ignore[arg-type]
