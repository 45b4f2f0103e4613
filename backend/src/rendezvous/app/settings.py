"""One validated settings tree.

Layers, later wins: the defaults in the models (mirrored in config/default.toml),
a site TOML file (`--config FILE`), environment variables
``RENDEZVOUS_<SECTION>__<KEY>`` (e.g. ``RENDEZVOUS_SERVER__PORT=8001``), then
command-line flags. Unknown sections or keys are errors, as are values out of
bounds. Core parameter dataclasses (estimator, planner, ...) become sections
automatically: their fields' metadata carries unit, bounds and description.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import tomllib
import typing
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model

from rendezvous.errors import InputError

REPO_CONFIG = Path(__file__).resolve().parents[4] / "config" / "default.toml"


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class ServerSettings(Section):
    host: str = Field("127.0.0.1", description="bind address; 127.0.0.1 unless the boat LAN is chosen explicitly")
    port: int = Field(8000, ge=1, le=65535, description="HTTP/websocket port")
    data_dir: Path = Field(Path("var"), description="SQLite database, tlogs and recordings")
    acoustic_udp_port: int = Field(5010, ge=0, le=65535, description="UDP port for acoustic AOA batches (0 = off)")
    vhf_udp_port: int = Field(5011, ge=0, le=65535, description="UDP port for VHF pulse/AOA datagrams (0 = off)")
    nmea_udp_port: int = Field(10110, ge=0, le=65535, description="UDP port for NMEA 0183 boat GPS/heading (0 = off)")
    udp_host: str = Field("127.0.0.1", description="bind address of the UDP sensor inputs")
    clock_tick_s: float = Field(10.0, gt=0.0, le=600.0, description="s; a `clock` event is logged this often")


class AuthSettings(Section):
    operator_token: str | None = Field(None, min_length=8, description="operator bearer token (else generated)")
    observer_token: str | None = Field(None, min_length=8, description="observer bearer token (else generated)")
    science_token: str | None = Field(None, min_length=8, description="science bearer token (else generated)")
    ingest_token: str | None = Field(None, min_length=8, description="ingest bearer token (else generated)")


class StoreSettings(Section):
    synchronous: Literal["FULL", "EXTRA"] = Field(
        "FULL",
        description="SQLite synchronous mode in WAL: FULL fsyncs the WAL on every commit (durable on power loss)",
    )
    busy_timeout_ms: int = Field(5000, ge=0, le=600_000, description="ms to wait for a locked database")


class HubSettings(Section):
    client_queue: int = Field(256, ge=8, le=100_000, description="messages buffered per websocket client before resync")
    replay_buffer: int = Field(5000, ge=100, le=1_000_000, description="recent events kept for reconnect resync")
    heartbeat_s: float = Field(5.0, gt=0.0, le=60.0, description="s between websocket heartbeats")
    track_window_s: float = Field(7200.0, gt=0.0, le=86_400.0, description="s of boat track in a snapshot")
    acoustic_window_s: float = Field(600.0, gt=0.0, le=7200.0, description="s of acoustic batches in a snapshot")


class IngestSettings(Section):
    max_datagram_bytes: int = Field(65_507, ge=512, le=65_507, description="bytes; larger UDP datagrams are rejected")
    max_clock_skew_s: float = Field(
        86_400.0, gt=0.0, description="s; live inputs stamped further than this from the server clock are rejected"
    )


class MavlinkSettings(Section):
    url: str | None = Field(
        None, description="pymavlink URL of the UAV link (udpin:0.0.0.0:14550, tcp:..., /dev/tty...)"
    )
    forward: list[str] = Field(default_factory=list, description="extra udpout: URLs that get the raw MAVLink stream")
    heartbeat_timeout_s: float = Field(2.5, gt=0.0, le=3.0, description="s without a vehicle heartbeat = link lost")


class SafetySettings(Section):
    reserve_s: float = Field(
        120.0, ge=0.0, le=1800.0, description="s of flight that must be left on landing on the boat"
    )
    cruise_mps: float = Field(10.0, gt=0.0, le=30.0, description="m/s, cruise speed assumed for the way back")
    climb_mps: float = Field(2.5, gt=0.0, le=10.0, description="m/s climb rate")
    descent_mps: float = Field(1.5, gt=0.0, le=10.0, description="m/s descent rate")
    return_alt_m: float = Field(15.0, gt=0.0, le=120.0, description="m above home for the return leg")
    max_alt_m: float = Field(120.0, gt=0.0, le=500.0, description="m above home, ceiling")
    min_alt_m: float = Field(2.0, ge=0.0, le=50.0, description="m above home, floor for go-to/orbit")
    min_flight_s: float = Field(60.0, ge=0.0, le=1800.0, description="s, shortest flight a takeoff must allow")
    takeoff_alt_m: float = Field(30.0, gt=0.0, le=120.0, description="m above home, default takeoff altitude")
    deck_m: float = Field(
        100.0, gt=0.0, le=5000.0, description="m, a grounded UAV farther from the boat is off the deck: no takeoff"
    )
    auto_return: bool = Field(
        True, description="send the UAV home (RTL) at the point of no return, in any decision mode (reserve guard)"
    )
    auto_return_lead_s: float = Field(
        10.0, ge=0.0, le=300.0, description="s, how early the reserve guard acts (telemetry gap, command, turn)"
    )
    area_centre_lat: float | None = Field(None, ge=-90.0, le=90.0, description="operating area centre (unset: none)")
    area_centre_lon: float | None = Field(None, ge=-180.0, le=180.0, description="operating area centre")
    area_radius_m: float | None = Field(None, gt=0.0, le=50_000.0, description="m, operating area radius")
    area_polygon: list[list[float]] = Field(
        default_factory=list, description="operating area polygon as [[lat, lon], ...] (empty: none)"
    )


class AutonomySettings(Section):
    takeoff: Literal["manual", "approve", "autonomous"] = Field("approve", description="who decides takeoffs")
    target: Literal["manual", "approve", "autonomous"] = Field("approve", description="who decides where to fly")
    return_: Literal["manual", "approve", "autonomous"] = Field(
        "approve", alias="return", description="who decides go-home / landing"
    )

    model_config = ConfigDict(extra="forbid", validate_assignment=True, populate_by_name=True)


class DemoSettings(Section):
    trace_dir: Path = Field(Path("../shared/data/traces/engineered-whale-2023-11"), description="trace folder")
    prefix: str = Field("2023-11-21_trace0", description="trace name prefix")
    speed: float = Field(10.0, gt=0.0, le=1000.0, description="replay speed (trace seconds per wall second)")
    sim_uav: bool = Field(True, description="start a simulated MAVLink vehicle for the demo")


BASE_SECTIONS: dict[str, type[Section]] = {
    "server": ServerSettings,
    "auth": AuthSettings,
    "store": StoreSettings,
    "hub": HubSettings,
    "ingest": IngestSettings,
    "mavlink": MavlinkSettings,
    "safety": SafetySettings,
    "autonomy": AutonomySettings,
    "demo": DemoSettings,
}

# Core parameter dataclasses that become settings sections: section -> "module:Class".
CORE_SECTIONS: dict[str, str] = {
    "estimator": "rendezvous.core.estimator_params:EstimatorParams",
    "dive_model": "rendezvous.core.dive_model:DiveParams",
    "planner": "rendezvous.core.planning_types:PlannerParams",
}


def section_from_dataclass(name: str, dc: type) -> type[Section]:
    """A settings section model mirroring a core parameter dataclass (bounds from field metadata)."""
    fields: dict[str, Any] = {}
    resolved = typing.get_type_hints(dc)
    for f in dataclasses.fields(dc):
        meta = dict(f.metadata)
        bounds = {k: meta[k] for k in ("ge", "gt", "le", "lt") if k in meta}
        unit = meta.get("unit", "")
        desc = f"{meta.get('doc', '')} [{unit}]" if unit else str(meta.get("doc", ""))
        if f.default is not dataclasses.MISSING:
            default: Any = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            raise TypeError(f"parameter {name}.{f.name} has no default")
        fields[f.name] = (Annotated[resolved[f.name], Field(description=desc, **bounds)], default)
    model = create_model(f"{name.title()}Section", __base__=Section, **fields)
    model.__doc__ = (dc.__doc__ or "").strip().splitlines()[0] if dc.__doc__ else name
    return model


def _sections() -> dict[str, type[Section]]:
    out = dict(BASE_SECTIONS)
    for name, path in CORE_SECTIONS.items():
        mod, cls = path.split(":")
        out[name] = section_from_dataclass(name, getattr(importlib.import_module(mod), cls))
    return out


def _settings_model() -> type[BaseModel]:
    fields: dict[str, Any] = {name: (model, Field(default_factory=model)) for name, model in _sections().items()}
    return create_model("Settings", __config__=ConfigDict(extra="forbid"), **fields)


def _deep_merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _env_layer(environ: dict[str, str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in environ.items():
        if not key.startswith("RENDEZVOUS_") or "__" not in key:
            continue
        section, _, field = key[len("RENDEZVOUS_") :].partition("__")
        out.setdefault(section.lower(), {})[field.lower()] = value
    for role in ("operator", "observer", "science", "ingest"):
        tok = environ.get(f"RENDEZVOUS_{role.upper()}_TOKEN")
        if tok:
            out.setdefault("auth", {})[f"{role}_token"] = tok
    return out


def read_toml(path: Path) -> dict[str, Any]:
    """A TOML file as a dict; a missing or malformed file is an InputError."""
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError as err:
        raise InputError(f"config file not found: {path}") from err
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"config file {path} is not valid TOML: {err}") from err


def load_settings(
    config_file: Path | None = None,
    overrides: dict[str, Any] | None = None,
    environ: dict[str, str] | None = None,
) -> Any:
    """Build the settings tree from the layers; raises InputError naming the first bad key."""
    data: dict[str, Any] = {}
    if config_file is not None:
        data = _deep_merge(data, read_toml(config_file))
    data = _deep_merge(data, _env_layer(dict(os.environ if environ is None else environ)))
    if overrides:
        data = _deep_merge(data, overrides)
    try:
        return _settings_model().model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(x) for x in first["loc"])
        raise InputError(f"bad setting {where}: {first['msg']}") from err


def core_params(settings: Any, section: str) -> Any:
    """The core dataclass instance for a core section (e.g. EstimatorParams from [estimator])."""
    mod, cls = CORE_SECTIONS[section].split(":")
    dc = getattr(importlib.import_module(mod), cls)
    return dc(**getattr(settings, section).model_dump())


def default_toml() -> str:
    """config/default.toml text: every section and key with its default, unit, bounds and description."""
    lines = [
        "# Rendezvous defaults: every tunable, with units and bounds. Generated by",
        "# `python -m rendezvous.app.settings`; a test fails if it drifts from the code.",
        "",
    ]
    for name, model in _sections().items():
        lines.append(f"[{name}]")
        for fname, finfo in model.model_fields.items():
            key = finfo.alias or fname
            bounds = [
                f"{op} {getattr(m, op)}"
                for m in finfo.metadata
                for op in ("ge", "gt", "le", "lt")
                if getattr(m, op, None) is not None
            ]
            note = (finfo.description or "") + (f" ({', '.join(bounds)})" if bounds else "")
            lines.append(f"# {note}".rstrip())
            default = finfo.get_default(call_default_factory=True)
            lines.append(f"{key} = {_toml_value(default)}" if default is not None else f"# {key} = (unset)")
        lines.append("")
    return "\n".join(lines)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, Path):
        return _toml_value(str(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


if __name__ == "__main__":
    import sys

    target = REPO_CONFIG if len(sys.argv) < 2 else Path(sys.argv[1])
    target.write_text(default_toml())
    print(f"wrote {target}")
