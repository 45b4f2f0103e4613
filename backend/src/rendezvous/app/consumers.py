"""The consumers a server runs, in dispatch order, built from settings.

Estimator first (it emits beliefs), then the planner (it reads them). The planner's battery reserve is never
smaller than the check point's ([safety] reserve_s), so it does not propose flights the check point would refuse.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from rendezvous.app.pipeline_types import Consumer
from rendezvous.app.settings import core_params


def build_consumers(settings: Any, seed: int = 0) -> list[Consumer]:
    from rendezvous.app.estimator_consumer import EstimatorConsumer
    from rendezvous.app.planner_consumer import PlannerConsumer
    from rendezvous.core.dive_model import SurfacingOdds

    dive = core_params(settings, "dive_model")
    # the estimator's silence-is-a-surfacing odds come from the same configured dive model as the planner's
    estimator = EstimatorConsumer(core_params(settings, "estimator"), seed=seed, dive_model=SurfacingOdds(dive))
    planner_params = core_params(settings, "planner")
    reserve = max(planner_params.reserve_s, settings.safety.reserve_s)
    # beliefs are refreshed at every clock tick at least: they are stale only after two ticks without one
    max_age = max(planner_params.max_belief_age_s, 2.0 * settings.server.clock_tick_s)
    planner_params = dataclasses.replace(planner_params, reserve_s=reserve, max_belief_age_s=max_age)
    planner = PlannerConsumer(planner_params, seed=seed + 1, dive_params=dive)
    return [estimator, planner]
