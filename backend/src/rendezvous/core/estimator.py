"""The state estimator: group separation -> matching -> bimodal beliefs -> surfacing status -> maneuver advice.

One `Estimator` holds every belief of an encounter in a local ENU frame (origin: the first position it hears of)
and is driven by input events in time order; it never reads a clock or a file. Each method returns the derived
events it causes as ``(type, payload)`` pairs; `snapshot` gives the `rendezvous track` line (see docs/estimator.md).
Stone Soup's tracker step is the shape: associate -> update or coast -> delete by time since last update ->
initiate from what is left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from rendezvous.core import beliefs as bf
from rendezvous.core.angles import angle_diff
from rendezvous.core.array_track import ArrayTrack
from rendezvous.core.estimator_params import EstimatorParams
from rendezvous.core.geo import LocalFrame
from rendezvous.core.grouping import Cluster, Detections, group_batch
from rendezvous.core.maneuver import BeliefView, advise, amplitudes_agree, heading_changed, mirror_to_eliminate
from rendezvous.core.matching import NEW_GROUP_COST, amplitude_cost, assign, pair_cost
from rendezvous.core.surfacing import DiveModel, SilenceThreshold, StatusState, on_acoustic_match, on_time, on_vhf_match
from rendezvous.core.vhf_fix import (
    HeldBearing,
    VhfTrack,
    cross_fix,
    drop_held,
    elsewhere_odds,
    lapse_elsewhere,
    reseed_elsewhere,
    share_of,
    track_bearing,
)

__all__ = ["Belief", "Estimator", "EstimatorParams", "sighted_motion"]

Emitted = list[tuple[str, dict[str, Any]]]


def sighted_motion(p: EstimatorParams) -> bf.Motion:
    """A group placed by a sighting or located by VHF bearings: a world position the boat then approaches; its motion
    is its own (world frame, no coupling to the boat, no station keeping toward a range)."""
    return bf.Motion(p.sighted_speed_sd_mps, p.sighted_tau_s, p.max_speed_mps, 1.0, math.inf, p.max_step_s, 0.0)


@dataclass(slots=True)
class Belief:
    """One tracked whale group: its particle cloud, motion constants and bookkeeping."""

    key: int
    cloud: bf.Cloud
    motion: bf.Motion
    state: StatusState
    created_t: float
    id: str | None = None
    n_matches: int = 1
    amplitude_db: float | None = None
    shadowed_since: float | None = None
    """Since when the clusters this belief could explain have gone to another belief (a duplicate), else None."""
    shadowed_by: int | None = None
    """Key of the belief that took the latest of those clusters (the group this one would duplicate)."""
    continues: frozenset[int] = frozenset()
    """Keys of the beliefs silent (not judged surfaced), or vocal but unheard in its first batch, when this one started:
    it may be their clicks."""
    vhf_odds: tuple[int, float] | None = None
    """(serial of a tag's VHF track, log odds that the whale is where that track says rather than here)."""


@dataclass(frozen=True, slots=True)
class Maneuver:
    """An advised turn the crew was seen to make: from ``start`` to ``end`` (s) the boat does not follow a group.
    ``v``: the boat's mean velocity (ENU m/s) over ``sighted_tau_s`` before, the followed group's own velocity."""

    start: float
    end: float
    v: tuple[float, float]


class Estimator:
    """Pure, deterministic estimator core; ``rng`` is its only source of randomness."""

    def __init__(self, params: EstimatorParams, rng: np.random.Generator, dive_model: DiveModel | None = None) -> None:
        self.p = params
        self.rng = rng
        self.dive: DiveModel = dive_model or SilenceThreshold(params.surfacing_silence_s)
        self.frame: LocalFrame | None = None
        self.track = ArrayTrack(params.tow_length_m)
        self.beliefs: list[Belief] = []
        self.clusters: list[dict[str, Any]] = []
        self.headings: list[tuple[float, float]] = []
        self.t = -np.inf
        self._serial = 0
        self._tags: dict[float, set[int]] = {}  # tag frequency (MHz) -> keys of the beliefs it was matched to
        self._published = 0
        self._vhf_held: list[HeldBearing] = []  # VHF bearings no belief explained, waiting for one that crosses
        self._vhf_tracks: dict[float | None, VhfTrack] = {}  # per tag: the whale its VHF bearings alone locate
        self._vhf_serial = 0
        self._next_advice_t: float | None = None
        self._turn_advised: tuple[float, float] | None = None  # (t s, compass deg) of the last turn advice not yet seen
        self._heading_t = -math.inf  # time (s) of the last heading sample _watch_turn saw
        self.maneuvers: list[Maneuver] = []  # the advised turns the crew was seen to make (the last 10 min)

    # ------------------------------------------------------------------ frame and geometry
    def _enu(self, lon: float, lat: float) -> np.ndarray:
        if self.frame is None:
            self.frame = LocalFrame(lon, lat)
        e, n = self.frame.to_enu(lon, lat)
        return np.array([float(e), float(n)])

    def _pose(self, t: float) -> tuple[np.ndarray, float]:
        e, n, h = self.track.pose(np.array([t]))
        return np.array([e[0], n[0]]), float(h[0])

    def _motion(self) -> bf.Motion:
        """A group first heard on the array: the crew follows it (motion relative to the boat, station keeping)."""
        p = self.p
        return bf.Motion(
            p.relative_speed_sd_mps,
            p.relative_tau_s,
            p.max_speed_mps,
            p.range_prior_m,
            p.station_keeping_s,
            p.max_step_s,
        )

    def _sighted_motion(self) -> bf.Motion:
        return sighted_motion(self.p)

    def _motion_now(self, b: Belief) -> bf.Motion:
        """The belief's motion constants, with the larger relative-speed std while it is silent."""
        m = b.motion
        if b.state.status == "vocal":
            return m
        sd = max(m.rel_sd, self.p.silent_speed_sd_mps)
        return bf.Motion(sd, m.rel_tau, m.max_speed, m.range_median, m.keep_tau, m.max_step, m.follow)

    def _predict(self, b: Belief, t: float) -> None:
        """Move the belief to t (s). While the crew makes an advised turn the boat goes where the maneuver takes it,
        not after the group: a followed belief then moves in the world frame (`sighted_motion`, its relative
        velocities plus the boat's velocity before the turn), and back relative to the boat after."""
        if t <= b.cloud.t:
            return
        if b.motion.follow != 0.0:
            for edge in sorted({x for w in self.maneuvers for x in (w.start, w.end) if b.cloud.t < x < t}):
                self._predict_span(b, edge)
        self._predict_span(b, t)

    def _predict_span(self, b: Belief, t: float) -> None:
        t0 = b.cloud.t
        now = next((w for w in self.maneuvers if w.start <= t0 < w.end), None) if b.motion.follow != 0.0 else None
        want = None if now is None else now.v
        if b.cloud.frame_v != want:  # a replaced cloud starts relative to the boat (frame_v None)
            b.cloud.vel += np.subtract(want or (0.0, 0.0), b.cloud.frame_v or (0.0, 0.0))
            b.cloud.frame_v = want
        times = np.array([t0, t])
        e, n, h = self.track.pose(times)
        fe, fn = self.track.followed(times)
        disp = np.array([fe[1] - fe[0], fn[1] - fn[0]])
        motion = self._motion_now(b) if now is None else sighted_motion(self.p)
        bf.predict(b.cloud, t, np.array([e[0], n[0]]), np.array([e[1], n[1]]), disp, float(h[1]), motion, self.rng)
        lapse_elsewhere(b.cloud, t, self.rng)

    # ------------------------------------------------------------------ inputs
    def on_boat_fix(self, t: float, lon: float, lat: float) -> None:
        """A boat GPS fix (trace or UTC seconds, WGS84 degrees)."""
        e, n = self._enu(lon, lat)
        self.track.add_boat(t, e, n)
        # the heading only matters after a turn advice; every 10 s is enough (a 90 deg turn takes about a minute)
        if self._turn_advised is not None and t >= self._heading_t + 10.0:
            self._watch_turn(t, self.track.course(t))

    def on_batch(
        self,
        t: float,
        lon: float,
        lat: float,
        heading: float,
        detections: list[tuple[float, float, float | None, float | None]],
    ) -> Emitted:
        """A PAMGuard batch: array pose at t; detections (t, axis angle deg, std deg or None, amplitude dB or None)."""
        e, n = self._enu(lon, lat)
        self.t = max(self.t, t)
        self.track.add_pose(t, e, n, heading)
        clusters = group_batch(
            self._detections(detections),
            self.p.max_groups,
            self.p.single_cluster_spread_deg,
            self.p.gmm_max_iter,
            max(self.p.bearing_sys_deg, self.p.std_floor_deg),
        )
        course = self.track.course(t)
        self._watch_turn(t, heading if course is None else course)
        self.headings = [h for h in self.headings if h[0] >= t - 600.0] + [(t, self._pose(t)[1])]
        out: Emitted = []
        matched, gated, feasible = self._associate(clusters)
        self._mark_shadowed(matched, feasible, t)
        self.clusters = []
        heard = set(matched.values())
        for ci, c in enumerate(clusters):
            bi = matched.get(ci)
            if bi is not None:
                out += self._update(self.beliefs[bi], c)
            elif c.n >= self.p.min_cluster_detections and ci not in gated and self._start_ok(c):
                out += self._new_belief(c, heard)
            self.clusters.append(self._cluster_view(c, self.beliefs[bi] if bi is not None else None))
        self._carry_dive_starts(matched, feasible)
        out += self.on_clock(t)
        return out

    def _detections(self, dets: list[tuple[float, float, float | None, float | None]]) -> Detections:
        p = self.p
        keep = [d for d in dets if d[2] is None or 0.0 <= d[2] <= p.std_max_deg]
        if not keep:
            z = np.zeros(0)
            return Detections(z, z, z, z, z, z, z)
        t = np.array([d[0] for d in keep], dtype=np.float64)
        axis = np.clip(np.array([d[1] for d in keep], dtype=np.float64), 0.0, 180.0)
        std = np.array([d[2] if d[2] else 0.0 for d in keep], dtype=np.float64)
        sigma = np.where(std > 0.0, np.maximum(std, p.std_floor_deg), p.std_floor_deg)
        amp = np.array([np.nan if d[3] is None else d[3] for d in keep], dtype=np.float64)
        e, n, h = self.track.pose(t)
        return Detections(t, axis, sigma, amp, e, n, h)

    def _mark_shadowed(self, matched: dict[int, int], feasible: np.ndarray, t: float) -> None:
        """A belief left unmatched while a cluster inside its gate went to another belief is shadowed by that one
        (`shadowed_by`, the latest): the same group tracked twice. Matched or ungated, the mark clears (see
        `duplicate_retire_s` in on_clock, which also clears it once the other belief is gone)."""
        winners = set(matched.values())
        for j, b in enumerate(self.beliefs):
            rivals = [wi for ci, wi in matched.items() if bool(feasible[ci, j])]
            if j in winners or not rivals:
                b.shadowed_since, b.shadowed_by = None, None
                continue
            if b.shadowed_since is None:
                b.shadowed_since = t
            b.shadowed_by = self.beliefs[rivals[-1]].key

    def _carry_dive_starts(self, matched: dict[int, int], feasible: np.ndarray) -> None:
        """A diving belief left unmatched while a cluster inside its gate went to another belief is the same group
        tracked twice: after the matches, the belief that took the cluster keeps the earlier dive start."""
        winners = set(matched.values())
        for j, b in enumerate(self.beliefs[: feasible.shape[1]]):  # beliefs started in this batch come after
            start = b.state.dive_since_t
            if j in winners or b.state.status == "surfaced" or start is None:
                continue
            for ci, wi in matched.items():
                w = self.beliefs[wi].state
                if bool(feasible[ci, j]) and (w.dive_since_t is None or start < w.dive_since_t):
                    w.dive_since_t = start

    def _associate(self, clusters: list[Cluster]) -> tuple[dict[int, int], set[int], np.ndarray]:
        """Hungarian matching; also the clusters inside a vocal belief's gate (never used to start a belief)."""
        if not clusters or not self.beliefs:
            return {}, set(), np.zeros((len(clusters), len(self.beliefs)), dtype=bool)
        t0 = min(c.t for c in clusters)
        for b in self.beliefs:
            self._predict(b, t0)
        vel = self.track.velocity(t0)
        cost = np.full((len(clusters), len(self.beliefs)), np.inf)
        for j, b in enumerate(self.beliefs):
            w = b.cloud.weights()
            for i, c in enumerate(clusters):
                here = np.array([c.east, c.north]) - vel * (c.t - b.cloud.t)
                alpha = bf.axis_angles(b.cloud, here, c.heading_deg)
                mean, spread, wk = [], [], []
                for lab in (0, 1):
                    m = b.cloud.label == lab
                    s = float(np.sum(w[m]))
                    if s <= 1e-9:
                        continue
                    mu = float(w[m] @ alpha[m]) / s
                    mean.append(mu)
                    spread.append(float(np.sqrt(max(float(w[m] @ (alpha[m] - mu) ** 2) / s, 0.0))))
                    wk.append(s)
                nll, inside = pair_cost(
                    np.array(mean), np.array(spread), np.array(wk), c.axis_deg, self._sigma(c), self.p.gate_deg
                )
                if inside:
                    cost[i, j] = nll + amplitude_cost(c.amplitude_db, b.amplitude_db, self.p.amplitude_scale_db)
        res = assign(np.where(np.isfinite(cost), cost, 1e9), np.isfinite(cost), NEW_GROUP_COST)
        # Only a group being heard blocks a new belief (a second cluster of it is not a new group); a silent
        # belief that coasted into a wide cloud gates almost every bearing, and must not stop a group from starting.
        vocal = np.array([b.state.status == "vocal" for b in self.beliefs])
        gated = {i for i in range(len(clusters)) if np.any(np.isfinite(cost[i]) & vocal)}
        return dict(res.pairs), gated, np.isfinite(cost)

    def _sigma(self, c: Cluster) -> float:
        """Std (deg) of a cluster's axis angle: random part, batch-common part, and array-heading uncertainty."""
        _, _, h = self.track.pose(np.array([c.t - 5.0, c.t + 5.0]))
        turn = abs((float(h[1] - h[0]) + 180.0) % 360.0 - 180.0) * self.p.turn_sigma_factor
        return float(np.sqrt(self.p.bearing_sys_deg**2 + c.sigma_deg**2 + turn**2))

    def _update(self, b: Belief, c: Cluster) -> Emitted:
        self._predict(b, c.t)
        here = np.array([c.east, c.north])
        if b.state.status != "vocal":
            self._reopen(b, c)
        after_turn = heading_changed(self.headings, c.t, 240.0, self.p.turn_detect_deg)
        if (
            after_turn
            and b.cloud.paired
            and amplitudes_agree(c.amplitude_db, b.amplitude_db, self.p.amplitude_scale_db)
        ):
            pred = {k.label: float(bf.axis_angles(_point(k), here, c.heading_deg)[0]) for k in bf.candidates(b.cloud)}
            drop = mirror_to_eliminate(pred, c.axis_deg, self.p.gate_deg)
            if drop is not None:
                bf.eliminate(b.cloud, drop, self.rng)
        bf.update_axis(
            b.cloud,
            here,
            c.heading_deg,
            c.axis_deg,
            self._sigma(c),
            self.p.outlier_prob,
            self.p.side_evidence,
            self.p.side_sigma_deg,
        )
        bf.maybe_resample(b.cloud, self.rng, self.p.ess_fraction, self.p.resolve_weight)
        b.n_matches += 1
        if c.amplitude_db is not None:
            b.amplitude_db = c.amplitude_db if b.amplitude_db is None else 0.7 * b.amplitude_db + 0.3 * c.amplitude_db
        out: Emitted = []
        if b.id is None and b.n_matches >= self.p.confirm_matches:
            out += self._publish(b, max(c.t, self.t))
        before = b.state.status
        on_acoustic_match(b.state, c.t)
        if b.id is not None and b.state.status != before:
            out.append(self._status_event(b, before, max(c.t, self.t), "cluster matched"))
        return out

    def _reopen(self, b: Belief, c: Cluster) -> None:
        """Re-acquired after a silence: restart both mirror hypotheses of the new cluster, weighted by the coast.

        While silent the boat may have turned, so the old cloud can lie near either new mirror line; each new
        hypothesis gets the coasted cloud's density at its mean (mixed with ``reopen_outlier`` of "anywhere within
        three prior ranges"), instead of the coasted cloud being carved by the new bearing alone.

        A belief placed in the world frame (a sighting or a VHF cross fix: its motion follows no boat) restarts both
        at equal weight. Its coast is a free swim with no range prior, and weighting by it did worse: in the 10-run
        noise study (seed 100) the range prior's area for the outlier term gave 116 m at 5 deg against 87 m.
        """
        here = np.array([c.east, c.north])
        old = b.cloud
        w = old.weights()
        d = old.pos - here[None, :]
        r = np.hypot(d[:, 0], d[:, 1])
        lr = np.log(np.maximum(r, 1.0))
        mu = float(w @ lr)
        sd = float(np.sqrt(max(float(w @ (lr - mu) ** 2), 0.0)))
        new = bf.init_cloud(
            self.rng,
            self.p.n_particles,
            c.t,
            here,
            c.heading_deg,
            c.axis_deg,
            self._sigma(c),
            float(np.exp(mu)),
            max(sd, 0.3),
            self.p.relative_speed_sd_mps,
        )
        if b.motion.follow == 0.0:
            b.cloud = new
            return
        spread = np.sqrt(np.sum(w @ (old.pos - w @ old.pos) ** 2))
        bw2 = max(30.0, 0.5 * float(spread)) ** 2
        area = np.pi * (3.0 * b.motion.range_median) ** 2
        for k in bf.candidates(new):
            d2 = np.sum((old.pos - np.array([k.east, k.north])[None, :]) ** 2, axis=1)
            kde = float(w @ np.exp(-0.5 * d2 / bw2)) / (2.0 * np.pi * bw2)
            dens = (1.0 - self.p.reopen_outlier) * kde + self.p.reopen_outlier / area
            new.logw[new.label == k.label] += np.log(max(dens, 1e-300))
        new.logw -= np.max(new.logw)
        b.cloud = new

    def _start_ok(self, c: Cluster) -> bool:
        """A cluster may start a belief when it knows its axis angle to within ``start_max_sigma_deg``: the std of
        its mean (members' random errors averaged) combined with the batch-common error. Judging each member
        instead would never start a belief where every bearing is noisier than that, however many agree."""
        return float(np.hypot(self.p.bearing_sys_deg, c.sigma_deg)) <= self.p.start_max_sigma_deg

    def _new_belief(self, c: Cluster, heard: set[int]) -> Emitted:
        """Start a belief on cluster c; `heard`: indices of the beliefs matched in this batch. A belief started
        earlier in the same batch is unheard too: a fragment of the same group, whose silence this one explains if
        it clicks no more after this one started."""
        self._serial += 1
        cloud = bf.init_cloud(
            self.rng,
            self.p.n_particles,
            c.t,
            np.array([c.east, c.north]),
            c.heading_deg,
            c.axis_deg,
            self._sigma(c),
            self.p.range_prior_m,
            self.p.range_prior_log_sd,
            self.p.relative_speed_sd_mps,
        )
        state = StatusState("vocal", c.t, c.t, c.t, dive_since_t=self._dive_in_progress(c.t))
        # the groups whose clicks these may be: the silent ones, and the vocal ones this batch did not hear (a
        # duplicate most often starts in the batch after its group's last match, before that group is labelled silent)
        cont = frozenset(
            b.key
            for j, b in enumerate(self.beliefs)
            if b.state.status == "silent" or (b.state.status == "vocal" and j not in heard)
        )
        self.beliefs.append(
            Belief(self._serial, cloud, self._motion(), state, c.t, amplitude_db=c.amplitude_db, continues=cont)
        )
        if self.p.confirm_matches <= 1:
            return self._publish(self.beliefs[-1], max(c.t, self.t))
        return []

    def _dive_in_progress(self, t: float) -> float:
        """When the dive of a group first heard at t began, as far as the array knows: the earliest dive start of
        the beliefs still diving (vocal, or silent but not judged surfaced), else t.

        A belief that starts while others are still diving most often re-acquires the same animals (a lost mirror
        side, a fragment that took the clusters); the group's dive clock must not restart then, or the planner takes
        a whale 40 min into its dive for one just down. For a second group heard mid-dive this is still the best
        bound the array has (it dived no later than it was heard; it is timed like the group it swims with), and the
        error is cheap: an early surfacing forecast costs a flight and a battery swap, a late one a missed surfacing.
        """
        starts = [
            b.state.dive_since_t
            for b in self.beliefs
            if b.state.status != "surfaced" and b.state.dive_since_t is not None
        ]
        return min([t, *starts])

    def _silence_explained(self, b: Belief) -> bool:
        """A silent belief is not judged surfaced while a belief that may carry its clicks clicks: one started after its
        last click, during its silence or in the first batch that missed it (`Belief.continues`). Those are most
        likely its own clicks, gone to a new belief after it lost them (a wrong range after a turn puts them outside
        its gate). In 5 deg simulations counting the beliefs started once it was labelled silent halved the false
        surfacings (about 25 per 1.8 h dive cycle of one whale); a duplicate most often starts in the minute before
        that label, in the first batch that missed it, and counts too (docs/estimator.md section 4). The belief stays
        silent, so a group that really surfaced while another started is still a target, with the dive model's prior
        odds of being at the surface (`p_surface`); it keeps its dive clock (a pause, not a new dive, if it clicks
        again). Once it clicks again, a belief started before that click no longer explains a later silence."""
        return self._carried(b)[0]

    def _carried(self, b: Belief) -> tuple[bool, float]:
        """One scan of the beliefs that may carry b's clicks (started after its last click, with b among those they
        continue): whether one of them clicks (`_silence_explained`), and when b's group was last heard as far as
        the array knows, its own last click or a later one of theirs. Once those fall silent too, b's silence counts
        from there: by then the clicks were most likely its own, and a surfacing is judged on the same clock for
        both."""
        last = b.state.last_match_t
        carriers = [o for o in self.beliefs if b.key in o.continues and o.created_t > last]
        vocal = any(o.state.status == "vocal" for o in carriers)
        return vocal, max([last, *(o.state.last_match_t for o in carriers)])

    def p_surface(self, b: Belief, t: float) -> float:
        """Probability (0..1) that belief b's group is at the surface at t: 0 while it clicks, 1 once surfaced; for a
        silent one, the dive model's odds that its silence is the end of the dive rather than a pause. A silence
        another belief's clicks explain (`_silence_explained`) is no evidence: its odds stay the prior, that the
        dive ends within the model's window."""
        s = b.state
        if s.status != "silent":
            return 0.0 if s.status == "vocal" else 1.0
        explained, heard = self._carried(b)
        silent_for = 0.0 if explained else max(t - heard, 0.0)
        return float(self.dive.p_surfacing(silent_for, heard - s.vocal_since_t))

    def _publish(self, b: Belief, t: float) -> Emitted:
        self._published += 1
        b.id = f"g{self._published}"
        return [
            (
                "belief_status",
                {
                    "t": t,
                    "id": b.id,
                    "status": b.state.status,
                    "previous": None,
                    "event": "created",
                    "reason": "new group",
                },
            )
        ]

    def _status_event(self, b: Belief, before: str, t: float, reason: str) -> tuple[str, dict[str, Any]]:
        return (
            "belief_status",
            {
                "t": t,
                "id": b.id,
                "status": b.state.status,
                "previous": before,
                "event": "changed",
                "reason": reason,
                "since_t": b.state.since_t,
            },
        )

    def on_vhf(
        self, t: float, lon: float, lat: float, bearing: float, std: float, freq_mhz: float | None = None
    ) -> Emitted:
        """An unambiguous VHF bearing (compass deg, std deg) from the receiver at (lon, lat).

        Updates every belief with a candidate inside the VHF gate (duplicates of one tagged group stay consistent);
        each becomes ``surfaced`` (tags transmit only at the surface) and, with `freq_mhz`, is remembered as the
        group carrying that tag (for mast pulses, `on_tag_pulse`). Every bearing also updates the tag's VHF-only
        track, which gives each such belief its "whale elsewhere" hypothesis (core/vhf_fix.py).
        """
        origin = self._enu(lon, lat)
        sigma = max(std, self.p.vhf_std_floor_deg)
        here = HeldBearing(t, origin, bearing, sigma, None if freq_mhz is None else round(freq_mhz, 3))
        track, log_else = self._vhf_track(here)
        out: Emitted = []
        explained = False
        for b in self.beliefs:
            self._predict(b, t)
            fits = False
            for k in bf.candidates(b.cloud):
                d = np.array([k.east, k.north]) - origin
                err = abs((np.degrees(np.arctan2(d[0], d[1])) - bearing + 180.0) % 360.0 - 180.0)
                width = self.p.vhf_gate_deg + 2.0 * sigma + np.degrees(k.sd_m / max(float(np.hypot(*d)), 1.0))
                fits = fits or err <= width
            # inside the gate is not enough: a cloud whose particles the bearing misses by several stds could take
            # it only as an outlier, which changes nothing, and the bearing would be lost instead of held for a fix
            if not fits or bf.bearing_inlier_log_odds(b.cloud, origin, bearing, sigma, self.p.outlier_prob) < 0.0:
                continue
            explained = True
            drop_held(b.cloud, self.rng)  # the hypothesis is re-drawn below from the track this bearing updated
            log_density = bf.update_bearing(b.cloud, origin, bearing, sigma, self.p.outlier_prob)
            bf.maybe_resample(b.cloud, self.rng, self.p.ess_fraction, self.p.resolve_weight)
            run = b.vhf_odds[1] if b.vhf_odds is not None and b.vhf_odds[0] == track.serial else None
            odds = elsewhere_odds(log_density, self.p.vhf_elsewhere_prob, log_else, run)
            b.vhf_odds = (track.serial, odds)
            reseed_elsewhere(
                self.rng,
                b.cloud,
                share_of(odds),
                track.pos,
                b.motion.rel_sd,
                t + self.p.vhf_pair_s,
                confirmed=track.n_bearings >= 2,
            )
            if here.tag is not None:
                self._tags.setdefault(here.tag, set()).add(b.key)
            before = b.state.status
            on_vhf_match(b.state, t)
            if b.id is not None and before != b.state.status:
                out.append(self._status_event(b, before, t, "VHF AOA matched"))
        if not explained:
            out += self._vhf_unexplained(here)
        return out + self.on_clock(t)

    def _vhf_track(self, v: HeldBearing) -> tuple[VhfTrack, float]:
        """Update the tag's VHF-only track with bearing v (core/vhf_fix.py): the track, and its log density of v."""
        self._vhf_serial += 1
        track, log_d = track_bearing(
            self.rng,
            self._vhf_tracks.get(v.tag),
            v,
            self.p.n_particles,
            self.p.vhf_max_range_m,
            self._sighted_motion(),
            self.p.outlier_prob,
            self.p.vhf_pair_s,
            self._vhf_serial,
        )
        self._vhf_tracks[v.tag] = track
        return track, log_d

    def _vhf_unexplained(self, v: HeldBearing) -> Emitted:
        """A VHF bearing outside every belief's gate (core/vhf_fix.py). Held; once one crosses a held one, the tagged
        whale is placed there: the beliefs carrying that tag (else the only published belief not clicking) move to
        it, keeping their identity and dive clock, or a new belief starts. A placed belief is a world position, like a
        sighting (no coupling to the boat, no station keeping)."""
        self._vhf_held = [h for h in self._vhf_held if v.t - h.t <= self.p.vhf_pair_s]
        n = self.p.n_particles
        pos = cross_fix(self.rng, n, v, self._vhf_held, self.p.vhf_max_range_m, self.p.sighted_speed_sd_mps)
        if pos is None:
            self._vhf_held.append(v)
            return []
        self._vhf_held = [h for h in self._vhf_held if h.tag != v.tag]
        keys = self._tags.get(v.tag, set()) if v.tag is not None else set()
        targets = [b for b in self.beliefs if b.key in keys and b.id is not None]
        if not targets:
            quiet = [b for b in self.beliefs if b.id is not None and b.state.status != "vocal"]
            targets = quiet if len(quiet) == 1 else []
        out: Emitted = []
        if not targets:
            self._serial += 1
            targets = [
                Belief(
                    self._serial,
                    self._placed(pos, v.t),
                    self._sighted_motion(),
                    StatusState("surfaced", v.t, v.t, v.t),
                    v.t,
                    n_matches=self.p.confirm_matches,
                )
            ]
            self.beliefs.append(targets[0])
            out += self._publish(targets[0], v.t)
        else:
            for b in targets:
                b.cloud, b.motion = self._placed(pos, v.t), self._sighted_motion()
                before = b.state.status
                on_vhf_match(b.state, v.t)
                if before != b.state.status:
                    out.append(self._status_event(b, before, v.t, "VHF AOA fix away from it"))
        if v.tag is not None:
            self._tags.setdefault(v.tag, set()).update(b.key for b in targets)
        return out

    def _placed(self, pos: np.ndarray, t: float) -> bf.Cloud:
        """A resolved cloud at given positions (ENU m), with the sighted model's world velocities."""
        n = pos.shape[0]
        vel = self.p.sighted_speed_sd_mps * self.rng.standard_normal((n, 2))
        return bf.Cloud(pos.copy(), vel, np.zeros(n), np.zeros(n, np.int8), t, False)

    def on_tag_pulse(self, t: float, freq_mhz: float) -> Emitted:
        """The mast receiver heard tag `freq_mhz` (tags transmit only at the surface): a surfacing cue.

        The groups earlier matched by a VHF bearing of that tag become ``surfaced``; with no such group, the cue
        goes to the only group that is silent (a vocal group is clicking, so it is not at the surface); otherwise
        nothing changes (the pulse stays in the log).
        """
        out = self.on_clock(t)
        keys = self._tags.get(round(freq_mhz, 3), set())
        chosen = [b for b in self.beliefs if b.key in keys and b.id is not None]
        if not chosen:
            silent = [b for b in self.beliefs if b.id is not None and b.state.status != "vocal"]
            chosen = silent if len(silent) == 1 else []
        for b in chosen:
            before = b.state.status
            on_vhf_match(b.state, t)
            if before != b.state.status:
                out.append(self._status_event(b, before, t, f"VHF tag {freq_mhz:.3f} MHz heard at the mast"))
        return out

    def on_last_seen(
        self,
        t: float,
        boat_lon: float,
        boat_lat: float,
        range_m: float,
        bearing: float,
        range_sd_frac: float,
        bearing_sd: float,
    ) -> Emitted:
        """Operator sighting: the whale dived at range/bearing from the boat. Seeds or sharpens a resolved belief."""
        boat = self._enu(boat_lon, boat_lat)
        rng = self.rng
        n = self.p.n_particles
        r = range_m * np.exp(range_sd_frac * rng.standard_normal(n))
        br = np.radians(bearing + bearing_sd * rng.standard_normal(n))
        cloud = self._placed(boat[None, :] + r[:, None] * np.stack([np.sin(br), np.cos(br)], axis=1), t)
        self._serial += 1
        b = Belief(
            self._serial,
            cloud,
            self._sighted_motion(),
            StatusState("silent", t, t, t, dive_since_t=t),  # seen diving: its dive began now
            t,
            n_matches=self.p.confirm_matches,
        )
        self.beliefs.append(b)
        return self._publish(b, t) + self.on_clock(t)

    def on_clock(self, t: float) -> Emitted:
        """Advance every belief to t: coast, update statuses, retire stale beliefs."""
        out: Emitted = []
        self.t = max(self.t, t)
        keep: list[Belief] = []
        stale = {b.key for b in self.beliefs if b.id is None and t - b.created_t > self.p.tentative_retire_s}
        alive = {b.key: b.id is not None for b in self.beliefs if b.key not in stale}  # key -> published
        for b in self.beliefs:
            quiet = t - b.state.last_match_t
            if b.key in stale:
                continue
            if b.shadowed_by is not None and b.shadowed_by not in alive:
                # the belief that took its clusters is gone (a tentative one never confirmed, or retired): this one
                # duplicates nothing; with no one left to hear the group, it must not be retired as its duplicate
                b.shadowed_since, b.shadowed_by = None, None
            limit = self.p.retire_s if b.n_matches >= self.p.established_matches else self.p.young_retire_s
            duplicate = (
                b.shadowed_since is not None
                and b.shadowed_by is not None
                and t - b.shadowed_since >= self.p.duplicate_retire_s
                and alive[b.shadowed_by]  # a published group, still tracked (a tentative one may yet be dropped)
            )
            if quiet > limit or duplicate:
                if b.id is None:
                    continue
                out.append(
                    (
                        "belief_status",
                        {
                            "t": t,
                            "id": b.id,
                            "status": b.state.status,
                            "previous": b.state.status,
                            "event": "retired",
                            "reason": "duplicate of a group heard" if duplicate else "not heard for too long",
                        },
                    )
                )
                continue
            self._predict(b, t)
            before = b.state.status
            explained, heard = self._carried(b)
            if not (b.state.status == "silent" and explained):
                on_time(b.state, t, self.p.delta_silent_s, self.dive, self.p.surfacing_probability, heard)
            if b.id is not None and b.state.status != before:
                out.append(self._status_event(b, before, t, "silence"))
            keep.append(b)
        self.beliefs = keep
        return out

    # ------------------------------------------------------------------ outputs
    def snapshot(self, t: float, particles: bool = True) -> dict[str, Any]:
        """The `rendezvous track` line at time t, plus display extras (docs/estimator.md)."""
        out = []
        for b in self.beliefs:
            if b.id is None:
                continue
            item: dict[str, Any] = {
                "id": b.id,
                "status": b.state.status,
                "candidates": self._candidates(b),
                "status_since_t": b.state.since_t,
                "dive_since_t": b.state.dive_since_t,
                "last_match_t": b.state.last_match_t,
                "p_surface": round(self.p_surface(b, t), 4),
                "resolved": not b.cloud.paired,
                "amplitude_db": None if b.amplitude_db is None else round(b.amplitude_db, 2),
            }
            if particles and self.p.display_particles > 0:
                item["particles"] = self._particles(b)
            out.append(item)
        return {"t": t, "beliefs": out, "clusters": self.clusters}

    def _candidates(self, b: Belief) -> list[dict[str, float]]:
        assert self.frame is not None
        cands = bf.candidates(b.cloud)
        lon, lat = self.frame.to_lonlat(np.array([k.east for k in cands]), np.array([k.north for k in cands]))
        ws = [round(k.weight, 6) for k in cands]
        ws[-1] = round(1.0 - sum(ws[:-1]), 6)
        return [
            {"lon": round(float(lo), 7), "lat": round(float(la), 7), "weight": w, "sd_m": round(k.sd_m, 1)}
            for lo, la, w, k in zip(lon, lat, ws, cands, strict=True)
        ]

    def _particles(self, b: Belief) -> list[list[float]]:
        assert self.frame is not None
        pos, w = bf.subsample(b.cloud, self.p.display_particles)
        lon, lat = self.frame.to_lonlat(pos[:, 0], pos[:, 1])
        rows: list[list[float]] = np.column_stack([np.round(lon, 6), np.round(lat, 6), np.round(w, 5)]).tolist()
        return rows

    def _cluster_view(self, c: Cluster, b: Belief | None) -> dict[str, Any]:
        assert self.frame is not None
        lon, lat = self.frame.to_lonlat(c.east, c.north)
        return {
            "t": c.t,
            "bearings_deg": [round(c.bearings[0], 2), round(c.bearings[1], 2)],
            "axis_deg": round(c.axis_deg, 2),
            "std_deg": round(self._sigma(c), 2),
            "amplitude_db": c.amplitude_db,
            "n": c.n,
            "belief": None if b is None else b.id,
            "array": {"lon": round(float(lon), 7), "lat": round(float(lat), 7), "heading_deg": round(c.heading_deg, 2)},
        }

    def advice_due(self, t: float) -> dict[str, Any] | None:
        """Maneuver advice when a maneuver interval has elapsed since the last one (first at the first belief)."""
        if self._next_advice_t is None:
            if not any(b.id is not None for b in self.beliefs):
                return None
            self._next_advice_t = t
        if t < self._next_advice_t:
            return None
        self._next_advice_t = t + self.p.maneuver_interval_s
        pos, heading = self._pose(t)
        boat = self.track.boat_position() or (float(pos[0]), float(pos[1]))
        views = []
        for b in self.beliefs:
            if b.id is None:
                continue
            k = bf.candidates(b.cloud)
            bimodal = len(k) > 1 and k[1].weight >= 0.1
            views.append(BeliefView(b.id, k[0].east, k[0].north, bimodal, b.amplitude_db, b.state.status == "vocal"))
        advice = advise(t, boat, heading, views, self.p.turn_deg, self.p.low_amplitude_db)
        if advice["action"] == "turn":
            advice["hold_s"] = self.p.maneuver_hold_s
            self._turn_advised = (t, float(advice["heading_deg"]))
        return advice

    def _watch_turn(self, t: float, heading: float | None) -> None:
        """Note an advised turn once the boat's course (compass deg at t s; the array heading without boat fixes)
        comes within ``turn_detect_deg`` of the advised heading, before the next advice: the maneuver began at the
        heading sample before and lasts the advised ``maneuver_hold_s``. Kept for 10 min after it ends."""
        if heading is None:
            return
        before, self._heading_t = self._heading_t, max(self._heading_t, t)
        self.maneuvers = [w for w in self.maneuvers if w.end >= t - 600.0]
        if self._turn_advised is None or t < before:
            return
        ta, want = self._turn_advised
        if t - ta > self.p.maneuver_interval_s:
            self._turn_advised = None
        elif abs(float(angle_diff(heading, want))) <= self.p.turn_detect_deg:
            start = max(ta, before)
            span = self.p.sighted_tau_s  # the group's own velocity is correlated over this long
            fe, fn = self.track.followed(np.array([start - span, start]))
            v = (float(fe[1] - fe[0]) / span, float(fn[1] - fn[0]) / span)
            self.maneuvers.append(Maneuver(start, start + self.p.maneuver_hold_s, v))
            self._turn_advised = None


def _point(k: bf.Candidate) -> bf.Cloud:
    """A one-particle cloud at a candidate's mean (to reuse the geometry helpers)."""
    return bf.Cloud(np.array([[k.east, k.north]]), np.zeros((1, 2)), np.zeros(1), np.zeros(1, np.int8), 0.0, False)
