"""Start `rendezvous sim-vehicle` as a separate process for integration tests (ports 14660-14699)."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]


def console_script() -> list[str]:
    """The installed console script next to this interpreter (the venv's .venv/bin/rendezvous)."""
    script = Path(sys.executable).parent / "rendezvous"
    if not script.exists():
        script = REPO / ".venv" / "bin" / "rendezvous"
    return [str(script)]


class SimVehicleProcess:
    """A running sim-vehicle; `control(...)` writes one JSON control line to its stdin."""

    def __init__(self, proc: subprocess.Popen[str]) -> None:
        self.proc = proc

    def control(self, **cmd: Any) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(cmd) + "\n")
        self.proc.stdin.flush()


@contextmanager
def sim_vehicle(personality: str, port: int, *extra: str) -> Iterator[SimVehicleProcess]:
    """Run `rendezvous sim-vehicle --personality P --connect udpout:127.0.0.1:PORT --control-stdin EXTRA...`."""
    cmd = [
        *console_script(),
        "sim-vehicle",
        "--personality",
        personality,
        "--connect",
        f"udpout:127.0.0.1:{port}",
        "--control-stdin",
        *extra,
    ]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith(f"sim-vehicle {personality} on"), (line, proc.stderr.read() if proc.stderr else "")
        yield SimVehicleProcess(proc)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
