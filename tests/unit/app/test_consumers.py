"""Server wiring: the planner's limits are never laxer than the server's own settings; the home follower keeps pace
with a replay's clock."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from tests.app.server_fixtures import make_settings

from rendezvous.app.consumers import build_consumers
from rendezvous.app.replay import ReplayClock
from rendezvous.app.uav_link import HomeFollower


def test_planner_reserve_and_belief_age_follow_the_check_point_and_the_clock(tmp_path: Path) -> None:
    settings = make_settings(tmp_path, safety={"reserve_s": 150.0}, server={"clock_tick_s": 300.0})
    planner = build_consumers(settings, 0)[1]
    params = planner.params  # type: ignore[attr-defined]
    assert params.reserve_s == 150.0, "the larger of the planner's and the check point's reserve"
    assert params.max_belief_age_s == 600.0, "beliefs a tick apart are not stale: two ticks without one are"
    default = build_consumers(make_settings(tmp_path), 0)[1].params  # type: ignore[attr-defined]
    assert default.max_belief_age_s == 120.0


def test_the_home_follower_looks_at_the_boat_every_2_s_of_event_time() -> None:
    def poll(clock: object) -> float:
        return HomeFollower(SimpleNamespace(clock=clock), bridge=None).poll_s()  # type: ignore[arg-type]

    assert poll(SimpleNamespace()) == 2.0  # a live clock: wall time
    assert poll(ReplayClock(0.0, 20.0)) == 0.1  # the demo at 20x
    assert poll(ReplayClock(0.0, 0.5)) == 2.0  # slower than real time: never less often than live
