"""The FastAPI application factory: routes, websocket, static console, UDP inputs.

`create_app` takes its collaborators (runtime, tokens, check point) explicitly,
so tests build an app on a temporary database with a manual clock.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import AsyncIterator, Callable
from pathlib import Path
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles
from starlette.requests import Request

from rendezvous import __version__
from rendezvous.adapters.nmea import NmeaAssembler
from rendezvous.app.auth import Tokens
from rendezvous.app.checkpoint import CheckPoint
from rendezvous.app.fast_ingest import FastIngest
from rendezvous.app.proposal_desk import ProposalDesk
from rendezvous.app.routes import events, health, ingest, proposals, science, uav, whatif, ws
from rendezvous.app.runtime import Runtime
from rendezvous.app.udp import open_inputs

FRONTEND_DIST = Path(__file__).resolve().parents[4] / "frontend" / "dist"

_NO_CONSOLE = """<!doctype html><title>Rendezvous</title><body style="font-family:sans-serif">
<h1>Rendezvous server</h1><p>The console is not built: run <code>make setup</code>.
The API is at <a href="/docs">/docs</a>.</p></body>"""

SWAGGER_ASSETS = "/docs/assets"
"""Where Swagger UI's files (frontend/dist/swagger/, copied from npm's swagger-ui-dist by the build) are served."""

_NO_DOCS = """<!doctype html><title>Rendezvous API</title><body style="font-family:sans-serif">
<h1>Rendezvous API</h1><p>The interactive docs are not built: run <code>make setup</code>.
The OpenAPI document is at <a href="/openapi.json">/openapi.json</a>.</p></body>"""


def create_app(
    runtime: Runtime,
    tokens: Tokens,
    checkpoint: CheckPoint | None = None,
    frontend_dir: Path | None = FRONTEND_DIST,
    udp: bool = True,
    on_started: Callable[[Runtime], Any] | None = None,
    fast_ingest: bool = True,
) -> FastAPI:
    """The app. `fast_ingest` False leaves the sensor-input routes to FastAPI alone (tests compare the two)."""

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        runtime.hub.bind(asyncio.get_running_loop())
        if not runtime.ready:
            await asyncio.to_thread(runtime.start)
        transports = await open_inputs(runtime, app.state.nmea) if udp else []
        beat = asyncio.create_task(_heartbeats(runtime))
        started = on_started(runtime) if on_started is not None else None
        try:
            yield
        finally:
            if started is not None and hasattr(started, "stop"):
                await asyncio.to_thread(started.stop)
            app.state.proposal_desk.close()
            beat.cancel()
            for tr in transports:
                tr.close()

    app = FastAPI(
        title="Rendezvous",
        version=__version__,
        summary="Whale rendezvous console: sensor ingest, beliefs, UAV commands, encounter log",
        lifespan=lifespan,
        # No OpenTelemetry on the boat: FastAPI's per-request check for a configured provider is skipped.
        telemetry={"tracing": False, "metrics": False, "logs": False},
        # FastAPI's own /docs and /redoc load their scripts from a CDN; /docs is served offline below, ReDoc not.
        docs_url=None,
        redoc_url=None,
    )
    if fast_ingest:
        app.add_middleware(FastIngest, runtime=runtime, tokens=tokens)
    app.state.runtime = runtime
    app.state.tokens = tokens
    app.state.checkpoint = checkpoint or CheckPoint(runtime)
    app.state.proposal_desk = ProposalDesk(runtime, app.state.checkpoint)
    runtime.observers.append(app.state.proposal_desk.on_event)
    app.state.nmea = NmeaAssembler(source="nmea")
    for module in (health, ingest, events, science, uav, proposals, whatif, ws):
        app.include_router(module.router)
    _offline_docs(app, frontend_dir)
    if frontend_dir is not None and (frontend_dir / "index.html").is_file():
        app.mount("/", StaticFiles(directory=frontend_dir, html=True), name="console")
    else:

        @app.get("/", include_in_schema=False)
        def no_console() -> HTMLResponse:
            return HTMLResponse(_NO_CONSOLE)

    return app


def _offline_docs(app: FastAPI, frontend_dir: Path | None) -> None:
    """/docs: Swagger UI from the server's own files (no CDN, no online validator badge), or a note saying how to
    build them when frontend/dist has none."""
    swagger = frontend_dir / "swagger" if frontend_dir is not None else None
    built = swagger is not None and all((swagger / f).is_file() for f in ("swagger-ui-bundle.js", "swagger-ui.css"))
    if swagger is not None and built:
        app.mount(SWAGGER_ASSETS, StaticFiles(directory=swagger), name="swagger-ui")
    # the console's static mount serves the icon
    icon = frontend_dir is not None and all((frontend_dir / f).is_file() for f in ("index.html", "favicon.svg"))

    async def docs(request: Request) -> HTMLResponse:
        if not built:
            return HTMLResponse(_NO_DOCS)
        root = str(request.scope.get("root_path", "")).rstrip("/")
        return get_swagger_ui_html(
            openapi_url=f"{root}{app.openapi_url}",
            title=f"{app.title} - API",
            swagger_js_url=f"{root}{SWAGGER_ASSETS}/swagger-ui-bundle.js",
            swagger_css_url=f"{root}{SWAGGER_ASSETS}/swagger-ui.css",
            swagger_favicon_url=f"{root}/favicon.svg" if icon else "data:,",
            swagger_ui_parameters={"validatorUrl": None},
        )

    app.add_route("/docs", docs, include_in_schema=False)


async def _heartbeats(runtime: Runtime) -> None:
    period = float(runtime.settings.hub.heartbeat_s)
    while True:
        await asyncio.sleep(period)
        runtime.hub.heartbeat()


def describe_tokens(tokens: Tokens, url: str) -> str:
    """The start-up banner: where the console is and which tokens were generated."""
    lines = [f"Rendezvous console: {url}", "Log in with one of these bearer tokens:"]
    for role, tok in tokens.by_role.items():
        note = " (generated)" if role in tokens.generated else " (from environment/config)"
        lines.append(f"  {role:9s} {tok}{note}")
    return "\n".join(lines)
