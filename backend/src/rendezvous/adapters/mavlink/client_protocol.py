"""The MAVLink command protocol of the ground-station client: COMMAND_LONG / COMMAND_INT, ACK, retries.

Split from `client` to keep modules small; `GroundStation` inherits it.
"""

from __future__ import annotations

import math
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from rendezvous.adapters.mavlink.client_state import VehicleView

MAV_RESULT = {
    0: "ACCEPTED",
    1: "TEMPORARILY_REJECTED",
    2: "DENIED",
    3: "UNSUPPORTED",
    4: "FAILED",
    5: "IN_PROGRESS",
    6: "CANCELLED",
}
Stage = Literal["sent", "acked", "denied", "timeout", "failed"]


@dataclass(frozen=True)
class StepEvent:
    """One send or one outcome of one MAVLink command inside a flight command."""

    step: str
    command: int
    stage: Stage
    attempt: int
    reason: str | None = None


@dataclass(frozen=True)
class AckResult:
    """Outcome of a command: stage acked/denied/timeout/failed, MAV_RESULT if an ACK came, a reason otherwise."""

    ok: bool
    stage: Stage
    reason: str | None = None
    attempts: int = 0
    result: int | None = None
    steps: tuple[StepEvent, ...] = field(default_factory=tuple)


StepCallback = Callable[[StepEvent], None]


class CommandProtocol:
    """Send commands and wait for their ACKs; the host class provides the link, the view and the locks."""

    target_system: int
    target_component: int
    ack_timeout_s: float
    retries: int
    clock: Callable[[], float]
    view: VehicleView
    _lock: threading.RLock
    _cmd_lock: threading.Lock
    _acks: dict[int, queue.Queue[Any]]
    _params: dict[str, queue.Queue[float]]
    _stop: threading.Event

    def send(self, build: Callable[[Any], None]) -> None:
        raise NotImplementedError

    def _statustext_since(self, t0: float) -> str | None:
        with self._lock:
            texts = [text for (t, sev, text) in self.view.statustexts if t >= t0 and sev <= 5]
        return "; ".join(texts[-2:]) if texts else None

    def command(
        self,
        command: int,
        params: tuple[float, ...],
        *,
        frame: int | None = None,
        step: str = "",
        done: Callable[[VehicleView], bool] | None = None,
        on_step: StepCallback | None = None,
    ) -> AckResult:
        """Send COMMAND_LONG (frame None) or COMMAND_INT (frame given; params 5/6 in degrees) and wait for the ACK.

        Retries `retries` times on silence; a refusal is not retried. `done(view)` says the effect is already
        visible, which settles a command whose ACK was lost (and a retry refused because it already happened).
        """
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        name = step or f"cmd{command}"
        events: list[StepEvent] = []

        def note(ev: StepEvent) -> None:
            events.append(ev)
            if on_step is not None:
                on_step(ev)

        with self._cmd_lock:
            q: queue.Queue[Any] = queue.Queue()
            self._acks[command] = q
            try:
                return self._attempts(command, p, frame, name, done, q, note, events)
            finally:
                self._acks.pop(command, None)

    def _attempts(
        self,
        command: int,
        p: list[float],
        frame: int | None,
        name: str,
        done: Callable[[VehicleView], bool] | None,
        q: queue.Queue[Any],
        note: Callable[[StepEvent], None],
        events: list[StepEvent],
    ) -> AckResult:
        t_first = self.clock()
        for attempt in range(1, self.retries + 2):
            if self._stop.is_set():
                return self._finish(
                    note, events, name, command, False, "failed", attempt - 1, None, f"{name}: ground station closed"
                )
            self._send_command(command, p, frame, attempt - 1)
            note(StepEvent(name, command, "sent", attempt))
            ack = self._wait_ack(q)
            if ack is None:
                if done is not None and self._holds(done):
                    return self._finish(
                        note, events, name, command, True, "acked", attempt, None, "ACK lost; vehicle state confirms it"
                    )
                continue
            result = int(ack.result)
            if result == 0:
                return self._finish(note, events, name, command, True, "acked", attempt, 0, None)
            if attempt > 1 and done is not None and self._holds(done):
                return self._finish(
                    note,
                    events,
                    name,
                    command,
                    True,
                    "acked",
                    attempt,
                    result,
                    "first ACK lost; vehicle state confirms it",
                )
            if ack is not None and self._statustext_since(t_first) is None:
                time.sleep(0.3)  # a refusal's STATUSTEXT may trail its ACK
            text = self._statustext_since(t_first)
            reason = f"{name}: {MAV_RESULT.get(result, result)}" + (f" ({text})" if text else "")
            stage: Stage = "denied" if result in (1, 2) else "failed"
            return self._finish(note, events, name, command, False, stage, attempt, result, reason)
        text = self._statustext_since(t_first)
        reason = f"{name}: no COMMAND_ACK after {self.retries + 1} attempts" + (f" ({text})" if text else "")
        return self._finish(note, events, name, command, False, "timeout", self.retries + 1, None, reason)

    def _finish(
        self,
        note: Callable[[StepEvent], None],
        events: list[StepEvent],
        name: str,
        command: int,
        ok: bool,
        stage: Stage,
        attempts: int,
        result: int | None,
        reason: str | None,
    ) -> AckResult:
        note(StepEvent(name, command, stage, attempts, reason))
        return AckResult(ok, stage, reason, attempts, result, tuple(events))

    def _holds(self, done: Callable[[VehicleView], bool]) -> bool:
        with self._lock:
            return bool(done(self.view))

    def _wait_ack(self, q: queue.Queue[Any]) -> Any:
        deadline = time.monotonic() + self.ack_timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or self._stop.is_set():
                return None
            try:
                ack = q.get(timeout=min(left, 0.1))
            except queue.Empty:
                continue
            if int(ack.result) == 5:  # IN_PROGRESS: the final ACK follows
                deadline = time.monotonic() + self.ack_timeout_s * 3
                continue
            return ack

    def _send_command(self, command: int, p: list[float], frame: int | None, confirmation: int) -> None:
        ts, tc = self.target_system, self.target_component
        if frame is None:
            self.send(lambda mav: mav.command_long_send(ts, tc, command, min(confirmation, 255), *p))
            return

        def deg(v: float) -> int:
            return 2**31 - 1 if math.isnan(v) else round(v * 1e7)

        self.send(
            lambda mav: mav.command_int_send(
                ts, tc, frame, command, 0, 0, p[0], p[1], p[2], p[3], deg(p[4]), deg(p[5]), p[6]
            )
        )

    def set_param(self, name: str, value: float, timeout_s: float | None = None) -> bool:
        """PARAM_SET with retries until the vehicle echoes PARAM_VALUE; False if it never does."""
        q: queue.Queue[float] = queue.Queue()
        self._params[name] = q
        try:
            for _ in range(self.retries + 1):
                self.send(
                    lambda mav: mav.param_set_send(
                        self.target_system, self.target_component, name.encode(), float(value), 9
                    )
                )
                try:
                    got = q.get(timeout=timeout_s or self.ack_timeout_s)
                except queue.Empty:
                    continue
                if abs(got - value) < 1e-3 * max(1.0, abs(value)):
                    return True
            return False
        finally:
            self._params.pop(name, None)
