"""The HTTP sensor-input hot path: acoustic and VHF JSON bodies answered below FastAPI's routing.

A burst of acoustic batches (targets.md: >= 1,000 batches/s to the durable log) spent most of the event loop's time
in the framework: route matching, dependency solving, the exception and exit-stack middlewares. This ASGI
middleware answers an authorised POST to /api/ingest/acoustic or /api/ingest/vhf itself, with the routes'
exact responses: 201 `{"seq": N, "durable": true}` once the input is in the log, or 422
`{"detail": {"reason": ..., "detail": ...}}` with the refusal counted and persisted (`Runtime.admit`). Anything
else, a missing or wrong token among it, goes on to the app, whose routes give the 401/403 and the OpenAPI
schema.
"""

from __future__ import annotations

import json
from collections.abc import Awaitable, Callable, MutableMapping
from typing import Any

from rendezvous.adapters.ingest_parse import Rejected, parse_acoustic, parse_vhf
from rendezvous.app.auth import INGEST_ROLES, Tokens, bearer_value
from rendezvous.app.runtime import Runtime, SensorInput

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

#: path -> (input source for the health counters, parser)
ROUTES: dict[str, tuple[str, Callable[[Any], SensorInput]]] = {
    "/api/ingest/acoustic": ("http_acoustic", parse_acoustic),
    "/api/ingest/vhf": ("http_vhf", parse_vhf),
}


async def accept(runtime: Runtime, source: str, parse: Callable[[Any], SensorInput], raw: bytes) -> dict[str, Any]:
    """Validate and log one input durably; the 201 body. Raises `Rejected` (already counted) on a bad input."""
    model = runtime.admit(source, parse, raw)
    seq = await runtime.ingest(model)
    runtime.input_health.accept(source)
    return {"seq": seq, "durable": True}


def rejection_detail(err: Rejected) -> dict[str, str]:
    """The 422 `detail` of a refused input."""
    return {"reason": err.reason, "detail": err.detail}


class FastIngest:
    """ASGI middleware for the sensor-input routes (see the module doc); `runtime` and `tokens` as in create_app."""

    def __init__(self, app: ASGIApp, runtime: Runtime, tokens: Tokens) -> None:
        self.app = app
        self.runtime = runtime
        self.tokens = tokens

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        route = ROUTES.get(scope["path"]) if scope["type"] == "http" and scope["method"] == "POST" else None
        if route is None or self.tokens.role_of(bearer_value(_header(scope, b"authorization"))) not in INGEST_ROLES:
            await self.app(scope, receive, send)
            return
        limit = self.runtime.settings.ingest.max_datagram_bytes
        got = await _body(receive, limit)
        if got is None:
            return  # the client went away before its body was complete: nothing to log, no one to answer
        raw, size = got
        source, parse = route
        try:
            if size > limit:  # refused unread: an oversized body is not held in memory
                self.runtime.reject(source, "too large", raw[:200])
                raise Rejected("too large", f"{size} bytes > {limit}")
            status, body = 201, await accept(self.runtime, source, parse, raw)
        except Rejected as err:
            status, body = 422, {"detail": rejection_detail(err)}
        await _json_response(send, status, body)


def _header(scope: Scope, name: bytes) -> str:
    for key, value in scope["headers"]:
        if key == name:
            return bytes(value).decode("latin-1")
    return ""


async def _body(receive: Receive, max_bytes: int) -> tuple[bytes, int] | None:
    """The request body (only its first `max_bytes` + 1 bytes when longer) and its size; None on a disconnect."""
    chunks: list[bytes] = []
    size = 0
    while True:
        message = await receive()
        if message["type"] == "http.disconnect":
            return None
        chunk = message.get("body", b"")
        if size <= max_bytes:
            chunks.append(chunk[: max_bytes + 1 - size])
        size += len(chunk)
        if not message.get("more_body", False):
            return b"".join(chunks), size


async def _json_response(send: Send, status: int, content: dict[str, Any]) -> None:
    """JSON rendered as FastAPI's JSONResponse renders it (compact, UTF-8)."""
    body = json.dumps(content, ensure_ascii=False, allow_nan=False, separators=(",", ":")).encode()
    headers = [(b"content-length", str(len(body)).encode()), (b"content-type", b"application/json")]
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})
