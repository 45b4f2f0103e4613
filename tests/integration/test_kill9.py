"""kill -9 while batches stream in: every acknowledged batch is in the log after the restart, and so is what the
estimator derives from each."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import httpx
from tests.app.server_fixtures import auth, batch
from tests.integration.server_process import ServerProcess


def test_acknowledged_batches_survive_kill9(tmp_path: Path) -> None:
    data = tmp_path / "data"
    server = ServerProcess(data, args=["--encounter", "k9"]).start()
    acked: list[tuple[int, str]] = []
    lock = threading.Lock()
    stop = threading.Event()

    def sender(k: int) -> None:
        with httpx.Client(base_url=server.base, headers=auth("ingest"), timeout=5.0) as http:
            i = 0
            while not stop.is_set():
                src = f"s{k}-{i}"
                try:
                    r = http.post("/api/ingest/acoustic", json=batch(t=time.time(), source=src))
                except httpx.HTTPError:
                    return
                if r.status_code == 201:
                    with lock:
                        acked.append((r.json()["seq"], src))
                i += 1

    threads = [threading.Thread(target=sender, args=(k,)) for k in range(4)]
    for th in threads:
        th.start()
    deadline = time.monotonic() + 30
    while len(acked) < 300 and time.monotonic() < deadline:
        time.sleep(0.01)
    server.kill()
    stop.set()
    for th in threads:
        th.join(timeout=10)
    assert len(acked) >= 300
    again = ServerProcess(data, args=["--encounter", "k9"]).start()
    try:
        stored: dict[int, str] = {}
        since = 0
        with httpx.Client(base_url=again.base, headers=auth("science"), timeout=10.0) as http:
            while True:
                page = http.get("/api/v1/events", params={"type": "acoustic_aoa_batch", "since_seq": since}).json()
                if not page["events"]:
                    break
                stored.update({e["seq"]: e["payload"]["source"] for e in page["events"]})
                since = page["next_seq"]
        missing = [(s, src) for s, src in acked if stored.get(s) != src]
        assert missing == [], f"{len(missing)} acknowledged batches lost"
        # the estimator logs one belief snapshot per batch: those the killed process never dispatched (its
        # backlog) are logged by the restart, once each
        snaps = _count(again, "belief_snapshot")
        assert snaps == len(stored), f"{snaps} belief snapshots for {len(stored)} batches"
        r = httpx.post(f"{again.base}/api/ingest/acoustic", json=batch(t=time.time()), headers=auth("ingest"))
        assert r.status_code == 201 and r.json()["seq"] > max(s for s, _ in acked)
    finally:
        again.stop()


def _count(server: ServerProcess, type_: str) -> int:
    n, since = 0, 0
    with httpx.Client(base_url=server.base, headers=auth("science"), timeout=10.0) as http:
        while True:
            page = http.get("/api/v1/events", params={"type": type_, "since_seq": since}).json()
            if not page["events"]:
                return n
            n += len(page["events"])
            since = page["next_seq"]
