"""Steps the UAV browser tests share: log in, confirm by press-and-hold, read the UAV off the page, and REST
look-ups on the server (state, events, modes) to check what was or was not sent.

The demo's replay clock and its simulated ArduCopter run at 10x: a flight of a few hundred metres takes seconds.
"""

from __future__ import annotations

import json
import math
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from typing import Any

from .conftest import Server
from .test_console import login

HOLD_MS = 1000  # frontend/src/control/confirm.ts HOLD_MS
CONFIRM_TTL_MS = 8000  # frontend/src/control/confirm.ts CONFIRM_TTL_MS


def rest(server: Server, path: str, token: str, body: dict[str, Any] | None = None) -> tuple[int, Any]:
    """GET (or POST with `body`) a JSON route; returns (status, parsed body) also for 4xx answers."""
    req = urllib.request.Request(
        server.base_url + path,
        data=None if body is None else json.dumps(body).encode(),
        headers={"Authorization": f"Bearer {token}", "Content-Type": "application/json"},
        method="GET" if body is None else "POST",
    )
    try:
        with urllib.request.urlopen(req, timeout=20) as res:
            return res.status, json.loads(res.read() or b"null")
    except urllib.error.HTTPError as err:
        return err.code, json.loads(err.read() or b"null")


def uav_state(server: Server) -> dict[str, Any]:
    return rest(server, "/api/v1/uav/state", server.observer_token)[1]


def last_seq(server: Server) -> int:
    return int(rest(server, "/api/health", server.observer_token)[1]["last_seq"])


def events_since(server: Server, seq: int, type_: str) -> list[dict[str, Any]]:
    return rest(server, f"/api/v1/events?type={type_}&since_seq={seq}&limit=1000", server.observer_token)[1]["events"]


def ensure_on_deck(server: Server, min_battery_pct: float = 50.0, timeout_s: float = 60.0) -> None:
    """If an earlier test left the UAV flying, send it home (RTL) and wait until it is on the deck with at least
    `min_battery_pct` (the simulator swaps the battery after 180 s disarmed on the deck: 18 s at 10x)."""
    st = uav_state(server)
    if not st.get("connected"):
        return
    if st.get("airborne") and st.get("mode") not in ("RTL", "LAND"):
        rest(server, "/api/v1/uav/commands", server.operator_token, {"kind": "rtl"})
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        st = uav_state(server)
        pct = (st.get("battery") or {}).get("pct") or 0.0
        if not st.get("airborne") and st.get("landed") == "on_ground" and pct >= min_battery_pct:
            return
        time.sleep(0.5)
    raise AssertionError(f"UAV not on the deck with {min_battery_pct:.0f} % after {timeout_s:.0f} s: {st}")


def open_console(page: Any, server: Server, token: str) -> None:
    login(page, server, token)
    page.get_by_test_id("console").wait_for(state="visible")
    page.wait_for_selector("[data-testid=connection-indicator][data-state=connected]", timeout=20_000)


def hold_confirm(
    page: Any, hold_ms: int | None = None, during: Callable[[], None] | None = None, timeout_ms: int = 10_000
) -> None:
    """Press and hold the confirm button, as an operator does, until the bar has filled and fired (it leaves the
    armed/holding state), running `during` meanwhile; then let go. With `hold_ms`, let go after that long instead
    (the "let go too early" case). Waiting on the bar, not on a fixed time, keeps a loaded machine's late timer
    from turning the test's release into a real early release."""
    button = page.get_by_test_id("confirm-hold")
    button.wait_for(state="visible", timeout=timeout_ms)
    box = button.bounding_box()
    assert box is not None
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    t0 = time.monotonic()
    try:
        if during is not None:
            during()
        if hold_ms is not None:
            page.wait_for_timeout(max(0.0, hold_ms - 1000 * (time.monotonic() - t0)))
            return
        page.wait_for_function(
            "() => !['armed', 'holding'].includes(document.querySelector('[data-testid=confirm-bar]')?.dataset.state)",
            timeout=max(timeout_ms, 4 * HOLD_MS),
        )
    finally:
        page.mouse.up()


def panel(page: Any) -> dict[str, str]:
    """The UAV card's data-* attributes and the marker's, in one atomic read."""
    return page.evaluate(
        """() => {
          const p = document.querySelector('[data-testid=uav-panel]');
          const m = document.querySelector('[data-testid=uav-marker]');
          const q = (id) => document.querySelector(`[data-testid=${id}]`);
          return {...p.dataset, alt: q('uav-alt')?.dataset.alt ?? '', battery: q('uav-battery')?.dataset.pct ?? '',
                  lat: m?.dataset.lat ?? '', lon: m?.dataset.lon ?? '', heading: m?.dataset.heading ?? ''};
        }"""
    )


def wait_panel(page: Any, js_condition: str, timeout_ms: int = 20_000) -> dict[str, str]:
    """Wait until `js_condition` (a JS expression over `p`: the UAV card's dataset, `p.alt` a number) holds."""
    page.wait_for_function(
        "() => { const p = {...document.querySelector('[data-testid=uav-panel]').dataset,"
        " alt: Number(document.querySelector('[data-testid=uav-alt]')?.dataset.alt ?? 'NaN')};"
        f" return ({js_condition}); }}",
        timeout=timeout_ms,
    )
    return panel(page)


def distance_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    dn = (lat2 - lat1) * 111_320.0
    de = (lon2 - lon1) * 111_320.0 * math.cos(math.radians((lat1 + lat2) / 2))
    return math.hypot(dn, de)
