"""Vocal / silent / surfaced status (core/surfacing.py)."""

from __future__ import annotations

from rendezvous.core.surfacing import SilenceThreshold, StatusState, on_acoustic_match, on_time, on_vhf_match


def test_vocal_silent_surfaced_vocal() -> None:
    s = StatusState("vocal", 0.0, 0.0, 0.0)
    model = SilenceThreshold(180.0)
    assert not on_time(s, 50.0, 60.0, model, 0.5) and s.status == "vocal"
    assert on_time(s, 70.0, 60.0, model, 0.5) and s.status == "silent" and s.since_t == 60.0
    assert not on_time(s, 120.0, 60.0, model, 0.5) and s.status == "silent"
    assert on_time(s, 190.0, 60.0, model, 0.5) and s.status == "surfaced" and s.since_t == 190.0
    assert on_acoustic_match(s, 400.0) and s.status == "vocal" and s.vocal_since_t == 400.0 and s.last_match_t == 400.0


def test_a_silence_counts_from_when_the_group_was_last_heard() -> None:
    """Clicks heard after this belief's last match (by a belief that carries them) restart the surfacing clock, not
    the vocal -> silent label, which is about this belief's own matches."""
    s = StatusState("vocal", 0.0, 0.0, 0.0)
    model = SilenceThreshold(180.0)
    assert on_time(s, 200.0, 60.0, model, 0.5, heard_t=100.0) and s.status == "silent" and s.since_t == 60.0
    assert not on_time(s, 270.0, 60.0, model, 0.5, heard_t=100.0) and s.status == "silent"
    assert on_time(s, 280.0, 60.0, model, 0.5, heard_t=100.0) and s.status == "surfaced"
    earlier = StatusState("vocal", 0.0, 50.0, 0.0)
    on_time(earlier, 240.0, 60.0, model, 0.5, heard_t=10.0)  # an older click than its own changes nothing
    assert earlier.status == "surfaced"


def test_vhf_means_surfaced_at_once() -> None:
    s = StatusState("vocal", 0.0, 10.0, 0.0)
    assert on_vhf_match(s, 20.0) and s.status == "surfaced" and s.last_vhf_t == 20.0
    assert not on_vhf_match(s, 30.0)


class _Never:
    def p_surfacing(self, silent_for_s: float, vocal_for_s: float) -> float:
        return 0.0


class _Recording:
    """A dive model that records what it is asked and never calls a surfacing."""

    def __init__(self) -> None:
        self.asked: list[tuple[float, float]] = []

    def p_surfacing(self, silent_for_s: float, vocal_for_s: float) -> float:
        self.asked.append((silent_for_s, vocal_for_s))
        return 0.0


def test_the_bout_before_a_silence_lasts_to_when_the_group_was_last_heard() -> None:
    s = StatusState("vocal", 0.0, 100.0, 20.0)  # its own clicks from 20 to 100 s, the group's heard to 150 s
    model = _Recording()
    on_time(s, 200.0, 60.0, model, 0.5, heard_t=150.0)
    on_time(s, 230.0, 60.0, model, 0.5, heard_t=150.0)
    assert s.status == "silent" and model.asked == [(50.0, 130.0), (80.0, 130.0)]
    on_time(s, 240.0, 60.0, model, 0.5)  # without a later click, its own
    assert model.asked[-1] == (140.0, 80.0)


def test_pluggable_dive_model() -> None:
    s = StatusState("vocal", 0.0, 0.0, 0.0)
    on_time(s, 10_000.0, 60.0, _Never(), 0.5)
    assert s.status == "silent"


def test_a_pause_keeps_the_dive_start_and_a_surfacing_restarts_it() -> None:
    s = StatusState("vocal", 0.0, 0.0, 0.0)
    model = SilenceThreshold(180.0)
    on_acoustic_match(s, 0.0)
    assert s.dive_since_t == 0.0
    on_time(s, 100.0, 60.0, model, 0.5)  # a 100 s pause: silent, not surfaced
    on_acoustic_match(s, 110.0)
    assert s.status == "vocal" and s.vocal_since_t == 110.0 and s.dive_since_t == 0.0
    on_time(s, 400.0, 60.0, model, 0.5)  # a surfacing
    assert s.status == "surfaced"
    on_acoustic_match(s, 900.0)
    assert s.dive_since_t == 900.0
