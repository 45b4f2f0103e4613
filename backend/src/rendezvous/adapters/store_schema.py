"""SQL schema of the event store (SQLAlchemy Core). Alembic migrations create it.

Kept portable (no SQLite-only types) so a shore archive can run on PostgreSQL.
"""

from __future__ import annotations

from sqlalchemy import Column, Float, ForeignKey, Index, Integer, MetaData, String, Table, Text

metadata = MetaData()

encounters = Table(
    "encounters",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("name", String(128), nullable=False, unique=True),
    Column("kind", String(32), nullable=False, default="live"),  # live | imported | replay | demo
    Column("created_at", Float, nullable=False),  # UTC epoch s (wall clock)
    Column("source", Text, nullable=True),  # e.g. the trace folder/prefix it was imported from
)

events = Table(
    "events",
    metadata,
    Column("seq", Integer, primary_key=True, autoincrement=True),
    Column("encounter_id", Integer, ForeignKey("encounters.id"), nullable=False),
    Column("type", String(64), nullable=False),
    Column("t", Float, nullable=False),  # event time, s
    Column("received_at", Float, nullable=False),  # UTC epoch s when logged
    Column("payload", Text, nullable=False),  # JSON
    # a derived event: seq of the input whose dispatch emitted it; NULL for inputs (and before migration 0002)
    Column("cause_seq", Integer, nullable=True),
    Index("ix_events_encounter_seq", "encounter_id", "seq"),
    Index("ix_events_type_seq", "type", "seq"),
    Index("ix_events_encounter_t", "encounter_id", "t"),
)

rejections = Table(
    "rejections",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("received_at", Float, nullable=False),
    Column("source", String(64), nullable=False),  # udp_acoustic, http_acoustic, nmea, vhf_udp, ...
    Column("reason", Text, nullable=False),
    Column("sample", Text, nullable=True),  # the first bytes of the input, escaped
)
