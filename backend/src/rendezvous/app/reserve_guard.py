"""The battery-reserve guard: Rendezvous sends the UAV home itself at the point of no return.

The check point refuses any command whose flight would eat into the battery reserve, but a UAV left where it is
(orbiting a candidate while a return proposal waits for an approval, say) spends the reserve by inaction, and the
autopilot's battery failsafe then lands it wherever it is: at sea. Once per flight, when `core.safety.must_return`
says the way home plus the reserve takes all the flight left (`safety.auto_return_lead_s` early), the guard logs
why (`operator_action` "safety_return", role system) and sends RTL through the check point (origin "safety"),
whatever the decision modes are: manual, approve or autonomous.

It stays out of the way of a person flying: not while autonomy is suspended after a mode change Rendezvous did
not command (a pilot took over, who is in command), and not a second time in the same flight (an operator who
stops the return after it keeps the UAV; the console shows a SAFETY RETURN banner saying so). An RTL that did not
go through (no ACK after the bridge's retries) is tried again every second; the reason is logged once.
"""

from __future__ import annotations

import logging
import math
from typing import Any

from rendezvous.app.checkpoint import boat_state, uav_state_for_safety
from rendezvous.app.poller import EventTimePoller
from rendezvous.contracts.events import OperatorAction
from rendezvous.core import safety

log = logging.getLogger(__name__)


class ReserveGuard(EventTimePoller):
    """Looks at the vehicle every second of event time; `step()` is one look (tests call it directly)."""

    every_s = 1.0
    name = "reserve-guard"

    def __init__(self, runtime: Any, checkpoint: Any, lead_s: float) -> None:
        super().__init__(runtime)
        self.checkpoint, self.lead_s = checkpoint, lead_s
        self.fired = False  # an RTL went through in the current flight; cleared once the UAV is on the ground
        self.announced = False  # the flight's safety_return is logged

    def step(self) -> dict[str, Any] | None:
        """Send the UAV home if it must go now; the check point's outcome when it did, else None."""
        vehicle = self.checkpoint.vehicle
        if vehicle is None:
            return None
        st = vehicle.state()
        uav = uav_state_for_safety(st)
        if not uav.airborne:
            self.fired = self.announced = False
            return None
        if self.fired or self.runtime.view.autonomy_suspended:
            return None
        due = safety.must_return(
            uav, st.get("mode"), boat_state(self.runtime.view.boat), self.checkpoint.limits, self.lead_s
        )
        if due is None:
            return None
        reason, home_s, left_s = due
        if not self.announced:
            self.announced = True
            now = self.runtime.clock.now()
            home = round(home_s, 1) if math.isfinite(home_s) else None  # None: the boat outruns the UAV
            detail = {"reason": reason, "home_s": home, "left_s": round(left_s, 1)}
            self.runtime.ingest_blocking(OperatorAction(t=now, role="system", action="safety_return", detail=detail))
            log.warning("safety return: %s", reason)
        outcome = self.checkpoint.submit("safety", "rtl", {}, "system")
        self.fired = outcome.accepted
        return dict(outcome.model_dump())
