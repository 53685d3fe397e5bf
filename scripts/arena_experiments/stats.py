"""The paper's statistical analysis (section 5.4): a two-tailed variance-ratio F-test decides
between Student's t-test (equal variances) and Welch's t-test (unequal variances).

scipy has no two-sample F-test, so it is computed here: F = s1^2 / s2^2 with (n1-1, n2-1)
degrees of freedom and p = 2 min(P(F' <= F), P(F' >= F)), capped at 1. The t-tests are written
out from their formulas (checked against scipy.stats.ttest_ind in the tests) so that the
degenerate cases have defined results instead of NaNs and warnings:

* fewer than 2 observations in either sample: no variance, so every p is NaN ("n/a").
* both samples have zero variance: the F-test's p is 1 (the variances are equal, both 0), and
  the t-test (Student, pooled variance 0) has p = 1 if the means are equal (the samples are
  identical constants) and p = 0 if they differ (two different constants: the difference is
  certain, t = +-infinity).
* one sample has zero variance, the other not: F is 0 or infinity and p = 0 (unequal
  variances), so Welch's test is used, which is well defined because its standard error comes
  from the other sample alone.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy import stats as sps

ALPHA = 0.05


@dataclass
class FTest:
    f: float
    dfn: int
    dfd: int
    p: float


@dataclass
class TTest:
    t: float
    df: float
    p: float
    kind: str  # "student" or "welch"


@dataclass
class Comparison:
    n1: int
    n2: int
    mean1: float
    mean2: float
    sd1: float
    sd2: float
    ftest: FTest
    ttest: TTest


def _clean(x: Sequence[float]) -> np.ndarray:
    a = np.asarray(list(x), dtype=float)
    return a[np.isfinite(a)]


def f_test(x: Sequence[float], y: Sequence[float]) -> FTest:
    """Two-tailed variance-ratio F-test of H0: var(x) == var(y)."""
    x, y = _clean(x), _clean(y)
    n1, n2 = len(x), len(y)
    if n1 < 2 or n2 < 2:
        return FTest(math.nan, max(n1 - 1, 0), max(n2 - 1, 0), math.nan)
    v1, v2 = float(np.var(x, ddof=1)), float(np.var(y, ddof=1))
    dfn, dfd = n1 - 1, n2 - 1
    if v1 == 0.0 and v2 == 0.0:
        return FTest(math.nan, dfn, dfd, 1.0)
    if v2 == 0.0:
        return FTest(math.inf, dfn, dfd, 0.0)
    f = v1 / v2
    p = 2.0 * min(sps.f.cdf(f, dfn, dfd), sps.f.sf(f, dfn, dfd))
    return FTest(f, dfn, dfd, float(min(1.0, p)))


def _t_result(diff: float, se2: float, df: float, kind: str) -> TTest:
    """t = diff / sqrt(se2) with its two-tailed p; zero spread gives t = 0, p = 1 for equal means
    and t = +-inf, p = 0 otherwise."""
    if se2 == 0.0:
        if diff == 0.0:
            return TTest(0.0, df, 1.0, kind)
        return TTest(math.copysign(math.inf, diff), df, 0.0, kind)
    t = diff / math.sqrt(se2)
    return TTest(t, df, float(2.0 * sps.t.sf(abs(t), df)), kind)


def student_t_test(x: Sequence[float], y: Sequence[float]) -> TTest:
    """Student's two-sample t-test with pooled variance, two-tailed."""
    x, y = _clean(x), _clean(y)
    n1, n2 = len(x), len(y)
    if n1 < 2 or n2 < 2:
        return TTest(math.nan, math.nan, math.nan, "student")
    m1, m2 = float(np.mean(x)), float(np.mean(y))
    df = n1 + n2 - 2
    sp2 = ((n1 - 1) * np.var(x, ddof=1) + (n2 - 1) * np.var(y, ddof=1)) / df
    return _t_result(m1 - m2, sp2 * (1.0 / n1 + 1.0 / n2), df, "student")


def welch_t_test(x: Sequence[float], y: Sequence[float]) -> TTest:
    """Welch's unequal-variance t-test, Welch-Satterthwaite degrees of freedom, two-tailed."""
    x, y = _clean(x), _clean(y)
    n1, n2 = len(x), len(y)
    if n1 < 2 or n2 < 2:
        return TTest(math.nan, math.nan, math.nan, "welch")
    m1, m2 = float(np.mean(x)), float(np.mean(y))
    a, b = float(np.var(x, ddof=1)) / n1, float(np.var(y, ddof=1)) / n2
    se2 = a + b
    # Welch-Satterthwaite; without spread it is undefined, and the pooled count stands in
    df = se2 ** 2 / (a ** 2 / (n1 - 1) + b ** 2 / (n2 - 1)) if se2 > 0 else float(n1 + n2 - 2)
    return _t_result(m1 - m2, se2, df, "welch")


def compare(x: Sequence[float], y: Sequence[float], alpha: float = ALPHA) -> Comparison:
    """The paper's procedure: F-test first; Welch if it rejects equal variances at alpha,
    Student otherwise (also when the F-test is undefined)."""
    xc, yc = _clean(x), _clean(y)
    ft = f_test(xc, yc)
    use_welch = (not math.isnan(ft.p)) and ft.p < alpha
    tt = welch_t_test(xc, yc) if use_welch else student_t_test(xc, yc)

    def sd(a):
        return float(np.std(a, ddof=1)) if len(a) > 1 else math.nan

    return Comparison(len(xc), len(yc), float(np.mean(xc)) if len(xc) else math.nan,
                      float(np.mean(yc)) if len(yc) else math.nan, sd(xc), sd(yc), ft, tt)


def format_p(p: float) -> str:
    """p-values as in the paper's Tables 2-5: three decimals, '< 0.001' below that."""
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return "n/a"
    if p < 0.001:
        return "< 0.001"
    return f"{p:.3f}"
