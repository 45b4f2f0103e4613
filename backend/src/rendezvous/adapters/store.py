"""SQLite event store: append-only, group-committed, durable before acknowledgement.

Durability: the database runs in WAL mode with ``synchronous=FULL``, so every
commit fsyncs the WAL; `append` returns only after the commit that holds the
event, so an acknowledged event survives a crash or power loss. Appends from
many threads are grouped by one writer thread into a single transaction
(group commit), which keeps throughput high without weakening durability.
Reads use their own connections (WAL readers never block the writer).
"""

from __future__ import annotations

import json
import logging
import math
import queue
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from alembic import command
from alembic.config import Config
from sqlalchemy import Engine, create_engine, event, func, insert, select
from sqlalchemy.exc import IntegrityError

from rendezvous.adapters.store_schema import encounters, events, rejections
from rendezvous.app.pipeline_types import StoredEvent

MIGRATIONS = Path(__file__).resolve().parents[4] / "migrations"
_MAX_GROUP = 2000


def _engine(path: Path, synchronous: str, busy_timeout_ms: int) -> Engine:
    engine = create_engine(f"sqlite:///{path}", future=True)

    @event.listens_for(engine, "connect")
    def _pragmas(dbapi_conn: Any, _record: Any) -> None:
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute(f"PRAGMA synchronous={synchronous}")
        cur.execute(f"PRAGMA busy_timeout={int(busy_timeout_ms)}")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.close()

    return engine


def migrate(engine: Engine, revision: str = "head", downgrade: bool = False) -> None:
    """Run the Alembic migrations on this engine (upgrade to `revision`, or downgrade to it)."""
    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS))
    with engine.begin() as conn:
        cfg.attributes["connection"] = conn
        if downgrade:
            command.downgrade(cfg, revision)
        else:
            command.upgrade(cfg, revision)


@dataclass
class _Write:
    rows: list[dict[str, Any]]
    future: Future[list[int]]
    notify: bool = False
    items: Sequence[tuple[str, float, dict[str, Any]]] = ()
    encounter: str = ""


CommitListener = Callable[[list[StoredEvent]], None]


class EventStore:
    """The event log and encounters in one SQLite file (`data_dir/rendezvous.sqlite3`)."""

    def __init__(self, data_dir: Path, synchronous: str = "FULL", busy_timeout_ms: int = 5000) -> None:
        data_dir.mkdir(parents=True, exist_ok=True)
        self.path = data_dir / "rendezvous.sqlite3"
        self.engine = _engine(self.path, synchronous, busy_timeout_ms)
        migrate(self.engine)
        self._encounter_ids: dict[str, int] = {}
        self._enc_lock = threading.Lock()
        self._queue: queue.Queue[_Write | None] = queue.Queue()
        self._closed = False
        self._listener: CommitListener | None = None
        self._writer = threading.Thread(target=self._write_loop, name="event-writer", daemon=True)
        self._writer.start()

    # ------------------------------------------------------------ encounters

    def ensure_encounter(self, name: str, kind: str = "live", source: str | None = None) -> int:
        """The id of encounter `name`, created if new."""
        if name in self._encounter_ids:
            return self._encounter_ids[name]
        with self._enc_lock:
            if name in self._encounter_ids:
                return self._encounter_ids[name]
            for _ in range(2):
                try:
                    with self.engine.begin() as conn:
                        row = conn.execute(select(encounters.c.id).where(encounters.c.name == name)).first()
                        if row is None:
                            key = conn.execute(
                                insert(encounters).values(name=name, kind=kind, created_at=time.time(), source=source)
                            ).inserted_primary_key
                            assert key is not None
                            eid = key[0]
                        else:
                            eid = row[0]
                    break
                except IntegrityError:  # created by another process in between: read it back
                    continue
            self._encounter_ids[name] = int(eid)
            return int(eid)

    def list_encounters(self) -> list[dict[str, Any]]:
        """Every encounter with its event count and time span."""
        q = (
            select(
                encounters.c.id,
                encounters.c.name,
                encounters.c.kind,
                encounters.c.created_at,
                encounters.c.source,
                func.count(events.c.seq),
                func.min(events.c.t),
                func.max(events.c.t),
            )
            .select_from(encounters.outerjoin(events, events.c.encounter_id == encounters.c.id))
            .group_by(encounters.c.id)
            .order_by(encounters.c.id)
        )
        with self.engine.connect() as conn:
            rows = conn.execute(q).all()
        keys = ("id", "name", "kind", "created_at", "source", "events", "t_min", "t_max")
        return [dict(zip(keys, r, strict=True)) for r in rows]

    def encounter_name(self, encounter_id: int) -> str:
        for name, eid in self._encounter_ids.items():
            if eid == encounter_id:
                return name
        with self.engine.connect() as conn:
            row = conn.execute(select(encounters.c.name).where(encounters.c.id == encounter_id)).first()
        if row is None:
            raise KeyError(encounter_id)
        self._encounter_ids[row[0]] = encounter_id
        return str(row[0])

    # ------------------------------------------------------------ writes

    def set_listener(self, listener: CommitListener | None) -> None:
        """Called on the writer thread, in seq order, with each committed `notify=True` write."""
        self._listener = listener

    def append_async(
        self,
        items: Sequence[tuple[str, float, dict[str, Any]]],
        encounter: str,
        notify: bool = False,
        cause_seq: int | None = None,
    ) -> Future[list[int]]:
        """Queue events for the next group commit (all in one transaction); the future resolves to their seqs once
        durable.

        With ``notify`` the commit listener gets the stored events (in seq order) right after the commit.
        ``cause_seq``: for derived events, the seq of the input whose dispatch emitted them (`dispatched_through`).
        """
        eid = self.ensure_encounter(encounter)
        now = time.time()
        rows = [
            {
                "encounter_id": eid,
                "type": ty,
                "t": float(t),
                "received_at": now,
                "payload": json.dumps(p, allow_nan=False),
                "cause_seq": cause_seq,
            }
            for ty, t, p in items
        ]
        fut: Future[list[int]] = Future()
        if self._closed:
            fut.set_exception(RuntimeError("event store is closed"))
            return fut
        self._queue.put(_Write(rows, fut, notify, items, encounter))
        return fut

    def flush(self, timeout: float = 10.0) -> bool:
        """Wait until every write queued before this call is committed (and its listener called); False on
        timeout or when the store is closed."""
        if self._closed:
            return False
        fut: Future[list[int]] = Future()
        self._queue.put(_Write([], fut, False, [], ""))
        try:
            fut.result(timeout)
        except Exception:  # noqa: BLE001 - a timeout or a failed commit: not flushed
            return False
        return True

    def append_many(
        self, items: Sequence[tuple[str, float, dict[str, Any]]], encounter: str, cause_seq: int | None = None
    ) -> list[StoredEvent]:
        """Append in one transaction and wait until durable; returns the stored events in order."""
        seqs = self.append_async(items, encounter, cause_seq=cause_seq).result()
        return [StoredEvent(s, ty, float(t), p, encounter) for s, (ty, t, p) in zip(seqs, items, strict=True)]

    def append(
        self, type_: str, t: float, payload: dict[str, Any], encounter: str, cause_seq: int | None = None
    ) -> StoredEvent:
        """Append one event and wait until it is durable."""
        return self.append_many([(type_, t, payload)], encounter, cause_seq)[0]

    def record_rejection(self, source: str, reason: str, sample: bytes | str | None = None) -> None:
        """Record a rejected input (not waited for: rejections must never slow good input)."""
        text = sample.decode("utf-8", "backslashreplace") if isinstance(sample, bytes) else sample
        row = {"received_at": time.time(), "source": source, "reason": reason[:500], "sample": (text or "")[:200]}
        fut: Future[list[int]] = Future()
        self._queue.put(_Write([{"__rejection__": row}], fut))

    def _write_loop(self) -> None:
        while True:
            first = self._queue.get()
            if first is None:
                return
            group = [first]
            n = len(first.rows)
            while n < _MAX_GROUP:
                try:
                    nxt = self._queue.get_nowait()
                except queue.Empty:
                    break
                if nxt is None:
                    self._queue.put(None)
                    break
                group.append(nxt)
                n += len(nxt.rows)
            self._commit(group)

    def _commit(self, group: list[_Write]) -> None:
        ev_rows = [r for w in group for r in w.rows if "__rejection__" not in r]
        rej_rows = [r["__rejection__"] for w in group for r in w.rows if "__rejection__" in r]
        try:
            with self.engine.begin() as conn:
                seqs: list[int] = []
                if ev_rows:
                    res = conn.execute(events.insert().returning(events.c.seq, sort_by_parameter_order=True), ev_rows)
                    seqs = [int(r[0]) for r in res]
                if rej_rows:
                    conn.execute(rejections.insert(), rej_rows)
        except Exception as err:  # noqa: BLE001 - every waiter must hear about it
            for w in group:
                if not w.future.done():
                    w.future.set_exception(err)
            return
        i = 0
        for w in group:
            k = 0 if not w.rows or "__rejection__" in w.rows[0] else len(w.rows)
            mine = seqs[i : i + k]
            i += k
            if w.notify and self._listener is not None:
                stored = [
                    StoredEvent(s, ty, float(t), p, w.encounter) for s, (ty, t, p) in zip(mine, w.items, strict=True)
                ]
                try:
                    self._listener(stored)
                except Exception:
                    logging.getLogger(__name__).exception("commit listener failed")
            w.future.set_result(mine)

    def close(self) -> None:
        """Flush pending writes and stop the writer."""
        if self._closed:
            return
        self._closed = True
        self._queue.put(None)
        self._writer.join(timeout=10)
        self.engine.dispose()

    # ------------------------------------------------------------ reads

    def last_seq(self) -> int:
        with self.engine.connect() as conn:
            return int(conn.execute(select(func.coalesce(func.max(events.c.seq), 0))).scalar_one())

    def query(
        self,
        *,
        encounter: str | None = None,
        types: Sequence[str] | None = None,
        since_seq: int = 0,
        limit: int = 1000,
        t_from: float | None = None,
        t_to: float | None = None,
        descending: bool = False,
    ) -> list[StoredEvent]:
        """Events with seq > since_seq matching the filters, oldest first (or newest first), at most `limit`."""
        q = select(events.c.seq, events.c.type, events.c.t, events.c.payload, events.c.encounter_id).where(
            events.c.seq > since_seq
        )
        if encounter is not None:
            q = q.where(events.c.encounter_id == self.ensure_encounter_id(encounter))
        if types:
            q = q.where(events.c.type.in_(list(types)))
        if t_from is not None:
            q = q.where(events.c.t >= t_from)
        if t_to is not None:
            q = q.where(events.c.t <= t_to)
        q = q.order_by(events.c.seq.desc() if descending else events.c.seq).limit(limit)
        with self.engine.connect() as conn:
            rows = conn.execute(q).all()
        return [
            StoredEvent(int(s), ty, float(t), json.loads(p), self.encounter_name(int(e))) for s, ty, t, p, e in rows
        ]

    def ensure_encounter_id(self, name: str) -> int:
        """The id of an existing encounter; KeyError if there is none of that name."""
        if name in self._encounter_ids:
            return self._encounter_ids[name]
        with self.engine.connect() as conn:
            row = conn.execute(select(encounters.c.id).where(encounters.c.name == name)).first()
        if row is None:
            raise KeyError(name)
        self._encounter_ids[name] = int(row[0])
        return int(row[0])

    def iter_encounter(self, encounter: str, page: int = 5000) -> Iterator[StoredEvent]:
        """Every event of an encounter in seq order, paged."""
        since = 0
        while True:
            batch = self.query(encounter=encounter, since_seq=since, limit=page)
            if not batch:
                return
            yield from batch
            since = batch[-1].seq

    def dispatched_through(self, encounter: str, derived_types: frozenset[str]) -> float:
        """The seq through which the encounter's inputs are known to have been dispatched with their emissions
        logged: the latest `cause_seq` of its derived events. Inputs after it may have been logged by a process
        that died before dispatching them (a crash with a dispatch backlog). +inf when the encounter has derived
        events but none with a cause (all logged before migration 0002: nothing can be told, nothing is redone);
        0 when it has no derived event at all (an imported trace: every input is still to be dispatched)."""
        eid = self.ensure_encounter_id(encounter)
        mine = events.c.encounter_id == eid
        with self.engine.connect() as conn:
            last = conn.execute(select(func.max(events.c.cause_seq)).where(mine)).scalar_one()
            if last is not None:
                return float(last)
            legacy = conn.execute(
                select(events.c.seq).where(mine, events.c.type.in_(sorted(derived_types))).limit(1)
            ).first()
        return math.inf if legacy is not None else 0.0

    def rejection_counts(self) -> dict[str, dict[str, int]]:
        """Persisted rejection counts by source and by reason."""
        with self.engine.connect() as conn:
            by_source = conn.execute(select(rejections.c.source, func.count()).group_by(rejections.c.source)).all()
            by_reason = conn.execute(select(rejections.c.reason, func.count()).group_by(rejections.c.reason)).all()
        return {"by_source": {s: int(n) for s, n in by_source}, "by_reason": {r: int(n) for r, n in by_reason}}
