"""Replaying a stored encounter into a live runtime, paced in trace time.

Inputs keep their spacing but are re-stamped onto the live clock: an event
at trace time t is logged with time T0 + (t - t_first), where T0 is the wall
clock when the replay started; the runtime's clock is a `ReplayClock` running
`speed` times faster than the wall so staleness and expiries stay consistent.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Iterable
from typing import Any

from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.contracts.events import OperatorAction

log = logging.getLogger(__name__)


class ReplayClock:
    """T0 + speed x (wall time since start): the live clock of a replayed encounter."""

    def __init__(self, t0: float, speed: float) -> None:
        self.t0 = t0
        self.speed = speed
        self._wall0 = time.monotonic()

    def now(self) -> float:
        return self.t0 + (time.monotonic() - self._wall0) * self.speed


def shift_times(obj: Any, dt: float) -> Any:
    """A copy of a payload with every field named `t` moved by dt seconds."""
    if isinstance(obj, dict):
        return {k: (v + dt if k == "t" and isinstance(v, (int, float)) else shift_times(v, dt)) for k, v in obj.items()}
    if isinstance(obj, list):
        return [shift_times(v, dt) for v in obj]
    return obj


class ReplaySource:
    """Feeds stored input events into a runtime at `speed` x real time on a background thread."""

    def __init__(
        self,
        runtime: Any,
        events: Iterable[StoredEvent],
        clock: ReplayClock,
        t_first: float,
        anchor_t: float | None = None,
    ) -> None:
        """Source time `t_first` becomes event time `anchor_t` (default: the clock's start)."""
        self.runtime = runtime
        self.events = events
        self.clock = clock
        self.dt = (clock.t0 if anchor_t is None else anchor_t) - t_first
        self.fed = 0
        self.done = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="replay", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def _run(self) -> None:
        try:
            for ev in self.events:
                if ev.type in self.runtime.derived_types:
                    continue
                t_new = ev.t + self.dt
                while not self._stop.is_set():
                    lag = (t_new - self.clock.now()) / self.clock.speed
                    if lag <= 0:
                        break
                    self._stop.wait(min(lag, 0.5))
                if self._stop.is_set():
                    return
                payload = shift_times(ev.payload, self.dt)
                self.runtime.store.append_async([(ev.type, t_new, payload)], self.runtime.encounter, notify=True)
                self.fed += 1
            # the recording is over: said in the log (the console's data only grows stale), once per run
            detail = {"fed": self.fed}
            self.runtime.ingest_blocking(
                OperatorAction(t=self.clock.now(), role="system", action="replay_finished", detail=detail)
            )
            log.warning("replay finished: %d events fed; the recording is over", self.fed)
        finally:
            self.done.set()
