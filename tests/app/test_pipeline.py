"""The pipeline loop: consumer order, emissions logged and seen downstream, rebuild without re-logging (and with
the logging a crash left undone)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

from sqlalchemy import select

from rendezvous.adapters.store import EventStore
from rendezvous.adapters.store_schema import events
from rendezvous.app.clock import ManualClock
from rendezvous.app.pipeline import MemoryLog, Pipeline
from rendezvous.app.pipeline_types import Emission, StoredEvent
from rendezvous.app.runtime import Runtime
from tests.app.server_fixtures import make_settings


class Counter:
    """Counts inputs; emits a `count` every third one."""

    name = "counter"
    emits = frozenset({"count"})

    def __init__(self) -> None:
        self.n = 0

    def handle(self, event: StoredEvent) -> list[Emission]:
        if event.type != "tick":
            return []
        self.n += 1
        return [Emission("count", event.t, {"n": self.n})] if self.n % 3 == 0 else []

    def view(self) -> dict[str, Any]:
        return {"n": self.n}


class Watcher:
    """Records the counts it sees (downstream of Counter)."""

    name = "watcher"
    emits = frozenset({"seen"})

    def __init__(self) -> None:
        self.seen: list[int] = []

    def handle(self, event: StoredEvent) -> list[Emission]:
        if event.type == "count":
            self.seen.append(event.payload["n"])
            return [Emission("seen", event.t, {"n": event.payload["n"]})]
        return []

    def view(self) -> dict[str, Any]:
        return {"seen": self.seen}


def test_emissions_are_logged_and_reach_later_consumers_only() -> None:
    log = MemoryLog()
    published: list[str] = []
    counter, watcher = Counter(), Watcher()
    pipe = Pipeline(log, [counter, watcher], publish=lambda e: published.append(e.type))
    for i in range(6):
        pipe.submit("tick", float(i), {})
    assert [e.type for e in log.events] == ["tick"] * 3 + ["count", "seen"] + ["tick"] * 3 + ["count", "seen"]
    assert [e.seq for e in log.events] == list(range(1, 11))
    assert watcher.seen == [3, 6]
    assert published == [e.type for e in log.events]
    assert pipe.view() == {"counter": {"n": 6}, "watcher": {"seen": [3, 6]}}


def test_rebuild_mode_recomputes_without_appending() -> None:
    log = MemoryLog()
    pipe = Pipeline(log, [Counter(), Watcher()])
    for i in range(6):
        pipe.submit("tick", float(i), {})
    fresh_c, fresh_w = Counter(), Watcher()
    rebuilt = Pipeline(MemoryLog(), [fresh_c, fresh_w])
    for ev in list(log.events):
        if ev.type == "tick":
            rebuilt.submit_stored(ev, record_emissions=False)
    assert rebuilt.log.events == []  # type: ignore[attr-defined]
    assert (fresh_c.n, fresh_w.seen) == (6, [3, 6])


def test_runtime_restart_rebuilds_consumers_and_view(tmp_path: Path) -> None:
    settings = make_settings(tmp_path)
    rt = Runtime(settings, [Counter(), Watcher()], clock=ManualClock(), encounter="e", ticks=False)
    rt.start()
    for i in range(7):
        rt.store.append_async([("tick", float(i), {})], "e", notify=True).result()
    assert rt.drain()
    counts_before = [e.payload["n"] for e in rt.store.query(types=["count"])]
    rt.stop()
    assert counts_before == [3, 6]

    counter, watcher = Counter(), Watcher()
    rt2 = Runtime(settings, [counter, watcher], clock=ManualClock(), encounter="e", ticks=False)
    rt2.start()
    assert (counter.n, watcher.seen) == (7, [3, 6])
    assert [e.payload["n"] for e in rt2.store.query(types=["count"])] == [3, 6]  # nothing re-logged
    rt2.store.append_async([("tick", 8.0, {})], "e", notify=True).result()
    rt2.store.append_async([("tick", 9.0, {})], "e", notify=True).result()
    assert rt2.drain()
    assert [e.payload["n"] for e in rt2.store.query(types=["count"])] == [3, 6, 9]
    rt2.stop()


def test_consumer_failure_is_counted_not_fatal(tmp_path: Path) -> None:
    class Broken(Counter):
        def handle(self, event: StoredEvent) -> list[Emission]:
            raise ValueError("bug")

    rt = Runtime(make_settings(tmp_path), [Broken()], clock=ManualClock(), encounter="e", ticks=False)
    rt.start()
    rt.store.append_async([("tick", 1.0, {})], "e", notify=True).result()
    assert rt.drain()
    assert rt.health()["dispatch_errors"] == 1
    rt.stop()


def _counts(rt: Runtime) -> list[tuple[int, int | None]]:
    """(n, seq of the tick it was derived from) of every logged count."""
    with rt.store.engine.connect() as conn:
        rows = conn.execute(
            select(events.c.payload, events.c.cause_seq).where(events.c.type == "count").order_by(events.c.seq)
        ).all()
    return [(json.loads(p)["n"], c) for p, c in rows]


def test_restart_logs_the_emissions_of_inputs_a_crash_left_undispatched(tmp_path: Path) -> None:
    """A process that dies with a dispatch backlog has logged inputs whose emissions were never logged. The restart
    dispatches exactly those as live (emissions logged once, naming their input), without the observers."""
    settings = make_settings(tmp_path)
    rt = Runtime(settings, [Counter(), Watcher()], clock=ManualClock(), encounter="e", ticks=False)
    rt.start()
    ticks = [rt.store.append_async([("tick", float(i), {})], "e", notify=True).result()[0] for i in range(4)]
    assert rt.drain()
    # the backlog: logged and acknowledged, never handed to the dispatcher (as when the process dies first)
    ticks += [rt.store.append_async([("tick", float(i), {})], "e").result()[0] for i in range(4, 7)]
    rt.stop()
    assert _counts(rt) == [(3, ticks[2])]

    counter, watcher = Counter(), Watcher()
    rt2 = Runtime(settings, [counter, watcher], clock=ManualClock(), encounter="e", ticks=False)
    observed: list[str] = []
    rt2.observers.append(lambda ev: observed.append(ev.type))
    rt2.start()
    assert (counter.n, watcher.seen) == (7, [3, 6])
    assert _counts(rt2) == [(3, ticks[2]), (6, ticks[5])]  # the backlog's count, logged now
    seen = [e.payload["n"] for e in rt2.store.query(types=["seen"])]
    assert seen == [3, 6]  # the downstream consumer's emission too, once
    # a rebuild never reaches the observers (the proposal desk commands the UAV); the one live event is the mark
    # of the resume, logged after it
    assert observed == ["operator_action"]
    marks = [e.payload for e in rt2.store.query(types=["operator_action"])]
    # the events rebuilt: 7 ticks, 2 counts and 2 "seen", the backlog's logged during the rebuild
    assert [(m["action"], m["detail"]["events"], m["detail"]["last_t"]) for m in marks] == [("server_resumed", 11, 6.0)]
    rt2.stop()

    rt3 = Runtime(settings, [Counter(), Watcher()], clock=ManualClock(), encounter="e", ticks=False)
    rt3.start()
    assert _counts(rt3) == [(3, ticks[2]), (6, ticks[5])], "a second restart logs nothing again"
    rt3.stop()


def test_a_log_of_inputs_only_gets_its_emissions_and_a_legacy_log_is_left_as_it_is(tmp_path: Path) -> None:
    settings = make_settings(tmp_path)
    store = EventStore(tmp_path)
    store.append_many([("tick", float(i), {}) for i in range(3)], "imported")  # an imported trace: inputs only
    # derived events logged before migration 0002 name no cause: nothing can be told, nothing is redone
    store.append_many([("tick", 0.0, {}), ("count", 0.0, {"n": 99}), ("tick", 1.0, {})], "legacy")
    assert store.dispatched_through("imported", frozenset({"count"})) == 0.0
    assert store.dispatched_through("legacy", frozenset({"count"})) == math.inf
    store.close()
    for name, expected in (("imported", [3]), ("legacy", [99])):
        rt = Runtime(settings, [Counter()], clock=ManualClock(), encounter=name, ticks=False)
        rt.start()
        assert [e.payload["n"] for e in rt.store.query(encounter=name, types=["count"])] == expected, name
        rt.stop()


def test_a_stop_with_a_backlog_leaves_it_to_the_next_start(tmp_path: Path) -> None:
    """Past its grace the dispatcher is abandoned, not left failing on the closed store; the restart does the rest."""

    class Slow(Counter):
        def handle(self, event: StoredEvent) -> list[Emission]:
            time.sleep(0.01)
            return super().handle(event)

    settings = make_settings(tmp_path)
    rt = Runtime(settings, [Slow()], clock=ManualClock(), encounter="e", ticks=False)
    rt.start()
    rt.store.append_async([("tick", float(i), {}) for i in range(300)], "e", notify=True).result()
    rt.stop(grace_s=0.2)
    assert rt.dispatch_errors <= 1  # at most the event in hand when the store closed
    before = len(_counts(rt))
    assert before < 100, "the backlog was not cut short: the test proves nothing"
    rt2 = Runtime(settings, [Counter()], clock=ManualClock(), encounter="e", ticks=False)
    rt2.start()
    assert [n for n, _ in _counts(rt2)] == list(range(3, 301, 3))
    rt2.stop()


def test_a_new_encounter_is_not_marked_resumed_by_events_logged_before_the_start(tmp_path: Path) -> None:
    """A walkthrough's fresh demo logged "server_resumed" (events 2, last_t null): the simulated UAV's link, opened
    before the runtime starts, had logged two telemetry records into the new encounter."""
    settings = make_settings(tmp_path)
    rt = Runtime(settings, [Counter()], clock=ManualClock(), encounter="fresh", ticks=False)
    rt.store.append_async([("tick", 1.0, {})], "fresh").result()
    rt.start()
    assert rt.drain()
    assert rt.store.query(types=["operator_action"]) == []
    rt.stop()
