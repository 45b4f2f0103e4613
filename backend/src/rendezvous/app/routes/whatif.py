"""What-if replay routes: re-run an encounter's recorded inputs with other estimator / dive-model / planner settings.

Read-only for the log (a what-if writes no event), so every read role may start one; runs are computed on one
background worker thread (never on the event loop), queued at most two deep (429 beyond), cut at a wall-time and
input budget (`truncated`), and cached per (encounter, its last seq, effective settings, seed, planner, t_to).
Bad settings answer 422 with the offending key. Also `GET /replay`: the console's replay view (a redirect).
"""

from __future__ import annotations

import dataclasses
import importlib
import threading
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path, Query, Request
from fastapi.responses import JSONResponse, RedirectResponse, Response
from pydantic import BaseModel, ConfigDict, Field

from rendezvous.app.auth import ReadRole
from rendezvous.app.consumers import build_consumers
from rendezvous.app.replay_whatif import (
    SECTIONS,
    WhatIfBusy,
    WhatIfDesk,
    WhatIfError,
    WhatIfRun,
    effective_settings,
    run_key,
)
from rendezvous.app.settings import CORE_SECTIONS

router = APIRouter()
NameP = Annotated[str, Path(max_length=128, description="encounter name")]
RunP = Annotated[str, Path(max_length=64, pattern=r"^[A-Za-z0-9]+$", description="what-if run id")]
_DESK_LOCK = threading.Lock()
Value = float | int | bool


class WhatIfRequest(BaseModel):
    """Settings to change (section -> field -> value), the seed, whether to run the planner, where to stop."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"settings": {"estimator": {"delta_silent_s": 120.0}}, "planner": False}]},
    )
    settings: dict[str, Annotated[dict[str, Value], Field(max_length=80)]] = Field(default_factory=dict, max_length=3)
    seed: int = Field(0, ge=0, le=2**31 - 1, description="seed of the estimator (planner: seed + 1), as `serve --seed`")
    planner: bool = Field(True, description="also re-run the planner (its proposals are shown as marks)")
    t_to: float | None = Field(None, allow_inf_nan=False, description="stop at this event time (s)")


def _desk(request: Request) -> WhatIfDesk:
    state = request.app.state
    with _DESK_LOCK:
        desk = getattr(state, "whatif_desk", None)
        if desk is None:
            desk = WhatIfDesk(state.runtime.store)
            state.whatif_desk = desk
    return desk


def _last_seq(request: Request, name: str) -> int:
    store = request.app.state.runtime.store
    try:
        last = store.query(encounter=name, limit=1, descending=True)
    except KeyError:
        raise HTTPException(404, f"no encounter named {name!r}") from None
    if not last:
        raise HTTPException(422, f"encounter {name!r} has no events to replay")
    return int(last[0].seq)


def _run(request: Request, name: str, run_id: str) -> WhatIfRun:
    run = _desk(request).get(run_id)
    if run is None or run.encounter != name:
        raise HTTPException(404, f"no what-if run {run_id!r} for encounter {name!r} (runs are kept in memory)")
    return run


@router.get("/api/v1/whatif/settings", summary="What a what-if may change: fields, current values, units, bounds")
def whatif_settings(request: Request, role: ReadRole) -> dict[str, Any]:
    current = request.app.state.runtime.settings
    out: dict[str, Any] = {}
    for section in SECTIONS:
        mod, cls = CORE_SECTIONS[section].split(":")
        dc = getattr(importlib.import_module(mod), cls)
        now = getattr(current, section).model_dump()
        rows = []
        for f in dataclasses.fields(dc):
            meta = dict(f.metadata)
            bounds = {k: meta[k] for k in ("ge", "gt", "le", "lt") if k in meta}
            kind = "int" if f.type in (int, "int") else "bool" if f.type in (bool, "bool") else "float"
            rows.append(
                {"name": f.name, "value": now[f.name], "default": f.default, "type": kind, "unit": meta.get("unit", "")}
                | {"doc": meta.get("doc", ""), "bounds": bounds}
            )
        out[section] = rows
    return {"sections": out}


@router.post(
    "/api/v1/encounters/{name}/whatif",
    status_code=202,
    summary="Start (or find) a what-if run of an encounter with other settings; poll GET .../whatif/{id}",
    responses={200: {"description": "already computed (cached)"}, 422: {"description": "bad settings"}},
)
def start_whatif(name: NameP, body: WhatIfRequest, request: Request, role: ReadRole) -> JSONResponse:
    upto = _last_seq(request, name)
    try:
        settings = effective_settings(request.app.state.runtime.settings, body.settings)
        build_consumers(settings, body.seed)  # cross-field checks of the core constructors, before queueing
    except (WhatIfError, ValueError, TypeError) as err:
        raise HTTPException(422, str(err)) from None
    changed = {s: dict(v) for s, v in body.settings.items() if v}
    run = WhatIfRun(
        id=run_key(name, upto, settings, body.seed, body.planner, body.t_to),
        encounter=name,
        upto_seq=upto,
        settings=settings,
        seed=body.seed,
        planner=body.planner,
        t_to=body.t_to,
        changed=changed,
    )
    try:
        run = _desk(request).submit(run)
    except WhatIfBusy as err:
        raise HTTPException(429, str(err)) from None
    return JSONResponse(run.summary(), status_code=200 if run.status == "done" else 202)


@router.get("/api/v1/encounters/{name}/whatif/{run_id}", summary="A what-if run: progress, marks, snapshot times")
def get_whatif(name: NameP, run_id: RunP, request: Request, role: ReadRole) -> dict[str, Any]:
    return _run(request, name, run_id).summary()


@router.get(
    "/api/v1/encounters/{name}/whatif/{run_id}/beliefs/at",
    summary="The what-if belief snapshot in force at time t (same shape as .../beliefs/at)",
)
def whatif_belief_at(
    name: NameP, run_id: RunP, request: Request, role: ReadRole, t: Annotated[float, Query(allow_inf_nan=False)]
) -> Response:
    text = _run(request, name, run_id).belief_at(t)
    if text is None:
        raise HTTPException(404, f"no what-if belief snapshot at or before t={t}")
    return Response(text, media_type="application/json")


@router.get("/replay", include_in_schema=False)
def replay_page() -> RedirectResponse:
    """The console's replay view lives at /#replay (one page, hash-routed)."""
    return RedirectResponse("/#replay", status_code=307)
