"""Proposals become commands exactly once: approval (first one counts), autonomy, expiry, supersession, restart."""

from __future__ import annotations

import asyncio
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from rendezvous.app.checkpoint import CheckPoint
from rendezvous.app.clock import ManualClock
from rendezvous.app.pipeline_types import Emission, StoredEvent
from rendezvous.app.proposal_desk import ProposalDesk, ProposalError, moot_reason
from rendezvous.app.runtime import Runtime
from rendezvous.contracts.proposals import Proposal
from tests.app.server_fixtures import NOW, make_settings
from tests.app.test_checkpoint import BOAT, FakeVehicle


def proposal(pid: str, kind: str = "takeoff", ttl: float = 60.0, supersedes: str | None = None) -> dict[str, Any]:
    goto = {"kind": "goto", "lat": 15.301, "lon": -61.40, "alt_m": 30.0}
    cmds = [{"kind": "takeoff", "alt_m": 30.0}, goto] if kind == "takeoff" else [goto]
    return Proposal(
        id=pid,
        kind=kind,
        action="takeoff" if kind == "takeoff" else "goto",
        commands=cmds,  # type: ignore[arg-type]
        target_lat=15.301,
        target_lon=-61.40,
        reason="test",
        expected_time_to_rendezvous_s=300.0,
        alternatives=[],
        belief={"t": NOW, "seq": 0},
        remaining_flight_s=900.0,
        reserve_s=120.0,  # type: ignore[arg-type]
        created_t=NOW,
        expires_t=NOW + ttl,
        supersedes=supersedes,
    ).model_dump(mode="json")


class Proposer:
    """A stand-in planner: turns `want_proposal` inputs into proposal emissions."""

    name = "planner"
    emits = frozenset({"proposal"})

    def handle(self, event: StoredEvent) -> list[Emission]:
        return [Emission("proposal", event.t, event.payload["p"])] if event.type == "want_proposal" else []

    def view(self) -> dict[str, Any]:
        return {}


def _start(tmp_path: Path, clock: ManualClock, vehicle: FakeVehicle, modes: dict[str, str] | None = None) -> Any:
    rt = Runtime(make_settings(tmp_path), [Proposer()], clock=clock, encounter="pd", ticks=False)
    rt.start()
    rt.view.apply(StoredEvent(0, "boat_fix", NOW, BOAT, "pd"))
    if modes:
        rt.view.modes.update(modes)
    desk = ProposalDesk(rt, CheckPoint(rt, vehicle))
    rt.observers.append(desk.on_event)
    return rt, desk


def _propose(rt: Any, p: dict[str, Any]) -> None:
    _log(rt, "want_proposal", {"p": p})


def _act(rt: Any, action: str, detail: dict[str, Any] | None = None) -> None:
    """An operator action (resume, set_mode, ...) as the routes log it."""
    payload = {"type": "operator_action", "t": NOW, "role": "operator", "action": action, "detail": detail or {}}
    _log(rt, "operator_action", payload)


def _log(rt: Any, type_: str, payload: dict[str, Any]) -> None:
    rt.store.append_async([(type_, NOW, payload)], rt.encounter, notify=True).result()
    assert rt.drain()


def test_first_approval_counts_and_becomes_exactly_its_commands(tmp_path: Path) -> None:
    v = FakeVehicle(airborne=False)
    rt, desk = _start(tmp_path, ManualClock(NOW), v)
    _propose(rt, proposal("p1"))
    out = desk.resolve("p1", "approved", "operator")
    assert all(c["accepted"] for c in out["commands"]) and [s[0] for s in v.sent] == ["takeoff", "goto"]
    with pytest.raises(ProposalError) as err:
        desk.resolve("p1", "approved", "operator")
    assert err.value.status == 409 and err.value.detail["by"] == "operator"
    assert [s[0] for s in v.sent] == ["takeoff", "goto"], "a second approval sends nothing"
    desk.close()
    rt.stop()


def test_expired_and_superseded_never_become_commands(tmp_path: Path) -> None:
    v = FakeVehicle(airborne=False)
    clock = ManualClock(NOW)
    rt, desk = _start(tmp_path, clock, v)
    _propose(rt, proposal("old", ttl=100.0))
    _propose(rt, proposal("new", ttl=100.0, supersedes="old"))
    with pytest.raises(ProposalError, match="superseded"):
        desk.resolve("old", "approved", "operator")
    clock.advance(101.0)
    with pytest.raises(ProposalError, match="expired"):
        desk.resolve("new", "approved", "operator")
    assert v.sent == []
    desk.close()
    rt.stop()


def test_manual_kind_cannot_be_approved(tmp_path: Path) -> None:
    v = FakeVehicle(airborne=False)
    rt, desk = _start(tmp_path, ManualClock(NOW), v, {"takeoff": "manual"})
    _propose(rt, proposal("p1"))
    with pytest.raises(ProposalError, match="manual"):
        desk.resolve("p1", "approved", "operator")
    assert v.sent == []
    desk.close()
    rt.stop()


def test_autonomous_kind_runs_once_and_not_again_after_restart(tmp_path: Path) -> None:
    v = FakeVehicle(airborne=True)
    rt, desk = _start(tmp_path, ManualClock(NOW), v, {"target": "autonomous"})
    _propose(rt, proposal("a1", kind="target"))
    deadline = time.monotonic() + 10
    while not v.sent and time.monotonic() < deadline:
        time.sleep(0.01)
    assert [(s[0], s[2]) for s in v.sent] == [("goto", "autonomy")]
    assert rt.view.proposals["a1"]["status"] == "auto_approved"
    desk.close()
    rt.stop()
    v2 = FakeVehicle(airborne=True)
    rt2, desk2 = _start(tmp_path, ManualClock(NOW), v2, {"target": "autonomous"})
    time.sleep(0.2)
    assert v2.sent == [], "replaying the log after a restart sends nothing"
    assert rt2.view.proposals["a1"]["status"] == "auto_approved"
    desk2.close()
    rt2.stop()


@contextmanager
def _lagging_view(rt: Any, lag_s: float) -> Iterator[None]:
    """Bind the hub to a loop in its own thread and stall that loop for `lag_s`: the live view (updated on the
    hub's loop, as in the server) then learns of new events `lag_s` after the dispatcher and its observers."""
    loop = asyncio.new_event_loop()
    th = threading.Thread(target=loop.run_forever, daemon=True)
    th.start()
    rt.hub.bind(loop)
    loop.call_soon_threadsafe(time.sleep, lag_s)
    try:
        yield
    finally:
        loop.call_soon_threadsafe(loop.stop)
        th.join(timeout=5)
        rt.hub.loop = None


def _wait_for(cond: Any, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while not cond() and time.monotonic() < deadline:
        time.sleep(0.01)
    return bool(cond())


def test_autonomy_runs_a_proposal_the_live_view_receives_late(tmp_path: Path) -> None:
    """The observer runs on the dispatcher thread, before the hub's loop folds the event into the view: the worker
    must wait for the view, not drop the proposal as unknown (found in the demo: returns never flown)."""
    v = FakeVehicle(airborne=True)
    rt, desk = _start(tmp_path, ManualClock(NOW), v, {"return": "autonomous", "target": "autonomous"})
    with _lagging_view(rt, 0.3):
        _propose(rt, proposal("r1", kind="return"))
        assert _wait_for(lambda: bool(v.sent)), "the autonomous proposal was dropped"
        assert _wait_for(lambda: rt.view.proposals["r1"]["status"] == "auto_approved")
    assert [(s[0], s[2]) for s in v.sent] == [("goto", "autonomy")]
    desk.close()
    rt.stop()


def test_a_second_approval_is_refused_while_the_view_still_shows_pending(tmp_path: Path) -> None:
    v = FakeVehicle(airborne=False)
    rt, desk = _start(tmp_path, ManualClock(NOW), v)
    _propose(rt, proposal("p1"))
    with _lagging_view(rt, 0.5):
        desk.resolve("p1", "approved", "operator")
        assert rt.view.proposals["p1"]["status"] == "pending"  # the loop has not caught up
        with pytest.raises(ProposalError) as err:
            desk.resolve("p1", "approved", "operator")
        assert err.value.status == 409
    assert [s[0] for s in v.sent] == ["takeoff", "goto"], "exactly one approval became commands"
    actions = [e.payload["action"] for e in rt.store.query(types=["operator_action"])]
    assert actions == ["proposal_approved", "proposal_approved_refused"], "the audit trail says which one counted"
    desk.close()
    rt.stop()


def test_while_autonomy_is_suspended_an_autonomous_proposal_stays_pending_for_the_operator(tmp_path: Path) -> None:
    v = FakeVehicle(airborne=True)
    rt, desk = _start(tmp_path, ManualClock(NOW), v, {"target": "autonomous"})
    rt.view.autonomy_suspended = {"t": NOW, "reason": "pilot took over"}
    _propose(rt, proposal("a1", kind="target"))
    time.sleep(0.3)
    assert v.sent == [] and rt.view.proposals["a1"]["status"] == "pending"
    desk.resolve("a1", "approved", "operator")  # the operator may still send it
    assert [(s[0], s[2]) for s in v.sent] == [("goto", "proposal")]
    desk.close()
    rt.stop()


def test_resuming_autonomy_runs_the_proposal_left_pending_during_the_takeover(tmp_path: Path) -> None:
    """Found in the demo: a return proposed while a pilot had the UAV stayed pending after the resume, the planner
    kept it as under way, and the UAV flew on to its battery failsafe."""
    v = FakeVehicle(airborne=True)
    # the stand-in "return" flies a goto, a target decision at the check point: both kinds autonomous
    rt, desk = _start(tmp_path, ManualClock(NOW), v, {"return": "autonomous", "target": "autonomous"})
    rt.view.autonomy_suspended = {"t": NOW, "from": "GUIDED", "to": "LOITER"}
    _propose(rt, proposal("r1", kind="return"))
    time.sleep(0.2)
    assert v.sent == []
    _act(rt, "autonomy_resumed")
    assert _wait_for(lambda: bool(v.sent)), "the resume must run the pending return"
    assert [(s[0], s[2]) for s in v.sent] == [("goto", "autonomy")]
    desk.close()
    rt.stop()


def test_a_kind_set_to_autonomous_runs_its_pending_proposal_and_one_taken_back_waits(tmp_path: Path) -> None:
    v = FakeVehicle(airborne=True)
    rt, desk = _start(tmp_path, ManualClock(NOW), v)
    _propose(rt, proposal("t1", kind="target"))
    _act(rt, "set_mode", {"kind": "target", "mode": "autonomous"})
    assert _wait_for(lambda: bool(v.sent)) and [(s[0], s[2]) for s in v.sent] == [("goto", "autonomy")]
    _act(rt, "set_mode", {"kind": "target", "mode": "approve"})
    _propose(rt, proposal("t2", kind="target"))
    time.sleep(0.2)
    assert len(v.sent) == 1 and rt.view.proposals["t2"]["status"] == "pending"
    desk.close()
    rt.stop()


def _acked(kind: str, origin: str) -> dict[str, Any]:
    """A command's final ACK as the MAVLink bridge logs it."""
    return {
        "type": "uav_command",
        "t": NOW,
        "command_id": "c1",
        "kind": kind,
        "origin": origin,
        "stage": "acked",
        "params": {"final": "yes"},
    }


def test_moot_reason_names_what_made_a_pending_proposal_moot() -> None:
    tel = {"t": NOW, "landed": "in_air"}
    assert moot_reason({"kind": "takeoff"}, "uav_telemetry", tel) == "the UAV is already airborne"
    assert moot_reason({"kind": "target"}, "uav_telemetry", tel) is None
    ground = {**tel, "landed": "on_ground"}
    for kind in ("target", "return"):
        assert moot_reason({"kind": kind}, "uav_telemetry", ground) == "the UAV is on the ground"
        assert moot_reason({"kind": kind}, "uav_telemetry", {**tel, "landed": None}) is None
    assert moot_reason({"kind": "takeoff"}, "uav_telemetry", ground) is None
    assert moot_reason({"kind": "return"}, "uav_command", _acked("rtl", "safety")) == (
        "a return is under way (the reserve guard's RTL)"
    )
    assert moot_reason({"kind": "target"}, "uav_command", _acked("land", "operator")) == (
        "a return is under way (the operator's LAND)"
    )
    assert moot_reason({"kind": "target"}, "uav_command", _acked("orbit", "operator")) is not None
    assert moot_reason({"kind": "target"}, "uav_command", _acked("orbit", "proposal")) is None
    assert moot_reason({"kind": "takeoff"}, "uav_command", _acked("takeoff", "operator")) is not None
    assert moot_reason({"kind": "takeoff"}, "uav_command", _acked("rtl", "operator")) is None
    # only the final ACK counts: not a send, a refusal, or a step of a longer command
    for cmd in ({**_acked("rtl", "operator"), "stage": "sent"}, {**_acked("rtl", "operator"), "params": {}}):
        assert moot_reason({"kind": "target"}, "uav_command", cmd) is None


def test_a_moot_proposal_is_withdrawn_and_can_no_longer_be_approved(tmp_path: Path) -> None:
    """A walkthrough found "goto g3#0" still approvable after the operator's RETURN had landed the UAV, and a
    return proposal pending through the reserve guard's RTL until it expired."""
    v = FakeVehicle(airborne=True)
    rt, desk = _start(tmp_path, ManualClock(NOW), v)
    _propose(rt, proposal("t1", kind="target"))
    _propose(rt, proposal("s1", kind="takeoff"))
    _log(rt, "uav_command", _acked("rtl", "operator"))
    assert _wait_for(lambda: rt.view.proposals["t1"]["status"] == "withdrawn")
    assert rt.view.proposals["t1"]["resolved_by"] == "system"
    assert rt.view.proposals["t1"]["note"] == "a return is under way (the operator's RTL)"
    assert rt.view.proposals["s1"]["status"] == "pending", "an RTL does not make a takeoff moot"
    with pytest.raises(ProposalError, match="withdrawn"):
        desk.resolve("t1", "approved", "operator")
    _propose(rt, proposal("r1", kind="return"))
    _log(rt, "uav_telemetry", {"type": "uav_telemetry", "t": NOW, "source": "mavlink", "landed": "on_ground"})
    assert _wait_for(lambda: rt.view.proposals["r1"]["status"] == "withdrawn")
    assert v.sent == [], "a withdrawal sends nothing"
    resolutions = [e.payload for e in rt.store.iter_encounter(rt.encounter) if e.type == "proposal_resolution"]
    assert [(r["id"], r["status"]) for r in resolutions] == [("t1", "withdrawn"), ("r1", "withdrawn")]
    desk.close()
    rt.stop()
