"""The console rides out a server restart: indicator goes to reconnecting, comes back live, data flows again.

Uses its own `rendezvous serve` (no demo), fed real acoustic batches through POST /api/ingest/acoustic.
"""

from __future__ import annotations

import json
import time
import urllib.request
from pathlib import Path
from typing import Any

import pytest

from .conftest import PageGuard, Server, local_server, open_guarded, start_server, stop_server, wait_healthy
from .test_console import assert_stayed_local, count, login, wait_count_above
from .uav_steps import rest

pytestmark = pytest.mark.e2e


def post_batch(server: Server, t: float, lat: float, angles: list[float]) -> None:
    body = {
        "type": "acoustic_aoa_batch",
        "source": "pamguard-1",
        "t": t,
        "array": {"lat": lat, "lon": -61.50, "heading_deg": 203.0},
        "detections": [{"t": t - 1.0, "angle_deg": a, "std_deg": 2.0, "amplitude_db": 130.0} for a in angles],
    }
    req = urllib.request.Request(
        f"{server.base_url}/api/ingest/acoustic",
        data=json.dumps(body).encode(),
        headers={"Authorization": f"Bearer {server.operator_token}", "Content-Type": "application/json"},
    )
    with urllib.request.urlopen(req, timeout=10) as res:
        assert 200 <= res.status < 300


def _server_batches(server: Server) -> str:
    """(seq, t) of every acoustic batch the server stored, or why it could not say."""
    try:
        _, page = rest(server, "/api/v1/events?type=acoustic_aoa_batch", server.observer_token)
        return str([(e["seq"], e["t"]) for e in page["events"]])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return f"(GET /api/v1/events failed: {exc})"


def wait_fans(page: Any, server: Server, guard: PageGuard, floor: int, timeout_ms: int) -> int:
    """`wait_count_above` on the fans layer; a timeout fails with what the page and the server held then."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        return wait_count_above(page, "fans", floor, timeout_ms)
    except PlaywrightTimeout:
        fans = page.get_by_test_id("layer-fans")
        link = page.get_by_test_id("connection-indicator").get_attribute("data-state")
        pytest.fail(
            f"fans still <= {floor} after {timeout_ms} ms: layer data-count={fans.get_attribute('data-count')} "
            f"batches={fans.get_attribute('data-batches')} newest seq={fans.get_attribute('data-newest-seq')}, "
            f"indicator={link}, websockets={guard.websockets}, page errors={guard.page_errors}, "
            f"failed requests={guard.failed}, batches stored (seq, t)={_server_batches(server)}\n"
            f"server log:\n{server.log_tail()}"
        )


def test_indicator_follows_a_server_restart(browser: Any, tmp_path: Path, output_dir: Path) -> None:
    server = local_server(output_dir / "serve-restart.log")
    proc = start_server("serve", server, tmp_path / "data")
    context = None
    try:
        wait_healthy(server, proc)
        context, page, guard = open_guarded(browser, server, {"width": 1180, "height": 820})
        login(page, server, server.observer_token)
        page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)
        for i in range(3):
            post_batch(server, time.time(), 15.40 - 0.001 * i, [60.0 + i, 120.0])
        assert wait_fans(page, server, guard, 5, 20_000) == 6  # 3 batches x 2 detections

        stop_server(proc)
        page.wait_for_selector("[data-testid=connection-indicator][data-state=reconnecting]", timeout=20_000)
        page.screenshot(path=str(output_dir / "console-reconnecting.png"))

        proc = start_server("serve", server, tmp_path / "data")
        wait_healthy(server, proc)
        page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=30_000)
        assert count(page, "fans") == 6, "the resynchronised state still holds the batches from before the restart"
        post_batch(server, time.time(), 15.39, [75.0])
        assert wait_fans(page, server, guard, 6, 20_000) == 7
        assert_stayed_local(guard)
    finally:
        if context is not None:
            context.close()
        stop_server(proc)
