"""resume_point: where a replay into an existing encounter goes on, or why it cannot."""

from __future__ import annotations

from pathlib import Path

import pytest

from rendezvous.adapters.store import EventStore
from rendezvous.commands.replay import REPLAY_STARTED, resume_point
from rendezvous.errors import InputError

SRC = "trace:x"


def _started(t: float, source_t: float, source: str = SRC) -> dict[str, object]:
    detail = {"source": source, "source_t": source_t, "t": t, "speed": 10.0, "resumed": False}
    return {"type": "operator_action", "t": t, "role": "system", "action": REPLAY_STARTED, "detail": detail}


def test_a_new_encounter_starts_afresh_and_a_replayed_one_goes_on_from_its_last_sensor_input(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    try:
        assert resume_point(store, "rp", SRC) is None
        store.ensure_encounter("rp", "replay")
        assert resume_point(store, "rp", SRC) is None, "an encounter without events is new"
        store.append("operator_action", 1000.0, _started(1000.0, 5.0), "rp")
        store.append("boat_fix", 1040.0, {"t": 1040.0}, "rp")
        store.append("uav_telemetry", 1043.0, {"t": 1043.0}, "rp")  # the server's own, up to its clock
        # the clock goes on from the last event; the source from the last sensor input fed (source t 45)
        assert resume_point(store, "rp", SRC) == (1043.0, 45.0)
    finally:
        store.close()


def test_an_encounter_holding_other_events_is_not_resumed_by_a_replay(tmp_path: Path) -> None:
    store = EventStore(tmp_path)
    try:
        store.ensure_encounter("live", "live")
        store.append("boat_fix", 1040.0, {"t": 1040.0}, "live")
        with pytest.raises(InputError, match="no replay of 'trace:x'"):
            resume_point(store, "live", SRC)
        store.append("operator_action", 1050.0, _started(1050.0, 0.0, source="trace:other"), "live")
        with pytest.raises(InputError, match="would mix"):
            resume_point(store, "live", SRC)
    finally:
        store.close()
