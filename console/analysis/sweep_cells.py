"""A sweep's analysis: the paper's Fig. 6 and Fig. 7 measures per grid cell, and a ranking of
the cells with confidence intervals.

Sources: `DATA/sweeps/<name>/sessions.parquet` says which cell each session belongs to (see
`console.sweep.manifest`); the measures come from the session store through
`console.analysis.generations.generation_measures`, as in the rest of the analysis. Only complete
sessions count; interrupted or missing ones are counted per cell and reported, never mixed in.

Per session, each generation measure (rated_gene_sd, pool_gene_sd, mean/max fitness, mean/max
rating) gives two numbers: `<measure>_final`, its value in the session's last generation, and
`<measure>_mean`, its mean over the session's generations (the area under the paper's curve
divided by its length). Per cell and condition these are summarised across sessions (the
subjects x replicates): mean, SD, SE, n and a t-based confidence interval (default 95 %).

The ranking orders the cells of each condition by one of those numbers (default
`mean_rating_final`: what the simulated participant gave the robots of the last generation, the
one measure no estimator can inflate), best first, and gives each cell's difference from the best
one with its interval: paired over (subject, replicate) when the sweep used common seeds, so each
pair met the same participant and started from the same population; Welch's otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from console.analysis.aggregate import across_sessions
from console.analysis.generations import MEASURES, generation_measures
from console.errors import ConsoleError
from console.store.dataset import Dataset, read_dataset
from console.store.sessions import COMPLETE
from console.sweep.manifest import Manifest, read_manifest

SUMMARIES = tuple(f"{m}_{kind}" for m in MEASURES for kind in ("final", "mean"))
DEFAULT_RANK_BY = "mean_rating_final"
CONTEXT = ("rated_gene_sd_mean", "max_fitness_final")
_PLAN_COLUMNS = ("cell_id", "cell_index", "subject", "replicate", "seed")


@dataclass
class SweepData:
    """One sweep: its manifest, its planned sessions (with store status) and their measures."""

    name: str
    manifest: Manifest
    sessions: pd.DataFrame  # sessions.parquet plus `status` ("missing" if never started)
    measures: pd.DataFrame  # generation_measures of its complete sessions, with the cell columns

    @property
    def keys(self) -> list[str]:
        return list(self.manifest.swept_keys)

    @property
    def common_seeds(self) -> bool:
        return bool(self.manifest.spec.get("seeding", "common") == "common")


def list_sweeps(data: str | Path) -> list[str]:
    root = Path(data) / "sweeps"
    if not root.is_dir():
        return []
    return sorted(p.parent.name for p in root.glob("*/manifest.json"))


def load_sweep(data: str | Path, name: str, study: Dataset | None = None) -> SweepData:
    """The sweep NAME under DATA; STUDY is DATA's store when the caller has loaded it already."""
    folder = Path(data) / "sweeps" / name
    if not (folder / "manifest.json").is_file():
        known = ", ".join(list_sweeps(data)) or "none"
        raise ConsoleError(f"no sweep {name!r} in {data} (sweeps there: {known})")
    manifest = read_manifest(folder / "manifest.json")
    planned = pd.read_parquet(folder / "sessions.parquet")
    if study is None:
        try:
            study = read_dataset(data)
        except ConsoleError:
            study = None
    status = {} if study is None else {s.session_id: s.status for s in study.sessions}
    planned["status"] = planned["session_id"].map(status).fillna("missing")
    measures = pd.DataFrame(columns=["session_id", "generation", *MEASURES])
    if study is not None:
        wanted = set(planned.loc[planned["status"] == COMPLETE, "session_id"])
        chosen = [s for s in study.sessions if s.session_id in wanted]
        if chosen:
            measures = generation_measures(study.only(s.session_id for s in chosen))
    cell_columns = ["session_id", *_PLAN_COLUMNS, *manifest.swept_keys]
    measures = measures.drop(columns=[c for c in _PLAN_COLUMNS if c in measures]).merge(
        planned[cell_columns], on="session_id", how="inner"
    )
    return SweepData(name=name, manifest=manifest, sessions=planned, measures=measures)


def sweep_curves(sweep: SweepData) -> pd.DataFrame:
    """Fig. 6 and Fig. 7 per cell: cell, swept keys, condition, generation, measure, mean, sd,
    se, n."""
    by = ["cell_index", "cell_id", *sweep.keys, "condition", "generation"]
    return across_sessions(sweep.measures, MEASURES, by=by)


def session_summaries(sweep: SweepData) -> pd.DataFrame:
    """One row per complete session: its cell, subject, replicate, and every `*_final` and
    `*_mean` number."""
    m = sweep.measures
    ident = [
        "session_id",
        "cell_index",
        "cell_id",
        *sweep.keys,
        "condition",
        "subject",
        "replicate",
    ]
    if m.empty:
        return pd.DataFrame(columns=[*ident, *SUMMARIES])
    ordered = m.sort_values(["session_id", "generation"], kind="stable")
    grouped = ordered.groupby("session_id", sort=True)
    # The last generation's own values (groupby.last would fill a missing one from earlier).
    final = ordered.drop_duplicates("session_id", keep="last").set_index("session_id")
    final = final[list(MEASURES)].add_suffix("_final")
    mean = grouped[list(MEASURES)].mean().add_suffix("_mean")
    first = grouped[ident[1:]].first()
    out = pd.concat([first, final, mean], axis=1).reset_index()
    return out[[*ident, *SUMMARIES]]


def _interval(values: np.ndarray, confidence: float) -> tuple[float, float, float, float]:
    """mean, sd, ci_low, ci_high (NaN interval when n < 2)."""
    n = len(values)
    if n == 0:
        return (math.nan,) * 4
    mean = float(values.mean())
    if n < 2:
        return mean, math.nan, math.nan, math.nan
    sd = float(values.std(ddof=1))
    half = float(stats.t.ppf(0.5 + confidence / 2, n - 1)) * sd / math.sqrt(n)
    return mean, sd, mean - half, mean + half


def cell_summary(
    sweep: SweepData, measures: Sequence[str] = SUMMARIES, confidence: float = 0.95
) -> pd.DataFrame:
    """cell, swept keys, condition, measure, n, mean, sd, se, ci_low, ci_high, incomplete."""
    per_session = session_summaries(sweep)
    group = ["cell_index", "cell_id", *sweep.keys, "condition"]
    planned = sweep.sessions
    incomplete = (
        planned[planned["status"] != COMPLETE].groupby(["cell_id", "condition"]).size().to_dict()
    )
    rows = []
    for key, part in per_session.groupby(group, sort=True, dropna=False):
        base = dict(zip(group, key, strict=True))
        for measure in measures:
            values = part[measure].dropna().to_numpy(float)
            mean, sd, low, high = _interval(values, confidence)
            rows.append(
                {
                    **base,
                    "measure": measure,
                    "n": len(values),
                    "mean": mean,
                    "sd": sd,
                    "se": sd / math.sqrt(len(values)) if len(values) > 1 else math.nan,
                    "ci_low": low,
                    "ci_high": high,
                    "incomplete": int(incomplete.get((base["cell_id"], base["condition"]), 0)),
                }
            )
    columns = [*group, "measure", "n", "mean", "sd", "se", "ci_low", "ci_high", "incomplete"]
    return pd.DataFrame(rows, columns=columns)


def _difference(
    best: pd.DataFrame, other: pd.DataFrame, by: str, paired: bool, confidence: float
) -> tuple[float, float, float, int]:
    """other - best: mean, ci_low, ci_high, n (pairs, or the smaller group)."""
    if paired:
        joined = best.merge(other, on=["subject", "replicate"], suffixes=("_best", "_other"))
        d = (joined[f"{by}_other"] - joined[f"{by}_best"]).dropna().to_numpy(float)
        mean, _, low, high = _interval(d, confidence)
        return mean, low, high, len(d)
    a = best[by].dropna().to_numpy(float)
    b = other[by].dropna().to_numpy(float)
    if len(a) < 2 or len(b) < 2:
        return float(b.mean() - a.mean()) if len(a) and len(b) else math.nan, math.nan, math.nan, 0
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    se = math.sqrt(va + vb)
    dof = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1)) if se > 0 else 1.0
    half = float(stats.t.ppf(0.5 + confidence / 2, dof)) * se
    diff = float(b.mean() - a.mean())
    return diff, diff - half, diff + half, min(len(a), len(b))


def rank_cells(
    sweep: SweepData, by: str = DEFAULT_RANK_BY, confidence: float = 0.95
) -> pd.DataFrame:
    """Cells of each condition, best first by `by` (higher is better)."""
    if by not in SUMMARIES:
        raise ConsoleError(f"cannot rank by {by!r} (one of: {', '.join(SUMMARIES)})")
    per_session = session_summaries(sweep)
    # Beside the ranked measure: the session's diversity (Fig. 6) and where fitness ended (Fig. 7).
    context = [m for m in CONTEXT if m != by]
    summary = cell_summary(sweep, [by, *context], confidence)
    wide = summary.pivot_table(
        index=["cell_id", "condition"], columns="measure", values="mean", dropna=False
    )
    head = summary[summary["measure"] == by].rename(columns={"mean": by})
    rows = []
    for condition, part in head.groupby("condition", sort=True):
        sessions = per_session[per_session["condition"] == condition]
        for row in _ranked(sweep, str(condition), part, sessions, by, confidence):
            means = wide.loc[(row["cell_id"], condition)]
            rows.append({**row, **{m: means.get(m, math.nan) for m in context}})
    columns = [
        "condition",
        "rank",
        "cell_id",
        *sweep.keys,
        "n",
        by,
        "ci_low",
        "ci_high",
        "diff_vs_best",
        "diff_ci_low",
        "diff_ci_high",
        "diff_n",
        "diff_method",
        *context,
        "incomplete",
    ]
    return pd.DataFrame(rows, columns=columns)


def _ranked(
    sweep: SweepData,
    condition: str,
    part: pd.DataFrame,
    sessions: pd.DataFrame,
    by: str,
    confidence: float,
) -> list[dict[str, object]]:
    """The cells of one condition best first, each with its difference from the best one. PART:
    their `cell_summary` rows of BY; SESSIONS: the condition's `session_summaries`."""
    part = part.sort_values([by, "cell_index"], ascending=[False, True], kind="stable")
    best = sessions[sessions["cell_id"] == part["cell_id"].iloc[0]]
    rows: list[dict[str, object]] = []
    for rank, (_, row) in enumerate(part.iterrows(), start=1):
        if rank == 1:
            diff, low, high, n_diff = 0.0, math.nan, math.nan, int(row["n"])
        else:
            other = sessions[sessions["cell_id"] == row["cell_id"]]
            diff, low, high, n_diff = _difference(best, other, by, sweep.common_seeds, confidence)
        rows.append(
            {
                "condition": condition,
                "rank": rank,
                "cell_id": row["cell_id"],
                **{k: row[k] for k in sweep.keys},
                "n": int(row["n"]),
                by: row[by],
                "ci_low": row["ci_low"],
                "ci_high": row["ci_high"],
                "diff_vs_best": diff,
                "diff_ci_low": low,
                "diff_ci_high": high,
                "diff_n": n_diff,
                "diff_method": "paired" if sweep.common_seeds else "welch",
                "incomplete": int(row["incomplete"]),
            }
        )
    return rows
