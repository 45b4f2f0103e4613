"""Surfacing status of a belief: vocal, silent or surfaced.

Sperm whales click through their dives and fall silent at the surface. A belief is

- ``vocal`` while clusters keep matching it (a match within the last ``delta_silent_s`` seconds);
- ``silent`` once nothing matched for ``delta_silent_s`` seconds (could be a pause in clicking, or a surfacing);
- ``surfaced`` when a VHF AOA matched it (tags transmit only at the surface), or when the dive model says the
  ongoing silence is a surfacing. It returns to ``vocal`` at the next matched cluster.

The dive model (core/dive_model.py, another module) plugs in through the small `DiveModel` protocol below; until
then `SilenceThreshold` stands in: a silence longer than a fixed time after clicking is a surfacing (pauses within
a dive are short, the surface period lasts ~9 +- 3 min).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

Status = Literal["vocal", "silent", "surfaced"]


class DiveModel(Protocol):
    """What the surfacing logic asks the dive model."""

    def p_surfacing(self, silent_for_s: float, vocal_for_s: float) -> float:
        """Probability (0..1) that a silence of ``silent_for_s`` after ``vocal_for_s`` of clicking is a surfacing."""
        ...


@dataclass(frozen=True, slots=True)
class SilenceThreshold:
    """Fallback dive model: any silence of at least ``silence_s`` seconds is a surfacing."""

    silence_s: float

    def p_surfacing(self, silent_for_s: float, vocal_for_s: float) -> float:
        return 1.0 if silent_for_s >= self.silence_s else 0.0


@dataclass(slots=True)
class StatusState:
    """Status bookkeeping of one belief (times in seconds)."""

    status: Status
    since_t: float
    last_match_t: float
    vocal_since_t: float
    last_vhf_t: float | None = None
    dive_since_t: float | None = None
    """When the group's current dive began: its clicks after a surfacing (a pause in clicking does not restart it);
    None before any click. The estimator may set it earlier for a belief that continues another (see there)."""


def on_acoustic_match(s: StatusState, t: float) -> bool:
    """A cluster matched at t; returns True when the status changed."""
    if s.status != "vocal":
        s.vocal_since_t = t
    if s.status == "surfaced" or s.dive_since_t is None:
        s.dive_since_t = t
    s.last_match_t = max(s.last_match_t, t)
    return _set(s, "vocal", t)


def on_vhf_match(s: StatusState, t: float) -> bool:
    """A VHF AOA matched at t: the tagged whale is at the surface."""
    s.last_vhf_t = t
    return _set(s, "surfaced", t)


def on_time(
    s: StatusState,
    t: float,
    delta_silent_s: float,
    model: DiveModel,
    p_threshold: float,
    heard_t: float | None = None,
) -> bool:
    """Advance the status to time t without a new match; returns True when it changed. ``heard_t``: when the group
    was last heard, if later than this belief's own last match (its clicks went to another belief): the silence that
    may be a surfacing counts from it, and the clicking bout before that silence lasts to it."""
    heard = s.last_match_t if heard_t is None else max(heard_t, s.last_match_t)
    silent_for = t - heard
    if s.status == "vocal" and t - s.last_match_t >= delta_silent_s:
        changed = _set(s, "silent", s.last_match_t + delta_silent_s)
        if model.p_surfacing(silent_for, heard - s.vocal_since_t) >= p_threshold:
            _set(s, "surfaced", t)
        return changed
    if s.status == "silent" and model.p_surfacing(silent_for, heard - s.vocal_since_t) >= p_threshold:
        return _set(s, "surfaced", t)
    return False


def _set(s: StatusState, status: Status, t: float) -> bool:
    if s.status == status:
        return False
    s.status = status
    s.since_t = t
    return True
