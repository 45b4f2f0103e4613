"""Read-only views of the event log for the science team: positions, tracks, flat rows, GeoJSON, CSV.

Pure functions over stored events (no I/O here; the routes fetch the events).
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable
from itertools import pairwise
from types import NoneType, UnionType
from typing import Any, Union, get_args, get_origin

from pydantic import BaseModel

from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.contracts.events import INPUT_MODELS
from rendezvous.contracts.proposals import Proposal
from rendezvous.core.geo import lon_delta_deg

BBox = tuple[float, float, float, float]  # min lon, min lat, max lon, max lat

DECISION_TYPES = (
    "proposal",
    "proposal_resolution",
    "uav_command",
    "operator_action",
    "maneuver_advice",
    "belief_status",
    "last_seen_diving",
)


DERIVED_COLUMNS: dict[str, tuple[str, ...]] = {
    # payload fields of the events the server makes itself (no contract model): estimator, desk, clock
    "belief_snapshot": ("t", "beliefs", "clusters"),
    "belief_status": ("t", "id", "status", "previous", "event", "reason", "since_t"),
    "maneuver_advice": ("t", "belief", "range_m", "bearing_deg", "action", "heading_deg", "reason", "hold_s"),
    "proposal_resolution": ("id", "status", "resolved_by", "note", "t"),
    "clock": ("t",),
}


def model_columns(model: type[BaseModel], prefix: str = "") -> tuple[str, ...]:
    """Dotted payload columns of a contract model, in field order, as `flatten` names them: a nested model's fields
    one column each, a list one column; a free-form dict (UAV command params, operator action detail) has no fixed
    columns (its keys become columns only where rows have them)."""
    out: list[str] = []
    for name, field in model.model_fields.items():
        inner = [a for a in get_args(field.annotation) if a is not NoneType]
        ann = inner[0] if get_origin(field.annotation) in (Union, UnionType) and len(inner) == 1 else field.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            out += model_columns(ann, f"{prefix}{name}.")
        elif ann is not dict and get_origin(ann) is not dict:
            out.append(prefix + name)
    return tuple(out)


EVENT_COLUMNS: dict[str, tuple[str, ...]] = {
    **{ty: model_columns(m) for ty, m in INPUT_MODELS.items()},
    "proposal": model_columns(Proposal),
    **DERIVED_COLUMNS,
}
"""The payload columns of each event type's CSV export (before any free-form dict keys); its keys are every event
type the log holds."""
EVENT_TYPES = tuple(EVENT_COLUMNS)
BASE_COLUMNS = ("seq", "type", "t", "encounter")
PROPOSAL_STATUSES = ("pending", "approved", "auto_approved", "rejected", "superseded", "expired", "withdrawn")
"""A proposal's status in the live view (GET /api/v1/proposals?status=...): the desk's resolutions, its
supersession by a newer one, its expiry, and 'withdrawn' (moot, retired by the server)."""


def check_types(types: Iterable[str], allowed: Iterable[str] = EVENT_TYPES, what: str = "event types") -> None:
    """ValueError naming the allowed values when any of `types` is not one of them."""
    ok = tuple(allowed)
    bad = sorted({t for t in types if t not in ok})
    if bad:
        raise ValueError(f"unknown {what} {', '.join(bad)}: {what} are {', '.join(ok)}")


def is_home_update(ev: StoredEvent) -> bool:
    """A `uav_command` record of kind set_home: the server moving the UAV's home to the boat (every few seconds)."""
    return ev.type == "uav_command" and ev.payload.get("kind") == "set_home"


def parse_bbox(text: str) -> BBox:
    """'minlon,minlat,maxlon,maxlat' in degrees; ValueError with a reason otherwise. A box whose minlon is
    east of its maxlon crosses the antimeridian (GeoJSON's convention, RFC 7946 section 5.2)."""
    parts = text.split(",")
    if len(parts) != 4:
        raise ValueError("bbox needs four numbers: minlon,minlat,maxlon,maxlat")
    try:
        lo0, la0, lo1, la1 = (float(p) for p in parts)
    except ValueError:
        raise ValueError("bbox needs four numbers: minlon,minlat,maxlon,maxlat") from None
    if not (-180 <= lo0 <= 180 and -180 <= lo1 <= 180 and -90 <= la0 <= la1 <= 90):
        raise ValueError("bbox must satisfy -180<=minlon,maxlon<=180 and -90<=minlat<=maxlat<=90")
    return lo0, la0, lo1, la1


def positions(ev: StoredEvent) -> list[tuple[float, float]]:
    """(lon, lat) points an event is about: a fix, the array, a receiver, the UAV, belief candidates."""
    p = ev.payload
    if ev.type == "acoustic_aoa_batch":
        return [(p["array"]["lon"], p["array"]["lat"])]
    if ev.type == "belief_snapshot":
        return [(c["lon"], c["lat"]) for b in p.get("beliefs", []) for c in b.get("candidates", [])]
    if ev.type == "last_seen_diving":
        return [(p["boat_lon"], p["boat_lat"])]
    if ev.type == "proposal":
        return [(p["target_lon"], p["target_lat"])]
    if isinstance(p.get("lat"), (int, float)) and isinstance(p.get("lon"), (int, float)):
        return [(p["lon"], p["lat"])]
    return []


def in_bbox(ev: StoredEvent, box: BBox) -> bool:
    """Whether any of the event's positions is inside the box (across the antimeridian when minlon > maxlon)."""
    w, s, e, n = box
    return any(s <= lat <= n and (w <= lon <= e if w <= e else lon >= w or lon <= e) for lon, lat in positions(ev))


def track(events: Iterable[StoredEvent], kind: str) -> list[list[float]]:
    """[[t, lon, lat(, alt_m)]] of the boat (boat_fix) or the UAV (uav_telemetry with a position)."""
    out: list[list[float]] = []
    for ev in events:
        p = ev.payload
        if kind == "boat" and ev.type == "boat_fix":
            out.append([ev.t, p["lon"], p["lat"]])
        elif kind == "uav" and ev.type == "uav_telemetry" and p.get("lat") is not None and p.get("lon") is not None:
            alt = p.get("alt_m")
            out.append([ev.t, float(p["lon"]), float(p["lat"]), float(alt) if alt is not None else float("nan")])
    return out


def flatten(obj: Any, prefix: str = "") -> dict[str, Any]:
    """Nested JSON as dotted columns; lists of scalars joined with ';', lists of objects as JSON text."""
    out: dict[str, Any] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(flatten(v, f"{prefix}{k}."))
    elif isinstance(obj, list):
        key = prefix[:-1]
        if all(not isinstance(x, (dict, list)) for x in obj):
            out[key] = ";".join("" if x is None else str(x) for x in obj)
        else:
            out[key] = json.dumps(obj, separators=(",", ":"))
    else:
        out[prefix[:-1]] = obj
    return out


def to_csv(events: Iterable[StoredEvent], types: Iterable[str] = ()) -> str:
    """One row per event: seq, type, t, encounter, then the payload's flattened fields: first the columns of each of
    `types` (EVENT_COLUMNS, so an export with no rows still has its header), then any other field a row has."""
    rows = [
        {"seq": e.seq, "type": e.type, "t": e.t, "encounter": e.encounter, **flatten(e.payload, "payload.")}
        for e in events
    ]
    cols: list[str] = []
    seen: set[str] = set()
    declared = [dict.fromkeys(BASE_COLUMNS)]
    declared += [dict.fromkeys(f"payload.{c}" for c in EVENT_COLUMNS.get(ty, ())) for ty in types]
    for r in [*declared, *rows]:
        for k in r:
            if k not in seen:
                seen.add(k)
                cols.append(k)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def to_geojson(events: Iterable[StoredEvent]) -> dict[str, Any]:
    """A FeatureCollection: one Point per event position (belief candidates one each), properties = the event."""
    feats: list[dict[str, Any]] = []
    for e in events:
        for i, (lon, lat) in enumerate(positions(e)):
            props: dict[str, Any] = {"seq": e.seq, "type": e.type, "t": e.t, "encounter": e.encounter}
            if e.type == "belief_snapshot":
                flat = [(b, c) for b in e.payload.get("beliefs", []) for c in b.get("candidates", [])]
                b, c = flat[i]
                props.update(belief=b.get("id"), status=b.get("status"), weight=c.get("weight"), sd_m=c.get("sd_m"))
            else:
                props["payload"] = e.payload
            feats.append(
                {"type": "Feature", "geometry": {"type": "Point", "coordinates": [lon, lat]}, "properties": props}
            )
    return {"type": "FeatureCollection", "features": feats}


def cut_at_antimeridian(points: list[list[float]]) -> list[list[list[float]]]:
    """A [[t, lon, lat, ...], ...] track in parts that never cross 180 deg: at each crossing (consecutive longitudes
    more than 180 deg apart) one part ends at the line and the next starts there, with the latitude and time
    interpolated (RFC 7946 section 3.1.9); a point already on the line is not doubled. Extra columns (altitude) are
    dropped at the inserted points."""
    if not points:
        return []
    parts: list[list[list[float]]] = [[points[0]]]
    for a, b in pairwise(points):
        if abs(b[1] - a[1]) > 180.0:
            d = lon_delta_deg(b[1], a[1])  # the short way, east > 0
            edge = 180.0 if d > 0 else -180.0  # the line on a's side
            frac = min(1.0, max(0.0, (edge - a[1]) / d)) if d != 0 else 0.0
            lat, t = a[2] + frac * (b[2] - a[2]), a[0] + frac * (b[0] - a[0])
            if a[1] != edge:
                parts[-1].append([t, edge, lat])
            parts.append([] if b[1] == -edge else [[t, -edge, lat]])
        parts[-1].append(b)
    return parts


def track_geojson(points: list[list[float]], kind: str, encounter: str) -> dict[str, Any]:
    """A track as one feature, times in properties: a LineString, or across 180 deg a MultiLineString cut at the
    line (cut_at_antimeridian) whose `times` are one list per part."""
    parts = cut_at_antimeridian(points)
    if not parts:
        return {"type": "FeatureCollection", "features": []}
    lines = [[[p[1], p[2]] for p in part] for part in parts]
    times = [[p[0] for p in part] for part in parts]
    geometry: dict[str, Any] = (
        {"type": "LineString", "coordinates": lines[0]}
        if len(parts) == 1
        else {"type": "MultiLineString", "coordinates": lines}
    )
    return {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "geometry": geometry,
                "properties": {"track": kind, "encounter": encounter, "times": times[0] if len(parts) == 1 else times},
            }
        ],
    }
