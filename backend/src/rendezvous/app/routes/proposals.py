"""Planner proposals: list, approve, reject. One approval counts; the rest see who approved."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query, Request
from starlette.concurrency import run_in_threadpool

from rendezvous.app.auth import OperatorRole, ReadRole
from rendezvous.app.proposal_desk import ProposalError
from rendezvous.app.routes.events import known_or_422
from rendezvous.app.science import PROPOSAL_STATUSES
from rendezvous.contracts.api import ProposalDecision

router = APIRouter()


@router.get("/api/v1/proposals", summary="Planner proposals, oldest first (filter by status, e.g. pending)")
async def list_proposals(
    request: Request, role: ReadRole, status: Annotated[str | None, Query(pattern=r"^[a-z_]{1,20}$")] = None
) -> dict[str, Any]:
    if status is not None:
        known_or_422([status], PROPOSAL_STATUSES, "proposal statuses")
    props = list(request.app.state.runtime.view.proposals.values())
    return {"proposals": [p for p in props if status is None or p.get("status") == status]}


async def _resolve(request: Request, pid: str, verdict: str, body: ProposalDecision | None) -> dict[str, Any]:
    desk = request.app.state.proposal_desk
    try:
        return dict(await run_in_threadpool(desk.resolve, pid, verdict, "operator", body.note if body else None))
    except ProposalError as err:
        raise HTTPException(err.status, err.detail) from err


@router.post(
    "/api/v1/proposals/{pid}/approve", summary="Approve a pending proposal (operator); it becomes its commands"
)
async def approve(
    pid: str, request: Request, role: OperatorRole, body: ProposalDecision | None = None
) -> dict[str, Any]:
    return await _resolve(request, pid, "approved", body)


@router.post("/api/v1/proposals/{pid}/reject", summary="Reject a pending proposal (operator)")
async def reject(
    pid: str, request: Request, role: OperatorRole, body: ProposalDecision | None = None
) -> dict[str, Any]:
    return await _resolve(request, pid, "rejected", body)
