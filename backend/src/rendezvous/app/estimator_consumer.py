"""The estimator as a pipeline consumer (live server, replay, `rendezvous track`, `rendezvous simulate`).

Handles ``acoustic_aoa_batch``, ``boat_fix``, ``vhf_aoa``, ``vhf_pulse`` (mast: surfacing cue), ``last_seen_diving``
and ``clock`` events; emits a
``belief_snapshot`` after every batch, clock tick, VHF bearing and sighting (payload: one `rendezvous track` line
plus display extras, documented in docs/estimator.md), a ``belief_status`` at every status change, and a
``maneuver_advice`` every maneuver interval. Deterministic for a given seed: time comes from the events only.
The surfacing status uses the dive model of core/dive_model.py (`SurfacingOdds`) unless another is passed in.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from rendezvous.app.pipeline_types import Emission, StoredEvent
from rendezvous.core.dive_model import SurfacingOdds
from rendezvous.core.estimator import Estimator
from rendezvous.core.estimator_params import EstimatorParams
from rendezvous.core.surfacing import DiveModel

_TRIGGERS = frozenset({"acoustic_aoa_batch", "vhf_aoa", "vhf_pulse", "last_seen_diving", "clock"})


def _num(x: Any) -> float:
    """A finite float, else ValueError (the log may hold raw inputs; NaN must never reach the particles)."""
    v = float(x)
    if not math.isfinite(v):
        raise ValueError("not finite")
    return v


def _opt(x: Any) -> float | None:
    return None if x is None else _num(x)


class EstimatorConsumer:
    """Pipeline consumer wrapping one `Estimator`."""

    name = "estimator"
    emits = frozenset({"belief_snapshot", "belief_status", "maneuver_advice"})

    def __init__(
        self, params: EstimatorParams | None = None, seed: int = 0, dive_model: DiveModel | None = None
    ) -> None:
        self.params = params or EstimatorParams()
        dive: DiveModel = dive_model if dive_model is not None else SurfacingOdds()
        self.estimator = Estimator(self.params, np.random.default_rng(seed), dive)
        self._latest: dict[str, Any] = {"t": None, "beliefs": [], "clusters": []}
        self.rejected = 0

    def handle(self, event: StoredEvent) -> list[Emission]:
        if event.type == "boat_fix":
            try:
                p = event.payload
                self.estimator.on_boat_fix(_num(event.t), _num(p["lon"]), _num(p["lat"]))
            except (KeyError, TypeError, ValueError):
                self.rejected += 1
            return []
        if event.type not in _TRIGGERS:
            return []
        try:
            call = self._parse(event)
        except (KeyError, TypeError, ValueError):
            self.rejected += 1
            return []
        # only the parsing above is guarded: an error inside the estimator is a bug, and must not pass for bad input
        # (the live runtime logs it with its traceback and keeps serving)
        derived = call()
        t = float(event.t)
        if event.type == "vhf_pulse" and not derived:
            return []  # pulses come ~1 per second: a snapshot only when one changed a status
        out = [Emission(ty, float(p["t"]), p) for ty, p in derived]
        snap = self.estimator.snapshot(t)
        self._latest = snap
        out.append(Emission("belief_snapshot", t, snap))
        advice = self.estimator.advice_due(t)
        if advice is not None:
            out.append(Emission("maneuver_advice", t, advice))
        return out

    def _parse(self, event: StoredEvent) -> Callable[[], list[tuple[str, dict[str, Any]]]]:
        """The estimator call an event asks for, its arguments parsed (KeyError, TypeError, ValueError: bad input)."""
        p = event.payload
        t = _num(event.t)
        est = self.estimator
        if event.type == "acoustic_aoa_batch":
            arr = p["array"]
            dets = [
                (_num(d["t"]), _num(d["angle_deg"]), _opt(d.get("std_deg")), _opt(d.get("amplitude_db")))
                for d in p["detections"]
            ]
            return partial(est.on_batch, t, _num(arr["lon"]), _num(arr["lat"]), _num(arr["heading_deg"]), dets)
        if event.type == "vhf_aoa":
            std = _num(p["std_deg"])
            if std <= 0.0:
                raise ValueError("std must be positive")
            freq = _opt(p.get("freq_mhz"))
            return partial(est.on_vhf, t, _num(p["lon"]), _num(p["lat"]), _num(p["bearing_deg"]), std, freq)
        if event.type == "vhf_pulse":
            if p.get("receiver") != "mast":
                return partial(est.on_clock, t)  # UAV payload pulses come with their bearing (vhf_aoa)
            return partial(est.on_tag_pulse, t, _num(p["freq_mhz"]))
        if event.type == "last_seen_diving":
            rng, sd = _num(p["range_m"]), _num(p.get("range_sd_frac", 0.25))
            if rng <= 0.0 or sd <= 0.0:
                raise ValueError("range and its spread must be positive")
            return partial(
                est.on_last_seen,
                t,
                _num(p["boat_lon"]),
                _num(p["boat_lat"]),
                rng,
                _num(p["bearing_deg"]),
                sd,
                _num(p.get("bearing_sd_deg", 10.0)),
            )
        return partial(est.on_clock, t)

    def view(self) -> dict[str, Any]:
        """The latest belief snapshot (same shape as a `rendezvous track` line, plus display extras)."""
        return self._latest
