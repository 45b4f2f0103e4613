"""UAV state and operator commands (through the single check point)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Request
from starlette.concurrency import run_in_threadpool

from rendezvous.app.auth import OperatorRole, ReadRole
from rendezvous.contracts.api import CommandOutcome, ModeChange, UavCommandRequest
from rendezvous.contracts.events import OperatorAction

router = APIRouter()


@router.get("/api/v1/uav/state", summary="Link, mode, armed, position, battery, remaining flight time")
def uav_state(request: Request, role: ReadRole) -> dict[str, Any]:
    cp = request.app.state.checkpoint
    if cp.vehicle is None:
        return {"connected": False, "link": "none", "reason": "no UAV link configured (start with --mavlink URL)"}
    return {"connected": True, **cp.vehicle.state()}


@router.post(
    "/api/v1/uav/commands",
    response_model=CommandOutcome,
    summary="Operator command to the UAV; passes the same check point as the planner's decisions",
    responses={409: {"description": "refused by the check point or the vehicle, with the reason"}},
)
async def uav_command(body: UavCommandRequest, request: Request, role: OperatorRole) -> Any:
    rt = request.app.state.runtime
    params = body.model_dump(exclude_none=True)
    await rt.ingest(OperatorAction(t=rt.clock.now(), role="operator", action="uav_command", detail=params))
    outcome: CommandOutcome = await run_in_threadpool(
        request.app.state.checkpoint.submit, "operator", body.kind, params, role
    )
    if not outcome.accepted:
        raise HTTPException(409, outcome.model_dump())
    return outcome


@router.get("/api/v1/modes", summary="Per decision kind (takeoff, target, return): manual, approve or autonomous")
async def get_modes(request: Request, role: ReadRole) -> dict[str, Any]:
    view = request.app.state.runtime.view
    return {"modes": dict(view.modes), "autonomy_suspended": view.autonomy_suspended}


@router.post("/api/v1/modes", summary="Set who decides one decision kind (operator)")
async def set_mode(body: ModeChange, request: Request, role: OperatorRole) -> dict[str, Any]:
    rt = request.app.state.runtime
    await rt.ingest(OperatorAction(t=rt.clock.now(), role="operator", action="set_mode", detail=body.model_dump()))
    await run_in_threadpool(rt.drain, 5.0)
    return {"modes": dict(rt.view.modes)}


@router.post(
    "/api/v1/uav/resume-autonomy", summary="Resume autonomy after a takeover by a pilot or the autopilot (operator)"
)
async def resume_autonomy(request: Request, role: OperatorRole) -> dict[str, Any]:
    rt = request.app.state.runtime
    cp = request.app.state.checkpoint
    if cp.vehicle is not None and hasattr(cp.vehicle, "clear_pilot_override"):
        cp.vehicle.clear_pilot_override()
    await rt.ingest(OperatorAction(t=rt.clock.now(), role="operator", action="autonomy_resumed", detail={}))
    await run_in_threadpool(rt.drain, 5.0)
    return {"autonomy_suspended": rt.view.autonomy_suspended}
