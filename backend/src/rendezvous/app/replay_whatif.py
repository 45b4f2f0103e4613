"""What-if replay: an encounter's recorded inputs re-run through fresh consumers built with other settings.

Same code path as the live server's rebuild: every logged event that is not a consumer output goes, in seq order,
through `Pipeline(MemoryLog(keep=False), build_consumers(settings, seed))`; the belief snapshots, status changes,
advice and proposals it emits are kept (snapshots as compact JSON) so the console can show them beside the
recorded ones. Bounded: inputs per run, wall time per run (a run stopped early says `truncated`), runs queued,
settings that make a run heavy, and the bytes the cache of finished runs may hold.

The recorded UAV flight is an input: a what-if planner proposes what it would have done given the vehicle as it
actually flew (the flight itself is not re-simulated).
"""

from __future__ import annotations

import bisect
import hashlib
import json
import logging
import queue
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError

from rendezvous.app.consumers import build_consumers
from rendezvous.app.pipeline import MemoryLog, Pipeline
from rendezvous.app.pipeline_types import StoredEvent
from rendezvous.app.replay_timeline import MARK_TYPES, marks

log = logging.getLogger(__name__)

SECTIONS = ("estimator", "dive_model", "planner")
MAX_INPUTS = 300_000
MAX_WALL_S = 90.0
MAX_QUEUED = 2
CACHE_BYTES = 96_000_000
#: (section, field) -> largest value a what-if may use (the live bounds allow more than a shared server should run)
HEAVY_CAPS: dict[tuple[str, str], float] = {
    ("estimator", "n_particles"): 20_000,
    ("estimator", "display_particles"): 500,
    ("planner", "n_particles"): 5_000,
    ("planner", "min_group_particles"): 5_000,
}


class WhatIfError(ValueError):
    """Settings a what-if cannot run with (the route answers 422 with this message)."""


class WhatIfBusy(RuntimeError):
    """Too many what-if runs queued (the route answers 429)."""


def effective_settings(base: Any, overrides: dict[str, dict[str, Any]]) -> Any:
    """The server's settings with some estimator / dive_model / planner fields changed, validated (WhatIfError)."""
    bad = sorted(set(overrides) - set(SECTIONS))
    if bad:
        raise WhatIfError(f"only {', '.join(SECTIONS)} settings can change in a what-if, not: {', '.join(bad)}")
    data = base.model_dump()
    for section, values in overrides.items():
        known = data[section]
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise WhatIfError(f"unknown {section} setting(s): {', '.join(unknown)}")
        for key, value in values.items():
            cap = HEAVY_CAPS.get((section, key))
            if cap is not None and isinstance(value, (int, float)) and value > cap:
                raise WhatIfError(f"{section}.{key} = {value} is more than a what-if may use ({cap:g})")
        data[section] = {**known, **values}
    try:
        return type(base).model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(x) for x in first["loc"])
        raise WhatIfError(f"bad setting {where}: {first['msg']} (got {first.get('input')!r})") from None


def settings_key(settings: Any) -> dict[str, Any]:
    """The parts of the settings a what-if result depends on."""
    dumped = settings.model_dump(mode="json")
    return {**{s: dumped[s] for s in SECTIONS}, "safety_reserve_s": dumped["safety"]["reserve_s"]}


def run_key(encounter: str, upto_seq: int, settings: Any, seed: int, planner: bool, t_to: float | None) -> str:
    doc = {"e": encounter, "seq": upto_seq, "s": settings_key(settings), "seed": seed, "p": planner, "t_to": t_to}
    return "w" + hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:20]


@dataclass
class WhatIfRun:
    """One what-if run: its request, progress and (when done) its outputs."""

    id: str
    encounter: str
    upto_seq: int
    settings: Any
    seed: int
    planner: bool
    t_to: float | None
    changed: dict[str, dict[str, Any]]
    status: str = "queued"  # queued | running | done | failed
    events_total: int = 0
    events_seen: int = 0
    inputs_done: int = 0
    truncated: str | None = None
    error: str | None = None
    wall_s: float = 0.0
    t_last: float | None = None
    snap_t: list[float] = field(default_factory=list)
    snap_json: list[str] = field(default_factory=list)
    derived: list[StoredEvent] = field(default_factory=list)
    nbytes: int = 0

    def summary(self) -> dict[str, Any]:
        found, cut = marks(self.derived)
        proposals = sum(1 for e in self.derived if e.type == "proposal")
        created = len({e.payload.get("id") for e in self.derived if e.type == "belief_status"})
        return {
            "id": self.id,
            "encounter": self.encounter,
            "status": self.status,
            "error": self.error,
            "changed": self.changed,
            "seed": self.seed,
            "planner": self.planner,
            "upto_seq": self.upto_seq,
            "t_to": self.t_to,
            "inputs_done": self.inputs_done,
            "progress": 1.0
            if self.status == "done"
            else round(min(1.0, self.events_seen / max(1, self.events_total)), 4),
            "truncated": self.truncated,
            "wall_s": round(self.wall_s, 3),
            "t_last": self.t_last,
            "snapshots": [[t, i + 1] for i, t in enumerate(self.snap_t)],
            "marks": found,
            "marks_truncated": cut,
            "counts": {"snapshots": len(self.snap_t), "beliefs": created, "proposals": proposals},
        }

    def belief_at(self, t: float) -> str | None:
        """The JSON text of {seq, t, snapshot} for the snapshot in force at t (None before the first)."""
        i = bisect.bisect_right(self.snap_t, t) - 1
        if i < 0:
            return None
        return f'{{"seq":{i + 1},"t":{json.dumps(self.snap_t[i])},"snapshot":{self.snap_json[i]}}}'


def compute(run: WhatIfRun, events: Callable[[], Iterator[StoredEvent]], max_wall_s: float = MAX_WALL_S) -> None:
    """Feed the recorded inputs through fresh consumers; fills `run` (single thread: the worker's)."""
    consumers = build_consumers(run.settings, run.seed)
    derived_types = frozenset().union(*(c.emits for c in consumers))
    if not run.planner:
        consumers = [c for c in consumers if c.name != "planner"]
    pipe = Pipeline(MemoryLog(keep=False), consumers, encounter=f"whatif:{run.encounter}")
    start = time.monotonic()
    run.status = "running"
    for ev in events():
        run.events_seen += 1
        if ev.seq > run.upto_seq or (run.t_to is not None and ev.t > run.t_to):
            break
        if ev.type in derived_types:
            continue
        if run.inputs_done >= MAX_INPUTS:
            run.truncated = f"stopped after {MAX_INPUTS} inputs"
            break
        if time.monotonic() - start > max_wall_s:
            run.truncated = f"stopped after {max_wall_s:g} s of computing (at t={ev.t:.0f})"
            break
        for out in pipe.submit(ev.type, ev.t, ev.payload):
            if out.type == "belief_snapshot":
                text = json.dumps(out.payload, separators=(",", ":"))
                run.snap_json.append(text)  # before its time: a reader bisecting snap_t finds the text
                run.snap_t.append(out.t)
                run.nbytes += len(text)
            elif out.type in MARK_TYPES and out.type in derived_types:
                run.derived.append(out)
                run.nbytes += 300
        run.inputs_done += 1
        run.t_last = ev.t
    run.wall_s = time.monotonic() - start
    run.status = "done"


class WhatIfDesk:
    """Queued what-if runs on one daemon worker thread, and an LRU cache of finished ones (by run key)."""

    def __init__(self, store: Any, max_wall_s: float = MAX_WALL_S, cache_bytes: int = CACHE_BYTES) -> None:
        self.store = store
        self.max_wall_s = max_wall_s
        self.cache_bytes = cache_bytes
        self.runs: OrderedDict[str, WhatIfRun] = OrderedDict()
        self._lock = threading.Lock()
        self._queue: queue.Queue[WhatIfRun] = queue.Queue()
        self._worker: threading.Thread | None = None

    def submit(self, run: WhatIfRun) -> WhatIfRun:
        """The run with this key (cached, queued or running), else `run` queued; WhatIfBusy when the queue is full."""
        with self._lock:
            found = self.runs.get(run.id)
            if found is not None and found.status != "failed":
                self.runs.move_to_end(run.id)
                return found
            pending = sum(1 for r in self.runs.values() if r.status in ("queued", "running"))
            if pending >= MAX_QUEUED:
                raise WhatIfBusy(f"{pending} what-if runs are already queued or running: try again when they finish")
            run.events_total = self._count_events(run)
            self.runs[run.id] = run
            if self._worker is None or not self._worker.is_alive():
                self._worker = threading.Thread(target=self._work, name="what-if", daemon=True)
                self._worker.start()
            self._queue.put(run)
            return run

    def get(self, run_id: str) -> WhatIfRun | None:
        with self._lock:
            return self.runs.get(run_id)

    def _count_events(self, run: WhatIfRun) -> int:
        for enc in self.store.list_encounters():
            if enc["name"] == run.encounter:
                return int(enc["events"] or 0)
        return 0

    def _events(self, encounter: str) -> Iterator[StoredEvent]:
        yield from self.store.iter_encounter(encounter, page=2000)

    def _work(self) -> None:
        while True:
            run = self._queue.get()
            try:
                compute(run, lambda r=run: self._events(r.encounter), self.max_wall_s)  # type: ignore[misc]
            except Exception as err:  # a consumer failing on odd input must not kill the worker
                log.exception("what-if %s failed", run.id)
                run.status = "failed"
                run.error = f"the what-if stopped: {type(err).__name__}: {err}"[:300]
            self._evict()

    def _evict(self) -> None:
        with self._lock:
            total = sum(r.nbytes for r in self.runs.values())
            for rid in list(self.runs):
                if total <= self.cache_bytes:
                    break
                r = self.runs[rid]
                if r.status in ("done", "failed"):
                    total -= r.nbytes
                    del self.runs[rid]
