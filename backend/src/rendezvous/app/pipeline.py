"""The one loop: event -> log -> consumers -> (derived events) -> publish.

Live server, replay, `rendezvous track` and `rendezvous simulate` all use this
class; only the log (SQLite or memory) and the event source differ. Consumers
see every logged event in seq order, including what earlier consumers emitted,
so a log replayed through fresh consumers rebuilds the same state.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Sequence
from typing import Any, Protocol

from rendezvous.app.pipeline_types import Consumer, Emission, StoredEvent


class EventLog(Protocol):
    """Append-only event storage with a strictly increasing seq."""

    def append(self, type_: str, t: float, payload: dict[str, Any], encounter: str) -> StoredEvent:
        """Store one event durably and return it with its seq."""
        ...

    def append_many(
        self, items: Sequence[tuple[str, float, dict[str, Any]]], encounter: str, cause_seq: int | None = None
    ) -> list[StoredEvent]:
        """Store several events in one transaction; ``cause_seq``: the input they were derived from, if any."""
        ...


class MemoryLog:
    """An in-memory event log (for `track`, `simulate` and tests)."""

    def __init__(self, keep: bool = True) -> None:
        self._seq = 0
        self.keep = keep
        self.events: list[StoredEvent] = []

    def append(self, type_: str, t: float, payload: dict[str, Any], encounter: str) -> StoredEvent:
        self._seq += 1
        ev = StoredEvent(self._seq, type_, float(t), payload, encounter)
        if self.keep:
            self.events.append(ev)
        return ev

    def append_many(
        self, items: Sequence[tuple[str, float, dict[str, Any]]], encounter: str, cause_seq: int | None = None
    ) -> list[StoredEvent]:
        return [self.append(ty, t, p, encounter) for ty, t, p in items]


Publisher = Callable[[StoredEvent], None]


class Pipeline:
    """Appends events, feeds consumers, appends their emissions, publishes everything.

    ``record_emissions=False`` is the rebuild mode used after a restart: the
    consumers' outputs are already in the log, so they are recomputed (to
    restore state) but not appended again.
    """

    def __init__(
        self,
        log: EventLog,
        consumers: Iterable[Consumer] = (),
        publish: Publisher | None = None,
        encounter: str = "",
    ) -> None:
        self.log = log
        self.consumers: list[Consumer] = list(consumers)
        self.publish = publish
        self.encounter = encounter

    def submit(self, type_: str, t: float, payload: dict[str, Any]) -> list[StoredEvent]:
        """Log one input event and everything it causes; returns them all in seq order."""
        first = self.log.append(type_, t, payload, self.encounter)
        return self._dispatch(first)

    def submit_stored(self, event: StoredEvent, record_emissions: bool = True) -> list[StoredEvent]:
        """Feed an event already in a log (replay/rebuild); emissions are appended unless rebuilding."""
        return self._dispatch(event, record_emissions)

    def _dispatch(self, first: StoredEvent, record_emissions: bool = True) -> list[StoredEvent]:
        out: list[StoredEvent] = []
        queue: deque[tuple[StoredEvent, int]] = deque([(first, 0)])
        while queue:
            event, start = queue.popleft()
            out.append(event)
            if self.publish is not None and (record_emissions or event is first):
                self.publish(event)
            for idx in range(start, len(self.consumers)):
                emitted = self.consumers[idx].handle(event)
                if emitted:
                    queue.extend((ev, idx + 1) for ev in self._store(emitted, first, record_emissions))
        return out

    def _store(self, emitted: list[Emission], cause: StoredEvent, record: bool) -> list[StoredEvent]:
        """One consumer's emissions for one event, logged in one transaction that names the input `cause`."""
        if record:
            items = [(em.type, em.t, em.payload) for em in emitted]
            return self.log.append_many(items, self.encounter, cause_seq=cause.seq)
        # Rebuild mode: the emissions are already logged; hand consumers unsequenced copies.
        return [StoredEvent(0, em.type, em.t, em.payload, cause.encounter) for em in emitted]

    def view(self) -> dict[str, Any]:
        """Every consumer's live view, keyed by consumer name."""
        return {c.name: c.view() for c in self.consumers}


def consumer_names(consumers: Iterable[Consumer]) -> list[str]:
    """Names of the consumers, in dispatch order."""
    return [c.name for c in consumers]


__all__ = ["Consumer", "Emission", "EventLog", "MemoryLog", "Pipeline", "StoredEvent", "consumer_names"]
