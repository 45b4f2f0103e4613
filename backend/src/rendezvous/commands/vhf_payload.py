"""`rendezvous vhf-payload`: the Raspberry Pi VHF payload service (UAV or mast receiver).

IQ comes from a recording (`--replay EXPERIMENT_DIR`) or live from SoapySDR (optional dependency). Every
datagram sent over UDP to `--server HOST:PORT` (the stand-in for the Xbee link) is exactly one `VhfPulse` or
`VhfAoa` model of rendezvous.contracts.events serialised with model_dump_json(). `--receiver mast` sends
pulses only (the surfacing cue); `--receiver uav` also sends one bearing per capture window. Live UAV
bearings need the autopilot's yaw and position: `--mavlink URL` (ATTITUDE, LOCAL_POSITION_NED,
GLOBAL_POSITION_INT).
"""

from __future__ import annotations

import argparse
import socket
import sys
import threading
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import ValidationError

from rendezvous.adapters.vhf_capture import SoapyReader, load_experiment
from rendezvous.commands.vhf_aoa import config_from_args, process_experiment
from rendezvous.contracts.events import VhfAoa, VhfPulse
from rendezvous.core.vhf.capture import CaptureResult, GpsTrack, Orientation, VhfConfig, process_capture
from rendezvous.core.vhf.decimate import Decimator
from rendezvous.errors import InputError

NAME = "vhf-payload"
HELP = "VHF payload service: tag pulses (and UAV bearings) from SoapySDR or a recording, sent as UDP JSON"
Message = VhfPulse | VhfAoa
Receiver = Literal["uav", "mast"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add = parser.add_argument
    add("--receiver", choices=("uav", "mast"), default="uav", help="uav: pulses + bearings; mast: pulses only")
    add("--server", default="127.0.0.1:5011", metavar="HOST:PORT", help="where datagrams go (default 127.0.0.1:5011)")
    add("--replay", type=Path, metavar="EXPERIMENT_DIR", help="replay a recorded experiment folder instead of SDR")
    add("--speed", type=float, default=1.0, help="replay pace (1 = real time, 0 = as fast as possible)")
    add(
        "--keep-times",
        action="store_true",
        help="replay: keep the recording's timestamps (default: shift them so the replay starts now, as a live "
        "server expects)",
    )
    add("--source", default=None, help="source name in the datagrams (default vhf-uav / vhf-mast)")
    add("--freq-mhz", type=float, default=148.7, help="tag frequency (default 148.7)")
    add("--baseline-m", type=float, default=1.10, help="antenna separation (default 1.10)")
    add("--center-mhz", type=float, default=None, help="SDR centre frequency (default: tag frequency)")
    add("--band-hz", type=float, default=None, help="tag band half width in the baseband (default: whole band)")
    add("--yaw-lag-s", type=float, default=0.0, help="known latency of the yaw log behind the IQ, seconds")
    add("--sdr-args", default="", help="SoapySDR device arguments, e.g. driver=uhd")
    add("--sample-rate", type=float, default=71_428.0, help="SDR sample rate, Sa/s")
    add("--gain-db", type=float, default=40.0, help="SDR manual gain, dB")
    add("--decimate", type=int, default=32, help="low-pass decimation factor before processing")
    add("--window-s", type=float, default=None, help="live processing window (default 40 s uav, 5 s mast)")
    add("--mavlink", default=None, metavar="URL", help="live UAV mode: autopilot link for yaw and position")
    add("--max-windows", type=int, default=0, help="live mode: stop after N windows (0 = run until killed)")


def parse_server(text: str) -> tuple[str, int]:
    """'HOST:PORT' -> (host, port); InputError when malformed."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"--server must be HOST:PORT, got {text!r}")
    return host, int(port)


class Sender:
    """One UDP datagram per model."""

    def __init__(self, host: str, port: int) -> None:
        self.addr = (host, port)
        self.sent = 0
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def send(self, msg: Message) -> None:
        self._sock.sendto(msg.model_dump_json().encode("utf-8"), self.addr)
        self.sent += 1

    def close(self) -> None:
        self._sock.close()


def messages(res: CaptureResult, t_ref_s: float, cfg: VhfConfig, source: str, receiver: Receiver) -> list[Message]:
    """Pulse datagrams (time order) then, for a UAV with a bearing and a position, the bearing datagram."""
    out: list[Message] = []
    freq = cfg.freq_hz / 1e6
    for p in res.pulses.pulses:
        snr_db = float(np.clip(p.snr_db, -50, 150))
        out.append(VhfPulse(source=source, t=t_ref_s + p.t_start, freq_mhz=freq, snr_db=snr_db,
                            duration_s=float(np.clip(p.duration_s, 1e-3, 5.0)), receiver=receiver))  # fmt: skip
    b = res.bearing
    if receiver == "uav" and b is not None and res.pulses.pulses and res.lat is not None and res.lon is not None:
        snr = res.pulses.snr_db
        out.append(VhfAoa(source=source, t=t_ref_s + float(res.timebase.t[-1]), freq_mhz=freq, lat=res.lat,
                          lon=res.lon, bearing_deg=b.bearing_deg % 360.0, std_deg=float(np.clip(b.std_deg, 0.1, 180.0)),
                          snr_db=None if snr is None else float(np.clip(snr, -50, 150)),
                          pulses=len(res.pulses.pulses)))  # fmt: skip
    return out


def paced(msgs: Iterable[Message], speed: float, sleep: Callable[[float], None] = time.sleep,
          clock: Callable[[], float] = time.monotonic) -> Iterable[Message]:  # fmt: skip
    """Yield messages at their recorded spacing divided by `speed` (no waiting when speed <= 0)."""
    start_wall = clock()
    first: float | None = None
    for m in msgs:
        if speed > 0.0:
            first = m.t if first is None else first
            delay = start_wall + (m.t - first) / speed - clock()
            if delay > 0.0:
                sleep(delay)
        yield m


def replay(args: argparse.Namespace, cfg: VhfConfig, sender: Sender, source: str) -> int:
    """Process a recorded experiment folder and send its datagrams."""
    caps = load_experiment(args.replay)
    results = process_experiment(caps, cfg)
    msgs: list[Message] = []
    for cap, res in zip(caps, results, strict=True):
        for note in (*cap.notes, *res.notes):
            sys.stderr.write(f"rendezvous vhf-payload: {cap.iq_path.name}: {note}\n")
        msgs.extend(messages(res, cap.t_ref_ns / 1e9, cfg, source, args.receiver))
    msgs.sort(key=lambda m: m.t)
    if msgs and not args.keep_times:
        shift = time.time() - msgs[0].t
        msgs = [m.model_copy(update={"t": m.t + shift}) for m in msgs]
    for m in paced(msgs, args.speed):
        sender.send(m)
    sys.stderr.write(f"rendezvous vhf-payload: sent {sender.sent} datagrams to {sender.addr[0]}:{sender.addr[1]}\n")
    return 0


class PoseListener:
    """Background MAVLink reader: yaw (ENU rad), local ENU position and GPS, stamped with host Unix ns."""

    def __init__(self, url: str) -> None:
        from pymavlink import mavutil

        self._conn = mavutil.mavlink_connection(url)
        self.att: list[tuple[int, float]] = []
        self.pos: list[tuple[int, float, float]] = []
        self.gps: list[tuple[int, float, float]] = []
        self._lock = threading.Lock()
        threading.Thread(target=self._loop, daemon=True).start()

    def _loop(self) -> None:
        while True:
            msg = self._conn.recv_match(type=["ATTITUDE", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT"],
                                        blocking=True, timeout=1.0)  # fmt: skip
            if msg is None:
                continue
            now, kind = time.time_ns(), msg.get_type()
            with self._lock:
                if kind == "ATTITUDE":  # NED yaw, clockwise from north -> ENU
                    self.att.append((now, float(np.pi / 2.0 - msg.yaw)))
                elif kind == "LOCAL_POSITION_NED":
                    self.pos.append((now, float(msg.y), float(msg.x)))
                elif msg.lat != 0 or msg.lon != 0:
                    self.gps.append((now, msg.lat / 1e7, msg.lon / 1e7))

    def window(self, t0_ns: int) -> tuple[Orientation | None, GpsTrack | None]:
        """Logs since `t0_ns` in seconds from `t0_ns`; the buffers are cleared."""
        with self._lock:
            att, pos, gps = np.array(self.att), np.array(self.pos), np.array(self.gps)
            self.att, self.pos, self.gps = [], [], []
        ori = g = None
        if att.size:
            t = (att[:, 0] - t0_ns) / 1e9
            tp = (pos[:, 0] - t0_ns) / 1e9 if pos.size else t
            x = np.interp(t, tp, pos[:, 1]) if pos.size else np.zeros_like(t)
            y = np.interp(t, tp, pos[:, 2]) if pos.size else np.zeros_like(t)
            ori = Orientation(t=t, yaw=att[:, 1], x=x, y=y)
        if gps.size:
            g = GpsTrack(t=(gps[:, 0] - t0_ns) / 1e9, lat=gps[:, 1], lon=gps[:, 2])
        return ori, g


def live(args: argparse.Namespace, cfg: VhfConfig, sender: Sender, source: str) -> int:
    """Stream from SoapySDR, process fixed windows, send datagrams until killed (or --max-windows)."""
    centre = (args.center_mhz if args.center_mhz is not None else args.freq_mhz) * 1e6
    reader = SoapyReader(args.sdr_args, args.sample_rate, centre, args.gain_db)
    pose = PoseListener(args.mavlink) if args.receiver == "uav" and args.mavlink else None
    if args.receiver == "uav" and pose is None:
        sys.stderr.write("rendezvous vhf-payload: no --mavlink: sending pulses only (no yaw, no bearing)\n")
    dec = Decimator(max(1, args.decimate))
    window_s = args.window_s or (40.0 if args.receiver == "uav" else 5.0)
    done = 0
    try:
        while args.max_windows <= 0 or done < args.max_windows:
            t_ns, x1, x2, t0_ns = [], [], [], time.time_ns()
            while time.time_ns() - t0_ns < window_s * 1e9:
                now, a, b = reader.read()
                a, b, _ = dec(a, b)
                if a.size:
                    t_ns.append(np.full(a.size, now, np.float64))
                    x1.append(a)
                    x2.append(b)
            if t_ns:
                ori, gps = pose.window(t0_ns) if pose is not None else (None, None)
                host = (np.concatenate(t_ns) - t0_ns) / 1e9
                res = process_capture(host, np.concatenate(x1), np.concatenate(x2), ori, gps, cfg)
                for m in messages(res, t0_ns / 1e9, cfg, source, args.receiver):
                    sender.send(m)
            done += 1
    finally:
        reader.close()
    return 0


def run(args: argparse.Namespace) -> int:
    cfg = config_from_args(args)
    host, port = parse_server(args.server)
    source = args.source or f"vhf-{args.receiver}"
    try:
        VhfPulse(source=source, t=0.0, freq_mhz=cfg.freq_hz / 1e6, snr_db=0.0)
    except ValidationError:
        raise InputError(f"--source {source!r} or --freq-mhz is not valid in a datagram") from None
    if args.replay is not None and not args.replay.is_dir():
        raise InputError(f"experiment folder not found: {args.replay}")
    sender = Sender(host, port)
    try:
        if args.replay is not None:
            return replay(args, cfg, sender, source)
        return live(args, cfg, sender, source)
    finally:
        sender.close()
