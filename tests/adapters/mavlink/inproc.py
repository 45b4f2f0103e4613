"""An in-process simulated vehicle on a thread, for adapter tests (the integration tests use a real process)."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

from rendezvous.sim.vehicle import SimVehicle, VehicleConfig
from rendezvous.sim.vehicle_link import Faults, VehicleLink


@contextmanager
def vehicle_thread(
    port: int, personality: str = "arducopter", time_scale: float = 1.0, faults: Faults | None = None, **config: object
) -> Iterator[VehicleLink]:
    """Serve a SimVehicle on udpout:127.0.0.1:PORT from a thread; yields the link (post() to inject faults)."""
    cfg = VehicleConfig(personality=personality, **config)  # type: ignore[arg-type]
    wall0 = time.monotonic()
    link = VehicleLink(
        SimVehicle(cfg),
        f"udpout:127.0.0.1:{port}",
        faults or Faults(),
        clock=lambda: (time.monotonic() - wall0) * time_scale,
    )
    stop = threading.Event()
    thread = threading.Thread(target=link.run, args=(stop,), daemon=True)
    thread.start()
    try:
        yield link
    finally:
        stop.set()
        thread.join(timeout=2.0)
        link.close()


def on_loop(link: VehicleLink, timeout_s: float = 2.0) -> None:
    """Wait until the vehicle loop has run once more (so posted actions took effect)."""
    done = threading.Event()
    link.post(lambda _lk: done.set())
    assert done.wait(timeout_s)
