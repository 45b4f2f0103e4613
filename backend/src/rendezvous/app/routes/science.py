"""Science API (read-only, versioned): per-encounter beliefs, decisions, tracks and exports (CSV, GeoJSON)."""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal

from fastapi import APIRouter, HTTPException, Path, Query, Request
from fastapi.responses import Response

from rendezvous.app.auth import ReadRole
from rendezvous.app.replay_timeline import MARK_TYPES, snapshot_times, timeline
from rendezvous.app.routes.events import BBoxQ, LimitQ, SinceQ, TFromQ, TToQ, TypeQ, known_or_422, rows, scan
from rendezvous.app.science import (
    DECISION_TYPES,
    is_home_update,
    to_csv,
    to_geojson,
    track,
    track_geojson,
)

router = APIRouter(prefix="/api/v1/encounters/{name}")
NameP = Annotated[str, Path(max_length=128, description="encounter name")]
FormatQ = Annotated[Literal["json", "csv", "geojson"], Query(description="response format")]


def _encounter(request: Request, name: str) -> dict[str, Any]:
    for enc in request.app.state.runtime.store.list_encounters():
        if enc["name"] == name:
            return dict(enc)
    raise HTTPException(404, f"no encounter named {name!r}")


def _all(request: Request, name: str, types: list[str], t_from: float | None, t_to: float | None) -> list[Any]:
    store = request.app.state.runtime.store
    out: list[Any] = []
    since = 0
    while True:
        page = store.query(encounter=name, types=types, since_seq=since, limit=5000, t_from=t_from, t_to=t_to)
        if not page:
            return out
        out += page
        since = page[-1].seq
        if len(out) > 500_000:
            raise HTTPException(413, "too many events: narrow t_from/t_to")


@router.get("", summary="One encounter: name, kind, source, event count, time span")
def encounter(name: NameP, request: Request, role: ReadRole) -> dict[str, Any]:
    return _encounter(request, name)


@router.get("/beliefs", summary="Belief snapshots of an encounter (paged), as stored when they were made")
def beliefs(
    name: NameP,
    request: Request,
    role: ReadRole,
    since_seq: SinceQ = 0,
    limit: LimitQ = 100,
    t_from: TFromQ = None,
    t_to: TToQ = None,
    bbox: BBoxQ = None,
) -> dict[str, Any]:
    _encounter(request, name)
    evs, cursor = scan(
        request.app.state.runtime.store,
        encounter=name,
        types=["belief_snapshot"],
        since_seq=since_seq,
        limit=limit,
        t_from=t_from,
        t_to=t_to,
        bbox=bbox,
    )
    return {"events": rows(evs), "next_seq": cursor}


@router.get("/beliefs/at", summary="The belief snapshot in force at time t (the latest made at or before t)")
def belief_at(
    name: NameP, request: Request, role: ReadRole, t: Annotated[float, Query(allow_inf_nan=False)]
) -> dict[str, Any]:
    _encounter(request, name)
    store = request.app.state.runtime.store
    found = store.query(encounter=name, types=["belief_snapshot"], t_to=t, limit=1, descending=True)
    if not found:
        raise HTTPException(404, f"no belief snapshot at or before t={t}")
    ev = found[0]
    return {"seq": ev.seq, "t": ev.t, "snapshot": ev.payload}


@router.get(
    "/decisions",
    summary="Proposals, approvals, UAV commands, operator actions, advice and status changes",
    description="Oldest first, paged by `since_seq` / `next_seq` (a page is complete when `events` is empty). "
    "The server moves the UAV's home to the boat every few seconds: those `uav_command` records of kind "
    "`set_home` (most of an encounter's commands) are left out unless `include_set_home=true`.",
)
def decisions(
    name: NameP,
    request: Request,
    role: ReadRole,
    type: TypeQ = None,
    since_seq: SinceQ = 0,
    limit: LimitQ = 500,
    t_from: TFromQ = None,
    t_to: TToQ = None,
    include_set_home: Annotated[
        bool, Query(description="also the uav_command records of kind set_home (home follows the boat)")
    ] = False,
) -> dict[str, Any]:
    _encounter(request, name)
    known_or_422(type, DECISION_TYPES, "decision types")
    store = request.app.state.runtime.store
    wanted = list(type or DECISION_TYPES)
    out: list[Any] = []
    cursor = since_seq
    while len(out) < limit:  # pages without the home updates, full unless the log is read to its end
        page = store.query(encounter=name, types=wanted, since_seq=cursor, limit=limit, t_from=t_from, t_to=t_to)
        for ev in page:
            cursor = ev.seq
            if include_set_home or not is_home_update(ev):
                out.append(ev)
                if len(out) == limit:
                    break
        if len(page) < limit:
            break
    return {"events": rows(out), "next_seq": cursor}


@router.get(
    "/tracks/{kind}",
    summary="The boat or UAV track: [[t, lon, lat(, alt_m)]], CSV or a GeoJSON LineString",
    description="In GeoJSON a track across 180 deg is a MultiLineString cut at the line (RFC 7946 section 3.1.9), "
    "its `times` one list per part.",
)
def tracks(
    name: NameP,
    kind: Literal["boat", "uav"],
    request: Request,
    role: ReadRole,
    format: FormatQ = "json",
    t_from: TFromQ = None,
    t_to: TToQ = None,
) -> Any:
    _encounter(request, name)
    points = track(_all(request, name, ["boat_fix" if kind == "boat" else "uav_telemetry"], t_from, t_to), kind)
    if format == "geojson":
        return Response(json.dumps(track_geojson(points, kind, name)), media_type="application/geo+json")
    if format == "csv":
        header = "t,lon,lat" + (",alt_m" if kind == "uav" else "")
        body = "\n".join([header, *(",".join(repr(x) for x in p) for p in points)]) + "\n"
        return Response(body, media_type="text/csv", headers=_attachment(f"{name}-{kind}-track.csv"))
    return {"encounter": name, "track": kind, "points": points}


@router.get(
    "/export",
    summary="Events of an encounter as CSV (one row per event) or GeoJSON (one point per position)",
    description="CSV columns: seq, type, t, encounter, then `payload.<field>` (nested fields dotted, lists joined "
    "with ';' or as JSON): first every field of each requested type, in the order asked, so an export with no "
    "matching event still has its header; then any free-form keys rows carry (UAV command params, action detail).",
)
def export(
    name: NameP,
    request: Request,
    role: ReadRole,
    format: Annotated[Literal["csv", "geojson"], Query()] = "csv",
    type: TypeQ = None,
    t_from: TFromQ = None,
    t_to: TToQ = None,
) -> Response:
    _encounter(request, name)
    if not type:
        raise HTTPException(422, "give one or more event types (type=...), e.g. type=boat_fix")
    known_or_422(type)
    evs = _all(request, name, type, t_from, t_to)
    if format == "geojson":
        return Response(json.dumps(to_geojson(evs)), media_type="application/geo+json")
    body = to_csv(evs, type)  # the header of each type's columns even when no event matched
    return Response(body, media_type="text/csv", headers=_attachment(f"{name}-{'-'.join(type)}.csv"))


@router.get(
    "/timeline",
    summary="Replay timeline: marks (status changes, proposals, resolutions, commands, operator actions, advice), "
    "belief spans and the (t, seq) of every belief snapshot",
)
def encounter_timeline(name: NameP, request: Request, role: ReadRole, t_from: TFromQ = None, t_to: TToQ = None) -> Any:
    enc = _encounter(request, name)
    evs = _all(request, name, list(MARK_TYPES), t_from, t_to)
    return timeline(enc, evs, snapshot_times(request.app.state.runtime.store, name, t_from, t_to))


def _attachment(filename: str) -> dict[str, str]:
    safe = "".join(ch if ch.isalnum() or ch in "-_.:" else "_" for ch in filename)
    return {"Content-Disposition": f'attachment; filename="{safe}"'}
