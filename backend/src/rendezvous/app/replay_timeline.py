"""The timeline of an encounter for browser replay: marks (status changes, decisions, commands) and snapshot times.

Pure functions over stored events (the routes fetch them), and `snapshot_times` (one narrow SQL read of the events
table, so the timeline never loads the snapshots' particle clouds). Times are the events' `t` (UTC / trace seconds).
A mark is `{t, seq, kind, belief, label}`: `kind` one of status | proposal | resolution | command | operator |
advice | sighting; `belief` the whale group it is about (belief id) or null.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from rendezvous.app.pipeline_types import StoredEvent

MARK_TYPES = (
    "belief_status",
    "proposal",
    "proposal_resolution",
    "uav_command",
    "operator_action",
    "maneuver_advice",
    "last_seen_diving",
)
MAX_MARKS = 5000
MAX_SNAPSHOTS = 50_000
_KIND = {
    "belief_status": "status",
    "proposal": "proposal",
    "proposal_resolution": "resolution",
    "uav_command": "command",
    "operator_action": "operator",
    "maneuver_advice": "advice",
    "last_seen_diving": "sighting",
}
_COMMAND_SHOWN = frozenset({"checked", "refused", "acked", "denied", "timeout", "failed"})


def _text(x: Any, limit: int = 120) -> str:
    return str(x)[:limit] if x is not None else ""


def _proposal(p: dict[str, Any]) -> str:
    """'plan-00011 takeoff → g3#1: <reason>': the id its resolution mark names too, the action, the whale group
    and candidate it goes to (none for a return), the proposal it supersedes."""
    group = p.get("group_id")
    cand = f"#{p.get('candidate')}" if group and p.get("candidate") is not None else ""
    target = f" → {_text(group, 64)}{cand}" if group else ""
    revises = f" (supersedes {_text(p.get('supersedes'), 64)})" if p.get("supersedes") else ""
    return f"{_text(p.get('id'), 64)} {p.get('action')}{target}{revises}: {_text(p.get('reason'), 80)}"


def _label(ev: StoredEvent) -> tuple[str, str | None] | None:
    """(label, belief id) of one event, or None when it is not worth a mark."""
    p = ev.payload
    if ev.type == "belief_status":
        prev = p.get("previous")
        move = f"{prev} → {p.get('status')}" if p.get("event") == "changed" else f"{p.get('event')} ({p.get('status')})"
        return f"{p.get('id')}: {move} · {_text(p.get('reason'), 60)}", _text(p.get("id"), 64) or None
    if ev.type == "proposal":
        return _proposal(p), p.get("group_id")
    if ev.type == "proposal_resolution":
        by = p.get("resolved_by")
        by_text = f" by {by}" if by and by != "system" else ""  # the system only withdraws, and says why
        note = f": {_text(p.get('note'), 80)}" if p.get("note") else ""
        return f"{_text(p.get('id'), 64)} {p.get('status')}{by_text}{note}", None
    if ev.type == "uav_command":
        if p.get("stage") not in _COMMAND_SHOWN or p.get("kind") == "set_home":
            return None  # home updates follow the boat every few seconds: not a decision
        reason = f" · {_text(p.get('reason'), 60)}" if p.get("reason") else ""
        return f"UAV {p.get('kind')} {p.get('stage')} ({p.get('origin')}){reason}", None
    if ev.type == "operator_action":
        return f"{p.get('role')}: {p.get('action')}", None
    if ev.type == "maneuver_advice":
        return f"maneuver: {p.get('action')} · {_text(p.get('reason'), 60)}", p.get("belief")
    if ev.type == "last_seen_diving":
        return f"sighting: diving {p.get('range_m')} m at {p.get('bearing_deg')}°", None
    return None


def marks(events: Iterable[StoredEvent], limit: int = MAX_MARKS) -> tuple[list[dict[str, Any]], bool]:
    """Timeline marks of events in seq order (at most `limit`; True when some were left off)."""
    out: list[dict[str, Any]] = []
    for ev in events:
        made = _label(ev)
        if made is None:
            continue
        if len(out) >= limit:
            return out, True
        label, belief = made
        out.append({"t": ev.t, "seq": ev.seq, "kind": _KIND[ev.type], "belief": belief, "label": label})
    return out, False


def belief_spans(events: Iterable[StoredEvent]) -> list[dict[str, Any]]:
    """Per belief id: first and last time it is mentioned by a status event, and its last status."""
    spans: dict[str, dict[str, Any]] = {}
    for ev in events:
        if ev.type != "belief_status":
            continue
        bid = str(ev.payload.get("id"))
        span = spans.setdefault(bid, {"id": bid, "first_t": ev.t, "last_t": ev.t, "status": None, "retired_t": None})
        span["last_t"] = ev.t
        span["status"] = ev.payload.get("status")
        if ev.payload.get("event") == "retired":
            span["retired_t"] = ev.t
    return list(spans.values())


def timeline(
    encounter: dict[str, Any], mark_events: list[StoredEvent], snapshot_times: list[tuple[int, float]]
) -> dict[str, Any]:
    """The timeline document served by GET /api/v1/encounters/{name}/timeline."""
    found, cut = marks(mark_events)
    return {
        "encounter": encounter["name"],
        "t_min": encounter.get("t_min"),
        "t_max": encounter.get("t_max"),
        "events": encounter.get("events"),
        "marks": found,
        "marks_truncated": cut,
        "beliefs": belief_spans(mark_events),
        "snapshots": [[t, seq] for seq, t in snapshot_times],
    }


def snapshot_times(store: Any, encounter: str, t_from: float | None, t_to: float | None) -> list[tuple[int, float]]:
    """(seq, t) of an encounter's belief snapshots, oldest first (at most MAX_SNAPSHOTS)."""
    sql = "SELECT seq, t FROM events WHERE encounter_id = ? AND type = 'belief_snapshot'"
    args: list[Any] = [store.ensure_encounter_id(encounter)]
    if t_from is not None:
        sql += " AND t >= ?"
        args.append(t_from)
    if t_to is not None:
        sql += " AND t <= ?"
        args.append(t_to)
    with store.engine.connect() as conn:
        found = conn.exec_driver_sql(f"{sql} ORDER BY seq LIMIT {MAX_SNAPSHOTS}", tuple(args)).all()
    return [(int(s), float(t)) for s, t in found]
