"""Group separation: split one batch of towed-array bearings into whale groups (GMM + BIC).

Representation. A linear array measures the axis angle a in [0, 180] degrees; both mirror bearings heading +- a
share it, so a mirror pair is ONE value and clustering it never splits a pair. The axis angle is the world
bearing relative to the axis folded at the axis itself: 0 and 180 are the two ends of the axis (toward and away
from the boat), reflecting boundaries, not neighbours. The fold therefore leaves no wrap-around to handle in
this value (359 vs 1 degree of world bearing relative to the heading both become ~1); world bearings, which do
wrap, are only formed after clustering, from circular means.

Model selection: `sklearn.mixture.GaussianMixture` with n = 1..min(k, m // 2) components, the n with the minimum
`bic()` wins. EM starts from quantile means (deterministic), capped at ``max_iter`` iterations. A batch is one
cluster without fitting when its angles all lie within ``single_spread_deg`` (the common case), or when no gap
between consecutive sorted angles exceeds twice the variance floor: with components no narrower than the floor, a
second component cannot pay its BIC penalty without such a gap.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Detections:
    """One batch's usable bearings, one entry per detection (arrays of equal length).

    t: time (s); axis: axis angle (deg, 0..180); sigma: measurement std (deg, > 0); amp: received level (dB, NaN if
    unknown); east/north: array position (ENU m) at that time; heading: array axis (compass deg, toward the boat).
    """

    t: FloatArray
    axis: FloatArray
    sigma: FloatArray
    amp: FloatArray
    east: FloatArray
    north: FloatArray
    heading: FloatArray

    @property
    def size(self) -> int:
        return int(self.t.size)


@dataclass(frozen=True, slots=True)
class Cluster:
    """One group's bearings in a batch, summarised as a single axis-angle measurement.

    axis_deg: weighted mean axis angle; sigma_deg: std of that mean (random part only, degrees); spread_deg: std of
    the members; t, east, north, heading_deg: mean time and array pose; bearings: the mirror pair of world
    bearings (heading + axis, heading - axis), compass deg; amplitude_db: mean level or None; n: members.
    """

    axis_deg: float
    sigma_deg: float
    spread_deg: float
    t: float
    east: float
    north: float
    heading_deg: float
    bearings: tuple[float, float]
    amplitude_db: float | None
    n: int


def _summarise(d: Detections, idx: NDArray[np.intp]) -> Cluster:
    w = 1.0 / d.sigma[idx] ** 2
    sw = float(np.sum(w))
    # Average the two mirror bearings separately (they are continuous in the heading), then re-fold.
    hr = np.radians(d.heading[idx])
    plus = hr + np.radians(d.axis[idx])
    minus = hr - np.radians(d.axis[idx])
    bp = float(np.degrees(np.arctan2(w @ np.sin(plus), w @ np.cos(plus))))
    bm = float(np.degrees(np.arctan2(w @ np.sin(minus), w @ np.cos(minus))))
    half = ((bp - bm + 180.0) % 360.0 - 180.0) / 2.0
    heading = (bm + half) % 360.0
    h0 = float(np.degrees(np.arctan2(w @ np.sin(hr), w @ np.cos(hr))))
    if abs((heading - h0 + 180.0) % 360.0 - 180.0) > 90.0:
        heading = (heading + 180.0) % 360.0
    axis = float(abs((bp - heading + 180.0) % 360.0 - 180.0))
    amps = d.amp[idx]
    amps = amps[np.isfinite(amps)]
    spread = float(np.sqrt(np.average((d.axis[idx] - np.average(d.axis[idx], weights=w)) ** 2, weights=w)))
    return Cluster(
        axis_deg=axis,
        sigma_deg=float(np.sqrt(1.0 / sw)),
        spread_deg=spread,
        t=float(np.average(d.t[idx], weights=w)),
        east=float(np.average(d.east[idx], weights=w)),
        north=float(np.average(d.north[idx], weights=w)),
        heading_deg=heading,
        bearings=((heading + axis) % 360.0, (heading - axis) % 360.0),
        amplitude_db=float(np.mean(amps)) if amps.size else None,
        n=int(idx.size),
    )


def one_component_bic(x: FloatArray, reg_var: float) -> float:
    """BIC of one Gaussian on the 1-D sample x, in closed form: EM's fixed point is the sample mean and the sample
    variance plus the floor ``reg_var``; two parameters."""
    var = float(np.var(x)) + reg_var
    loglik = -0.5 * float(np.sum(np.log(2.0 * np.pi * var) + (x - float(np.mean(x))) ** 2 / var))
    return -2.0 * loglik + 2.0 * float(np.log(x.size))


def choose_components(x: FloatArray, k: int, max_iter: int, reg_var: float = 1.0, seed: int = 0) -> NDArray[np.intp]:
    """GMM labels of the 1-D sample x with n <= k components chosen by minimum BIC (labels 0..n-1).

    EM starts from quantile means (``means_init``); ``seed`` only feeds sklearn's random responsibility
    initialisation, which those means override.
    """
    m = x.size
    n_max = max(1, min(k, m // 2))
    if n_max == 1:
        return np.zeros(m, dtype=np.intp)
    from sklearn.exceptions import ConvergenceWarning  # imported on first need: ~1 s on this machine
    from sklearn.mixture import GaussianMixture

    data = x.reshape(-1, 1)
    best_bic = one_component_bic(x, reg_var)
    best: NDArray[np.intp] = np.zeros(m, dtype=np.intp)
    for n in range(2, n_max + 1):
        means = np.quantile(x, (np.arange(n) + 0.5) / n).reshape(-1, 1)
        # 1-D data: "diag" is the same model as "full" without the Cholesky calls, and "random_from_data" skips the
        # k-means++ pass whose responsibilities the given means override (same fit, about a third faster)
        gmm = GaussianMixture(
            n,
            covariance_type="diag",
            max_iter=max_iter,
            reg_covar=reg_var,
            means_init=means,
            init_params="random_from_data",
            random_state=seed,
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gmm.fit(data)
        bic = float(gmm.bic(data))
        if bic < best_bic - 1e-9:
            best_bic = bic
            best = gmm.predict(data).astype(np.intp)
    # Relabel to 0..n-1 in order of first appearance (empty components vanish).
    _, labels = np.unique(best, return_inverse=True)
    return labels.astype(np.intp)


def group_batch(
    d: Detections, k: int, single_spread_deg: float, max_iter: int, floor_deg: float = 1.0
) -> list[Cluster]:
    """Clusters of one batch, ordered by mean axis angle. Empty batch -> [].

    ``floor_deg``: no component narrower than this (the GMM's variance floor, degrees): groups closer than the
    batch-common bearing error cannot be told apart.
    """
    if d.size == 0:
        return []
    x = d.axis
    gap = float(np.max(np.diff(np.sort(x)))) if d.size > 1 else 0.0
    if d.size < 4 or k <= 1 or float(np.max(x) - np.min(x)) <= single_spread_deg or gap <= 2.0 * floor_deg:
        labels = np.zeros(d.size, dtype=np.intp)
    else:
        labels = choose_components(x, k, max_iter, max(floor_deg, 1e-3) ** 2)
    out = [_summarise(d, np.flatnonzero(labels == lab)) for lab in np.unique(labels)]
    return sorted(out, key=lambda c: c.axis_deg)
