"""The paper's claims (sections 5.3, 5.4, 6.2), each checked against our numbers.

Every check has a stated, fixed criterion (in `criterion`), so the verdict is mechanical:
CONFIRMED, PARTLY, NOT CONFIRMED, or NOT TESTABLE (the sweep lacks the cells the claim needs,
e.g. diminishing returns with only two group sizes in --quick).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .analysis import PAIRS, PAPER_TABLES
from .stats import format_p

CONFIRMED, PARTLY, NOT, UNTESTABLE = "CONFIRMED", "PARTLY", "NOT CONFIRMED", "NOT TESTABLE"
# no reason is written in advance: which of the open choices move a claim is measured by the
# sensitivity study (scripts/sensitivity), and the numbers of this run are in `numbers`
SEE_SENSITIVITY = ("not explained by this run; the claim-robustness table of scripts/sensitivity "
                   "(docs/findings.md) shows which open parameters move it, and at what value")


@dataclass
class Claim:
    id: str
    section: str
    text: str
    criterion: str
    verdict: str = UNTESTABLE
    numbers: str = ""
    reason: str = ""
    details: list = field(default_factory=list)


def _fmt(x, nd=1):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return f"{x:.{nd}f}"


def _pct(x):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.0f}%"


def _share_verdict(hold: int, total: int) -> str:
    if total == 0:
        return UNTESTABLE
    if hold == total:
        return CONFIRMED
    if hold == 0:
        return NOT
    return PARTLY


class Data:
    def __init__(self, s1: pd.DataFrame, s2: pd.DataFrame, tests: dict, worlds, sizes, noises):
        self.s1, self.s2, self.tests = s1, s2, tests
        self.worlds, self.sizes, self.noises = list(worlds), sorted(sizes), sorted(noises)

    def m1(self, w, c, n, col="deliveries_mean"):
        if self.s1.empty:
            return math.nan
        r = self.s1[(self.s1["world"] == w) & (self.s1["controller"] == c) & (self.s1["robots"] == n)]
        return float(r[col].iloc[0]) if len(r) else math.nan

    def m2(self, w, n, v, col="deliveries_mean"):
        if self.s2.empty:
            return math.nan
        r = self.s2[(self.s2["world"] == w) & (self.s2["robots"] == n)
                    & (np.isclose(self.s2["noise_variance"], v))]
        return float(r[col].iloc[0]) if len(r) else math.nan

    def sizes_of(self, w, c):
        return [n for n in self.sizes if not math.isnan(self.m1(w, c, n))]


def _sig(data: Data, w, n, pair, sign: int) -> bool:
    """The t-test rejects equal means at 0.05, in the direction `sign` (mean a - mean b)."""
    c = data.tests.get((w, n, pair))
    if c is None or math.isnan(c.ttest.p):
        return False
    return c.ttest.p < 0.05 and np.sign(c.mean1 - c.mean2) == sign


def claim_random_worst(d: Data) -> Claim:
    cl = Claim("C1", "5.3.1", "Random performs worst in both environments (every group size).",
               "Random's mean deliveries below both Directed's and Ant's in every (environment, "
               "group size) cell: all cells CONFIRMED, some PARTLY, none NOT CONFIRMED.")
    hold = total = sig = 0
    parts = []
    for w in d.worlds:
        cells = []
        for n in d.sizes:
            r, di, a = d.m1(w, "random", n), d.m1(w, "directed", n), d.m1(w, "ant", n)
            if any(math.isnan(x) for x in (r, di, a)):
                continue
            total += 1
            ok = r < di and r < a
            hold += ok
            sig += _sig(d, w, n, ("random", "directed"), -1) and _sig(d, w, n, ("ant", "random"), 1)
            cells.append(f"{n}: R {_fmt(r)} / D {_fmt(di)} / A {_fmt(a)}")
        if cells:
            parts.append(f"{w}: " + "; ".join(cells))
    cl.verdict = _share_verdict(hold, total)
    cl.numbers = (f"{hold}/{total} cells hold ({sig} with both t-tests significant at 0.05). "
                  "Mean deliveries " + " | ".join(parts))
    if cl.verdict != CONFIRMED and total:
        cl.reason = SEE_SENSITIVITY
    return cl


def _score_beats(cl: Claim, d: Data, w: str, winner: str, loser: str) -> int:
    """Sets cl's verdict and numbers from how many group sizes on world `w` have `winner`'s mean
    deliveries above `loser`'s (and how many significantly); returns the group sizes compared."""
    hold = total = sig = 0
    cells = []
    for n in d.sizes:
        a, b = d.m1(w, winner, n), d.m1(w, loser, n)
        if math.isnan(a) or math.isnan(b):
            continue
        total += 1
        hold += a > b
        # the tests are stored under one order of the pair
        if (w, n, (winner, loser)) in d.tests:
            sig += _sig(d, w, n, (winner, loser), 1)
        else:
            sig += _sig(d, w, n, (loser, winner), -1)
        cells.append(f"{n}: {winner[0].upper()} {_fmt(a)} vs {loser[0].upper()} {_fmt(b)}")
    cl.verdict = _share_verdict(hold, total)
    cl.numbers = f"{hold}/{total} group sizes ({sig} significant): " + "; ".join(cells)
    return total


def claim_easy_directed_beats_ant(d: Data) -> Claim:
    cl = Claim("C2", "5.3.1, 5.4", "In the easy environment Directed performs better than Ant.",
               "Directed's mean above Ant's at every group size on easy (CONFIRMED), at some "
               "(PARTLY), at none (NOT CONFIRMED); the t-test significance is reported too.")
    total = _score_beats(cl, d, "easy", "directed", "ant")
    if cl.verdict != CONFIRMED and total:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_easy_ratio(d: Data) -> Claim:
    cl = Claim("C3", "5.3.1", "On easy, Ant achieves approximately 85% of Directed's score.",
               "Pooled ratio sum(Ant means)/sum(Directed means) over group sizes on easy: within "
               "0.75-0.95 CONFIRMED; 0.65-0.75 or 0.95-1.0 (Ant still behind, near the paper's "
               "ratio) PARTLY; else NOT CONFIRMED.")
    trip = [(n, d.m1("easy", "ant", n), d.m1("easy", "directed", n)) for n in d.sizes]
    trip = [(n, x, y) for n, x, y in trip if not (math.isnan(x) or math.isnan(y))]
    if not trip or sum(y for _, _, y in trip) <= 0:
        cl.numbers = "no Directed deliveries on easy to compare with"
        return cl
    ratio = sum(x for _, x, _ in trip) / sum(y for _, _, y in trip)
    per = [f"{n}: {_pct(x / y) if y > 0 else 'n/a'}" for n, x, y in trip]
    cl.numbers = f"Ant/Directed = {_pct(ratio)} pooled (per group size {', '.join(per)})"
    if 0.75 <= ratio <= 0.95:
        cl.verdict = CONFIRMED
    elif 0.65 <= ratio < 0.75 or 0.95 < ratio <= 1.0:
        cl.verdict = PARTLY
    else:
        cl.verdict = NOT
    if cl.verdict != CONFIRMED:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_hard_ant_beats_directed(d: Data) -> Claim:
    cl = Claim("C4", "5.3.1, 5.4", "In the hard environment Ant performs better than Directed.",
               "Ant's mean above Directed's at every group size on hard (CONFIRMED), at some "
               "(PARTLY), at none (NOT CONFIRMED).")
    total = _score_beats(cl, d, "hard", "ant", "directed")
    same = [n for n in d.sizes
            if not math.isnan(d.m1("easy", "directed", n, "first_goal_mean_s"))
            and d.m1("easy", "directed", n, "first_goal_mean_s")
            == d.m1("hard", "directed", n, "first_goal_mean_s")]
    if cl.verdict != CONFIRMED and total:
        # measured, not supposed: does the closed gap delay Directed's first robot at all?
        cl.reason = (f"Directed's mean first-goal time is identical on easy and hard at {len(same)}/"
                     f"{len(d.sizes)} group sizes ({', '.join(map(str, same)) or 'none'}); "
                     + SEE_SENSITIVITY)
    return cl


def claim_hard_reduces(d: Data) -> Claim:
    cl = Claim("C5", "5.3.1", "In the hard environment the success of all strategies is reduced.",
               "For each controller, mean deliveries over group sizes lower on hard than on "
               "easy: all three CONFIRMED, some PARTLY, none NOT CONFIRMED.")
    if not {"easy", "hard"} <= set(d.worlds):
        return cl
    hold = total = 0
    cells = []
    for c in ("random", "directed", "ant"):
        e = [d.m1("easy", c, n) for n in d.sizes]
        h = [d.m1("hard", c, n) for n in d.sizes]
        e, h = np.nanmean(e) if not all(map(math.isnan, e)) else math.nan, \
            np.nanmean(h) if not all(map(math.isnan, h)) else math.nan
        if math.isnan(e) or math.isnan(h):
            continue
        total += 1
        hold += h < e
        cells.append(f"{c}: easy {_fmt(e)} → hard {_fmt(h)}")
    cl.verdict = _share_verdict(hold, total)
    cl.numbers = "; ".join(cells)
    if cl.verdict != CONFIRMED and total:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_group_size(d: Data) -> Claim:
    cl = Claim("C6", "5.3.1", "Success increases with group size, but the increase slows down "
               "for larger groups (diminishing returns).",
               "Per (environment, controller) series: mean deliveries rise at every step of group "
               "size; diminishing returns: the gain per added robot over the last step is below "
               "that of the first step (needs >= 3 group sizes). CONFIRMED if every series "
               "rises and most show diminishing returns; PARTLY if at least half rise; else NOT.")
    rise = total = dim = dim_total = 0
    cells = []
    for w in d.worlds:
        for c in ("random", "directed", "ant"):
            ns = d.sizes_of(w, c)
            if len(ns) < 2:
                continue
            m = [d.m1(w, c, n) for n in ns]
            total += 1
            up = all(b > a for a, b in zip(m, m[1:]))
            rise += up
            s = f"{w}/{c}: " + " → ".join(_fmt(x) for x in m)
            if len(ns) >= 3:
                g0 = (m[1] - m[0]) / (ns[1] - ns[0])
                g1 = (m[-1] - m[-2]) / (ns[-1] - ns[-2])
                dim_total += 1
                dim += g1 < g0
                s += f" (gain/robot first {g0:.2f}, last {g1:.2f})"
            cells.append(s)
    if total == 0:
        return cl
    if rise == total and dim_total and dim * 2 > dim_total:
        cl.verdict = CONFIRMED
    elif rise * 2 >= total:
        cl.verdict = PARTLY
    else:
        cl.verdict = NOT
    cl.numbers = (f"rising in {rise}/{total} series; diminishing returns in "
                  f"{dim}/{dim_total} series" + ("" if dim_total else " (not testable: fewer "
                                                  "than 3 group sizes)") + ". " + "; ".join(cells))
    if cl.verdict != CONFIRMED:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_directed_startup(d: Data) -> Claim:
    cl = Claim("C7", "5.3.2", "Directed reaches the goal in around 10 s in each group size "
               "(easy).",
               "Directed's mean time to first goal on easy within 7-13 s at every group size "
               "CONFIRMED; within 5-20 s at every size PARTLY; else NOT CONFIRMED.")
    ms = [(n, d.m1("easy", "directed", n, "first_goal_mean_s")) for n in d.sizes]
    ms = [(n, m) for n, m in ms if not math.isnan(m)]
    if not ms:
        return cl
    if all(7 <= m <= 13 for _, m in ms):
        cl.verdict = CONFIRMED
    elif all(5 <= m <= 20 for _, m in ms):
        cl.verdict = PARTLY
    else:
        cl.verdict = NOT
    hard = [(n, d.m1("hard", "directed", n, "first_goal_mean_s")) for n in d.sizes]
    cl.numbers = ("easy: " + ", ".join(f"{n}: {_fmt(m)} s" for n, m in ms) + "; hard: " +
                  ", ".join(f"{n}: {_fmt(m)} s" for n, m in hard))
    if cl.verdict != CONFIRMED:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_ant_startup(d: Data) -> Claim:
    cl = Claim("C8", "5.3.2", "Ant takes longer than Directed to reach the goal; its mean and "
               "standard deviation both fall rapidly with group size (both environments).",
               "Per environment: Ant's mean and sd of time to first goal lower at the largest "
               "group size than at the smallest, and Ant slower than Directed at the smallest. "
               "All checks CONFIRMED, some PARTLY, none NOT CONFIRMED.")
    hold = total = 0
    cells = []
    for w in d.worlds:
        ns = [n for n in d.sizes if not math.isnan(d.m1(w, "ant", n, "first_goal_mean_s"))]
        if len(ns) < 2:
            continue
        m = [d.m1(w, "ant", n, "first_goal_mean_s") for n in ns]
        s = [d.m1(w, "ant", n, "first_goal_sd_s") for n in ns]
        reached = [int(d.m1(w, "ant", n, "first_goal_n")) for n in ns]
        ntr = [int(d.m1(w, "ant", n, "n")) for n in ns]
        dm = d.m1(w, "directed", ns[0], "first_goal_mean_s")
        checks = [m[-1] < m[0], (not math.isnan(s[0])) and (not math.isnan(s[-1])) and s[-1] < s[0]]
        if not math.isnan(dm):
            checks.append(m[0] > dm)
        total += len(checks)
        hold += sum(checks)
        cells.append(f"{w}: mean " + " → ".join(_fmt(x) for x in m) + " s, sd " +
                     " → ".join(_fmt(x) for x in s) + " s (reached: " +
                     ", ".join(f"{k}/{t}" for k, t in zip(reached, ntr)) + ")" +
                     (f"; Directed at {ns[0]}: {_fmt(dm)} s" if not math.isnan(dm) else ""))
    cl.verdict = _share_verdict(hold, total)
    cl.numbers = f"{hold}/{total} checks hold. " + "; ".join(cells)
    if cl.verdict != CONFIRMED and total:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_hard_startup(d: Data) -> Claim:
    cl = Claim("C9", "5.3.2", "On hard the start-up time is longer for small groups, and similar "
               "to easy for large groups (Ant and Directed).",
               "For Ant and Directed: hard's mean time to first goal above easy's at the smallest "
               "group size, and within 25% of easy's at the largest. All CONFIRMED, some PARTLY.")
    if not {"easy", "hard"} <= set(d.worlds) or len(d.sizes) < 2:
        return cl
    hold = total = 0
    cells = []
    for c in ("ant", "directed"):
        ns = [n for n in d.sizes if not math.isnan(d.m1("easy", c, n, "first_goal_mean_s"))
              and not math.isnan(d.m1("hard", c, n, "first_goal_mean_s"))]
        if len(ns) < 2:
            continue
        lo, hi = ns[0], ns[-1]
        el, hl = d.m1("easy", c, lo, "first_goal_mean_s"), d.m1("hard", c, lo, "first_goal_mean_s")
        eh, hh = d.m1("easy", c, hi, "first_goal_mean_s"), d.m1("hard", c, hi, "first_goal_mean_s")
        if not (math.isnan(el) or math.isnan(hl)):
            total += 1
            hold += hl > el
        if not (math.isnan(eh) or math.isnan(hh)) and eh > 0:
            total += 1
            hold += abs(hh - eh) / eh <= 0.25
        cells.append(f"{c}: {lo} robots easy {_fmt(el)} / hard {_fmt(hl)} s; {hi} robots easy "
                     f"{_fmt(eh)} / hard {_fmt(hh)} s")
    cl.verdict = _share_verdict(hold, total)
    cl.numbers = f"{hold}/{total} checks hold. " + "; ".join(cells)
    if cl.verdict != CONFIRMED and total:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_noise_80(d: Data) -> Claim:
    cl = Claim("C10", "6.2", "With localization noise variance 8 m², success is around 80% of "
               "that with perfect localization (both environments).",
               "Pooled ratio sum(means at the largest noise)/sum(means at noise 0) over group "
               "sizes, per environment: both within 0.7-0.9 CONFIRMED; one, or both within "
               "0.5-1.0 PARTLY; else NOT CONFIRMED. Needs noise 8 in the sweep.")
    if 8.0 not in d.noises or 0.0 not in d.noises:
        return cl
    ratios = {}
    cells = []
    for w in d.worlds:
        trip = [(n, d.m2(w, n, 0.0), d.m2(w, n, 8.0)) for n in d.sizes]
        trip = [(n, a, b) for n, a, b in trip if not (math.isnan(a) or math.isnan(b))]
        if not trip or sum(a for _, a, _ in trip) <= 0:
            continue
        r = sum(b for _, _, b in trip) / sum(a for _, a, _ in trip)
        ratios[w] = r
        per = ", ".join(f"{n}: {_fmt(a)} → {_fmt(b)}" for n, a, b in trip)
        cells.append(f"{w}: {_pct(r)} ({per})")
    if not ratios:
        return cl
    inside = [0.7 <= r <= 0.9 for r in ratios.values()]
    loose = [0.5 <= r <= 1.0 for r in ratios.values()]
    if all(inside):
        cl.verdict = CONFIRMED
    elif any(inside) or all(loose):
        cl.verdict = PARTLY
    else:
        cl.verdict = NOT
    cl.numbers = "; ".join(cells)
    if cl.verdict != CONFIRMED:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_noise_monotone(d: Data) -> Claim:
    cl = Claim("C11", "6.2", "Success decreases as localization error increases, apparently "
               "independently of group size.",
               "Per (environment, group size): mean deliveries at the largest noise below noise "
               "0. All cells CONFIRMED, some PARTLY, none NOT CONFIRMED.")
    if len(d.noises) < 2:
        return cl
    hold = total = 0
    cells = []
    for w in d.worlds:
        for n in d.sizes:
            m = [d.m2(w, n, v) for v in d.noises]
            if math.isnan(m[0]) or math.isnan(m[-1]):
                continue
            total += 1
            hold += m[-1] < m[0]
            cells.append(f"{w}/{n}: " + " → ".join(_fmt(x) for x in m))
    cl.verdict = _share_verdict(hold, total)
    cl.numbers = f"{hold}/{total} cells (noise {', '.join(f'{v:g}' for v in d.noises)}): " + \
        "; ".join(cells)
    if cl.verdict != CONFIRMED and total:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_random_walk(d: Data) -> Claim:
    cl = Claim("C12", "6.2", "Time in RandomWalk increases with the number of robots, the "
               "localization error and the difficulty of the environment.",
               "Three checks over experiment 2's cells: largest vs smallest group size at each "
               "(environment, noise); largest vs zero noise at each (environment, group size); "
               "hard vs easy at each (group size, noise). CONFIRMED if all three hold in every "
               "cell; PARTLY if each holds in most cells or some hold; NOT if none holds in most.")
    if d.s2.empty:
        return cl
    res = {}
    have = [n for n in d.sizes
            if any(not math.isnan(d.m2(w, n, v, "random_walk_mean")) for w in d.worlds
                   for v in d.noises)]
    if not have:
        return cl
    lo, hi = have[0], have[-1]
    h = t = 0
    for w in d.worlds:
        for v in d.noises:
            a, b = d.m2(w, lo, v, "random_walk_mean"), d.m2(w, hi, v, "random_walk_mean")
            if lo != hi and not (math.isnan(a) or math.isnan(b)):
                t += 1
                h += b > a
    res["robots"] = (h, t)
    h = t = 0
    for w in d.worlds:
        for n in d.sizes:
            a, b = d.m2(w, n, d.noises[0], "random_walk_mean"), d.m2(w, n, d.noises[-1], "random_walk_mean")
            if len(d.noises) > 1 and not (math.isnan(a) or math.isnan(b)):
                t += 1
                h += b > a
    res["noise"] = (h, t)
    h = t = 0
    if {"easy", "hard"} <= set(d.worlds):
        for n in d.sizes:
            for v in d.noises:
                a, b = d.m2("easy", n, v, "random_walk_mean"), d.m2("hard", n, v, "random_walk_mean")
                if not (math.isnan(a) or math.isnan(b)):
                    t += 1
                    h += b > a
    res["difficulty"] = (h, t)
    tested = {k: v for k, v in res.items() if v[1]}
    if not tested:
        return cl
    if all(hh == tt for hh, tt in tested.values()) and len(tested) == 3:
        cl.verdict = CONFIRMED
    elif any(hh * 2 > tt for hh, tt in tested.values()):
        cl.verdict = PARTLY
    else:
        cl.verdict = NOT
    def cell(w, n, v):
        return _pct(d.m2(w, n, v, "random_walk_mean"))
    grid = "; ".join(f"{w}: " + ", ".join(f"{n}r/v{v:g} {cell(w, n, v)}" for n in (lo, hi)
                                          for v in (d.noises[0], d.noises[-1])) for w in d.worlds)
    split = "; ".join(
        f"{w}: frustration {_pct(np.nanmean([d.m2(w, n, v, 'rw_frustration_mean') for n in d.sizes for v in d.noises]))}"
        f", no crumbs {_pct(np.nanmean([d.m2(w, n, v, 'rw_no_crumbs_mean') for n in d.sizes for v in d.noises]))}"
        for w in d.worlds)
    cl.numbers = (", ".join(f"{k}: {hh}/{tt}" for k, (hh, tt) in res.items()) +
                  f". Mean RandomWalk share {grid}. Split (mean over cells) {split}")
    if cl.verdict != CONFIRMED:
        cl.reason = SEE_SENSITIVITY
    return cl


def claim_significance(d: Data) -> Claim:
    cl = Claim("C13", "5.4", "The samples come from different distributions for each pair of "
               "controllers except Ant and Directed in the easy environment with 15 robots.",
               "Agreement of our t-test decision (p < 0.05) with the paper's Tables 3 and 5, "
               "cell by cell: >= 90% of cells CONFIRMED, >= 60% PARTLY, else NOT CONFIRMED.")
    agree = total = 0
    diffs = []
    for w in d.worlds:
        paper = PAPER_TABLES.get((w, "t"), {})
        for n in d.sizes:
            if n not in paper:
                continue
            for i, pair in enumerate(PAIRS):
                c = d.tests.get((w, n, pair))
                if c is None or math.isnan(c.ttest.p):
                    continue
                total += 1
                ours, theirs = c.ttest.p < 0.05, paper[n][i] < 0.05
                agree += ours == theirs
                if ours != theirs:
                    diffs.append(f"{w}/{n}/{pair[0][:3]}-{pair[1][:3]} p {format_p(c.ttest.p)} "
                                 f"(paper {format_p(paper[n][i])})")
    if total == 0:
        return cl
    share = agree / total
    cl.verdict = CONFIRMED if share >= 0.9 else PARTLY if share >= 0.6 else NOT
    cl.numbers = f"{agree}/{total} cells agree" + (f"; differing: {', '.join(diffs)}" if diffs else "")
    if cl.verdict != CONFIRMED:
        cl.reason = SEE_SENSITIVITY
    return cl


ALL = (claim_random_worst, claim_easy_directed_beats_ant, claim_easy_ratio,
       claim_hard_ant_beats_directed, claim_hard_reduces, claim_group_size,
       claim_directed_startup, claim_ant_startup, claim_hard_startup, claim_noise_80,
       claim_noise_monotone, claim_random_walk, claim_significance)


def evaluate(s1, s2, tests, worlds, sizes, noises) -> list[Claim]:
    d = Data(s1, s2, tests, worlds, sizes, noises)
    out = []
    for f in ALL:
        try:
            out.append(f(d))
        except Exception as e:  # noqa: BLE001 (a claim that cannot be computed is reported)
            c = Claim(f.__name__, "", f.__doc__ or f.__name__, "", UNTESTABLE,
                      numbers=f"could not be evaluated: {type(e).__name__}: {e}")
            out.append(c)
    return out
