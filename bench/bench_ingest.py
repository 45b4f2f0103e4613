"""Acoustic ingest to the durable event log, batches per second (targets: floor 1,000/s, goal 5,000/s).

Three measurements on a real server process (SQLite WAL, synchronous=FULL):
- HTTP: concurrent POST /api/ingest/acoustic clients, each waiting for its 201 (= durable): wrk (the median of
  TRIALS runs, each on a fresh server) and a Python client;
- UDP: datagrams to the acoustic port until the log holds them all;
- store: the event store alone, appends from 8 threads, each waiting until durable.
"""

# Run from the checkout with PYTHONPATH=. (as `make bench` does): the benchmarks reuse the test fixtures.
from __future__ import annotations

import asyncio
import json
import re
import shutil
import socket
import sqlite3
import statistics
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import httpx
from tests.app.server_fixtures import auth, batch
from tests.integration.server_process import ServerProcess

from common import write_result
from rendezvous.adapters.store import EventStore

FLOOR, GOAL = 1000.0, 5000.0


def _wrk(server: ServerProcess, seconds: int, concurrency: int) -> float | None:
    """Requests/s of 201s measured by wrk (a C load generator), or None when wrk is not installed."""
    if shutil.which("wrk") is None:
        return None
    body = json.dumps(batch(t=time.time()))
    with tempfile.TemporaryDirectory() as d:
        lua = Path(d) / "post.lua"
        lua.write_text(
            f'wrk.method = "POST"\nwrk.body = {json.dumps(body)}\n'
            f'wrk.headers["Content-Type"] = "application/json"\n'
            f'wrk.headers["Authorization"] = "{auth("ingest")["Authorization"]}"\n'
        )
        before = _logged(server)
        out = subprocess.run(
            ["wrk", "-t1", f"-c{concurrency}", f"-d{seconds}s", "-s", str(lua), f"{server.base}/api/ingest/acoustic"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    if "Non-2xx" in out:
        raise RuntimeError(f"wrk saw errors:\n{out}")
    m = re.search(r"Requests/sec:\s+([0-9.]+)", out)
    done = re.search(r"([0-9]+) requests in", out)
    assert m and done, out
    # Every request wrk counted got its 201, so it is in the log (wrk's last requests in flight may add a few more).
    assert _logged(server) - before >= int(done.group(1)), out
    return float(m.group(1))


async def _http(server: ServerProcess, n: int, concurrency: int) -> float:
    body = batch(t=time.time())
    per = n // concurrency
    limits = httpx.Limits(max_connections=concurrency)

    async def worker(http: httpx.AsyncClient) -> None:
        for _ in range(per):
            r = await http.post("/api/ingest/acoustic", json=body)
            assert r.status_code == 201, r.text

    async with httpx.AsyncClient(base_url=server.base, headers=auth("ingest"), limits=limits, timeout=30) as http:
        t0 = time.perf_counter()
        await asyncio.gather(*(worker(http) for _ in range(concurrency)))
        return per * concurrency / (time.perf_counter() - t0)


def _udp(server: ServerProcess, n: int) -> tuple[float, int]:
    """Batches/s from the first datagram until the log holds them all (or 60 s), and how many never got there."""
    data = json.dumps(batch(t=time.time())).encode()
    start = _logged(server)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    t0 = time.perf_counter()
    for _ in range(n):
        sock.sendto(data, ("127.0.0.1", server.udp["acoustic"]))
    while (got := _logged(server) - start) < n and time.perf_counter() - t0 < 60:
        time.sleep(0.02)
    return got / (time.perf_counter() - t0), n - got


def _logged(server: ServerProcess) -> int:
    """Acoustic batches in the server's durable log, read from its SQLite file (read-only, beside the server).

    Not `/api/health`'s `last_seq`: that is the view's latest seq, which counts the derived events too and runs
    ahead of the inputs while the estimator has a backlog."""
    db = sqlite3.connect(f"file:{server.data_dir / 'rendezvous.sqlite3'}?mode=ro", uri=True)
    try:
        return int(db.execute("SELECT count(*) FROM events WHERE type = 'acoustic_aoa_batch'").fetchone()[0])
    finally:
        db.close()


def _store(n: int, threads: int) -> float:
    with tempfile.TemporaryDirectory() as d:
        store = EventStore(Path(d))
        payload = batch()
        per = n // threads

        def writer() -> None:
            for _ in range(per):
                store.append("acoustic_aoa_batch", payload["t"], payload, "bench")

        ths = [threading.Thread(target=writer) for _ in range(threads)]
        t0 = time.perf_counter()
        for th in ths:
            th.start()
        for th in ths:
            th.join()
        rate = per * threads / (time.perf_counter() - t0)
        store.close()
    return rate


TRIALS = 3  # wrk runs, each on a fresh server: the rate moves by +-15 % between server processes on a shared host


def main() -> None:
    wrk_rates: list[float] = []
    for trial in range(TRIALS):
        with tempfile.TemporaryDirectory() as d:
            server = ServerProcess(Path(d) / "data", args=["--encounter", "bench"]).start()
            try:
                rate = _wrk(server, 8, 32)
                if rate is not None:
                    wrk_rates.append(rate)
                if trial == 0:
                    py_rate = asyncio.run(_http(server, 3000, 32))
                    udp_rate, udp_lost = _udp(server, 6000)
            finally:
                server.stop()
            if rate is None:
                break
    wrk_rate = statistics.median(wrk_rates) if wrk_rates else None
    store_rate = _store(12000, 8)
    write_result(
        "ingest",
        {
            "http_batches_per_s_wrk": round(wrk_rate) if wrk_rate is not None else "wrk not installed",
            "http_batches_per_s_wrk_trials": [round(r) for r in wrk_rates],
            "http_batches_per_s_python_client": round(py_rate),
            "udp_batches_per_s": round(udp_rate),
            "udp_datagrams_lost": udp_lost,
            "store_batches_per_s": round(store_rate),
            "target": {"floor": FLOOR, "goal": GOAL, "unit": "batches/s to the durable log"},
            "floor_ratio_udp": round(udp_rate / FLOOR, 2),
            "floor_ratio_http": round((wrk_rate or py_rate) / FLOOR, 2),
            "meets_floor": min(wrk_rate or py_rate, udp_rate) >= FLOOR,
            "note": "HTTP is bound by one Python event loop on 2 cores shared with the load generator; "
            "the python client is itself the bottleneck, wrk measures the server",
            "durability": "SQLite WAL, synchronous=FULL, 2xx/ack only after the group commit",
        },
    )


if __name__ == "__main__":
    main()
