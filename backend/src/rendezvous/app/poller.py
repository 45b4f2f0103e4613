"""A daemon thread that looks at something every few seconds of event time (the home follower, the reserve guard)."""

from __future__ import annotations

import logging
import threading
from typing import Any, Self

log = logging.getLogger(__name__)


class EventTimePoller:
    """Calls `step()` every `every_s` seconds of event time until `stop()`; an exception is logged, not fatal.

    Event time: wall seconds divided by the clock's `speed` (a replay or demo at 20x looks 20 times as often), so
    what is watched moves as far between two looks at any speed."""

    every_s = 1.0
    name = "poller"

    def __init__(self, runtime: Any) -> None:
        self.runtime = runtime
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)

    def poll_s(self) -> float:
        """Wall seconds between two looks."""
        return self.every_s / max(float(getattr(self.runtime.clock, "speed", 1.0)), 1.0)

    def start(self) -> Self:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def step(self) -> Any:
        raise NotImplementedError

    def _run(self) -> None:
        while not self._stop.wait(self.poll_s()):
            try:
                self.step()
            except Exception:
                log.exception("%s step failed", self.name)
