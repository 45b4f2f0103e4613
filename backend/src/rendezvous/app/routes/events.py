"""Read access to the event log: events (type, time range, bounding box, pagination), encounters, beliefs.

Pagination: pass `since_seq` = the previous page's `next_seq`; a page is complete when `events` is empty.
"""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query, Request

from rendezvous.app.auth import ReadRole
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.science import EVENT_TYPES, check_types, in_bbox, parse_bbox
from rendezvous.contracts.api import EventsPage

router = APIRouter()
_SCAN_LIMIT = 50_000  # rows read per request at most when a bbox filter drops most of them

TypeQ = Annotated[list[str] | None, Query(max_length=40, description="event type(s), e.g. boat_fix")]
SEQ_MAX = 2**63 - 1
"""Largest seq the store can hold (SQLite INTEGER): a larger since_seq is a 422, not a 500."""
SinceQ = Annotated[int, Query(ge=0, le=SEQ_MAX, description="return events with seq > since_seq")]
LimitQ = Annotated[int, Query(ge=1, le=5000, description="page size")]
EncQ = Annotated[str | None, Query(max_length=128, description="encounter name")]
TFromQ = Annotated[float | None, Query(allow_inf_nan=False, description="event time >= t_from (s)")]
TToQ = Annotated[float | None, Query(allow_inf_nan=False, description="event time <= t_to (s)")]
BBoxQ = Annotated[
    str | None,
    Query(
        max_length=100,
        description="minlon,minlat,maxlon,maxlat (degrees): events located inside; minlon > maxlon crosses 180 deg",
    ),
]


def known_or_422(types: list[str] | None, allowed: tuple[str, ...] = EVENT_TYPES, what: str = "event types") -> None:
    """422 naming the allowed values when a type filter holds an unknown one."""
    try:
        check_types(types or (), allowed, what)
    except ValueError as err:
        raise HTTPException(422, str(err)) from err


def scan(
    store: Any,
    *,
    encounter: str | None,
    types: list[str] | None,
    since_seq: int,
    limit: int,
    t_from: float | None,
    t_to: float | None,
    bbox: str | None,
) -> tuple[list[StoredEvent], int]:
    """A page of events and the seq to continue from (raises HTTPException for bad filters)."""
    try:
        box = parse_bbox(bbox) if bbox else None
    except ValueError as err:
        raise HTTPException(422, str(err)) from err
    out: list[StoredEvent] = []
    cursor, scanned = since_seq, 0
    while len(out) < limit and scanned < _SCAN_LIMIT:
        try:
            page = store.query(
                encounter=encounter,
                types=types,
                since_seq=cursor,
                limit=limit if box is None else 2000,
                t_from=t_from,
                t_to=t_to,
            )
        except KeyError as err:
            raise HTTPException(404, f"no encounter named {encounter!r}") from err
        if not page:
            break
        for ev in page:
            cursor = ev.seq
            if box is None or in_bbox(ev, box):
                out.append(ev)
                if len(out) == limit:
                    break
        scanned += len(page)
        if box is None:
            break
    return out, cursor


def rows(evs: list[StoredEvent]) -> list[dict[str, Any]]:
    return [{"seq": e.seq, "type": e.type, "t": e.t, "payload": e.payload, "encounter": e.encounter} for e in evs]


@router.get(
    "/api/v1/events",
    response_model=EventsPage,
    summary="The event log, oldest first, filtered by type, encounter, time range and bounding box",
    responses={
        200: {
            "content": {
                "application/json": {
                    "example": {
                        "events": [
                            {
                                "seq": 12,
                                "type": "boat_fix",
                                "t": 1709215260.0,
                                "encounter": "live-2024-02-29",
                                "payload": {"type": "boat_fix", "t": 1709215260.0, "lat": 15.62, "lon": -61.53},
                            }
                        ],
                        "next_seq": 12,
                    }
                }
            }
        }
    },
)
def list_events(
    request: Request,
    role: ReadRole,
    type: TypeQ = None,
    since_seq: SinceQ = 0,
    limit: LimitQ = 500,
    encounter: EncQ = None,
    t_from: TFromQ = None,
    t_to: TToQ = None,
    bbox: BBoxQ = None,
) -> dict[str, Any]:
    known_or_422(type)
    evs, cursor = scan(
        request.app.state.runtime.store,
        encounter=encounter,
        types=type,
        since_seq=since_seq,
        limit=limit,
        t_from=t_from,
        t_to=t_to,
        bbox=bbox,
    )
    return {"events": rows(evs), "next_seq": cursor}


@router.get("/api/v1/encounters", summary="Every encounter with its event count and time span")
def list_encounters(request: Request, role: ReadRole) -> dict[str, Any]:
    return {"encounters": request.app.state.runtime.store.list_encounters()}


@router.get("/api/v1/beliefs/latest", summary="The latest belief snapshot (a `rendezvous track` line)")
def beliefs_latest(request: Request, role: ReadRole) -> dict[str, Any]:
    rt = request.app.state.runtime
    if not any("belief_snapshot" in c.emits for c in rt.consumers):
        raise HTTPException(404, "no estimator is running in this server")
    snap = rt.view.beliefs
    if snap is None:
        raise HTTPException(404, "no belief yet: no whale group has been heard in this encounter")
    return dict(snap)
