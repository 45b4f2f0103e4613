"""Proposals from the planner become UAV commands here, and only here.

- approve-each: an operator approves a pending proposal (`resolve`); the first approval counts, later ones get
  409 with who approved; an expired or superseded proposal is refused.
- autonomous: a live `proposal` event of a kind the operator set to autonomous is executed by a worker thread
  (`on_event`, called for live events only, never while the log is replayed after a restart). The worker first
  waits until the live view holds the proposal (the view is updated on the hub's loop, after the dispatcher thread
  that calls `on_event`). While autonomy is suspended (a pilot or the autopilot took over) it leaves the proposal
  pending, for the operator to approve or let expire. A proposal it does not run is logged with the reason.
- manual: proposals are advice; they cannot be approved (the operator sends commands).
- withdrawn: a pending proposal the vehicle's own course made moot (`moot_reason`: a takeoff once the UAV is
  airborne, a go-to or return once it is on the ground or an RTL/LAND is acked, a go-to once an operator commanded
  one, a takeoff once an operator took off) is resolved "withdrawn" by the system, with the reason, so it cannot be
  approved later: a walkthrough found a go-to still approvable after the operator's RETURN had landed the UAV.

Either way each proposal is resolved once (a `proposal_resolution` event) and its commands go, in order, through
the single check point, stopping at the first refusal. Every operator approval or rejection is logged as an
`operator_action`, one that was refused as `proposal_<verdict>_refused` with the reason.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from typing import Any

from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.contracts.events import OperatorAction

AIRBORNE_WAIT_S = 30.0
VIEW_WAIT_S = 5.0  # how long the autonomy worker waits for the live view to receive a proposal

log = logging.getLogger(__name__)

_AIRBORNE = ("in_air", "taking_off")


def moot_reason(prop: dict[str, Any], ev_type: str, payload: dict[str, Any]) -> str | None:
    """Why a pending proposal no longer applies after this event (telemetry or a command's final ACK), else None."""
    kind = prop.get("kind")
    if ev_type == "uav_telemetry":
        landed = payload.get("landed")
        if kind == "takeoff" and landed in _AIRBORNE:
            return "the UAV is already airborne"
        if kind in ("target", "return") and landed == "on_ground":
            return "the UAV is on the ground"
        return None
    params = payload.get("params") or {}
    if ev_type != "uav_command" or payload.get("stage") != "acked" or params.get("final") != "yes":
        return None
    cmd, origin = payload.get("kind"), payload.get("origin")
    by = {"operator": "the operator's", "safety": "the reserve guard's"}.get(str(origin), "an approved")
    if cmd in ("rtl", "land") and kind in ("target", "return"):
        return f"a return is under way ({by} {str(cmd).upper()})"
    if origin == "operator" and cmd in ("goto", "orbit") and kind == "target":
        return f"the operator sent the UAV on a {cmd} meanwhile"
    if origin == "operator" and cmd == "takeoff" and kind == "takeoff":
        return "the operator took off meanwhile"
    return None


class ProposalError(Exception):
    def __init__(self, status: int, detail: Any) -> None:
        super().__init__(str(detail))
        self.status, self.detail = status, detail


class ProposalDesk:
    def __init__(self, runtime: Any, checkpoint: Any) -> None:
        self.runtime, self.checkpoint = runtime, checkpoint
        self._lock = threading.Lock()
        # resolved here but maybe not yet in the live view (which the hub's loop updates a moment later)
        self._resolved: dict[str, dict[str, Any]] = {}
        # (proposal id, seq of the event that queued it, None to run it or the reason to withdraw it)
        self._queue: queue.Queue[tuple[str, int, str | None] | None] = queue.Queue()
        self._withdrawing: set[str] = set()
        self._worker = threading.Thread(target=self._run, name="autonomy", daemon=True)
        self._worker.start()

    def close(self) -> None:
        self._queue.put(None)
        self._worker.join(timeout=5)

    # ---------------------------------------------------------------- decisions

    def _claim(self, pid: str, status: str, by: str, note: str | None) -> dict[str, Any]:
        """Mark a pending, live proposal resolved (durably) and return it; ProposalError otherwise."""
        rt = self.runtime
        with self._lock:
            prop = rt.view.proposals.get(pid)
            if prop is None:
                raise ProposalError(404, f"no proposal {pid!r}")
            prop = {**prop, **self._resolved.get(pid, {})}
            if prop.get("status") != "pending":
                raise ProposalError(409, {"reason": f"proposal is {prop.get('status')}", "by": prop.get("resolved_by")})
            now = rt.clock.now()
            if prop.get("expires_t") is not None and now >= float(prop["expires_t"]):
                raise ProposalError(409, {"reason": "proposal expired", "expires_t": prop["expires_t"]})
            if status == "approved" and rt.view.modes.get(prop.get("kind")) == "manual":
                raise ProposalError(409, {"reason": f"{prop.get('kind')} decisions are manual: send a command instead"})
            resolution = {"id": pid, "status": status, "resolved_by": by, "note": note, "t": now}
            rt.store.append_async([("proposal_resolution", now, resolution)], rt.encounter, notify=True).result()
            self._resolved[pid] = resolution
            while len(self._resolved) > 500:  # the view has them by then
                self._resolved.pop(next(iter(self._resolved)))
            rt.drain(5.0)
            return prop

    def resolve(self, pid: str, verdict: str, by: str, note: str | None = None) -> dict[str, Any]:
        """An operator's approve/reject (blocking). Approve runs the proposal's commands through the check point."""
        rt = self.runtime
        detail: dict[str, Any] = {"id": pid, "note": note}
        try:
            prop = self._claim(pid, verdict, by, note)
        except ProposalError as err:
            detail["refused"] = err.detail
            rt.ingest_blocking(
                OperatorAction(t=rt.clock.now(), role="operator", action=f"proposal_{verdict}_refused", detail=detail)
            )
            raise
        action = OperatorAction(t=rt.clock.now(), role="operator", action=f"proposal_{verdict}", detail=detail)
        rt.ingest_blocking(action)
        out: dict[str, Any] = {"id": pid, "status": verdict}
        if verdict == "approved":
            out["commands"] = self._execute(prop, "proposal", "operator")
        return out

    def _execute(self, prop: dict[str, Any], origin: str, authorised_by: str) -> list[dict[str, Any]]:
        results = []
        for cmd in prop.get("commands") or []:
            params = {k: v for k, v in cmd.items() if k != "kind" and v is not None and not isinstance(v, bool)}
            outcome = self.checkpoint.submit(origin, str(cmd.get("kind")), params, authorised_by)
            results.append(outcome.model_dump())
            if not outcome.accepted:
                break
            if cmd.get("kind") == "takeoff" and not self._wait_airborne():
                results.append(
                    {
                        "kind": "takeoff",
                        "accepted": False,
                        "stage": "timeout",
                        "reason": f"not airborne {AIRBORNE_WAIT_S:.0f} s after takeoff; later commands not sent",
                    }
                )
                break
        return results

    def _wait_airborne(self) -> bool:
        """After a takeoff ACK, wait (wall clock) until the vehicle reports airborne: the next leg needs it."""
        vehicle = self.checkpoint.vehicle
        deadline = time.monotonic() + AIRBORNE_WAIT_S
        while time.monotonic() < deadline:
            if vehicle is None or vehicle.state().get("airborne"):
                return True
            time.sleep(0.1)
        return False

    # ---------------------------------------------------------------- autonomy

    def on_event(self, ev: StoredEvent) -> None:
        """Live events only: queue an autonomous proposal for execution (off the dispatcher thread). When autonomy
        is resumed, or a kind is set to autonomous, the proposals still pending that it now covers are queued too
        (a return proposed during a takeover would otherwise wait for an operator who just handed over)."""
        view = self.runtime.view
        if ev.type == "proposal" and view.modes.get(ev.payload.get("kind")) == "autonomous":
            self._queue.put((str(ev.payload.get("id")), ev.seq, None))
            return
        if ev.type in ("uav_telemetry", "uav_command"):
            for pid, prop in list(view.proposals.items()):
                if prop.get("status") != "pending" or pid in self._withdrawing or pid in self._resolved:
                    continue
                why = moot_reason(prop, ev.type, ev.payload)
                if why is not None:
                    self._withdrawing.add(pid)
                    self._queue.put((pid, ev.seq, why))
            return
        if ev.type != "operator_action":
            return
        action, detail = ev.payload.get("action"), ev.payload.get("detail") or {}
        if action == "autonomy_resumed":
            kinds = {k for k, mode in view.modes.items() if mode == "autonomous"}
        elif action == "set_mode" and detail.get("mode") == "autonomous":
            kinds = {detail.get("kind")}
        else:
            return
        for pid, prop in list(view.proposals.items()):
            if prop.get("status") == "pending" and prop.get("kind") in kinds:
                self._queue.put((pid, ev.seq, None))

    def _view_has(self, seq: int) -> bool:
        """Wait (wall clock, at most VIEW_WAIT_S) until the live view has applied the event `seq`."""
        deadline = time.monotonic() + VIEW_WAIT_S
        while self.runtime.view.last_seq < seq:
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.005)
        return True

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            pid, seq, withdraw = item
            if withdraw is not None:
                self._withdraw(pid, withdraw)
                continue
            if not self._view_has(seq):
                log.warning("autonomous proposal %s not run: not in the live view %.0f s after it", pid, VIEW_WAIT_S)
                continue
            view = self.runtime.view
            kind = (view.proposals.get(pid) or {}).get("kind")
            if view.modes.get(kind) != "autonomous":
                continue  # the operator took the kind back meanwhile: it waits for an approval
            if view.autonomy_suspended:
                log.info("autonomous proposal %s left pending: autonomy is suspended", pid)
                continue
            try:
                prop = self._claim(pid, "auto_approved", "autonomy", None)
            except ProposalError as err:  # superseded, expired or resolved meanwhile: never a command
                log.info("autonomous proposal %s not run: %s", pid, err.detail)
                continue
            self._execute(prop, "autonomy", "system")

    def _withdraw(self, pid: str, why: str) -> None:
        try:
            self._claim(pid, "withdrawn", "system", why)
            log.info("proposal %s withdrawn: %s", pid, why)
        except ProposalError as err:  # approved, expired or superseded meanwhile: nothing to withdraw
            log.debug("proposal %s not withdrawn: %s", pid, err.detail)
        finally:
            self._withdrawing.discard(pid)
