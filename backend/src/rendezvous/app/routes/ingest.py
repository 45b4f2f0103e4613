"""Sensor input over HTTP: acoustic AOA batches, VHF datagrams, NMEA lines, operator sightings.

Bodies are read raw and validated here (not by FastAPI) so that every
rejection is counted with its reason; 2xx only after the event is durable.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Request

from rendezvous.adapters.ingest_parse import Rejected
from rendezvous.adapters.nmea import NmeaError
from rendezvous.app.auth import IngestRole, OperatorRole
from rendezvous.app.fast_ingest import ROUTES, accept, rejection_detail
from rendezvous.contracts.events import AcousticAoaBatch, LastSeenDiving, OperatorAction, VhfAoa

router = APIRouter()


def _body_schema(model: Any) -> dict[str, Any]:
    return {"requestBody": {"required": True, "content": {"application/json": {"schema": model.model_json_schema()}}}}


async def _accept(request: Request, source: str, parse: Any) -> dict[str, Any]:
    """The route's answer; `FastIngest` gives the same one to an authorised caller before routing."""
    try:
        return await accept(request.app.state.runtime, source, parse, await request.body())
    except Rejected as err:
        raise HTTPException(422, rejection_detail(err)) from err


@router.post(
    "/api/ingest/acoustic",
    status_code=201,
    summary="One acoustic AOA batch (ingest or operator token); 201 once durable",
    openapi_extra=_body_schema(AcousticAoaBatch),
)
async def ingest_acoustic(request: Request, role: IngestRole) -> dict[str, Any]:
    return await _accept(request, *ROUTES["/api/ingest/acoustic"])


@router.post(
    "/api/ingest/vhf",
    status_code=201,
    summary="One VHF pulse or VHF AOA (the payload's JSON datagram)",
    openapi_extra=_body_schema(VhfAoa),
)
async def ingest_vhf(request: Request, role: IngestRole) -> dict[str, Any]:
    return await _accept(request, *ROUTES["/api/ingest/vhf"])


@router.post(
    "/api/ingest/nmea",
    status_code=201,
    summary="NMEA 0183 sentences (text/plain, one per line): GGA, RMC, VTG, HDT",
    openapi_extra={"requestBody": {"required": True, "content": {"text/plain": {"schema": {"type": "string"}}}}},
)
async def ingest_nmea(request: Request, role: IngestRole) -> dict[str, Any]:
    rt = request.app.state.runtime
    raw = await request.body()
    if len(raw) > rt.settings.ingest.max_datagram_bytes:
        rt.reject("http_nmea", "too large", raw[:200])
        raise HTTPException(422, {"reason": "too large", "detail": f"{len(raw)} bytes"})
    text = raw.decode("ascii", "replace")
    accepted, rejected = 0, []
    for line in filter(None, (s.strip() for s in text.splitlines())):
        try:
            fix = request.app.state.nmea.feed(line, rt.clock.now())
        except NmeaError as err:
            rt.reject("http_nmea", str(err), line)
            rejected.append(str(err))
            continue
        accepted += 1
        if fix is not None:
            await rt.ingest(fix)
    if rejected and not accepted:
        raise HTTPException(422, {"reason": rejected[0], "rejected": len(rejected)})
    return {"accepted": accepted, "rejected": len(rejected), "reasons": rejected[:10]}


@router.post(
    "/api/v1/operator/last-seen",
    status_code=201,
    summary="Operator sighting: whale last seen diving at range/bearing from the boat",
)
async def last_seen(body: LastSeenDiving, request: Request, role: OperatorRole) -> dict[str, Any]:
    rt = request.app.state.runtime
    await rt.ingest(OperatorAction(t=body.t, role="operator", action="last_seen_diving", detail=body.model_dump()))
    return {"seq": await rt.ingest(body), "durable": True}
