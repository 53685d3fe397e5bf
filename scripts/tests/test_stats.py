"""The statistics against values computed independently of the code under test."""
import math
import random

import numpy as np
import pytest
from scipy import stats as sps

from arena_experiments.stats import compare, f_test, format_p, student_t_test, welch_t_test

# R's `sleep` data set (Cushny and Peebles), the example of R's t.test and var.test pages.
SLEEP_1 = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0]
SLEEP_2 = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4]


def _var(x):
    m = sum(x) / len(x)
    return sum((v - m) ** 2 for v in x) / (len(x) - 1)


def _beta_cdf(z, a, b, n=20000):
    """Regularized incomplete beta I_z(a, b) by composite Simpson on t^(a-1) (1-t)^(b-1),
    normalized by the same integral over [0, 1] (pure Python; a, b >= 1 so it is bounded)."""
    def integral(hi):
        h = hi / n
        s = 0.0
        for i in range(n + 1):
            t = i * h
            w = 1 if i in (0, n) else (4 if i % 2 else 2)
            s += w * (t ** (a - 1)) * ((1 - t) ** (b - 1))
        return s * h / 3
    return integral(z) / integral(1.0)


def _f_cdf(x, d1, d2):
    """F distribution CDF from its definition: I_{d1 x / (d1 x + d2)}(d1/2, d2/2)."""
    return _beta_cdf(d1 * x / (d1 * x + d2), d1 / 2, d2 / 2)


# ------------------------------------------------------------------ F-test

def test_f_test_r_sleep_example():
    # R: var.test(extra ~ group, data = sleep) -> F = 0.7983, num df = 9, denom df = 9,
    # p-value = 0.7427
    r = f_test(SLEEP_1, SLEEP_2)
    assert r.dfn == 9 and r.dfd == 9
    assert r.f == pytest.approx(0.7983, abs=5e-5)
    assert r.p == pytest.approx(0.7427, abs=5e-5)


def test_f_test_closed_form_2_2():
    # F(2, 2) has CDF x / (1 + x): with three observations per sample p = 2 min(F/(1+F), 1/(1+F))
    x, y = [1.0, 2.0, 4.0], [3.0, 3.5, 3.7]
    F = _var(x) / _var(y)
    want = 2 * min(F / (1 + F), 1 / (1 + F))
    r = f_test(x, y)
    assert r.f == pytest.approx(F)
    assert r.p == pytest.approx(want, rel=1e-12)


def test_f_test_closed_form_dfd_2():
    # F(d1, 2) has CDF (d1 x / (d1 x + 2))^(d1/2)
    x = [2.0, 5.0, 1.0, 7.0, 3.0, 9.0]  # d1 = 5
    y = [4.0, 4.5, 6.0]  # d2 = 2
    F = _var(x) / _var(y)
    cdf = (5 * F / (5 * F + 2)) ** 2.5
    r = f_test(x, y)
    assert r.p == pytest.approx(min(1.0, 2 * min(cdf, 1 - cdf)), rel=1e-10)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_f_test_against_numerical_integration(seed):
    rng = random.Random(seed)
    x = [rng.gauss(0, 1.0) for _ in range(12)]
    y = [rng.gauss(0, 1.8) for _ in range(9)]
    F = _var(x) / _var(y)
    c = _f_cdf(F, 11, 8)
    want = min(1.0, 2 * min(c, 1 - c))
    assert f_test(x, y).p == pytest.approx(want, abs=1e-6)


def test_f_test_is_symmetric_and_capped():
    x, y = [1, 2, 3, 4, 8], [2, 3, 2, 5, 4, 6]
    assert f_test(x, y).p == pytest.approx(f_test(y, x).p)
    same = [1.0, 2.0, 3.0]
    assert f_test(same, [10.0, 11.0, 12.0]).p == pytest.approx(1.0)


# ------------------------------------------------------------------ t-tests

def test_t_tests_r_sleep_example():
    # R: t.test(extra ~ group, data = sleep) -> t = -1.8608, df = 17.776, p-value = 0.07939
    w = welch_t_test(SLEEP_1, SLEEP_2)
    assert w.t == pytest.approx(-1.8608, abs=5e-5)
    assert w.df == pytest.approx(17.776, abs=5e-4)
    assert w.p == pytest.approx(0.07939, abs=5e-6)
    # R: t.test(extra ~ group, data = sleep, var.equal = TRUE) -> df = 18, p-value = 0.07919
    s = student_t_test(SLEEP_1, SLEEP_2)
    assert s.df == 18
    assert s.t == pytest.approx(-1.8608, abs=5e-5)
    assert s.p == pytest.approx(0.07919, abs=5e-6)


def test_student_hand_formula_df2():
    # n1 + n2 - 2 = 2: the t(2) two-sided tail is 1 - |t| / sqrt(t^2 + 2)
    x, y = [1.0, 3.0], [6.0, 7.0]
    sp2 = (_var(x) + _var(y)) / 2
    t = (2.0 - 6.5) / math.sqrt(sp2 * (1 / 2 + 1 / 2))
    r = student_t_test(x, y)
    assert r.t == pytest.approx(t)
    assert r.p == pytest.approx(1 - abs(t) / math.sqrt(t * t + 2), rel=1e-12)


def test_welch_hand_formula():
    x = [3.1, 4.5, 2.2, 5.9, 4.4, 3.0]
    y = [8.0, 1.5, 12.2, 6.1]
    a, b = _var(x) / len(x), _var(y) / len(y)
    t = (sum(x) / len(x) - sum(y) / len(y)) / math.sqrt(a + b)
    df = (a + b) ** 2 / (a * a / (len(x) - 1) + b * b / (len(y) - 1))
    r = welch_t_test(x, y)
    assert r.t == pytest.approx(t)
    assert r.df == pytest.approx(df)
    assert r.p == pytest.approx(2 * sps.t.sf(abs(t), df))


@pytest.mark.parametrize("seed", range(5))
def test_t_tests_match_scipy(seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(5, 2, size=12)
    y = rng.normal(6, 4, size=12)
    for equal, ours in ((True, student_t_test), (False, welch_t_test)):
        ref = sps.ttest_ind(x, y, equal_var=equal)
        got = ours(x, y)
        assert got.t == pytest.approx(ref.statistic, rel=1e-10)
        assert got.p == pytest.approx(ref.pvalue, rel=1e-9)


# ------------------------------------------------------------------ the paper's procedure

def test_compare_chooses_welch_when_variances_differ():
    x = [10, 11, 9, 10, 10.5, 9.5, 10, 10.2, 9.8, 10.1, 9.9, 10]
    y = [2, 15, 7, 22, 0, 11, 18, 3, 9, 25, 1, 14]
    c = compare(x, y)
    assert c.ftest.p < 0.05 and c.ttest.kind == "welch"
    c2 = compare(SLEEP_1, SLEEP_2)
    assert c2.ftest.p >= 0.05 and c2.ttest.kind == "student"
    assert c2.ttest.p == pytest.approx(0.07919, abs=5e-6)


def test_degenerate_both_constant():
    # both samples zero variance: F p = 1; equal means -> t p = 1, different means -> t p = 0
    c = compare([3, 3, 3, 3], [3, 3, 3])
    assert c.ftest.p == 1.0 and c.ttest.kind == "student" and c.ttest.p == 1.0
    c = compare([0, 0, 0], [4, 4, 4])
    assert c.ftest.p == 1.0 and c.ttest.p == 0.0 and math.isinf(c.ttest.t) and c.ttest.t < 0


def test_degenerate_one_constant():
    # one zero variance: variances certainly differ (p 0) -> Welch from the other sample alone
    x, y = [0, 0, 0, 0], [1.0, 2.0, 3.0, 2.0]
    c = compare(x, y)
    assert c.ftest.p == 0.0 and c.ttest.kind == "welch"
    b = _var(y) / 4
    t = (0 - 2.0) / math.sqrt(b)
    assert c.ttest.t == pytest.approx(t)
    assert c.ttest.df == pytest.approx(3.0)  # Welch-Satterthwaite with a = 0: n2 - 1
    assert c.ttest.p == pytest.approx(2 * sps.t.sf(abs(t), 3.0))
    assert compare(y, x).ftest.p == 0.0


def test_degenerate_too_few():
    c = compare([1.0], [2.0, 3.0])
    assert math.isnan(c.ftest.p) and math.isnan(c.ttest.p)
    assert format_p(c.ttest.p) == "n/a"
    c = compare([], [])
    assert math.isnan(c.ttest.p)


def test_nan_values_are_dropped():
    c = compare([1.0, float("nan"), 2.0, 3.0], [2.0, 3.0, 4.0])
    assert c.n1 == 3


def test_format_p():
    assert format_p(0.0004) == "< 0.001"
    assert format_p(0.0) == "< 0.001"
    assert format_p(0.001) == "0.001"
    assert format_p(0.0245) == "0.024" or format_p(0.0245) == "0.025"
    assert format_p(0.42) == "0.420"
    assert format_p(1.0) == "1.000"
    assert format_p(float("nan")) == "n/a"
