"""`rendezvous replay`: serve the console while a stored encounter is fed through the live pipeline."""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator
from typing import Any

from rendezvous.adapters.store import EventStore
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.replay import ReplayClock, ReplaySource
from rendezvous.commands.serve import REPLAYED_ENCOUNTER_HELP, add_server_arguments, serve, settings_from_args
from rendezvous.contracts.events import OperatorAction
from rendezvous.errors import InputError

NAME = "replay"
HELP = "Replay a stored encounter through the live pipeline at N x speed, with the console served."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", metavar="ENCOUNTER", help="name of a stored encounter (see /api/v1/encounters)")
    p.add_argument("--speed", type=float, default=1.0, help="trace seconds per wall second (default 1)")
    p.add_argument("--skip-s", type=float, default=0.0, help="start this many trace seconds in")
    add_server_arguments(p, REPLAYED_ENCOUNTER_HELP)


def first_time(store: EventStore, encounter: str) -> float:
    try:
        first = store.query(encounter=encounter, limit=1)
    except KeyError as err:
        raise InputError(f"no stored encounter named {encounter!r}") from err
    if not first:
        raise InputError(f"encounter {encounter!r} is empty")
    return first[0].t


REPLAY_STARTED = "replay_started"
SENSOR_TYPES = ("acoustic_aoa_batch", "boat_fix", "vhf_pulse", "vhf_aoa", "last_seen_diving")


def resume_point(store: EventStore, encounter: str, source: str) -> tuple[float, float] | None:
    """Where a replay of `source` into `encounter` goes on after a stop or crash: (the encounter's last event time,
    the source time it had reached), from the `replay_started` record of the last start. None for a new or empty
    encounter; InputError for one that holds events but no replay of `source` (time would run backwards, or two
    recordings would mix in one encounter)."""
    info = next((e for e in store.list_encounters() if e["name"] == encounter), None)
    if info is None or not info["events"]:
        return None
    for ev in store.query(encounter=encounter, types=["operator_action"], limit=100_000, descending=True):
        d = ev.payload.get("detail") or {}
        if ev.payload.get("action") == REPLAY_STARTED and d.get("source") == source:
            # the source got as far as the latest sensor input fed (the server's own events, such as a simulated
            # UAV's telemetry, run up to the clock, a little ahead of it); the clock goes on from the last event
            fed = store.query(encounter=encounter, types=SENSOR_TYPES, limit=1, descending=True)
            t_last = float(info["t_max"])
            return t_last, (fed[0].t if fed else t_last) - (float(d["t"]) - float(d["source_t"]))
    raise InputError(
        f"encounter {encounter!r} holds {info['events']} events but no replay of {source!r}: "
        "resuming it would mix times and recordings; leave out --encounter for a new one"
    )


def replay_clock(speed: float, resume: tuple[float, float] | None) -> ReplayClock:
    """The live clock of a replay: from now, or, resuming (`resume_point`), from the encounter's last event."""
    return ReplayClock(time.time() if resume is None else resume[0], speed)


def start_replay(
    runtime: Any,
    source: str,
    speed: float,
    skip_s: float,
    clock: ReplayClock,
    resume: tuple[float, float] | None = None,
) -> ReplaySource:
    """Feed `source`'s input events from `skip_s` on (or, resuming, those after the source time `resume_point`
    had reached) into the runtime's live encounter, source time `t` becoming `t + clock.t0 - start`; the mapping
    is logged first (an `operator_action` "replay_started" by system) so a restart can go on where this one
    stopped."""
    after_t = None if resume is None else resume[1]
    if after_t is None:
        t0, anchor = first_time(runtime.store, source) + skip_s, clock.t0
        events: Iterator[StoredEvent] = (e for e in runtime.store.iter_encounter(source) if e.t >= t0)
    else:  # from now on: the clock ran on while the server rebuilt its state
        t0, anchor = after_t, clock.now()
        events = (e for e in runtime.store.iter_encounter(source) if e.t > t0)
    detail = {"source": source, "source_t": t0, "t": anchor, "speed": speed, "resumed": after_t is not None}
    runtime.ingest_blocking(OperatorAction(t=anchor, role="system", action=REPLAY_STARTED, detail=detail))
    feeder = ReplaySource(runtime, events, clock, t0, anchor)
    feeder.start()
    return feeder


def run(args: argparse.Namespace) -> int:
    if not (0.0 < args.speed <= 1000.0):
        raise InputError("--speed must be in (0, 1000]")
    settings = settings_from_args(args)
    probe = EventStore(settings.server.data_dir, settings.store.synchronous)
    try:
        first_time(probe, args.source)
    finally:
        probe.close()
    name = args.encounter or f"replay-{args.source}-{time.strftime('%Y%m%dT%H%M%S', time.gmtime())}"
    probe = EventStore(settings.server.data_dir, settings.store.synchronous)
    try:
        resume = resume_point(probe, name, args.source)
    finally:
        probe.close()
    clock = replay_clock(args.speed, resume)
    return serve(
        settings,
        name,
        args.seed,
        clock=clock,
        encounter_kind="replay",
        ticks=False,
        on_started=lambda rt: start_replay(rt, args.source, args.speed, args.skip_s, clock, resume),
    )
