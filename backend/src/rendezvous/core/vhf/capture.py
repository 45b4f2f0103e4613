"""One capture end to end: time base, pulses, relative channel, heading, Bartlett bearing.

Inputs are arrays (times in seconds on the host clock, any common origin). Orientation is the UAV's yaw
(ENU rad) and local position (m); GPS gives the receiver's mean position. A second pass may supply a
`Calibration` measured on the other captures of the same flight (see `calibrate`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from rendezvous.core.geo import wrap_lon_deg
from rendezvous.core.vhf.bearing import Bearing, ComplexArray, bartlett_bearing, wavenumber_baseline
from rendezvous.core.vhf.heading import (
    Circle,
    fit_circle,
    frame_rotation,
    heading_to_centre,
    interp_yaw,
    yaw_span_deg,
)
from rendezvous.core.vhf.pulses import Band, DetectorConfig, PulseTrain, detect_pulses, frame_spectra
from rendezvous.core.vhf.timebase import BoolArray, FloatArray, TimeBase, padding_mask, sample_times

EARTH_RADIUS_M = 6_371_008.8


@dataclass(frozen=True)
class VhfConfig:
    """Processing settings; defaults are the payload's (148.7 MHz tag, 1.10 m baseline)."""

    freq_hz: float = 148.7e6
    baseline_m: float = 1.10
    band: Band = field(default_factory=Band)
    detector: DetectorConfig = field(default_factory=DetectorConfig)
    nominal_rate_hz: float | None = None
    grid_step_deg: float = 1.0  # profile grid; the peak is refined by a parabola
    block_frames: int = 3  # frames (of detector.frame_s) averaged per relative-channel block
    yaw_lag_s: float = 0.0  # known latency of the yaw log behind the IQ (added to the IQ time), seconds
    mount_offset_deg: float = 0.0  # baseline axis relative to the nose (0: RX1 front, RX2 back)
    min_yaw_span_deg: float = 90.0  # below this the magnitude profile is uninformative
    min_circle_arc_deg: float = 270.0
    min_circle_radius_m: float = 2.0
    heading_sd_deg: float = 3.0  # yaw reference accuracy, added in quadrature to the profile's std


@dataclass(frozen=True)
class Orientation:
    """Orientation log: time (s), yaw (ENU rad), local x east / y north (m)."""

    t: FloatArray
    yaw: FloatArray
    x: FloatArray
    y: FloatArray


@dataclass(frozen=True)
class GpsTrack:
    """Receiver GPS fixes: time (s), latitude and longitude (deg)."""

    t: FloatArray
    lat: FloatArray
    lon: FloatArray


@dataclass(frozen=True)
class Calibration:
    """Per-flight constants measured on sibling captures (None = unknown)."""

    nose_to_centre_deg: float | None = None  # yaw minus direction to the circle centre while circling
    nose_to_centre_sd_deg: float = 0.0
    phase_offset_rad: float | None = None  # phi0 between the receive chains
    phase_offset_sd_rad: float = np.radians(10.0)


@dataclass(frozen=True)
class CaptureResult:
    """Everything measured on one capture."""

    timebase: TimeBase
    pulses: PulseTrain
    bearing: Bearing | None
    heading_source: str | None  # "yaw", "track" (circle geometry), "calibrated-phase" or None
    yaw_span_deg: float
    circle: Circle | None
    nose_to_centre_deg: float | None  # circular mean of yaw - direction to centre (circling captures)
    nose_to_centre_sd_deg: float | None
    track_bearing: Bearing | None  # bearing assuming the nose points at the centre (offset 0)
    lat: float | None
    lon: float | None
    t_mid: float
    notes: tuple[str, ...]

    @property
    def aoa_deg(self) -> float | None:
        return None if self.bearing is None else self.bearing.bearing_deg


def mean_position(gps: GpsTrack | None, t0: float, t1: float) -> tuple[float | None, float | None]:
    """Mean GPS position during [t0, t1], (None, None) without fixes there. Longitudes are averaged about the
    first, so a capture across the antimeridian averages the short way."""
    if gps is None or gps.t.size == 0:
        return None, None
    m = (gps.t >= t0) & (gps.t <= t1)
    if not np.any(m):
        return None, None
    lon = gps.lon[m]
    return float(np.mean(gps.lat[m])), float(wrap_lon_deg(lon[0] + np.mean(wrap_lon_deg(lon - lon[0]))))


def _gps_enu(gps: GpsTrack, lat0: float, lon0: float) -> tuple[FloatArray, FloatArray]:
    east = np.radians(wrap_lon_deg(gps.lon - lon0)) * EARTH_RADIUS_M * np.cos(np.radians(lat0))
    return east, np.radians(gps.lat - lat0) * EARTH_RADIUS_M


def circ_mean_sd_deg(rad: FloatArray) -> tuple[float, float]:
    z = np.mean(np.exp(1j * rad))
    r = float(np.clip(abs(z), 1e-9, 1.0))
    return float(np.degrees(np.angle(z))), float(np.degrees(np.sqrt(-2.0 * np.log(r))))


def relative_channel(
    host_t: FloatArray, x1: ComplexArray, x2: ComplexArray, cfg: VhfConfig
) -> tuple[TimeBase, PulseTrain, FloatArray, ComplexArray]:
    """Time base, pulses, and the in-pulse blocks' mid times and mean relative channel RX2 conj(RX1)."""
    kept = padding_mask(x1, x2, host_t)
    tb = sample_times(host_t, kept, cfg.nominal_rate_hz)
    frames = frame_spectra(x1[kept], x2[kept], tb, cfg.detector.frame_s, cfg.band)
    train = detect_pulses(frames, cfg.detector)
    idx = np.flatnonzero(train.frame_mask)
    if idx.size == 0:
        return tb, train, np.zeros(0), np.zeros(0, np.complex128)
    # blocks of up to `block_frames` consecutive usable frames (never across a gap)
    new_run = np.concatenate(([True], np.diff(idx) > 1))
    run_id = np.cumsum(new_run) - 1
    pos = np.arange(idx.size) - np.flatnonzero(new_run)[run_id]
    block = np.cumsum(new_run | (pos % max(1, cfg.block_frames) == 0)) - 1
    mid = 0.5 * (frames.t0[idx] + frames.t1[idx])
    count = np.bincount(block)
    t_b = np.bincount(block, mid) / count
    h_b = np.asarray(
        (np.bincount(block, frames.cross[idx].real) + 1j * np.bincount(block, frames.cross[idx].imag)) / count,
        dtype=np.complex128,
    )
    return tb, train, t_b, h_b


def _yaw_in_true_frame(ori: Orientation, gps: GpsTrack | None, lat: float | None, lon: float | None,
                       cfg: VhfConfig, notes: list[str]) -> FloatArray:  # fmt: skip
    """Yaw of the baseline axis; rotated onto GPS east-north when the local frame is measurably rotated."""
    yaw = np.asarray(ori.yaw + np.radians(cfg.mount_offset_deg), dtype=np.float64)
    if gps is None or lat is None or lon is None:
        return yaw
    east, north = _gps_enu(gps, lat, lon)
    rot, rms, ext = frame_rotation(ori.t, ori.x, ori.y, gps.t, east, north)
    if np.isfinite(rot) and ext > cfg.min_circle_radius_m and abs(rot) > 3.0 * rms / ext:
        notes.append(f"local frame rotated {np.degrees(rot):.1f} deg from GPS east-north; yaw corrected")
        return np.asarray(yaw + rot, dtype=np.float64)
    return yaw


def _circle_stage(ori: Orientation, yaw: FloatArray, tf: FloatArray, hf: ComplexArray, inside: BoolArray,
                  t0: float, t1: float, kd: float, cfg: VhfConfig) -> tuple[Circle | None, float | None,
                                                                             float | None, Bearing | None]:  # fmt: skip
    """Circle fitted to the track and, when the UAV circled, the bearing assuming the nose tracks the centre."""
    m = (ori.t >= t0) & (ori.t <= t1)
    circle = fit_circle(ori.x[m], ori.y[m])
    if circle is None or circle.arc_deg < cfg.min_circle_arc_deg or circle.radius_m < cfg.min_circle_radius_m:
        return circle, None, None, None
    cen = heading_to_centre(ori.x, ori.y, circle)
    n2c, n2c_sd = circ_mean_sd_deg((yaw - cen)[m])
    if not np.any(inside):
        return circle, n2c, n2c_sd, None
    psi_track = interp_yaw(tf, ori.t, cen)
    return circle, n2c, n2c_sd, bartlett_bearing(psi_track[inside], hf[inside], kd, cfg.grid_step_deg)


def process_capture(
    host_t: FloatArray,
    x1: ComplexArray,
    x2: ComplexArray,
    ori: Orientation | None,
    gps: GpsTrack | None,
    cfg: VhfConfig,
    calib: Calibration | None = None,
) -> CaptureResult:
    """Bearing of the tag for one capture (see the module docstring); never reads a clock or a file."""
    tb, train, tf, hf = relative_channel(host_t, x1, x2, cfg)
    notes: list[str] = [] if train.pulses else ["no tag pulse found"]
    t0, t1 = float(tb.t[0]), float(tb.t[-1])
    lat, lon = mean_position(gps, t0, t1)

    def result(bearing: Bearing | None = None, source: str | None = None, span: float = 0.0,
               circle: Circle | None = None, n2c: float | None = None, n2c_sd: float | None = None,
               track: Bearing | None = None) -> CaptureResult:  # fmt: skip
        return CaptureResult(tb, train, bearing, source, span, circle, n2c, n2c_sd, track, lat, lon,
                             0.5 * (t0 + t1), tuple(notes))  # fmt: skip

    if ori is None or ori.t.size < 2 or ori.t.max() < t0 or ori.t.min() > t1:
        notes.append("orientation log does not overlap the IQ in time")
        return result()
    if lat is None:
        notes.append("no GPS fix during the capture")
    kd = wavenumber_baseline(cfg.freq_hz, cfg.baseline_m)
    yaw = _yaw_in_true_frame(ori, gps, lat, lon, cfg, notes)
    psi = interp_yaw(tf + cfg.yaw_lag_s, ori.t, yaw)
    inside = np.isfinite(psi)
    span = yaw_span_deg(psi[inside])
    circle, n2c, n2c_sd, track = _circle_stage(ori, yaw, tf, hf, inside, t0, t1, kd, cfg)
    if not np.any(inside):
        notes.append("no pulse inside the orientation log")
        return result(None, None, span, circle, n2c, n2c_sd, track)
    first = bartlett_bearing(psi[inside], hf[inside], kd, cfg.grid_step_deg)
    bearing, source = _with_prior(psi[inside], hf[inside], kd, first, calib, cfg), "yaw"
    if span < cfg.min_yaw_span_deg:
        notes.append(f"yaw turned only {span:.0f} deg: bearing weakly observable")
    if track is not None and _prefer_track(first, track, n2c_sd):
        psi_track = interp_yaw(tf, ori.t, heading_to_centre(ori.x, ori.y, circle)) if circle else psi
        track = _with_prior(psi_track[inside], hf[inside], kd, track, calib, cfg)
        known = calib is not None and calib.nose_to_centre_deg is not None
        offset = calib.nose_to_centre_deg if calib is not None and calib.nose_to_centre_deg is not None else 0.0
        extra = calib.nose_to_centre_sd_deg if calib is not None and known else 30.0
        notes.append(f"yaw log does not explain the phase (peak {first.coherence:.2f} vs {track.coherence:.2f} "
                     f"with the circle): circle geometry used, nose-to-centre offset {offset:.1f} deg")  # fmt: skip
        bearing, source = _shifted(track, -offset, extra), "track"
    bearing = replace(bearing, std_deg=float(min(180.0, np.hypot(bearing.std_deg, cfg.heading_sd_deg))))
    return result(bearing, source, span, circle, n2c, n2c_sd, track)


def prior_strength(first: Bearing, calib: Calibration) -> float:
    """beta = kappa0 / (kappa N): calibration concentration over the capture's own phase information.

    kappa from the capture's first-pass resultant length rho (kappa ~ 1 / (2 (1 - rho))), N = sectors of
    baseline heading covered (errors within a sector are correlated), kappa0 = 1 / sd^2 of the calibration.
    """
    rho = float(np.clip(np.sqrt(max(first.coherence, 0.0)), 0.05, 0.99))
    kappa = 1.0 / (2.0 * (1.0 - rho))
    kappa0 = 1.0 / max(calib.phase_offset_sd_rad, 1e-3) ** 2
    return float(kappa0 / (kappa * max(first.sectors, 1)))


def _with_prior(psi: FloatArray, h: ComplexArray, kd: float, first: Bearing, calib: Calibration | None,
                cfg: VhfConfig) -> Bearing:  # fmt: skip
    """Re-estimate with the flight's receive-chain phase as a prior, when it is known."""
    if calib is None or calib.phase_offset_rad is None:
        return first
    beta = prior_strength(first, calib)
    return bartlett_bearing(psi, h, kd, cfg.grid_step_deg, phase_prior=(calib.phase_offset_rad, beta))


def _prefer_track(by_yaw: Bearing, by_track: Bearing, n2c_sd: float | None) -> bool:
    """Use the circle geometry when the yaw log clearly fails to explain the phase and the circle does."""
    follows_centre = n2c_sd is not None and n2c_sd < 30.0
    return (not follows_centre) and by_track.coherence >= 0.3 and by_track.coherence >= 2.0 * by_yaw.coherence


def _shifted(b: Bearing, delta_deg: float, extra_sd_deg: float) -> Bearing:
    """The same bearing rotated by `delta_deg` (compass), std combined with `extra_sd_deg`."""
    grid = b.grid_deg
    shift = round(delta_deg / float(grid[1] - grid[0])) if grid.size > 1 else 0
    return replace(
        b,
        bearing_deg=(b.bearing_deg + delta_deg) % 360.0,
        std_deg=float(min(180.0, np.hypot(b.std_deg, extra_sd_deg))),
        profile=np.roll(b.profile, shift),
        peaks_deg=tuple((p + delta_deg) % 360.0 for p in b.peaks_deg),
    )
