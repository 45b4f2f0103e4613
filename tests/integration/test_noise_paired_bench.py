"""bench/bench_noise_paired.py on the short whale-day fixture (tests/fixtures/dswp_short): the open loop really is
paired (the same boat track at every noise, the estimator's errors differing), the UAV never flies, runs are
deterministic, and the summary's arithmetic."""

from __future__ import annotations

from pathlib import Path

import pytest
from tests.integration import bench_module

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "dswp_short"


def test_only_the_noise_differs_between_paired_runs() -> None:
    bench = bench_module.load("bench_noise_paired")
    low = bench.run_open_loop(FIXTURE, "short_", 5, 0, 0.1)
    high = bench.run_open_loop(FIXTURE, "short_", 5, 0, 10.0)
    # the crew steers by the truth: the boat goes the same way whatever the estimator believes
    assert low["boat_track"] == high["boat_track"] and len(low["boat_track"]) > 50
    assert low["uav_track"] == high["uav_track"] == [] and low["flights"] == high["flights"] == 0
    assert len(low["min_error_by_surfacing_m"]) == len(high["min_error_by_surfacing_m"]) >= 1
    # the estimator saw different bearings, so its errors differ
    assert low["min_error_by_surfacing_m"] != high["min_error_by_surfacing_m"]
    again = bench.run_open_loop(FIXTURE, "short_", 5, 0, 10.0)
    assert again["min_error_by_surfacing_m"] == high["min_error_by_surfacing_m"]  # deterministic per seed


def test_the_summary_pairs_surfacing_by_surfacing() -> None:
    bench = bench_module.load("bench_noise_paired")
    s = bench.summary([(100.0, 90.0), (50.0, 70.0), (30.0, 20.0)])
    assert s["surfacings"] == 3
    assert s["reference_mean_m"] == 60.0 and s["mean_m"] == 60.0 and s["ratio_of_means"] == 1.0
    assert s["paired_difference_m"] == 0.0
    # differences -10, +20, -10: sd 17.32, sem 10.0
    assert s["paired_difference_sem_m"] == pytest.approx(10.0, abs=0.05)
    assert s["worse_than_reference"] == 1 and s["better_than_reference"] == 2
    assert s["median_of_ratios"] == pytest.approx(0.9)
