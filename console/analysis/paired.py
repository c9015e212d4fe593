"""The statistics policy of every paired comparison `analyze` reports (Fig. 6, 7 and 8).

One rule, implemented here with numpy and scipy's distribution functions only, so the numbers
do not depend on which scipy version decides what `scipy.stats.wilcoxon(method="auto")` means,
and agree with R's `wilcox.test(a, b, paired = TRUE)` and `t.test(a, b, paired = TRUE)` with
their defaults:

- Differences d = a - b (condition_a minus condition_b: hmhe - iec).
- Zero differences are dropped before ranking (Wilcoxon's original rule, R's and scipy's
  zero_method="wilcox"); n_nonzero is what the signed-rank test uses, `n_zero_diffs` says how
  many were dropped.
- Ties among |d| get mid-ranks.
- Statistic: V = R+, the sum of the ranks of the positive differences, as R reports it (scipy
  reports min(R+, R-) for two-sided tests; the two carry the same information, V keeps the
  direction).
- p, two-sided: the exact null distribution of V (enumerated, all 2^n sign patterns equally
  likely) when there are no ties and no zeros and n_nonzero <= EXACT_MAX_N (R: n < 50);
  otherwise the normal approximation, mean n(n+1)/4, variance n(n+1)(2n+1)/24 minus
  sum(t^3 - t)/48 over tie groups, with R's continuity correction (0.5 towards the mean).
- Paired t: t = mean(d) / (sd(d) / sqrt(n)), df = n - 1, two-sided (R's t.test).
- Effect sizes: Cohen's d_z = mean(d) / sd(d) (sample SD), and the matched-pairs rank-biserial
  r = (R+ - R-) / (R+ + R-) over the non-zero differences.
- Holm's step-down correction of the Wilcoxon p within each figure (for Fig. 8, within each
  instrument); comparisons that could not be tested are not counted in the family.
- Untestable: fewer than 2 pairs, or every difference 0 (no signed-rank test, no t); every
  difference equal but not 0 leaves the t test undefined (SD 0) while the signed-rank test runs.
  The row says so in `testable` and `note`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy
from scipy import stats

#: the largest number of non-zero differences for which the exact p is used (R: n < 50)
EXACT_MAX_N = 49

#: the columns every paired-test row has, after the figure's own identifying columns
TEST_COLUMNS: list[str] = [
    "condition_a",
    "condition_b",
    "mean_a",
    "sd_a",
    "n_a",
    "mean_b",
    "sd_b",
    "n_b",
    "n_pairs",
    "mean_diff",
    "n_zero_diffs",
    "ties",
    "wilcoxon_V",
    "wilcoxon_method",
    "wilcoxon_p",
    "wilcoxon_p_holm",
    "t_statistic",
    "t_df",
    "t_p",
    "cohens_dz",
    "rank_biserial",
    "testable",
    "note",
]
#: the policy, written on every row of every test CSV (see `policy_columns`)
POLICY_COLUMNS: list[str] = [
    "statistic_convention",
    "zero_handling",
    "tie_handling",
    "exact_rule",
    "correction",
    "scipy_version",
    "numpy_version",
]


@dataclass(frozen=True)
class SignedRank:
    """One Wilcoxon signed-rank test as R's wilcox.test(paired = TRUE) computes it."""

    v: float  # R+ (R's V)
    p: float  # two-sided
    method: str  # "exact" or "normal approximation, continuity corrected"
    n: int  # non-zero differences used
    zeros: int  # zero differences dropped
    ties: bool  # ties among the |d| of the non-zero differences
    r_plus: float
    r_minus: float


def signed_rank_distribution(n: int) -> np.ndarray:
    """Counts of each value 0..n(n+1)/2 of V over the 2^n equally likely sign patterns."""
    counts = np.zeros(n * (n + 1) // 2 + 1, dtype=np.float64)
    counts[0] = 1.0
    top = 0
    for k in range(1, n + 1):
        # rank k either positive (adds k to V) or negative
        counts[k : top + k + 1] += counts[: top + 1].copy()
        top += k
    return counts


def signed_rank(d: np.ndarray) -> SignedRank | None:
    """The two-sided signed-rank test of differences D (see the module docs); None when every
    difference is 0 or there are none."""
    d = np.asarray(d, dtype=float)
    nonzero = d[d != 0]
    n = int(nonzero.size)
    if n == 0:
        return None
    ranks = stats.rankdata(np.abs(nonzero))
    r_plus = float(ranks[nonzero > 0].sum())
    r_minus = float(ranks[nonzero < 0].sum())
    _, tie_sizes = np.unique(ranks, return_counts=True)
    ties = bool((tie_sizes > 1).any())
    zeros = int(d.size - n)
    mean = n * (n + 1) / 4
    if not ties and zeros == 0 and n <= EXACT_MAX_N:
        counts = signed_rank_distribution(n)
        total = counts.sum()
        v = int(round(r_plus))
        # the tail on V's side of the mean: P(V >= v) above it, P(V <= v) below
        tail = (counts[v:] if r_plus > mean else counts[: v + 1]).sum() / total
        return SignedRank(
            r_plus, float(min(1.0, 2 * tail)), "exact", n, zeros, ties, r_plus, r_minus
        )
    p = normal_p(r_plus, n, tie_sizes)
    method = "normal approximation, continuity corrected"
    return SignedRank(r_plus, p, method, n, zeros, ties, r_plus, r_minus)


def normal_p(v: float, n: int, tie_sizes: np.ndarray, correct: bool = True) -> float:
    """Two-sided p of V = v over n non-zero differences by the normal approximation, as R's
    wilcox.test(exact = FALSE, correct = CORRECT): tie-corrected variance, and with CORRECT the
    continuity correction of 0.5 towards the mean."""
    tie_sizes = np.asarray(tie_sizes, dtype=float)
    var = n * (n + 1) * (2 * n + 1) / 24 - float((tie_sizes**3 - tie_sizes).sum()) / 48
    z = v - n * (n + 1) / 4
    if correct:
        z -= math.copysign(0.5, z) * (z != 0)
    z /= math.sqrt(var)
    return float(min(1.0, 2 * min(stats.norm.cdf(z), stats.norm.sf(z))))


def holm(p: np.ndarray) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (R's p.adjust(p, "holm")); NaN stays NaN and is not
    counted in the family."""
    p = np.asarray(p, dtype=float)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(~np.isnan(p))
    if ok.size == 0:
        return out
    order = ok[np.argsort(p[ok], kind="stable")]
    m = ok.size
    adjusted = np.maximum.accumulate((m - np.arange(m)) * p[order])
    out[order] = np.minimum(adjusted, 1.0)
    return out


def rank_biserial(d: np.ndarray) -> float:
    """Matched-pairs rank-biserial correlation of differences D (zeros dropped)."""
    result = signed_rank(d)
    if result is None:
        return float("nan")
    return (result.r_plus - result.r_minus) / (result.r_plus + result.r_minus)


def paired_tests(a: np.ndarray, b: np.ndarray) -> dict[str, object]:
    """Signed-rank test, paired t and effect sizes of paired vectors A, B (module docs); the
    cells of a test that cannot run are NaN and `note` says why."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    d = a - b
    n = int(d.size)
    nan = float("nan")
    out: dict[str, object] = {
        "n_pairs": n,
        "mean_diff": float(d.mean()) if n else nan,
        "n_zero_diffs": int((d == 0).sum()),
        "ties": False,
        "wilcoxon_V": nan,
        "wilcoxon_method": "",
        "wilcoxon_p": nan,
        "t_statistic": nan,
        "t_df": nan,
        "t_p": nan,
        "cohens_dz": nan,
        "rank_biserial": nan,
        "testable": False,
        "note": "",
    }
    if n < 2:
        out["note"] = f"{n} pairs: a paired test needs at least 2"
        return out
    w = signed_rank(d)
    if w is None:
        out["note"] = "all differences 0: not testable"
        return out
    out.update(
        ties=w.ties,
        wilcoxon_V=w.v,
        wilcoxon_method=w.method,
        wilcoxon_p=w.p,
        rank_biserial=(w.r_plus - w.r_minus) / (w.r_plus + w.r_minus),
        testable=True,
    )
    notes = []
    if w.zeros:
        notes.append(f"{w.zeros} zero differences dropped from the signed-rank test")
    sd = float(d.std(ddof=1))
    if sd > 0:
        t = float(d.mean() / (sd / math.sqrt(n)))
        out.update(
            t_statistic=t,
            t_df=float(n - 1),
            t_p=float(2 * stats.t.sf(abs(t), n - 1)),
            cohens_dz=float(d.mean() / sd),
        )
    else:
        notes.append("all differences equal: t and d_z undefined")
    out["note"] = "; ".join(notes)
    return out


def condition_pairs(conditions: list[str]) -> list[tuple[str, str]]:
    """hmhe before iec (differences are hmhe - iec); otherwise every pair in sorted order."""
    present = sorted(set(conditions))
    if set(present) >= {"hmhe", "iec"} and len(present) == 2:
        return [("hmhe", "iec")]
    return list(itertools.combinations(present, 2))


def compare(
    scores: pd.DataFrame, keys: list[str], key_values: Sequence[tuple[object, ...]]
) -> list[dict[str, object]]:
    """Paired tests of `scores` (participant_id, condition, value and KEYS) for each value of
    KEYS in KEY_VALUES and each condition pair, Holm-corrected over the rows of one pair (one
    figure). With one condition, its rows have the condition's mean and no test."""
    rows: list[dict[str, object]] = []
    conditions = scores["condition"].tolist()
    pairs = condition_pairs(conditions) or [(c, "") for c in sorted(set(conditions))]
    for a, b in pairs:
        block = []
        for values in key_values:
            mask = np.ones(len(scores), dtype=bool)
            for k, v in zip(keys, values, strict=True):
                mask &= (scores[k] == v).to_numpy()
            part = scores[mask].pivot_table(
                index="participant_id", columns="condition", values="value"
            )
            col_a = part[a].dropna() if a in part else pd.Series(dtype=float)
            col_b = part[b].dropna() if b in part else pd.Series(dtype=float)
            both = part[[a, b]].dropna() if {a, b} <= set(part.columns) else part.iloc[0:0]
            row = dict(zip(keys, values, strict=True))
            row.update(
                condition_a=a,
                condition_b=b,
                mean_a=col_a.mean(),
                sd_a=col_a.std(ddof=1),
                n_a=len(col_a),
                mean_b=col_b.mean() if b else float("nan"),
                sd_b=col_b.std(ddof=1) if b else float("nan"),
                n_b=len(col_b),
                **paired_tests(
                    both[a].to_numpy(float) if a in both else np.array([]),
                    both[b].to_numpy(float) if b in both else np.array([]),
                ),
            )
            block.append(row)
        adjusted = holm(np.array([r["wilcoxon_p"] for r in block], dtype=float))
        for r, p in zip(block, adjusted, strict=True):
            r["wilcoxon_p_holm"] = p
        rows.extend(block)
    return rows


def versions() -> dict[str, str]:
    return {"scipy_version": scipy.__version__, "numpy_version": np.__version__}


def policy_columns(correction: str) -> dict[str, str]:
    """The policy as the cells every test CSV row carries."""
    return {
        "statistic_convention": "V = R+ (sum of ranks of positive a - b), as R reports",
        "zero_handling": "zero differences dropped before ranking (R, Wilcoxon)",
        "tie_handling": "mid-ranks; tie-corrected variance in the normal approximation",
        "exact_rule": (
            f"exact if no ties, no zeros and n <= {EXACT_MAX_N}; otherwise normal "
            "approximation with continuity correction (R wilcox.test defaults)"
        ),
        "correction": correction,
        **versions(),
    }


def policy_text() -> list[str]:
    """The policy in words, for report.md."""
    v = versions()
    return [
        "Every paired comparison (differences a - b over participants who did both conditions):",
        "",
        "- Wilcoxon signed-rank test, two-sided. Statistic V = R+ (sum of the ranks of the",
        "  positive differences), as R's `wilcox.test(a, b, paired = TRUE)` reports it.",
        "- Zero differences are dropped before ranking; ties get mid-ranks.",
        f"- p: exact null distribution when there are no ties, no zeros and n <= {EXACT_MAX_N};",
        "  otherwise the normal approximation with the tie-corrected variance and R's continuity",
        "  correction. `wilcoxon_method` says which, per row; the numbers agree with R's defaults.",
        "- Paired t test (R's `t.test(paired = TRUE)`), Cohen's d_z = mean(d) / SD(d) and the",
        "  matched-pairs rank-biserial r = (R+ - R-) / (R+ + R-).",
        "- Holm's correction of the Wilcoxon p within each figure (Fig. 8: within each",
        "  instrument); untestable rows (fewer than 2 pairs, or every difference 0) are not",
        "  counted and are marked `testable = FALSE` with a note.",
        f"- Computed with scipy {v['scipy_version']} (distribution functions only) and numpy "
        f"{v['numpy_version']}.",
    ]
