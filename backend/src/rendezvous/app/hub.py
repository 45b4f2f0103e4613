"""Websocket fan-out: one snapshot on connect, then every event, with bounded per-client queues.

Runs on the asyncio loop. A `belief_snapshot` event's message also carries the
view's `dive_clocks` (derived, not logged). Events arrive from the dispatcher thread through
`publish_threadsafe`; each is folded into the `LiveView`, serialised once and
put on every client's queue. Messages carry the hub's publication sequence
`seq` (monotonic in delivery order). A client whose queue overflows is not
waited for: its queue is cleared and it gets a fresh snapshot instead. A client
that reconnects with `since_seq` gets the missed messages from a replay buffer
when they are all still there, else a snapshot.
"""

from __future__ import annotations

import asyncio
import json
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from rendezvous.app.live_view import LiveView
from rendezvous.app.pipeline_types import StoredEvent


@dataclass(eq=False)
class Client:
    role: str
    queue: asyncio.Queue[str]
    needs_snapshot: bool = False
    dropped: int = 0
    wake: asyncio.Event = field(default_factory=asyncio.Event)


class Hub:
    def __init__(
        self,
        view: LiveView,
        health: Callable[[], dict[str, Any]],
        client_queue: int = 256,
        replay_buffer: int = 5000,
        clock: Callable[[], float] = time.time,
    ) -> None:
        self.view = view
        self.health = health
        self.client_queue = client_queue
        self.clock = clock
        self.seq = 0
        self.clients: set[Client] = set()
        self._buffer: deque[tuple[int, str]] = deque(maxlen=replay_buffer)
        self.loop: asyncio.AbstractEventLoop | None = None

    def bind(self, loop: asyncio.AbstractEventLoop) -> None:
        self.loop = loop

    # ---------------------------------------------------------- publishing

    def publish_threadsafe(self, ev: StoredEvent) -> None:
        """Called from any thread: deliver `ev` on the hub's loop (or inline when no loop is bound)."""
        if self.loop is None or self.loop.is_closed():
            self.publish(ev)
        else:
            self.loop.call_soon_threadsafe(self.publish, ev)

    def publish(self, ev: StoredEvent) -> None:
        """Fold the event into the view and fan it out (loop thread)."""
        self.view.apply(ev)
        self.seq += 1
        msg = {
            "type": "event",
            "seq": self.seq,
            "server_time": self.clock(),
            "event": {"seq": ev.seq, "type": ev.type, "t": ev.t, "payload": ev.payload},
        }
        if ev.type == "belief_snapshot":
            msg["dive_clocks"] = self.view.dive_clocks()  # derived for display (app/dive_clock.py)
        text = json.dumps(msg, separators=(",", ":"))
        self._buffer.append((self.seq, text))
        for c in self.clients:
            self._offer(c, text)

    def heartbeat(self) -> None:
        text = json.dumps({"type": "heartbeat", "seq": self.seq, "server_time": self.clock()})
        for c in self.clients:
            self._offer(c, text)

    def _offer(self, c: Client, text: str) -> None:
        if c.needs_snapshot:
            return
        try:
            c.queue.put_nowait(text)
        except asyncio.QueueFull:
            c.dropped += 1
            c.needs_snapshot = True
            while not c.queue.empty():
                c.queue.get_nowait()
            c.wake.set()

    # ---------------------------------------------------------- clients

    def snapshot_text(self) -> str:
        return json.dumps(
            {
                "type": "snapshot",
                "seq": self.seq,
                "server_time": self.clock(),
                "state": self.view.snapshot_state(self.health()),
            },
            separators=(",", ":"),
        )

    def connect(self, role: str, since_seq: int | None = None) -> tuple[Client, list[str]]:
        """Register a client; returns it and the first messages to send (snapshot or missed events)."""
        c = Client(role=role, queue=asyncio.Queue(maxsize=self.client_queue))
        first: list[str]
        oldest = self._buffer[0][0] if self._buffer else self.seq + 1
        if since_seq is not None and 0 <= since_seq <= self.seq and (since_seq >= oldest - 1 or since_seq == self.seq):
            first = [text for s, text in self._buffer if s > since_seq]
        else:
            first = [self.snapshot_text()]
        self.clients.add(c)
        return c, first

    def disconnect(self, c: Client) -> None:
        self.clients.discard(c)

    async def next_message(self, c: Client) -> str:
        """The next text for this client: a snapshot after an overflow, else its queued message."""
        while True:
            if c.needs_snapshot:
                c.needs_snapshot = False
                c.wake.clear()
                return self.snapshot_text()
            if not c.queue.empty():
                return c.queue.get_nowait()
            get = asyncio.ensure_future(c.queue.get())
            wake = asyncio.ensure_future(c.wake.wait())
            try:
                done, _ = await asyncio.wait({get, wake}, return_when=asyncio.FIRST_COMPLETED)
            finally:
                for fut in (get, wake):
                    if not fut.done():
                        fut.cancel()
            if get in done and not get.cancelled() and not c.needs_snapshot:
                return get.result()
