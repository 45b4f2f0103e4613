"""Sensor-maneuver advice and amplitude-based mirror elimination (system.md step 7).

Advice, every maneuver interval, about the belief closest to the boat:

- ``follow_bearing``: its received amplitude fell below ``low_amplitude_db`` (the group is drawing away): head
  along its last bearing to keep near it;
- ``turn``: it is still bimodal (left/right unresolved) and clicking: turn sharply (``turn_deg``) toward its
  heavier candidate; the new array axis separates the true bearing from its mirror and adds a triangulation
  baseline. A silent group gives no bearing to separate, so a turn would only carry the boat away from where it
  may surface;
- ``keep_heading``: otherwise (resolved and loud enough, or silent), or nothing is tracked.

After a turn, clusters are matched to beliefs with their amplitude as well as bearing (amplitude is roughly
inversely proportional to range, so a group keeps its level through a turn); a matched belief whose one candidate
still fits the cluster while the other misses it by more than twice the gate loses the one that no longer fits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

Action = Literal["keep_heading", "turn", "follow_bearing"]


@dataclass(frozen=True, slots=True)
class BeliefView:
    """What the advisor needs of one belief (ENU metres, compass degrees, dB)."""

    id: str
    east: float
    north: float
    bimodal: bool
    amplitude_db: float | None
    vocal: bool = True


def advise(
    t: float,
    boat_en: tuple[float, float],
    heading_deg: float,
    beliefs: list[BeliefView],
    turn_deg: float,
    low_amplitude_db: float,
) -> dict[str, Any]:
    """Maneuver advice at time t (s) for a boat at ``boat_en`` heading ``heading_deg`` (compass)."""
    if not beliefs:
        return {"t": t, "action": "keep_heading", "heading_deg": _c(heading_deg), "belief": None, "reason": "no belief"}
    dist = [float(np.hypot(b.east - boat_en[0], b.north - boat_en[1])) for b in beliefs]
    k = int(np.argmin(dist))
    b = beliefs[k]
    brg = _c(np.degrees(np.arctan2(b.east - boat_en[0], b.north - boat_en[1])))
    base = {"t": t, "belief": b.id, "range_m": round(dist[k], 1), "bearing_deg": round(brg, 2)}
    if b.amplitude_db is not None and b.amplitude_db < low_amplitude_db:
        return {**base, "action": "follow_bearing", "heading_deg": round(brg, 2), "reason": "amplitude below threshold"}
    if b.bimodal and b.vocal:
        rel = (brg - heading_deg + 180.0) % 360.0 - 180.0
        new = _c(heading_deg + (turn_deg if rel >= 0.0 else -turn_deg))
        return {**base, "action": "turn", "heading_deg": round(new, 2), "reason": "left/right unresolved"}
    reason = (
        "left/right unresolved, but the group is silent (a turn separates nothing until it clicks)"
        if b.bimodal
        else "resolved"
    )
    return {**base, "action": "keep_heading", "heading_deg": round(_c(heading_deg), 2), "reason": reason}


def _c(deg: float) -> float:
    c = float(deg) % 360.0
    return 0.0 if c >= 360.0 else c


def heading_changed(headings: list[tuple[float, float]], t: float, window_s: float, threshold_deg: float) -> bool:
    """True when the array heading changed by more than ``threshold_deg`` within the last ``window_s`` seconds.

    ``headings``: (t, compass deg) samples, oldest first.
    """
    recent = [h for (tt, h) in headings if t - window_s <= tt <= t]
    if len(recent) < 2:
        return False
    ref = recent[0]
    return any(abs((h - ref + 180.0) % 360.0 - 180.0) > threshold_deg for h in recent[1:])


def mirror_to_eliminate(predicted_axis_deg: dict[int, float], cluster_axis_deg: float, gate_deg: float) -> int | None:
    """The candidate label that no longer fits a cluster matched to its belief (after a turn), or None.

    One candidate must fit (within the gate) and the other miss by more than twice the gate.
    """
    if len(predicted_axis_deg) != 2:
        return None
    (la, pa), (lb, pb) = predicted_axis_deg.items()
    ea, eb = abs(pa - cluster_axis_deg), abs(pb - cluster_axis_deg)
    if ea <= gate_deg and eb > 2.0 * gate_deg:
        return lb
    if eb <= gate_deg and ea > 2.0 * gate_deg:
        return la
    return None


def amplitudes_agree(cluster_db: float | None, belief_db: float | None, scale_db: float) -> bool:
    """True when both levels are known and differ by less than ``scale_db``."""
    return cluster_db is not None and belief_db is not None and abs(cluster_db - belief_db) < scale_db
