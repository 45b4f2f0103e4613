"""`rendezvous noise-study` end to end on the short whale-day fixture (tests/fixtures/dswp_short): the table's
shape and normalisation, per-cell counts, the standard errors, and clear errors on bad arguments.

Two noise levels, one run each, so four closed-loop runs; the real table comes from the shared days (docs/planner.md
section 6).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from tests.integration import bench_module

from rendezvous.cli import main
from rendezvous.commands.noise_study import _ratio_sem, _sem

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "dswp_short"


def _study(out: Path, *extra: str) -> int:
    return main(["noise-study", str(FIXTURE), "--name", "short_", "--out", str(out), "--workers", "1", *extra])


@pytest.fixture(scope="module")
def result(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    out = tmp_path_factory.mktemp("noise") / "noise.json"
    assert _study(out, "--noises", "0.1,10", "--runs", "1", "--seed", "3") == 0
    return json.loads(out.read_text())  # type: ignore[no-any-return]


def test_every_setting_and_noise_is_one_cell_normalised_to_acoustic_only_at_the_lowest_noise(
    result: dict[str, Any],
) -> None:
    cells = result["cells"]
    assert [(c["vhf"], c["noise_deg"]) for c in cells] == [(False, 0.1), (False, 10.0), (True, 0.1), (True, 10.0)]
    ref = cells[0]
    assert ref["relative"] == 1.0 and ref["relative_sem"] is None
    assert result["reference_m"] == ref["mean_min_error_m"] > 0.0
    for c in cells[1:]:
        assert c["relative"] == pytest.approx(c["mean_min_error_m"] / ref["mean_min_error_m"])


def test_every_cell_scores_the_same_surfacings(result: dict[str, Any]) -> None:
    """Same whale, same runs: each cell sees every surfacing that starts inside a run, with or without an estimate."""
    totals = {c["surfacings"] + c["surfacings_without_estimate"] for c in result["cells"]}
    assert len(totals) == 1 and totals.pop() >= 2
    for c in result["cells"]:
        assert c["surfacings"] >= 2  # so every cell has a standard error
        assert c["sem_m"] is not None and c["sem_m"] >= 0.0
        assert math.isfinite(c["mean_min_error_m"])


def test_the_table_has_a_row_per_setting_and_a_column_per_noise(result: dict[str, Any]) -> None:
    lines = result["table"].splitlines()
    assert lines[0] == "| setting | 0.1 deg | 10 deg |"
    assert lines[2].startswith("| acoustic only | 1.00 (") and lines[3].startswith("| acoustic + VHF | ")
    assert lines[3].count("+-") == 2 and lines[2].count("+-") == 1  # no error bar on the reference itself


def test_standard_errors() -> None:
    assert _sem([1.0]) is None
    assert _sem([1.0, 3.0]) == pytest.approx(1.0)  # std sqrt(2), n 2
    assert _ratio_sem(2.0, 0.2, 1.0, 0.1) == pytest.approx(2.0 * math.hypot(0.1, 0.1))
    assert _ratio_sem(2.0, None, 1.0, 0.1) is None


@pytest.mark.parametrize(
    "extra",
    [["--noises", "a,b"], ["--noises", "-1"], ["--noises", "nan"], ["--runs", "0"], ["--flight-time-min", "0"]],
)
def test_bad_arguments_are_a_clear_error_and_write_nothing(
    tmp_path: Path, extra: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "noise.json"
    assert _study(out, *extra) != 0
    assert not out.exists()
    assert capsys.readouterr().err.strip()


def test_a_folder_without_traces_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["noise-study", str(tmp_path), "--out", str(tmp_path / "n.json")]) != 0
    assert "ground_truth" in capsys.readouterr().err


def _pool_module() -> Any:
    return bench_module.load("pool_noise_study")


def _fake_study(seed: int, minima: dict[tuple[bool, float], list[float]]) -> dict[str, Any]:
    cells = [
        {
            "vhf": vhf,
            "noise_deg": noise,
            "mean_min_error_m": sum(xs) / len(xs),
            "sem_m": _sem(xs),
            "surfacings": len(xs),
            "surfacings_without_estimate": 1,
        }
        for (vhf, noise), xs in minima.items()
    ]
    return {"config": {"seed": seed, "noises_deg": [0.1, 5.0]}, "cells": cells}


def test_pooled_replicates_equal_one_study_of_all_their_surfacings() -> None:
    pool = _pool_module().pool
    a = {
        (False, 0.1): [50.0, 90.0, 130.0],
        (False, 5.0): [40.0, 300.0],
        (True, 0.1): [5.0, 7.0],
        (True, 5.0): [9.0, 11.0],
    }
    b = {
        (False, 0.1): [70.0, 20.0],
        (False, 5.0): [60.0, 80.0, 75.0],
        (True, 0.1): [6.0, 2.0],
        (True, 5.0): [30.0, 1.0],
    }
    pooled = pool([_fake_study(1, a), _fake_study(2, b)])
    for c in pooled["cells"]:
        key = (c["vhf"], c["noise_deg"])
        xs = a[key] + b[key]
        assert c["surfacings"] == len(xs) and c["surfacings_without_estimate"] == 2
        assert c["mean_min_error_m"] == pytest.approx(sum(xs) / len(xs))
        assert c["sem_m"] == pytest.approx(_sem(xs))
    ref = sum(a[(False, 0.1)] + b[(False, 0.1)]) / 5
    assert pooled["reference_m"] == pytest.approx(ref)
    assert pooled["cells"][1]["relative"] == pytest.approx(pooled["cells"][1]["mean_min_error_m"] / ref)
    assert pooled["table"].splitlines()[0] == "| setting | 0.1 deg | 5 deg |"


def test_pooling_one_study_gives_its_own_table(result: dict[str, Any]) -> None:
    assert _pool_module().pool([result])["table"] == result["table"]


def test_the_same_runs_twice_are_not_replicates() -> None:
    study = _fake_study(7, {(False, 0.1): [1.0, 2.0], (True, 0.1): [1.0, 3.0]})
    with pytest.raises(ValueError, match="share a seed"):
        _pool_module().pool([study, study])
