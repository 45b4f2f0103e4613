"""`EstimatorParams`: every tunable of the acoustic/VHF state estimator, with units, bounds and why.

One flat frozen dataclass (the config section ``[estimator]``). Defaults are physical or operational facts, not fits
to any recording; docs/estimator.md gives the reasoning for each.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any


def _f(default: Any, unit: str, doc: str, **bounds: float) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc, **bounds})


@dataclass(frozen=True)
class EstimatorParams:
    """Tunables of group separation, beliefs, matching, surfacing, maneuvers and VHF fusion."""

    # ---- group separation (GMM + BIC)
    max_groups: int = _f(3, "", "k: most whale groups expected in one batch (GMM components n <= k)", ge=1, le=10)
    gmm_max_iter: int = _f(30, "", "EM iterations cap per GMM fit", ge=5, le=500)
    single_cluster_spread_deg: float = _f(
        8.0, "deg", "a batch whose axis angles all lie within this span is one cluster (no GMM)", ge=0.0, le=90.0
    )
    min_cluster_detections: int = _f(
        1, "", "detections a cluster needs to start a belief (confirmation follows)", ge=1, le=50
    )
    start_max_sigma_deg: float = _f(
        10.0, "deg", "a cluster must know its axis angle to within this std to start a belief", gt=0.0, le=90.0
    )
    # ---- measurement model
    std_floor_deg: float = _f(1.0, "deg", "std used for a bearing whose std is 0 or missing", gt=0.0, le=30.0)
    std_max_deg: float = _f(
        30.0, "deg", "bearings with a larger std carry no usable direction and are dropped", gt=0.0, le=180.0
    )
    bearing_sys_deg: float = _f(
        5.0,
        "deg",
        "error common to a batch (array heading and shape, refraction); does not average out",
        ge=0.0,
        le=30.0,
    )
    side_evidence: float = _f(
        0.25,
        "",
        "weight of one batch's left/right evidence (batch period / bearing-error correlation time)",
        gt=0.0,
        le=1.0,
    )
    side_sigma_deg: float = _f(
        0.0,
        "deg",
        "array-axis uncertainty added when weighing left against right (feathering, snaking)",
        ge=0.0,
        le=45.0,
    )
    turn_sigma_factor: float = _f(
        1.0, "", "bearing std added per degree the array heading turns within +-5 s of a cluster", ge=0.0, le=10.0
    )
    outlier_prob: float = _f(
        0.05, "", "probability a cluster mean is unrelated to the belief (robust likelihood)", ge=0.0, le=0.5
    )
    # ---- beliefs (particle filter)
    n_particles: int = _f(
        4000,
        "",
        "particles per belief (left/right evidence is weak: fewer make the side a coin flip)",
        ge=50,
        le=100_000,
    )
    ess_fraction: float = _f(
        0.5, "", "resample when the effective sample size falls below this fraction", gt=0.0, le=1.0
    )
    range_prior_m: float = _f(
        150.0, "m", "median range from the array of a newly heard group (no operator sighting)", gt=1.0, le=20_000.0
    )
    range_prior_log_sd: float = _f(
        0.5, "", "log-normal spread of the range prior (0.5: 95 % within x/2.7..x*2.7)", gt=0.0, le=3.0
    )
    station_keeping_s: float = _f(
        600.0,
        "s",
        "time scale on which the followed group's range relaxes to the prior (crew keeps station)",
        gt=0.0,
        le=1e7,
    )
    max_speed_mps: float = _f(4.0, "m/s", "whale speed bound (sperm whale bursts; cruise is 1-2 m/s)", gt=0.0, le=15.0)
    relative_speed_sd_mps: float = _f(
        0.2, "m/s", "std of the whale's velocity relative to the boat following it, per axis", gt=0.0, le=5.0
    )
    silent_speed_sd_mps: float = _f(
        0.6,
        "m/s",
        "the same while the group is silent (at the surface the crew repositions, the whale turns)",
        gt=0.0,
        le=5.0,
    )
    reopen_outlier: float = _f(
        0.2,
        "",
        "after a silence, chance the coasted belief is wrong when it picks a side of the new mirror pair",
        gt=0.0,
        lt=1.0,
    )
    sighted_speed_sd_mps: float = _f(
        0.7,
        "m/s",
        "std of the world velocity, per axis, of a group placed by a sighting (it moves on its own, not with the boat)",
        gt=0.0,
        le=5.0,
    )
    sighted_tau_s: float = _f(300.0, "s", "correlation time of that world velocity", gt=0.0, le=1e5)
    relative_tau_s: float = _f(40.0, "s", "correlation time of that relative velocity", gt=0.0, le=1e5)
    max_step_s: float = _f(30.0, "s", "longest prediction step (longer gaps are split)", gt=0.0, le=600.0)
    resolve_weight: float = _f(
        0.02, "", "a mirror candidate lighter than this is eliminated (belief resolved)", ge=0.0, le=0.5
    )
    # ---- matching and lifecycle
    gate_deg: float = _f(25.0, "deg", "largest axis-angle difference for a cluster to match a belief", gt=0.0, le=90.0)
    amplitude_scale_db: float = _f(
        6.0, "dB", "amplitude std in matching (a difference this big costs 0.5 nat)", gt=0.0, le=60.0
    )
    confirm_matches: int = _f(
        3, "", "matched batches (the first included) before a new belief is published", ge=1, le=20
    )
    tentative_retire_s: float = _f(
        60.0, "s", "a new belief not confirmed within this long is dropped", gt=0.0, le=3600.0
    )
    established_matches: int = _f(
        12,
        "",
        "matched batches (2 min of clicking) after which a belief is kept for retire_s, not young_retire_s",
        ge=1,
        le=1000,
    )
    duplicate_retire_s: float = _f(
        120.0,
        "s",
        "a belief whose bearings keep going to another, heard belief for this long is a duplicate and is retired",
        gt=0.0,
        le=86_400.0,
    )
    young_retire_s: float = _f(
        900.0,
        "s",
        "fewer matches: retired after this long without one (longer than a 9 +- 3 min surfacing)",
        gt=0.0,
        le=86_400.0,
    )

    retire_s: float = _f(
        3600.0, "s", "a belief is retired after this long without any match (no longer near)", gt=0.0, le=86_400.0
    )
    # ---- surfacing status
    delta_silent_s: float = _f(60.0, "s", "no matched cluster for this long -> status silent", gt=0.0, le=3600.0)
    surfacing_silence_s: float = _f(
        180.0, "s", "fallback dive model: a silence this long after clicking is a surfacing", gt=0.0, le=7200.0
    )
    surfacing_probability: float = _f(0.5, "", "dive-model probability above which silent -> surfaced", gt=0.0, lt=1.0)
    # ---- maneuvers
    maneuver_interval_s: float = _f(300.0, "s", "how often maneuver advice is given", gt=0.0, le=7200.0)
    turn_deg: float = _f(90.0, "deg", "size of the advised sharp turn", gt=0.0, le=180.0)
    turn_detect_deg: float = _f(
        30.0, "deg", "array heading change that counts as a maneuver (mirror test)", gt=0.0, le=180.0
    )
    maneuver_hold_s: float = _f(
        120.0,
        "s",
        "how long the crew holds an advised turn (sent with the advice); meanwhile the boat does not follow a group",
        gt=0.0,
        le=1800.0,
    )
    low_amplitude_db: float = _f(
        120.0, "dB", "nearest group quieter than this -> advise heading along its last bearing", ge=0.0, le=250.0
    )
    # ---- geometry and VHF
    tow_length_m: float = _f(
        100.0,
        "m",
        "array distance astern of the boat GPS along its track (calibrated online when possible)",
        ge=0.0,
        le=2000.0,
    )
    vhf_gate_deg: float = _f(30.0, "deg", "largest VHF bearing difference for a match (plus 2 std)", gt=0.0, le=180.0)
    vhf_std_floor_deg: float = _f(3.0, "deg", "smallest std trusted for a VHF bearing", gt=0.0, le=45.0)
    vhf_max_range_m: float = _f(
        2000.0,
        "m",
        "farthest a tag is heard (100 mW fish tracker): how far along a bearing the whale may be",
        gt=0.0,
        le=20_000.0,
    )
    vhf_elsewhere_prob: float = _f(
        0.05,
        "",
        "probability, before each VHF bearing a belief explains, that the belief has gone wrong and the tagged whale "
        "is where its VHF bearings alone say (a range the bearings cannot see, a belief that rode with the boat): "
        "core/vhf_fix.py",
        ge=0.0,
        lt=1.0,
    )
    vhf_pair_s: float = _f(
        180.0,
        "s",
        "a VHF bearing no belief explains waits this long for a second that crosses it; a tag's VHF-only track ends "
        "after this long without a bearing, and the 'whale elsewhere' particles a lone bearing gave a belief lapse "
        "then (one alone may be an outlier)",
        gt=0.0,
        le=3600.0,
    )
    display_particles: int = _f(200, "", "particles per belief in a snapshot, for display", ge=0, le=5000)

    def replace(self, **changes: Any) -> EstimatorParams:
        """A copy with some fields changed (unknown names raise TypeError)."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        unknown = set(changes) - set(data)
        if unknown:
            raise TypeError(f"unknown EstimatorParams field(s): {', '.join(sorted(unknown))}")
        data.update(changes)
        return EstimatorParams(**data)


def check_params(p: EstimatorParams) -> None:
    """Raise ValueError when a field is outside its metadata bounds."""
    for f in fields(p):
        v = getattr(p, f.name)
        m = f.metadata
        if (
            ("ge" in m and v < m["ge"])
            or ("gt" in m and v <= m["gt"])
            or ("le" in m and v > m["le"])
            or ("lt" in m and v >= m["lt"])
        ):
            raise ValueError(f"estimator.{f.name} = {v} is outside its bounds")
