"""`rendezvous serve`: the console server on the boat LAN (or localhost)."""

from __future__ import annotations

import argparse
import socket
import sys
from pathlib import Path
from typing import Any

import uvicorn

from rendezvous.app.auth import Tokens
from rendezvous.app.checkpoint import CheckPoint
from rendezvous.app.clock import Clock
from rendezvous.app.consumers import build_consumers
from rendezvous.app.reserve_guard import ReserveGuard
from rendezvous.app.runtime import Runtime
from rendezvous.app.server import create_app, describe_tokens
from rendezvous.app.settings import load_settings
from rendezvous.app.uav_link import HomeFollower, open_bridge
from rendezvous.errors import InputError

NAME = "serve"
HELP = "Run the console server: ingest, estimator, planner, UAV link, websocket and REST API."


LIVE_ENCOUNTER_HELP = "encounter name (default: live-<UTC date>, resumed after a restart)"
REPLAYED_ENCOUNTER_HELP = (
    "encounter name (default: a new one at each start); an existing one is resumed where its replay stopped"
)


def add_server_arguments(p: argparse.ArgumentParser, encounter_help: str = LIVE_ENCOUNTER_HELP) -> None:
    """Flags shared by serve, demo and replay (contracts.md)."""
    p.add_argument("--host", help="bind address (default 127.0.0.1; the boat LAN must be chosen explicitly)")
    p.add_argument("--port", type=int, help="HTTP port (default 8000)")
    p.add_argument("--data-dir", type=Path, help="SQLite database and recordings (default ./var)")
    p.add_argument("--config", type=Path, help="site TOML file (see config/default.toml)")
    p.add_argument("--acoustic-udp-port", type=int, help="UDP port for acoustic AOA batches (default 5010, 0 = off)")
    p.add_argument("--mavlink", help="pymavlink URL of the UAV (udpin:0.0.0.0:14550, tcp:host:port, serial device)")
    p.add_argument("--encounter", help=encounter_help)
    p.add_argument("--seed", type=int, default=0, help="seed of the estimator and planner (default 0)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_server_arguments(p)


def settings_from_args(args: argparse.Namespace, extra: dict[str, Any] | None = None) -> Any:
    server: dict[str, Any] = {}
    for flag, key in (
        ("host", "host"),
        ("port", "port"),
        ("data_dir", "data_dir"),
        ("acoustic_udp_port", "acoustic_udp_port"),
    ):
        value = getattr(args, flag, None)
        if value is not None:
            server[key] = value
    over: dict[str, Any] = {"server": server}
    if getattr(args, "mavlink", None):
        over["mavlink"] = {"url": args.mavlink}
    for section, values in (extra or {}).items():
        over[section] = {**over.get(section, {}), **values}
    return load_settings(args.config, over)


def _tune_gil() -> None:
    """Shorter GIL switch interval: the loop, writer and dispatcher threads hand over sooner."""
    sys.setswitchinterval(0.001)


def check_ports(settings: Any) -> None:
    """Fail early, in one line, when a configured port is taken (instead of a start-up traceback)."""
    cfg = settings.server
    wanted = [(cfg.host, cfg.port, socket.SOCK_STREAM, "tcp")] + [
        (cfg.udp_host, p, socket.SOCK_DGRAM, "udp")
        for p in (cfg.acoustic_udp_port, cfg.vhf_udp_port, cfg.nmea_udp_port)
        if p
    ]
    for host, port, kind, proto in wanted:
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        with socket.socket(family, kind) as s:
            if kind == socket.SOCK_STREAM:
                s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind((host, port))
            except OSError as err:
                raise InputError(f"cannot bind {host}:{port}/{proto}: {err.strerror}") from err


def serve(
    settings: Any,
    encounter: str | None,
    seed: int,
    clock: Clock | None = None,
    encounter_kind: str = "live",
    ticks: bool = True,
    on_started: Any = None,
) -> int:
    """Build the runtime and app and run uvicorn until interrupted."""
    check_ports(settings)
    _tune_gil()
    consumers = build_consumers(settings, seed)
    runtime = Runtime(settings, consumers, clock=clock, encounter=encounter, encounter_kind=encounter_kind, ticks=ticks)
    tokens = Tokens.from_settings(settings.auth)
    bridge = open_bridge(runtime)
    checkpoint = CheckPoint(runtime, bridge)
    follower = HomeFollower(runtime, bridge).start() if bridge is not None else None
    guard = None
    if bridge is not None and settings.safety.auto_return:
        guard = ReserveGuard(runtime, checkpoint, settings.safety.auto_return_lead_s).start()
    app = create_app(runtime, tokens, checkpoint, on_started=on_started)
    url = f"http://{settings.server.host}:{settings.server.port}"
    print(describe_tokens(tokens, url), flush=True)
    config = uvicorn.Config(
        app,
        host=settings.server.host,
        port=settings.server.port,
        log_level="warning",
        ws="websockets-sansio",
        loop="uvloop",
        http="httptools",
        proxy_headers=False,  # served directly on the boat LAN, no proxy in front; a per-request cost spared
    )
    try:
        uvicorn.Server(config).run()
    finally:
        if guard is not None:
            guard.stop()
        if follower is not None:
            follower.stop()
        if bridge is not None:
            bridge.close()
        runtime.stop()
    return 0


def run(args: argparse.Namespace) -> int:
    settings = settings_from_args(args)
    if settings.server.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"note: binding {settings.server.host}: the console is reachable from the network", file=sys.stderr)
    return serve(settings, args.encounter, args.seed)
