"""Bootstrap intervals and Welch's test against closed forms."""

import math

import numpy as np
import pytest

from ltlmon_rl.experiments.statistics import bootstrap_ci, incomplete_beta, welch_test


@pytest.mark.parametrize("t", [0.3, 1.0, 2.5, 12.0])
def test_t_tail_matches_closed_forms_for_one_and_two_degrees_of_freedom(t):
    # two-sided p of Student's t: I_{v/(v+t^2)}(v/2, 1/2); v=1 is Cauchy, v=2 has a closed form too
    cauchy = 1 - 2 / math.pi * math.atan(t)
    assert incomplete_beta(0.5, 0.5, 1 / (1 + t * t)) == pytest.approx(cauchy, rel=1e-9)
    two = 1 - t / math.sqrt(2 + t * t)
    assert incomplete_beta(1.0, 0.5, 2 / (2 + t * t)) == pytest.approx(two, rel=1e-9)


def test_t_critical_values():
    # tabulated 97.5% quantiles of Student's t: p = 0.05 exactly there
    for dof, quantile in ((5, 2.570582), (10, 2.228139), (30, 2.042272)):
        assert incomplete_beta(dof / 2, 0.5, dof / (dof + quantile ** 2)) == pytest.approx(0.05, abs=2e-6)


def test_welch_test_equal_variances_reduces_to_students():
    a, b = [1.0, 2.0, 3.0, 4.0, 5.0], [3.0, 4.0, 5.0, 6.0, 7.0]
    t, p = welch_test(a, b)
    # equal sizes and variances: t = -2 / sqrt(2.5/5 * 2) = -2, dof = 8; tabulated p(|t| > 2, 8) = 0.0805
    assert t == pytest.approx(-2.0)
    assert p == pytest.approx(0.08052, abs=1e-4)


def test_welch_test_edge_cases():
    assert welch_test([0.0, 0.0, 0.0], [0.0, 0.0]) == (0.0, 1.0)
    assert welch_test([1.0, 1.0], [0.0, 0.0])[1] == 0.0
    assert all(math.isnan(v) for v in welch_test([1.0], [0.0, 1.0]))


def test_bootstrap_interval_brackets_the_mean_and_shrinks_with_more_data():
    rng = np.random.default_rng(1)
    small, large = rng.normal(size=5), rng.normal(size=500)
    lo_s, hi_s = bootstrap_ci(small)
    lo_l, hi_l = bootstrap_ci(large)
    assert lo_s < small.mean() < hi_s and lo_l < large.mean() < hi_l
    assert hi_l - lo_l < (hi_s - lo_s) / 3
    assert bootstrap_ci(small) == (lo_s, hi_s)          # seeded: tables rebuild identically
    assert all(math.isnan(v) for v in bootstrap_ci([]))


def test_t_interval_uses_tabulated_quantiles():
    from ltlmon_rl.experiments.statistics import t_interval, t_quantile

    assert t_quantile(0.95, 4) == pytest.approx(2.776445, abs=1e-5)
    assert t_quantile(0.95, 1) == pytest.approx(12.7062, abs=1e-3)
    low, high = t_interval([1.0, 2.0, 3.0, 4.0, 5.0])       # mean 3, s = 1.5811, n = 5
    assert (low, high) == pytest.approx((3 - 2.776445 * 1.5811388 / 5 ** 0.5, 3 + 2.776445 * 1.5811388 / 5 ** 0.5))
    assert all(math.isnan(v) for v in t_interval([1.0]))


def test_bootstrap_cell_prints_the_mean_and_the_bootstrap_interval():
    from ltlmon_rl.experiments.statistics import bootstrap_cell, bootstrap_ci

    values = [0.0, 1.0, 1.0, 0.0, 1.0]
    low, high = bootstrap_ci(values)
    assert bootstrap_cell(values) == f"0.60 [{low:.2f}, {high:.2f}]"
    assert bootstrap_cell([3.0, 5.0], 0) == "4 [3, 5]"


def test_t_cell_is_the_mean_and_its_t_interval_leaving_missing_values_out():
    from ltlmon_rl.experiments.statistics import t_cell, t_interval

    low, high = t_interval([1.0, 2.0, 3.0])
    assert t_cell([1.0, None, 2.0, float("nan"), 3.0]) == f"2.000 [{low:.3f}, {high:.3f}]"
    assert t_cell([2.5], digits=2) == "2.50" and t_cell([None]) == "-"


def test_paired_test_matches_scipy_and_its_edge_cases():
    from ltlmon_rl.experiments.statistics import paired_test

    scipy_stats = pytest.importorskip("scipy.stats")
    a, b = [15.93, 16.02, 16.33, 14.1], [2.67, 2.68, 1.36, 3.0]
    t, p = paired_test(a, b)
    expected = scipy_stats.ttest_rel(a, b)
    assert t == pytest.approx(expected.statistic) and p == pytest.approx(expected.pvalue)
    assert paired_test([1, 2], [1, 2]) == (0.0, 1.0) and paired_test([2, 3], [1, 2])[1] == 0.0
    assert all(map(math.isnan, paired_test([1], [2])))
