"""Replay load time: how long the browser's replay view takes to open a long recorded encounter.

The longest shared engineered-whale trace (~1.8 h, with boat track) is imported, with UAV telemetry added for the
flights a field day has (`FLIGHT_S` flights every `EVERY_S`, at `TELEMETRY_HZ`, circling 300 m from the first boat
fix; the trace itself has no UAV), and replayed through a live server at 1000x (estimator and planner outputs all
recorded, as after a field day). Then, against that server:

1. API: the requests the replay view makes to open it (timeline, then every page of the drawable event types),
   best of 3;
2. browser: Debian's Chromium (Playwright, with the browser tests' launch flags: nothing leaves the machine) opens
   `#replay?e=<name>` after login, until the view says it is ready (`data-state=ready`), best of 3.

Reported as encounter hours opened per second of load and events per second (no target in targets.md; a crew
should not wait long for a day's encounter). Writes bench/results/replay.json.
Usage: PYTHONPATH=. .venv/bin/python bench/bench_replay.py (as `make bench` does).
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
from tests.app.server_fixtures import TOKENS, auth
from tests.e2e.conftest import CHROMIUM, CHROMIUM_ARGS, Server
from tests.e2e.test_console import login
from tests.integration.server_process import BIN, ServerProcess

from common import write_result
from rendezvous.adapters.store import EventStore

REPO = Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data" / "traces" / "engineered-whale-2023-11"
PREFIX = "2023-11-22_trace2"  # the longest shared trace with a boat track
NAME = "rp"
FRAME_TYPES = ["boat_fix", "acoustic_aoa_batch", "uav_telemetry", "proposal", "proposal_resolution"]  # replay/api.ts
PAGE = 5000
FLIGHT_S, EVERY_S, TELEMETRY_HZ = 600.0, 1500.0, 2.0


def add_flights(data: Path) -> int:
    """UAV telemetry of the synthetic flights, appended to the imported encounter; returns how many events."""
    store = EventStore(data)
    try:
        first = next(e for e in store.query(encounter=f"trace:{PREFIX}", limit=200) if e.type == "boat_fix")
        t_end = max(e.t for e in store.iter_encounter(f"trace:{PREFIX}"))
        lat0, lon0 = float(first.payload["lat"]), float(first.payload["lon"])
        rows: list[tuple[str, float, dict[str, Any]]] = []
        start = first.t + 300.0
        while start + FLIGHT_S <= t_end:
            for k in range(int(FLIGHT_S * TELEMETRY_HZ)):
                t = start + k / TELEMETRY_HZ
                a = 2.0 * math.pi * k / (120.0 * TELEMETRY_HZ)  # a 300 m circle every 2 min
                lat = lat0 + 300.0 * math.cos(a) / 111_195.0
                lon = lon0 + 300.0 * math.sin(a) / (111_195.0 * math.cos(math.radians(lat0)))
                rows.append(
                    (
                        "uav_telemetry",
                        t,
                        {
                            "type": "uav_telemetry",
                            "source": "bench",
                            "t": t,
                            "lat": round(lat, 7),
                            "lon": round(lon, 7),
                            "alt_m": 30.0,
                            "heading_deg": round(math.degrees(a) % 360.0, 1),
                            "groundspeed_mps": 10.0,
                            "battery_pct": round(100.0 - 80.0 * k / (FLIGHT_S * TELEMETRY_HZ), 1),
                            "mode": "GUIDED",
                            "armed": True,
                            "landed": "in_air",
                        },
                    )
                )
            start += EVERY_S
        rows.sort(key=lambda r: r[1])
        store.append_many(rows, f"trace:{PREFIX}")
        return len(rows)
    finally:
        store.close()


def _events(server: ServerProcess, encounter: str) -> int:
    with httpx.Client(base_url=server.base, headers=auth("science"), timeout=30) as http:
        for e in http.get("/api/v1/encounters").json()["encounters"]:
            if e["name"] == encounter:
                return int(e["events"])
    return 0


def _wait_replayed(server: ServerProcess, quiet_s: float = 5.0, limit_s: float = 900.0) -> int:
    """Wait until the replayed encounter stops growing (the replay and its consumers are done)."""
    deadline, last, since = time.monotonic() + limit_s, -1, time.monotonic()
    while time.monotonic() < deadline:
        n = _events(server, NAME)
        if n != last:
            last, since = n, time.monotonic()
        elif n > 0 and time.monotonic() - since >= quiet_s:
            return n
        time.sleep(0.5)
    raise RuntimeError(f"replay did not settle within {limit_s} s ({last} events)")


def api_load(server: ServerProcess) -> tuple[float, int, dict[str, Any]]:
    """(seconds, events fetched, timeline) of the replay view's own requests."""
    types = [("type", t) for t in FRAME_TYPES]
    t0 = time.perf_counter()
    with httpx.Client(base_url=server.base, headers=auth("observer"), timeout=60) as http:
        tl = http.get(f"/api/v1/encounters/{NAME}/timeline").json()
        since, n = 0, 0
        while True:
            params = [("encounter", NAME), *types, ("since_seq", str(since)), ("limit", str(PAGE))]
            page = http.get("/api/v1/events", params=params).json()
            if not page["events"]:
                break
            n += len(page["events"])
            since = page["next_seq"]
    return time.perf_counter() - t0, n, tl


def browser_load(server: ServerProcess, runs: int) -> list[float]:
    """Seconds from navigating to the encounter's replay URL to the view being ready, per run."""
    from playwright.sync_api import sync_playwright

    out = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        site = Server(server.base, TOKENS["observer"], TOKENS["operator"])
        try:
            for _ in range(runs):
                page = browser.new_page(viewport={"width": 1280, "height": 800})
                login(page, site, TOKENS["observer"])
                page.get_by_test_id("replay-open").wait_for(state="visible")
                t0 = time.perf_counter()
                page.evaluate(f"() => {{ location.hash = '#replay?e={NAME}'; }}")
                page.wait_for_selector(
                    f"[data-testid=replay-info][data-state=ready][data-encounter={NAME}]", timeout=600_000
                )
                out.append(time.perf_counter() - t0)
                page.close()
        finally:
            browser.close()
    return out


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "data"
        subprocess.run(
            [str(BIN), "import-trace", str(DATA), "--name", PREFIX, "--data-dir", str(data)], check=True, timeout=300
        )
        telemetry = add_flights(data)
        server = ServerProcess(data, command="replay", args=[f"trace:{PREFIX}", "--speed", "1000", "--encounter", NAME])
        server.start()
        try:
            total = _wait_replayed(server)
            loads = [api_load(server) for _ in range(3)]
            api_s = min(s for s, _, _ in loads)
            fetched, tl = loads[0][1], loads[0][2]
            span_s = float(tl["t_max"]) - float(tl["t_min"])
            browser = browser_load(server, 3)
        finally:
            server.stop()
    best = min(browser)
    hours = span_s / 3600.0
    write_result(
        "replay",
        {
            "trace": PREFIX,
            "encounter_span_s": round(span_s, 1),
            "encounter_events": total,
            "synthetic_uav_telemetry": {
                "events": telemetry,
                "flight_s": FLIGHT_S,
                "every_s": EVERY_S,
                "hz": TELEMETRY_HZ,
            },
            "events_fetched_by_the_view": fetched,
            "snapshots_in_timeline": len(tl.get("snapshots", [])),
            "api_load_s": round(api_s, 3),
            "browser_load_s": [round(x, 3) for x in browser],
            "encounter_hours_per_load_s": {"api": round(hours / api_s, 2), "browser": round(hours / best, 2)},
            "events_per_s": {"api": round(fetched / api_s), "browser": round(fetched / best)},
            "target": "none in targets.md",
        },
    )


if __name__ == "__main__":
    sys.exit(main())
