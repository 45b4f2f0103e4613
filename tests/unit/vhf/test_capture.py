"""One capture end to end, and the per-flight calibration: traps reproduced synthetically."""

from __future__ import annotations

import numpy as np
import pytest
from tests.unit.vhf.synth import angle_error, make_capture

from rendezvous.core.vhf.capture import Orientation, VhfConfig, process_capture
from rendezvous.core.vhf.decimate import Decimator
from rendezvous.core.vhf.flight import calibrate, resolve_with_siblings

CFG = VhfConfig()


def _run(s, calib=None):  # type: ignore[no-untyped-def]
    return process_capture(s.host_t, s.x1, s.x2, s.ori, s.gps, CFG, calib)


def test_frozen_yaw_log_while_circling_falls_back_to_circle_geometry() -> None:
    s = make_capture(bearing_deg=80.0, frozen_yaw_log=True)
    r = _run(s)
    assert r.heading_source == "track"
    assert r.bearing is not None and abs(angle_error(r.bearing.bearing_deg, 80.0)) < 1.0
    assert r.bearing.std_deg >= 30.0  # nose-to-centre offset unknown without sibling captures


def test_calibration_from_siblings_fixes_the_nose_offset_and_phase() -> None:
    sibs = [_run(make_capture(bearing_deg=80.0, rng_seed=i)) for i in range(3)]
    calib = calibrate(sibs)
    assert calib.nose_to_centre_deg == pytest.approx(0.0, abs=1.0)
    assert calib.phase_offset_rad is not None
    assert np.degrees(calib.phase_offset_rad) == pytest.approx(-15.0, abs=2.0)
    r = _run(make_capture(bearing_deg=80.0, frozen_yaw_log=True, rng_seed=9), calib)
    assert r.heading_source == "track"
    assert r.bearing is not None and r.bearing.std_deg < 10.0


def test_static_capture_is_resolved_by_the_flights_other_bearings() -> None:
    sibs = [_run(make_capture(bearing_deg=80.0, motion="inplace", turn_deg=-400.0, rng_seed=i)) for i in range(3)]
    calib = calibrate(sibs)
    static = _run(make_capture(bearing_deg=80.0, motion="static", rng_seed=5), calib)
    assert static.bearing is not None
    assert static.bearing.std_deg > 20.0  # its own data cannot choose between mirror / 2 pi candidates
    picked = resolve_with_siblings(static, sibs)
    assert picked.bearing is not None and abs(angle_error(picked.bearing.bearing_deg, 80.0)) < 2.0


def test_orientation_log_of_another_time_gives_no_bearing() -> None:
    s = make_capture()
    other = Orientation(t=s.ori.t + 2000.0, yaw=s.ori.yaw, x=s.ori.x, y=s.ori.y)
    r = process_capture(s.host_t, s.x1, s.x2, other, s.gps, CFG)
    assert r.bearing is None and len(r.pulses.pulses) > 20
    assert any("does not overlap" in n for n in r.notes)


def test_local_frame_rotated_from_north_is_corrected_by_gps() -> None:
    s = make_capture(bearing_deg=200.0)
    rot = np.radians(25.0)  # a mocap/VIO frame 25 deg off east-north: positions and yaw both rotated
    c, sn = np.cos(rot), np.sin(rot)
    ori = Orientation(t=s.ori.t, yaw=s.ori.yaw - rot, x=c * s.ori.x + sn * s.ori.y, y=-sn * s.ori.x + c * s.ori.y)
    r = process_capture(s.host_t, s.x1, s.x2, ori, s.gps, CFG)
    assert r.bearing is not None and abs(angle_error(r.bearing.bearing_deg, 200.0)) < 1.0
    assert any("local frame rotated 25.0" in n for n in r.notes)


def test_streaming_decimator_matches_one_shot_and_keeps_relative_phase() -> None:
    rng = np.random.default_rng(2)
    x1 = rng.normal(size=5000) + 1j * rng.normal(size=5000)
    x2 = x1 * np.exp(0.7j)
    whole = Decimator(8)
    a1, a2, _ = whole(x1, x2)
    parts = Decimator(8)
    chunks = [parts(x1[i : i + 777], x2[i : i + 777]) for i in range(0, 5000, 777)]
    b1 = np.concatenate([c[0] for c in chunks])
    assert np.allclose(a1, b1)
    assert np.allclose(np.angle(a2 * np.conj(a1)), 0.7)


def test_mean_receiver_position_across_the_antimeridian() -> None:
    from rendezvous.core.vhf.capture import GpsTrack, mean_position

    gps = GpsTrack(t=np.arange(4.0), lat=np.full(4, -16.8), lon=np.array([179.9998, 179.9999, -179.9999, -179.9998]))
    lat, lon = mean_position(gps, 0.0, 3.0)
    assert lat == pytest.approx(-16.8) and lon is not None and abs(abs(lon) - 180.0) < 1e-9
    lat, lon = mean_position(gps, 2.0, 3.0)
    assert lon == pytest.approx(-179.99985)
    assert mean_position(gps, 10.0, 11.0) == (None, None)
