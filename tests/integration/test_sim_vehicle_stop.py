"""`rendezvous sim-vehicle` ends on SIGTERM however many arrive: the demo sends one with terminate() and Linux
another when the demo dies (PR_SET_PDEATHSIG). The handler used to call threading.Event.set(); a second signal run
while the first held the event's lock deadlocked it, and the vehicle outlived its demo (an orphan found after a test
run, its gdb backtrace blocked on that lock inside the signal handler). The race is microseconds wide and cannot be
forced from outside, so the process test below is a guard of the shutdown path; the unit test pins the handler's
property: it stores a flag and nothing else, so running it again while it runs cannot block."""

from __future__ import annotations

import signal
import subprocess
import threading

from tests.integration.sim_vehicle_process import sim_vehicle

from rendezvous.commands.sim_vehicle import SignalStop


def test_the_stop_handler_is_a_flag_and_ends_the_loop() -> None:
    stop = SignalStop()
    assert not stop.is_set()
    stop.on_signal(signal.SIGTERM, None)
    stop.on_signal(signal.SIGTERM, None)  # again, as if delivered while the first ran
    assert stop.is_set()
    assert not any(isinstance(v, type(threading.Lock())) for v in vars(stop).values()), "no lock to hold"


def test_two_sigterms_and_a_burst_end_the_process_at_once() -> None:
    for n in (2, 50):
        with sim_vehicle("arducopter", 14698) as v:
            for _ in range(n):
                v.proc.send_signal(signal.SIGTERM)
            try:
                code = v.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                raise AssertionError(f"sim-vehicle still running 10 s after {n} SIGTERMs") from None
            assert code == 0, f"exit {code} after {n} SIGTERMs"
