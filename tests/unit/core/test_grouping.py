"""Group separation: GMM + BIC on axis angles (core/grouping.py)."""

from __future__ import annotations

import numpy as np
import pytest

from rendezvous.core.grouping import Detections, choose_components, group_batch, one_component_bic


def _dets(axis: list[float], sigma: float = 1.0, heading: float = 90.0) -> Detections:
    a = np.array(axis, dtype=np.float64)
    z = np.zeros_like(a)
    return Detections(np.arange(a.size, dtype=np.float64), a, np.full_like(a, sigma), z * np.nan, z, z, z + heading)


def test_tight_batch_is_one_cluster_without_fitting() -> None:
    cl = group_batch(_dets([50.0, 51.0, 52.5, 49.0, 50.5]), k=3, single_spread_deg=8.0, max_iter=30)
    assert len(cl) == 1
    c = cl[0]
    assert abs(c.axis_deg - 50.6) < 0.2 and c.n == 5
    assert abs(c.bearings[0] - 140.6) < 0.2 and abs(c.bearings[1] - 39.4) < 0.2


def test_two_groups_are_separated_and_n_never_exceeds_k() -> None:
    rng = np.random.default_rng(0)
    axis = list(40 + 1.5 * rng.standard_normal(12)) + list(120 + 1.5 * rng.standard_normal(12))
    two = group_batch(_dets(axis), k=3, single_spread_deg=8.0, max_iter=30, floor_deg=5.0)
    assert len(two) == 2
    assert abs(two[0].axis_deg - 40.0) < 1.5 and abs(two[1].axis_deg - 120.0) < 1.5
    assert two[0].n == 12 and two[1].n == 12
    one = group_batch(_dets(axis), k=1, single_spread_deg=8.0, max_iter=30)
    assert len(one) == 1
    three = list(axis) + list(170 + rng.standard_normal(12))
    assert len(group_batch(_dets(three), k=2, single_spread_deg=8.0, max_iter=30, floor_deg=5.0)) <= 2


def test_unimodal_noise_prefers_one_component() -> None:
    rng = np.random.default_rng(3)
    x = 70 + 6.0 * rng.standard_normal(30)
    labels = choose_components(x, k=3, max_iter=30, reg_var=25.0)
    assert len(set(labels.tolist())) == 1


def test_degenerate_batches() -> None:
    assert group_batch(_dets([]), 3, 8.0, 30) == []
    single = group_batch(_dets([33.0]), 3, 8.0, 30)
    assert len(single) == 1 and single[0].n == 1
    same = group_batch(_dets([77.0] * 9), 3, 8.0, 30)
    assert len(same) == 1 and abs(same[0].axis_deg - 77.0) < 1e-9 and same[0].spread_deg < 1e-9
    # Identical values but far apart from another identical set: still no crash, two clusters.
    pair = group_batch(_dets([10.0] * 6 + [150.0] * 6), 3, 8.0, 30, floor_deg=5.0)
    assert sorted(round(c.axis_deg) for c in pair) == [10, 150]


def test_endfire_angles_stay_in_range() -> None:
    cl = group_batch(_dets([0.0, 0.5, 1.0, 179.0, 179.5, 180.0], heading=10.0), 3, 8.0, 30, floor_deg=5.0)
    assert all(0.0 <= c.axis_deg <= 180.0 for c in cl)
    assert len(cl) == 2  # toward the boat and away from it are the two ends of the axis, not neighbours


def test_one_component_bic_in_closed_form_equals_sklearns() -> None:
    """choose_components scores n = 1 without EM: its BIC must be the one sklearn's fit gives."""
    import warnings

    from sklearn.exceptions import ConvergenceWarning
    from sklearn.mixture import GaussianMixture

    rng = np.random.default_rng(5)
    for _ in range(30):
        x = rng.uniform(0, 180) + rng.normal(0, rng.uniform(0.5, 20), size=int(rng.integers(4, 120)))
        reg = float(rng.uniform(0.01, 4.0))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            g = GaussianMixture(1, reg_covar=reg, means_init=[[float(np.median(x))]]).fit(x.reshape(-1, 1))
        assert one_component_bic(x, reg) == pytest.approx(g.bic(x.reshape(-1, 1)), rel=1e-12)


def test_the_fit_is_the_full_covariance_k_means_fit_it_replaced() -> None:
    """1-D data: the "diag" / "random_from_data" fit labels every batch as the "full" / "k-means++" one did."""
    import warnings

    from sklearn.mixture import GaussianMixture

    rng = np.random.default_rng(7)
    for _ in range(20):
        x = np.concatenate([rng.normal(rng.uniform(10, 80), 5, 6), rng.normal(rng.uniform(90, 170), 8, 7)])
        best_bic, best = one_component_bic(x, 25.0), np.zeros(x.size, dtype=np.intp)
        for n in (2, 3):
            means = np.quantile(x, (np.arange(n) + 0.5) / n).reshape(-1, 1)
            g = GaussianMixture(
                n,
                covariance_type="full",
                max_iter=30,
                reg_covar=25.0,
                means_init=means,
                init_params="k-means++",
                random_state=0,
            )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                g.fit(x.reshape(-1, 1))
            if g.bic(x.reshape(-1, 1)) < best_bic - 1e-9:
                best_bic, best = float(g.bic(x.reshape(-1, 1))), g.predict(x.reshape(-1, 1))
        _, ref = np.unique(best, return_inverse=True)
        assert np.array_equal(choose_components(x, 3, 30, 25.0), ref)
