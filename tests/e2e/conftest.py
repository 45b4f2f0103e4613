"""Browser test fixtures: the real server (`rendezvous demo`) and a Chromium page that may talk to nothing else.

- `demo_server` starts `.venv/bin/rendezvous demo --port <free> --data-dir <tmp>` with fresh observer/operator
  tokens in the environment, waits for `GET /api/health` = 200 and stops it afterwards. Set
  RENDEZVOUS_E2E_BASE_URL (and the token variables) to test an already running server instead.
- `browser` is Debian's /usr/bin/chromium driven by Playwright (never a downloaded browser).
- `guarded_page` routes every request: anything not for the server's host:port is aborted and recorded in
  `page_guard.blocked`, as are websockets to anywhere else; tests assert both lists stay empty.
"""

from __future__ import annotations

import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

import pytest

REPO = Path(__file__).resolve().parents[2]
OUTPUT = Path(__file__).resolve().parent / "output"
CHROMIUM = Path(os.environ.get("RENDEZVOUS_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # belt and braces: no name but loopback resolves, so even an unrouted request cannot leave the machine
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1, EXCLUDE localhost",
]
HEALTH_TIMEOUT_S = 90.0


@dataclass
class Server:
    base_url: str
    observer_token: str
    operator_token: str
    log_path: Path | None = None
    ingest_token: str = field(default_factory=lambda: f"ing-{secrets.token_urlsafe(12)}")

    @property
    def netloc(self) -> str:
        return urlsplit(self.base_url).netloc

    def log_tail(self, n: int = 40) -> str:
        if self.log_path is None or not self.log_path.is_file():
            return "(no server log)"
        return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])


def local_server(log_path: Path) -> Server:
    """A server to start on a free loopback port with fresh observer/operator tokens, its log at log_path (emptied)."""
    server = Server(
        f"http://127.0.0.1:{free_port()}",
        f"obs-{secrets.token_urlsafe(12)}",
        f"op-{secrets.token_urlsafe(12)}",
        log_path,
    )
    log_path.unlink(missing_ok=True)
    return server


@contextmanager
def serving(command: str, server: Server, data_dir: Path, extra: Sequence[str] = ()) -> Iterator[Server]:
    """`rendezvous <command>` (start_server) running and healthy for the block, stopped after it."""
    proc = start_server(command, server, data_dir, extra)
    try:
        wait_healthy(server, proc)
        yield server
    finally:
        stop_server(proc)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _health(base_url: str) -> dict[str, object] | None:
    try:
        with urllib.request.urlopen(f"{base_url}/api/health", timeout=2) as res:
            return json.loads(res.read()) if res.status == 200 else None
    except (urllib.error.URLError, OSError, ValueError):
        return None


def wait_healthy(server: Server, proc: subprocess.Popen[bytes] | None) -> None:
    deadline = time.monotonic() + HEALTH_TIMEOUT_S
    while time.monotonic() < deadline:
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"rendezvous demo exited with {proc.returncode} before it was healthy:\n{server.log_tail()}")
        if _health(server.base_url) is not None:
            return
        time.sleep(0.25)
    pytest.fail(f"rendezvous demo not healthy after {HEALTH_TIMEOUT_S:.0f} s:\n{server.log_tail()}")


@pytest.fixture(scope="session")
def output_dir() -> Path:
    OUTPUT.mkdir(parents=True, exist_ok=True)
    return OUTPUT


@pytest.fixture(scope="session")
def demo_server(tmp_path_factory: pytest.TempPathFactory, output_dir: Path) -> Iterator[Server]:
    external = os.environ.get("RENDEZVOUS_E2E_BASE_URL")
    if external:
        server = Server(
            external.rstrip("/"),
            os.environ["RENDEZVOUS_OBSERVER_TOKEN"],
            os.environ.get("RENDEZVOUS_OPERATOR_TOKEN", ""),
        )
        wait_healthy(server, None)
        yield server
        return
    if not (REPO / "frontend" / "dist" / "index.html").is_file():
        pytest.fail("frontend/dist/index.html missing: run `make setup` (cd frontend && npm ci && npm run build)")
    with serving("demo", local_server(output_dir / "demo-server.log"), tmp_path_factory.mktemp("demo-data")) as server:
        yield server


def start_server(command: str, server: Server, data_dir: Path, extra: Sequence[str] = ()) -> subprocess.Popen[bytes]:
    """`rendezvous <command> --port P --data-dir D [extra]` with the server's tokens; UDP inputs off (no clashes)."""
    exe = REPO / ".venv" / "bin" / "rendezvous"
    cmd = [str(exe)] if exe.is_file() else [sys.executable, "-m", "rendezvous.cli"]
    env = {
        **os.environ,
        "RENDEZVOUS_OBSERVER_TOKEN": server.observer_token,
        "RENDEZVOUS_OPERATOR_TOKEN": server.operator_token,
        "RENDEZVOUS_INGEST_TOKEN": server.ingest_token,
        "RENDEZVOUS_SERVER__ACOUSTIC_UDP_PORT": "0",
        "RENDEZVOUS_SERVER__VHF_UDP_PORT": "0",
        "RENDEZVOUS_SERVER__NMEA_UDP_PORT": "0",
        "PYTHONUNBUFFERED": "1",
    }
    port = urlsplit(server.base_url).port
    assert server.log_path is not None
    with server.log_path.open("ab") as log:
        return subprocess.Popen(
            [*cmd, command, "--port", str(port), "--data-dir", str(data_dir), *extra],
            cwd=REPO,
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
        )


def stop_server(proc: subprocess.Popen[bytes]) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=5)


@pytest.fixture(scope="session")
def browser() -> Iterator[object]:
    if not CHROMIUM.is_file():
        pytest.fail(
            f"{CHROMIUM} not found: install Debian's chromium (apt-get install chromium); never `playwright install`"
        )
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


@dataclass
class PageGuard:
    """What the page tried to reach beyond the server, and what went wrong inside it."""

    allowed_netloc: str
    blocked: list[str] = field(default_factory=list)
    websockets: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)

    def route(self, route: object) -> None:
        request = route.request  # type: ignore[attr-defined]
        parts = urlsplit(request.url)
        if parts.scheme in ("http", "https") and parts.netloc == self.allowed_netloc:
            route.continue_()  # type: ignore[attr-defined]
        else:
            self.blocked.append(request.url)
            route.abort("blockedbyclient")  # type: ignore[attr-defined]

    def foreign_websockets(self) -> list[str]:
        return [u for u in self.websockets if urlsplit(u).netloc != self.allowed_netloc]


def open_guarded(browser: object, server: Server, viewport: dict[str, int]) -> tuple[object, object, PageGuard]:
    """A fresh context and page whose every request is checked against the server's host:port."""
    context = browser.new_context(viewport=viewport, service_workers="block", has_touch=True)  # type: ignore[attr-defined]
    guard = PageGuard(server.netloc)
    context.route("**/*", guard.route)
    page = context.new_page()
    page.on("websocket", lambda ws: guard.websockets.append(ws.url))
    page.on("pageerror", lambda err: guard.page_errors.append(str(err)))
    page.on("requestfailed", lambda req: guard.failed.append(f"{req.url} {req.failure}"))
    return context, page, guard


@pytest.fixture()
def guarded(browser: object, demo_server: Server) -> Iterator[tuple[object, PageGuard]]:
    context, page, guard = open_guarded(browser, demo_server, {"width": 1180, "height": 820})
    try:
        yield page, guard
    finally:
        context.close()  # type: ignore[attr-defined]
