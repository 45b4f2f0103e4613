"""The server's moving parts, wired: store, pipeline, dispatcher thread, hub, clock ticks.

Flow of an input: validated model -> `EventStore` group commit (durable) ->
commit listener (writer thread, seq order) -> dispatcher queue -> pipeline
consumers on the dispatcher thread (their emissions appended to the store)
-> hub (asyncio loop) -> websocket clients. On start-up the encounter's log
is replayed through fresh consumers (inputs only; their emissions are already
logged) and into the live view, so a restart resumes the same beliefs.
"""

from __future__ import annotations

import asyncio
import logging
import queue
import threading
import time
from collections.abc import Callable
from datetime import UTC, datetime
from typing import Any

from pydantic import BaseModel

from rendezvous.adapters.ingest_parse import Rejected, load_json
from rendezvous.adapters.store import EventStore
from rendezvous.app.clock import Clock, SystemClock
from rendezvous.app.health import InputHealth
from rendezvous.app.hub import Hub
from rendezvous.app.live_view import LiveView
from rendezvous.app.pipeline import Pipeline
from rendezvous.app.pipeline_types import Consumer, StoredEvent
from rendezvous.app.settings import core_params
from rendezvous.contracts.events import AcousticAoaBatch, OperatorAction, VhfAoa, VhfPulse

log = logging.getLogger(__name__)
#: What a JSON sensor input (an HTTP body or a UDP datagram) parses to.
SensorInput = AcousticAoaBatch | VhfPulse | VhfAoa


class StoreLog:
    """The pipeline's view of the store: emissions are appended durably, without re-dispatch."""

    def __init__(self, store: EventStore) -> None:
        self.store = store

    def append(self, type_: str, t: float, payload: dict[str, Any], encounter: str) -> StoredEvent:
        return self.store.append(type_, t, payload, encounter)

    def append_many(self, items: Any, encounter: str, cause_seq: int | None = None) -> list[StoredEvent]:
        return self.store.append_many(items, encounter, cause_seq)


def default_encounter(now: float, prefix: str = "live") -> str:
    """One live encounter per UTC day by default, so a restart the same day resumes it."""
    return f"{prefix}-{datetime.fromtimestamp(now, UTC):%Y-%m-%d}"


class Runtime:
    def __init__(
        self,
        settings: Any,
        consumers: list[Consumer],
        clock: Clock | None = None,
        encounter: str | None = None,
        encounter_kind: str = "live",
        encounter_source: str | None = None,
        ticks: bool = True,
    ) -> None:
        self.settings = settings
        self.ticks = ticks
        self.clock: Clock = clock or SystemClock()
        self.started_at = time.time()
        self.store = EventStore(settings.server.data_dir, settings.store.synchronous, settings.store.busy_timeout_ms)
        counts = self.store.rejection_counts()
        self.input_health = InputHealth(counts["by_source"], counts["by_reason"])
        hub_cfg = settings.hub
        self.view = LiveView(hub_cfg.track_window_s, hub_cfg.acoustic_window_s)
        auto = settings.autonomy
        self.view.modes = {"takeoff": auto.takeoff, "target": auto.target, "return": auto.return_}
        self.view.safety = settings.safety.model_dump(mode="json")
        self.view.dive_params = core_params(settings, "dive_model")
        self.hub = Hub(self.view, self.health, hub_cfg.client_queue, hub_cfg.replay_buffer, self.clock.now)
        self.encounter = encounter or default_encounter(self.clock.now())
        self.store.ensure_encounter(self.encounter, encounter_kind, encounter_source)
        # read before anything (a UAV link opened ahead of `start`) can log to a new encounter
        self.resumed_from_t = self.last_t
        self.consumers = consumers
        self.derived_types: frozenset[str] = (
            frozenset().union(*(c.emits for c in consumers)) if consumers else frozenset()
        )
        self.pipeline = Pipeline(StoreLog(self.store), consumers, publish=None, encounter=self.encounter)
        self._dispatch_q: queue.Queue[StoredEvent | None] = queue.Queue()
        self._threads: list[threading.Thread] = []
        self._stop = threading.Event()
        self.dispatch_errors = 0
        self._abandon = False
        self.ready = False
        self._idle = threading.Condition()
        self._in_flight = 0
        #: Called on the dispatcher thread with every live event (inputs and derived), never during a rebuild.
        self.observers: list[Any] = []

    # ------------------------------------------------------------ life cycle

    def start(self) -> None:
        """Rebuild state from the log, then start dispatching and clock ticks. An encounter that held events when
        this runtime was made (resumed after a stop or a crash) is marked in its log (an `operator_action`
        "server_resumed" by system, with the events rebuilt and the time of the last before), so the science team
        sees the outage, not only a gap."""
        n = self.rebuild()
        self.pipeline.publish = self.hub.publish_threadsafe
        self.store.set_listener(self._on_commit)
        self._spawn(self._dispatch_loop, "dispatcher")
        if self.ticks:
            self._spawn(self._tick_loop, "clock-ticks")
        self.ready = True
        if self.resumed_from_t is not None:
            detail = {"events": n, "last_t": self.resumed_from_t}
            self.ingest_blocking(
                OperatorAction(t=self.clock.now(), role="system", action="server_resumed", detail=detail)
            )

    @property
    def last_t(self) -> float | None:
        """The time of this encounter's latest event (s), None while it has none."""
        info = next((e for e in self.store.list_encounters() if e["name"] == self.encounter), None)
        return None if info is None or info["t_max"] is None else float(info["t_max"])

    def _spawn(self, fn: Any, name: str) -> None:
        th = threading.Thread(target=fn, name=name, daemon=True)
        th.start()
        self._threads.append(th)

    def rebuild(self) -> int:
        """Replay this encounter's log into the view and the consumers; returns events replayed.

        Inputs the last process dispatched (through `EventStore.dispatched_through`) only restore the consumers'
        state: their emissions are in the log. Inputs after that were logged but never dispatched (the process died
        with a backlog): they are dispatched as they would have been live, and their emissions logged now (each
        naming its input, so a second restart does not log them again), reaching the view through this same
        iteration. Observers (the proposal desk, which may command the UAV) never see a rebuild."""
        n = redone = 0
        done = self.store.dispatched_through(self.encounter, self.derived_types)
        for ev in self.store.iter_encounter(self.encounter):
            n += 1
            self.view.apply(ev)
            if ev.type not in self.derived_types:
                record = ev.seq > done
                redone += record
                self._safe_dispatch(ev, record=record, observe=False)
        # Publication seqs continue from the log, so they never repeat across restarts.
        self.hub.seq = self.store.last_seq()
        log.info("rebuilt %s from %d events (%d never dispatched before, now done)", self.encounter, n, redone)
        return n

    def stop(self, grace_s: float = 10.0) -> None:
        """Stop ticking and dispatching, then close the store. The dispatcher gets `grace_s` to finish its backlog;
        what is left then is logged input only, dispatched by the next start (`rebuild`)."""
        self.ready = False
        self._stop.set()
        self._dispatch_q.put(None)
        deadline = time.monotonic() + grace_s
        for th in self._threads:
            th.join(timeout=max(deadline - time.monotonic(), 0.0))
        if any(th.is_alive() for th in self._threads):
            self._abandon = True  # the dispatcher returns at its next event instead of failing on the closed store
            log.warning("stopping with %d inputs not dispatched: the next start does them", self._dispatch_q.qsize())
        self.store.close()

    # ------------------------------------------------------------ dispatch

    def _on_commit(self, stored: list[StoredEvent]) -> None:
        with self._idle:
            self._in_flight += len(stored)
        for ev in stored:
            self._dispatch_q.put(ev)

    def _dispatch_loop(self) -> None:
        while True:
            ev = self._dispatch_q.get()
            if ev is None or self._abandon:
                return
            self._safe_dispatch(ev, record=True)
            with self._idle:
                self._in_flight -= 1
                if self._in_flight == 0:
                    self._idle.notify_all()

    def _safe_dispatch(self, ev: StoredEvent, record: bool, observe: bool = True) -> None:
        try:
            produced = self.pipeline.submit_stored(ev, record_emissions=record)
        except Exception:
            self.dispatch_errors += 1
            log.exception("consumer failed on event seq=%s type=%s", ev.seq, ev.type)
            if record and self.pipeline.publish is not None:
                self.pipeline.publish(ev)
            produced = [ev]
        if not (record and observe):
            return
        for out in produced:
            for observer in self.observers:
                try:
                    observer(out)
                except Exception:
                    log.exception("observer failed on event seq=%s type=%s", out.seq, out.type)

    def _tick_loop(self) -> None:
        period = float(self.settings.server.clock_tick_s)
        while not self._stop.wait(period):
            now = self.clock.now()
            self.store.append_async([("clock", now, {"t": now})], self.encounter, notify=True)

    def drain(self, timeout: float = 10.0) -> bool:
        """Wait until every input queued so far is committed and dispatched (tests, replay); False on timeout."""
        deadline = time.monotonic() + timeout
        if not self.store.flush(timeout):
            return False
        with self._idle:
            while self._in_flight > 0:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._idle.wait(left)
        return True

    # ------------------------------------------------------------ input

    def _row(self, model: BaseModel) -> tuple[str, float, dict[str, Any]]:
        payload = model.model_dump(mode="json")
        return (payload["type"], float(payload["t"]), payload)

    async def ingest(self, model: BaseModel) -> int:
        """Log one input durably (awaits the commit) and queue it for the consumers; returns its seq."""
        fut = self.store.append_async([self._row(model)], self.encounter, notify=True)
        seqs = await asyncio.wrap_future(fut)
        return seqs[0]

    def ingest_nowait(self, model: BaseModel) -> None:
        """Log one input without waiting (UDP: there is no one to acknowledge to)."""
        self.store.append_async([self._row(model)], self.encounter, notify=True)

    def ingest_blocking(self, model: BaseModel) -> int:
        """Log one input from a non-async thread and wait until it is durable."""
        return self.store.append_async([self._row(model)], self.encounter, notify=True).result()[0]

    def admit(self, source: str, parse: Callable[[Any], SensorInput], raw: bytes) -> SensorInput:
        """The validated input in a raw JSON body or datagram (`load_json`, `parse`, then the clock check).

        A refusal is counted and persisted with its reason (`reject`), then raised as `Rejected`."""
        try:
            model = parse(load_json(raw, self.settings.ingest.max_datagram_bytes))
            skew = self.check_clock(model.t)
            if skew:
                raise Rejected("time out of range", skew)
        except Rejected as err:
            self.reject(source, err.reason, raw[:200])
            raise
        return model

    def reject(self, source: str, reason: str, sample: bytes | str | None = None) -> None:
        """Count and persist a rejected input."""
        self.input_health.reject(source, reason)
        self.store.record_rejection(source, reason, sample)

    def check_clock(self, t: float) -> str | None:
        """A reason to refuse a live input stamped too far from the server clock, else None."""
        skew = abs(t - self.clock.now())
        limit = self.settings.ingest.max_clock_skew_s
        return f"time {t:.0f} is {skew:.0f} s from the server clock (limit {limit:.0f} s)" if skew > limit else None

    # ------------------------------------------------------------ status

    def health(self) -> dict[str, Any]:
        return {
            "status": "ok" if self.ready else "starting",
            "encounter": self.encounter,
            "last_seq": self.view.last_seq,
            "rejected": self.input_health.as_dict(),
            "dispatch_errors": self.dispatch_errors,
            "dispatch_backlog": self._dispatch_q.qsize(),
            "uptime_s": round(time.time() - self.started_at, 1),
            "consumers": [c.name for c in self.consumers],
        }
