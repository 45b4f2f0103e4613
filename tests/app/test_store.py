"""Event store: durable settings, seq order, queries, migrations up and down."""

from __future__ import annotations

import threading
from pathlib import Path

from sqlalchemy import create_engine, inspect, text

from rendezvous.adapters.store import EventStore, migrate


def test_wal_and_full_sync(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    with store.engine.connect() as conn:
        assert conn.execute(text("PRAGMA journal_mode")).scalar() == "wal"
        assert conn.execute(text("PRAGMA synchronous")).scalar() == 2  # FULL
    store.close()


def test_seq_strictly_increasing_across_threads(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    got: list[int] = []
    lock = threading.Lock()

    def writer(k: int) -> None:
        for i in range(200):
            ev = store.append("x", float(i), {"k": k, "i": i}, "enc")
            with lock:
                got.append(ev.seq)

    threads = [threading.Thread(target=writer, args=(k,)) for k in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert sorted(got) == list(range(1, 801))
    seqs = [e.seq for e in store.iter_encounter("enc", page=100)]
    assert seqs == list(range(1, 801))
    store.close()


def test_commit_listener_sees_seq_order(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    seen: list[int] = []
    store.set_listener(lambda evs: seen.extend(e.seq for e in evs))
    futs = [store.append_async([("x", 0.0, {"i": i})], "enc", notify=True) for i in range(500)]
    for f in futs:
        f.result()
    store.append("quiet", 0.0, {}, "enc")  # notify=False: not seen
    assert seen == list(range(1, 501))
    store.close()


def test_query_filters(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    for i in range(10):
        store.append("a" if i % 2 else "b", float(i), {"i": i}, "e1" if i < 5 else "e2")
    assert [e.payload["i"] for e in store.query(types=["a"])] == [1, 3, 5, 7, 9]
    assert [e.payload["i"] for e in store.query(encounter="e2", t_from=6, t_to=8)] == [6, 7, 8]
    assert [e.seq for e in store.query(since_seq=7, limit=2)] == [8, 9]
    encs = {e["name"]: e["events"] for e in store.list_encounters()}
    assert encs == {"e1": 5, "e2": 5}
    store.close()


def test_reopen_keeps_everything(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    store.append("x", 1.0, {"v": 1}, "enc")
    store.record_rejection("udp_acoustic", "not JSON", b"\xff")
    store.close()
    again = EventStore(tmp_path)
    assert [e.payload for e in again.query()] == [{"v": 1}]
    assert again.rejection_counts()["by_reason"] == {"not JSON": 1}
    assert again.append("x", 2.0, {}, "enc").seq == 2
    again.close()


def test_migrations_upgrade_and_downgrade(tmp_path: Path) -> None:
    engine = create_engine(f"sqlite:///{tmp_path / 'm.sqlite3'}")
    migrate(engine)
    assert {"encounters", "events", "rejections"} <= set(inspect(engine).get_table_names())
    migrate(engine, "base", downgrade=True)
    assert not {"encounters", "events", "rejections"} & set(inspect(engine).get_table_names())
    migrate(engine)
    assert "events" in inspect(engine).get_table_names()
    engine.dispose()


def test_migration_0002_adds_cause_seq_and_keeps_the_rows(tmp_path: Path) -> None:
    engine = create_engine(f"sqlite:///{tmp_path / 'rendezvous.sqlite3'}")
    migrate(engine, "0001")
    with engine.begin() as conn:
        conn.exec_driver_sql("INSERT INTO encounters (name, kind, created_at) VALUES ('old', 'live', 0)")
        conn.exec_driver_sql(
            "INSERT INTO events (encounter_id, type, t, received_at, payload) VALUES (1, 'x', 1, 0, '{}')"
        )
    migrate(engine)
    assert "cause_seq" in {c["name"] for c in inspect(engine).get_columns("events")}
    engine.dispose()
    store = EventStore(tmp_path)  # opens the upgraded file as the server would
    assert [(e.seq, e.type) for e in store.query()] == [(1, "x")]
    assert store.append("y", 2.0, {}, "old", cause_seq=1).seq == 2
    assert store.dispatched_through("old", frozenset({"y"})) == 1.0
    store.close()
    engine = create_engine(f"sqlite:///{tmp_path / 'rendezvous.sqlite3'}")
    migrate(engine, "0001", downgrade=True)
    assert "cause_seq" not in {c["name"] for c in inspect(engine).get_columns("events")}
    with engine.connect() as conn:
        assert conn.exec_driver_sql("SELECT count(*) FROM events").scalar_one() == 2
    engine.dispose()
