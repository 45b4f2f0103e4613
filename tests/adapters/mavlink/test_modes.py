"""Our mode tables against pymavlink's own (an independent encoding of the same autopilot conventions)."""

from __future__ import annotations

from pymavlink import mavutil

from rendezvous.adapters.mavlink import modes

PYMAVLINK_PX4_NAMES = {
    "AUTO.LOITER": "LOITER",
    "AUTO.MISSION": "MISSION",
    "AUTO.RTL": "RTL",
    "AUTO.LAND": "LAND",
    "AUTO.TAKEOFF": "TAKEOFF",
    "AUTO.RTGS": "RTGS",
    "AUTO.FOLLOW_TARGET": "FOLLOWME",
}


def test_arducopter_numbers_match_pymavlink() -> None:
    acm = mavutil.mode_mapping_acm
    for name, number in modes.ARDUCOPTER_MODES.items():
        assert acm[number] == name
    assert modes.mode_name(3, 4) == "GUIDED" and modes.set_mode_params(3, "RTL") == (1.0, 6.0, 0.0)


def test_px4_encoding_matches_pymavlink() -> None:
    checked = 0
    for ours, theirs in PYMAVLINK_PX4_NAMES.items():
        _base, main, sub = mavutil.px4_map[theirs]
        assert modes.PX4_MODES[ours] == (main, sub)
        custom = modes.px4_encode(main, sub)
        assert mavutil.interpret_px4_mode(0, custom) == theirs
        assert modes.px4_name(custom) == ours
        checked += 1
    for name in ("MANUAL", "ALTCTL", "POSCTL", "OFFBOARD", "STABILIZED", "ACRO"):
        custom = modes.px4_encode(*modes.PX4_MODES[name])
        assert mavutil.interpret_px4_mode(0, custom) == name
    assert checked == 7
    assert modes.px4_encode(4, 3) == 0x03040000
    assert modes.custom_mode_from_set_mode(12, 4.0, 3.0) == 0x03040000
