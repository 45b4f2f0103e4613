"""Websocket hub: snapshot then deltas, a slow client never stalls the others, reconnect resync."""

from __future__ import annotations

import asyncio
import json

from rendezvous.app.hub import Hub
from rendezvous.app.live_view import LiveView
from rendezvous.app.pipeline_types import StoredEvent


def _fix(seq: int) -> StoredEvent:
    return StoredEvent(seq, "boat_fix", 100.0 + 10 * seq, {"t": 100.0 + 10 * seq, "lat": 15.0, "lon": -61.0}, "e")


def _hub(queue: int = 4, buffer: int = 100) -> Hub:
    return Hub(LiveView(), lambda: {"status": "ok"}, client_queue=queue, replay_buffer=buffer, clock=lambda: 0.0)


def test_snapshot_then_events_in_order() -> None:
    async def go() -> None:
        hub = _hub(queue=100)
        hub.publish(_fix(1))
        c, first = hub.connect("observer")
        snap = json.loads(first[0])
        assert snap["type"] == "snapshot" and snap["seq"] == 1
        assert len(snap["state"]["boat_track"]) == 1
        for s in (2, 3):
            hub.publish(_fix(s))
        got = [json.loads(await hub.next_message(c)) for _ in range(2)]
        assert [m["seq"] for m in got] == [2, 3]
        assert [m["event"]["seq"] for m in got] == [2, 3]

    asyncio.run(go())


def test_slow_client_gets_resync_and_fast_client_everything() -> None:
    async def go() -> None:
        hub = _hub(queue=4)
        slow, _ = hub.connect("observer")
        fast, _ = hub.connect("observer")
        received: list[int] = []
        for s in range(1, 21):
            hub.publish(_fix(s))
            received.append(json.loads(await hub.next_message(fast))["seq"])
        assert received == list(range(1, 21))
        assert slow.dropped >= 1
        msg = json.loads(await hub.next_message(slow))
        assert msg["type"] == "snapshot" and msg["seq"] == 20
        hub.publish(_fix(21))
        assert json.loads(await hub.next_message(slow))["seq"] == 21

    asyncio.run(go())


def test_reconnect_since_seq_replays_missed_events() -> None:
    async def go() -> None:
        hub = _hub(queue=100, buffer=10)
        for s in range(1, 6):
            hub.publish(_fix(s))
        _, first = hub.connect("observer", since_seq=3)
        assert [json.loads(m)["seq"] for m in first] == [4, 5]
        for s in range(6, 30):
            hub.publish(_fix(s))
        _, first = hub.connect("observer", since_seq=3)  # too old for the buffer
        assert json.loads(first[0])["type"] == "snapshot"
        _, first = hub.connect("observer", since_seq=29)  # up to date
        assert first == []

    asyncio.run(go())


def test_live_view_has_mirror_pairs_and_no_fake_beliefs() -> None:
    view = LiveView()
    batch = {
        "type": "acoustic_aoa_batch",
        "source": "p",
        "t": 5.0,
        "array": {"lat": 15.0, "lon": -61.0, "heading_deg": 350.0},
        "detections": [{"t": 4.0, "angle_deg": 30.0, "std_deg": 2.0, "amplitude_db": None}],
    }
    view.apply(StoredEvent(1, "acoustic_aoa_batch", 5.0, batch, "e"))
    state = view.snapshot_state({})
    assert state["acoustic"][0]["bearings"] == [[20.0, 320.0, 2.0, None]]
    assert state["beliefs"] is None


def test_live_view_expires_and_supersedes_proposals() -> None:
    view = LiveView()
    view.apply(StoredEvent(1, "proposal", 10.0, {"id": "a", "kind": "takeoff", "expires_t": 40.0}, "e"))
    view.apply(
        StoredEvent(2, "proposal", 20.0, {"id": "b", "kind": "takeoff", "expires_t": 50.0, "supersedes": "a"}, "e")
    )
    assert view.proposals["a"]["status"] == "superseded" and view.proposals["b"]["status"] == "pending"
    view.apply(StoredEvent(3, "clock", 50.0, {"t": 50.0}, "e"))
    assert view.proposals["b"]["status"] == "expired"
    assert view.snapshot_state({})["proposals"] == []


def test_live_view_keeps_the_airborne_uav_track() -> None:
    view = LiveView()
    for k, landed in enumerate(["on_ground", "in_air", "in_air", "in_air"]):
        p = {"t": float(k), "lat": 15.0 + k * 1e-4, "lon": -61.0, "alt_m": 10.0 * k, "landed": landed}
        view.apply(StoredEvent(k + 1, "uav_telemetry", float(k), p, "e"))
    assert [pt[0] for pt in view.snapshot_state({})["uav_track"]] == [1.0, 2.0, 3.0]


def test_live_view_lists_flight_commands_not_the_home_following_the_boat() -> None:
    view = LiveView()
    view.apply(StoredEvent(1, "uav_command", 1.0, {"command_id": "c1", "kind": "takeoff", "stage": "acked"}, "e"))
    for i in range(100):  # a few a minute while the boat moves: they pushed the takeoff out of the last 50
        view.apply(StoredEvent(2 + i, "uav_command", 2.0 + i, {"command_id": f"h{i}", "kind": "set_home"}, "e"))
    assert [c["command_id"] for c in view.snapshot_state({})["commands"]] == ["c1"]


def test_live_view_keeps_the_reserve_guards_return_until_the_uav_is_down() -> None:
    view = LiveView()
    air = {"lat": 15.0, "lon": -61.0, "alt_m": 30.0, "landed": "in_air"}
    view.apply(StoredEvent(1, "uav_telemetry", 1.0, air, "e"))
    said = {"role": "system", "action": "safety_return", "detail": {"reason": "357 s left", "left_s": 357.0}}
    view.apply(StoredEvent(2, "operator_action", 2.0, said, "e"))
    view.apply(StoredEvent(3, "uav_telemetry", 3.0, {**air, "mode": "BRAKE"}, "e"))
    assert view.snapshot_state({})["safety_return"] == {"t": 2.0, "reason": "357 s left", "left_s": 357.0}
    view.apply(StoredEvent(4, "uav_telemetry", 4.0, {**air, "alt_m": 0.0, "landed": "on_ground"}, "e"))
    assert view.snapshot_state({})["safety_return"] is None
