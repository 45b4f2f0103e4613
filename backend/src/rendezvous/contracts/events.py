"""Pydantic models for every event the system records.

Every input (sensor data, telemetry, operator actions) and every output of the
estimator and planner is an event in the append-only log. Models forbid extra
fields so a malformed input is rejected with a reason instead of half-read.

Conventions: times are UTC epoch seconds (trace seconds in imported traces),
positions WGS84 degrees, bearings compass degrees (clockwise from true north)
unless a field says otherwise.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

Lat = Annotated[float, Field(ge=-90.0, le=90.0, allow_inf_nan=False, description="WGS84 latitude, degrees")]
Lon = Annotated[float, Field(ge=-180.0, le=180.0, allow_inf_nan=False, description="WGS84 longitude, degrees")]
Time = Annotated[
    float, Field(allow_inf_nan=False, description="seconds: UTC epoch, or trace seconds in imported traces")
]
Compass = Annotated[
    float, Field(ge=0.0, lt=360.0, allow_inf_nan=False, description="compass degrees, clockwise from true north")
]
Name = Annotated[str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.:@/-]+$")]


class Strict(BaseModel):
    """Base model: unknown fields are errors, NaN/inf are rejected."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


# ---------------------------------------------------------------- acoustic


class ArrayPose(Strict):
    """Towed array position and axis heading when the batch was formed."""

    lat: Lat
    lon: Lon
    heading_deg: Compass = Field(description="array axis, compass degrees, pointing from the array toward the boat")


class AcousticDetection(Strict):
    """One PAMGuard bearing: the angle between the array axis and the source."""

    t: Time
    angle_deg: float = Field(
        ge=0.0,
        le=180.0,
        allow_inf_nan=False,
        description="angle to the array axis, 0..180; 0 along the axis toward the boat",
    )
    std_deg: float | None = Field(
        default=None, ge=0.0, le=180.0, allow_inf_nan=False, description="bearing std, degrees; 0 or null = unknown"
    )
    amplitude_db: float | None = Field(
        default=None, ge=0.0, le=250.0, allow_inf_nan=False, description="received level, dB"
    )


class AcousticAoaBatch(Strict):
    """A batch of acoustic AOA detections, exactly as in contracts.md."""

    type: Literal["acoustic_aoa_batch"] = "acoustic_aoa_batch"
    source: Name
    t: Time
    array: ArrayPose
    detections: list[AcousticDetection] = Field(max_length=10_000)

    def world_bearings(self) -> list[tuple[float, float]]:
        """The mirror pair (heading + angle, heading - angle) of each detection, compass degrees."""
        h = self.array.heading_deg
        return [((h + d.angle_deg) % 360.0, (h - d.angle_deg) % 360.0) for d in self.detections]


# ---------------------------------------------------------------- boat


class BoatFix(Strict):
    """Boat GPS position, with course/speed/heading when the source gives them."""

    type: Literal["boat_fix"] = "boat_fix"
    source: Name = "gps"
    t: Time
    lat: Lat
    lon: Lon
    heading_deg: Compass | None = Field(default=None, description="true heading (HDT), compass degrees")
    cog_deg: Compass | None = Field(default=None, description="course over ground, compass degrees")
    sog_mps: float | None = Field(
        default=None, ge=0.0, le=50.0, allow_inf_nan=False, description="speed over ground, m/s"
    )


# ---------------------------------------------------------------- VHF


class VhfPulse(Strict):
    """A detected VHF tag pulse (mast receiver or UAV payload)."""

    type: Literal["vhf_pulse"] = "vhf_pulse"
    source: Name
    t: Time
    freq_mhz: float = Field(gt=1.0, lt=1000.0, allow_inf_nan=False)
    snr_db: float = Field(ge=-50.0, le=150.0, allow_inf_nan=False)
    duration_s: float | None = Field(default=None, gt=0.0, le=5.0, allow_inf_nan=False)
    receiver: Literal["mast", "uav"] = "uav"


class VhfAoa(Strict):
    """An unambiguous VHF bearing from the UAV payload to a tag."""

    type: Literal["vhf_aoa"] = "vhf_aoa"
    source: Name
    t: Time
    freq_mhz: float = Field(gt=1.0, lt=1000.0, allow_inf_nan=False)
    lat: Lat = Field(description="receiver (UAV mean) position during the capture")
    lon: Lon
    bearing_deg: Compass
    std_deg: float = Field(gt=0.0, le=180.0, allow_inf_nan=False)
    snr_db: float | None = Field(default=None, ge=-50.0, le=150.0, allow_inf_nan=False)
    pulses: int = Field(default=0, ge=0)


# ---------------------------------------------------------------- UAV


class UavTelemetry(Strict):
    """UAV state as reported by the autopilot over MAVLink."""

    type: Literal["uav_telemetry"] = "uav_telemetry"
    source: Name = "mavlink"
    t: Time
    lat: Lat | None = None
    lon: Lon | None = None
    alt_m: float | None = Field(default=None, ge=-500.0, le=10_000.0, allow_inf_nan=False)
    alt_frame: Literal["relative_home", "amsl"] = "relative_home"
    heading_deg: Compass | None = None
    groundspeed_mps: float | None = Field(default=None, ge=0.0, le=100.0, allow_inf_nan=False)
    battery_pct: float | None = Field(default=None, ge=0.0, le=100.0, allow_inf_nan=False)
    battery_v: float | None = Field(default=None, ge=0.0, le=100.0, allow_inf_nan=False)
    remaining_flight_s: float | None = Field(default=None, ge=0.0, allow_inf_nan=False)
    mode: str | None = Field(default=None, max_length=32)
    armed: bool | None = None
    landed: Literal["on_ground", "in_air", "taking_off", "landing", "unknown"] | None = None
    link: Literal["ok", "lost"] = "ok"


class UavCommandRecord(Strict):
    """A command sent to the UAV (or refused before sending) and its outcome."""

    type: Literal["uav_command"] = "uav_command"
    t: Time
    command_id: str = Field(max_length=64)
    kind: Literal["takeoff", "goto", "orbit", "rtl", "land", "stop", "set_home"]
    origin: Literal["operator", "proposal", "autonomy", "safety"]
    stage: Literal["checked", "refused", "sent", "acked", "denied", "timeout", "failed"]
    reason: str | None = Field(default=None, max_length=500)
    params: dict[str, float | str | None] = Field(default_factory=dict)


# ---------------------------------------------------------------- operators and decisions


class OperatorAction(Strict):
    """Anything an operator did: a login, a mode change, an approval, a command, a sighting."""

    type: Literal["operator_action"] = "operator_action"
    t: Time
    role: Literal["operator", "observer", "science", "ingest", "system"]
    action: str = Field(min_length=1, max_length=64)
    detail: dict[str, Any] = Field(default_factory=dict)


class LastSeenDiving(Strict):
    """Operator sighting: the whale was last seen diving at this range and bearing from the boat."""

    type: Literal["last_seen_diving"] = "last_seen_diving"
    t: Time
    boat_lat: Lat
    boat_lon: Lon
    range_m: float = Field(gt=0.0, le=20_000.0, allow_inf_nan=False)
    bearing_deg: Compass
    range_sd_frac: float = Field(default=0.25, gt=0.0, le=2.0, allow_inf_nan=False)
    bearing_sd_deg: float = Field(default=10.0, gt=0.0, le=180.0, allow_inf_nan=False)


class Decision(Strict):
    """A planner or estimator output (proposal, advice, status change, snapshot) recorded in the log."""

    type: Literal["decision"] = "decision"
    t: Time
    kind: str = Field(min_length=1, max_length=64)
    payload: dict[str, Any] = Field(default_factory=dict)


INPUT_MODELS: dict[str, type[Strict]] = {
    m.model_fields["type"].default: m
    for m in (
        AcousticAoaBatch,
        BoatFix,
        VhfPulse,
        VhfAoa,
        UavTelemetry,
        UavCommandRecord,
        OperatorAction,
        LastSeenDiving,
        Decision,
    )
}
