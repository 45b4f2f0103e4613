"""The estimator consumer rejects bad input, and only bad input: an error inside the estimator is not counted as a
rejected event but raised (the live runtime logs it with its traceback and keeps serving)."""

from __future__ import annotations

from typing import Any

import pytest

from rendezvous.app.estimator_consumer import EstimatorConsumer
from rendezvous.app.pipeline_types import StoredEvent


def _vhf(**payload: Any) -> StoredEvent:
    body = {"lon": -61.40, "lat": 15.30, "bearing_deg": 10.0, "std_deg": 5.0, "freq_mhz": 148.7} | payload
    return StoredEvent(1, "vhf_aoa", 100.0, body, "default")


@pytest.mark.parametrize(
    "bad",
    [{"bearing_deg": None}, {"bearing_deg": float("nan")}, {"std_deg": 0.0}, {"lon": "east"}, {"lat": float("inf")}],
)
def test_a_malformed_vhf_bearing_is_rejected_and_counted(bad: dict[str, Any]) -> None:
    c = EstimatorConsumer()
    assert c.handle(_vhf(**bad)) == [] and c.rejected == 1


def test_a_good_vhf_bearing_gives_a_snapshot() -> None:
    c = EstimatorConsumer()
    out = c.handle(_vhf())
    assert c.rejected == 0 and [e.type for e in out][-1] == "belief_snapshot"


def test_an_error_inside_the_estimator_is_raised_not_counted_as_bad_input(monkeypatch: pytest.MonkeyPatch) -> None:
    c = EstimatorConsumer()

    def broken(*args: Any) -> list[Any]:
        raise TypeError("a bug, not an input")

    monkeypatch.setattr(c.estimator, "on_vhf", broken)
    with pytest.raises(TypeError, match="a bug"):
        c.handle(_vhf())
    assert c.rejected == 0
