"""Maneuver advice and mirror elimination (core/maneuver.py)."""

from __future__ import annotations

import pytest

from rendezvous.core.maneuver import BeliefView, advise, amplitudes_agree, heading_changed, mirror_to_eliminate


def test_no_belief_keeps_heading() -> None:
    a = advise(0.0, (0.0, 0.0), 90.0, [], 90.0, 120.0)
    assert a["action"] == "keep_heading" and a["belief"] is None


def test_unresolved_closest_belief_means_a_sharp_turn_toward_it() -> None:
    far = BeliefView("g2", 0.0, 900.0, True, 140.0)
    near = BeliefView("g1", 100.0, 100.0, True, 140.0)  # north-east of a boat heading north
    a = advise(5.0, (0.0, 0.0), 0.0, [far, near], 90.0, 120.0)
    assert a["action"] == "turn" and a["belief"] == "g1" and a["heading_deg"] == pytest.approx(90.0)
    left = advise(5.0, (0.0, 0.0), 0.0, [BeliefView("g1", -100.0, 100.0, True, None)], 90.0, 120.0)
    assert left["heading_deg"] == pytest.approx(270.0)


def test_a_silent_unresolved_group_is_no_reason_to_turn() -> None:
    """No clicks, no new bearing for the turned array to separate: the boat keeps its heading (near the group)."""
    silent = BeliefView("g1", 100.0, 100.0, True, 140.0, vocal=False)
    a = advise(5.0, (0.0, 0.0), 0.0, [silent], 90.0, 120.0)
    assert a["action"] == "keep_heading" and a["belief"] == "g1" and a["heading_deg"] == pytest.approx(0.0)
    assert "silent" in a["reason"]
    clicking = advise(5.0, (0.0, 0.0), 0.0, [BeliefView("g1", 100.0, 100.0, True, 140.0, vocal=True)], 90.0, 120.0)
    assert clicking["action"] == "turn"


def test_quiet_group_means_follow_its_bearing_and_resolved_keeps_heading() -> None:
    quiet = BeliefView("g1", 0.0, -300.0, True, 110.0)
    a = advise(5.0, (0.0, 0.0), 0.0, [quiet], 90.0, 120.0)
    assert a["action"] == "follow_bearing" and a["heading_deg"] == pytest.approx(180.0)
    ok = advise(5.0, (0.0, 0.0), 0.0, [BeliefView("g1", 0.0, 300.0, False, 130.0)], 90.0, 120.0)
    assert ok["action"] == "keep_heading"


def test_mirror_elimination_rule() -> None:
    assert mirror_to_eliminate({0: 60.0, 1: 140.0}, 62.0, 20.0) == 1
    assert mirror_to_eliminate({0: 100.0, 1: 40.0}, 41.0, 20.0) == 0
    assert mirror_to_eliminate({0: 60.0, 1: 85.0}, 62.0, 20.0) is None  # both still plausible
    assert mirror_to_eliminate({0: 60.0}, 62.0, 20.0) is None
    assert amplitudes_agree(130.0, 133.0, 6.0) and not amplitudes_agree(130.0, None, 6.0)


def test_heading_change_detection() -> None:
    hs = [(0.0, 350.0), (60.0, 355.0), (120.0, 40.0)]
    assert heading_changed(hs, 120.0, 200.0, 30.0)
    assert not heading_changed(hs[:2], 60.0, 200.0, 30.0)
