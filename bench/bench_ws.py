"""Websocket fan-out: 30 tablets, one acoustic batch per second, delivery latency p50/p99.

Latency = time the websocket client receives the event - time the batch was POSTed
(the HTTP ack comes only after the batch is durable, so this includes the log).
Targets: p99 floor 100 ms, goal 30 ms.

The first batch is sent before the measured ones and reported on its own (`first_batch_max_ms`): it pays for the
sender's TCP connection and the server's first ingest (validators, first commit), 40-45 ms here against 10-18 ms
after. In 30 measured seconds its 30 deliveries were the slowest 3 %, so the p99 measured that one-off start.
"""

# Run from the checkout with PYTHONPATH=. (as `make bench` does): the benchmarks reuse the test fixtures.
from __future__ import annotations

import asyncio
import json
import tempfile
import time
from pathlib import Path

import httpx
import websockets
from tests.app.server_fixtures import TOKENS, auth, batch
from tests.integration.server_process import ServerProcess

from common import percentile, write_result

CLIENTS, SECONDS = 30, 30


async def _run(server: ServerProcess) -> tuple[list[float], list[float]]:
    """Latencies (s) of the measured batches' deliveries, and of the first (warm-up) batch's."""
    url = server.base.replace("http", "ws") + f"/ws?token={TOKENS['observer']}"
    sent: dict[str, float] = {}
    lat: list[float] = []
    first: list[float] = []
    ready = asyncio.Event()
    connected = 0

    async def tablet() -> None:
        nonlocal connected
        async with websockets.connect(url, max_size=None) as ws:
            await ws.recv()  # snapshot
            connected += 1
            if connected == CLIENTS:
                ready.set()
            while True:
                msg = json.loads(await ws.recv())
                now = time.perf_counter()
                if msg["type"] == "event" and msg["event"]["type"] == "acoustic_aoa_batch":
                    src = msg["event"]["payload"]["source"]
                    if src == "warm-up":
                        first.append(now - sent[src])
                    elif src in sent:
                        lat.append(now - sent[src])
                    if src == "end":
                        return

    tasks = [asyncio.create_task(tablet()) for _ in range(CLIENTS)]
    await asyncio.wait_for(ready.wait(), 30)
    async with httpx.AsyncClient(base_url=server.base, headers=auth("ingest")) as http:
        sent["warm-up"] = time.perf_counter()
        r = await http.post("/api/ingest/acoustic", json=batch(t=time.time(), source="warm-up"))
        assert r.status_code == 201
        await asyncio.sleep(1.0)
        for i in range(SECONDS):
            src = f"b{i}"
            sent[src] = time.perf_counter()
            r = await http.post("/api/ingest/acoustic", json=batch(t=time.time(), source=src))
            assert r.status_code == 201
            await asyncio.sleep(1.0)
        await http.post("/api/ingest/acoustic", json=batch(t=time.time(), source="end"))
    await asyncio.wait_for(asyncio.gather(*tasks), 30)
    return lat, first


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        server = ServerProcess(Path(d) / "data", args=["--encounter", "bench"]).start()
        try:
            lat, first = asyncio.run(_run(server))
        finally:
            server.stop()
    ms = [x * 1000 for x in lat]
    write_result(
        "ws_fanout",
        {
            "clients": CLIENTS,
            "rate_hz": 1,
            "deliveries": len(ms),
            "p50_ms": round(percentile(ms, 50), 2),
            "p99_ms": round(percentile(ms, 99), 2),
            "max_ms": round(max(ms), 2),
            "first_batch_max_ms": round(1000 * max(first), 2),
            "first_batch_note": "the sender's first batch (new connection, first ingest), not in p50/p99",
            "target_p99_ms": {"floor": 100, "goal": 30},
            "meets_floor": percentile(ms, 99) <= 100,
            "meets_goal": percentile(ms, 99) <= 30,
        },
    )


if __name__ == "__main__":
    main()
