"""Replay timeline marks name proposals by id, so a proposal's mark and its resolution's mark can be matched."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from rendezvous.contracts.proposals import Proposal
from tests.app.server_fixtures import auth, make_app

T0 = 1_000.0


def _proposal(pid: str, action: str, group: str | None, cand: int | None, **over: Any) -> dict[str, Any]:
    """A valid contracts.proposals.Proposal payload, as the planner logs it."""
    cmds = {"takeoff": [{"kind": "takeoff", "alt_m": 40.0}], "goto": [{"kind": "goto", "lat": 15.61, "lon": -61.52}]}
    body = {
        "id": pid,
        "kind": {"takeoff": "takeoff", "goto": "target", "return": "return"}[action],
        "action": action,
        "commands": cmds.get(action, [{"kind": "rtl", "follow_boat": True}]),
        "target_lat": 15.61,
        "target_lon": -61.52,
        "group_id": group,
        "candidate": cand,
        "reason": f"why {pid}",
        "expected_time_to_rendezvous_s": 300.0,
        "alternatives": [],
        "belief": {"t": T0, "seq": 1},
        "remaining_flight_s": 1500.0,
        "reserve_s": 240.0,
        "created_t": T0,
        "expires_t": T0 + 60.0,
        **over,
    }
    return Proposal.model_validate(body).model_dump(mode="json")


def _resolution(pid: str, status: str, by: str, note: str | None, t: float) -> tuple[str, float, dict[str, Any]]:
    """As the proposal desk logs it."""
    return "proposal_resolution", t, {"id": pid, "status": status, "resolved_by": by, "note": note, "t": t}


def test_proposal_and_resolution_marks_name_the_same_id(tmp_path: Path) -> None:
    items = [
        ("proposal", T0, _proposal("plan-00011", "takeoff", "g3", 1)),
        _resolution("plan-00011", "approved", "operator", None, T0 + 5),
        ("proposal", T0 + 10, _proposal("plan-00012", "goto", "g3", 0)),
        ("proposal", T0 + 20, _proposal("plan-00013", "goto", "g4", None, supersedes="plan-00012")),
        _resolution("plan-00013", "withdrawn", "system", "the operator commanded a go-to meanwhile", T0 + 25),
        ("proposal", T0 + 30, _proposal("plan-00014", "return", None, None)),
        _resolution("plan-00014", "rejected", "operator", "not yet", T0 + 35),
        _resolution("plan-00015", "auto_approved", "autonomy", None, T0 + 40),
    ]
    app = make_app(tmp_path)
    with TestClient(app, headers=auth("science")) as c:
        app.state.runtime.store.append_async(items, "test", notify=True).result()
        marks = c.get("/api/v1/encounters/test/timeline").json()["marks"]
    app.state.runtime.stop()
    labels = {(m["kind"], m["t"]): m["label"] for m in marks}
    assert labels[("proposal", T0)] == "plan-00011 takeoff → g3#1: why plan-00011"
    assert labels[("resolution", T0 + 5)] == "plan-00011 approved by operator"
    assert labels[("proposal", T0 + 10)] == "plan-00012 goto → g3#0: why plan-00012"
    assert labels[("proposal", T0 + 20)] == "plan-00013 goto → g4 (supersedes plan-00012): why plan-00013"
    assert labels[("resolution", T0 + 25)] == "plan-00013 withdrawn: the operator commanded a go-to meanwhile"
    assert labels[("proposal", T0 + 30)] == "plan-00014 return: why plan-00014"
    assert labels[("resolution", T0 + 35)] == "plan-00014 rejected by operator: not yet"
    assert labels[("resolution", T0 + 40)] == "plan-00015 auto_approved by autonomy"
    # a science user matches them by the id that starts each label
    first: dict[str, set[str]] = {}
    for m in marks:
        found = re.match(r"plan-\d+ ", m["label"])
        assert found, m
        first.setdefault(m["kind"], set()).add(found.group(0).strip())
    assert first["resolution"] - {"plan-00015"} <= first["proposal"]
    assert [m["belief"] for m in marks if m["kind"] == "proposal"] == ["g3", "g3", "g4", None]
