"""Estimation accuracy (beyond the paper): do HMHE's estimated fitnesses rank genes as people do?

Ground truth comes from genes whose fitness was estimated in one generation and that were rated
later: elites are copied unchanged into the next generation (`hmhe` breeding), so the very same
genome can be estimated in generation g and rated in a later one. Genomes are matched exactly
(all 28 loci equal, within one session); each estimated instance is paired with the first later
generation that rated the same genome.

For every pair, the estimate as the session ran (its configured estimator and estimation pool) is
compared with the later rating, and so is each of `hmhe.ESTIMATORS` recomputed from generation
g's own rated genes and ratings with its default parameters. Accuracy is Spearman's rank
correlation between estimate and rating over all pairs of a condition (`scipy.stats.spearmanr`),
also the mean absolute error; fewer than 3 pairs leave them empty.

Caveat the report repeats: the later rating is from a later moment, and participants' criteria
drift (the paper's discussion), so this measures estimation and drift together. The
participant's ground truth of that later trial, `trials.participant_score` (simulated
participants with a `score`), is a second, noise- and drift-free reference when the store has it.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy import stats

from console.analysis.generations import gene_columns

AS_RUN = "as_run"
ACCURACY_COLUMNS = [
    "condition",
    "estimator",
    "reference",
    "n_pairs",
    "n_sessions",
    "spearman_rho",
    "spearman_p",
    "mean_abs_error",
]
MIN_PAIRS = 3


def _estimators() -> tuple[str, ...]:
    from hmhe import ESTIMATORS

    return tuple(ESTIMATORS)


def estimation_pairs(individuals: pd.DataFrame, trials: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per estimated gene later rated: the estimates (as run and re-computed), rating,
    and the later trial's `participant_score` from `trials` (NaN where there is none)."""
    from hmhe import estimate_fitness

    loci = gene_columns(individuals)
    needed = {"fitness", "fitness_source", "individual"}
    if individuals.empty or not loci or not needed <= set(individuals.columns):
        return pd.DataFrame()
    methods = _estimators()
    rows = []
    for session_id, s in individuals.groupby("session_id", sort=True):
        s = s.sort_values(["generation", "individual"], kind="stable")
        genes = s[loci].to_numpy(float)
        keys = [g.tobytes() for g in np.ascontiguousarray(genes)]
        manual = (s["fitness_source"] == "manual").to_numpy()
        generation = s["generation"].to_numpy(int)
        # first generation at which each genome was rated, after a given one: scan backwards
        rated_at: dict[bytes, list[tuple[int, int]]] = {}
        for pos in np.flatnonzero(manual).tolist():
            rated_at.setdefault(keys[pos], []).append((int(generation[pos]), pos))
        found: list[tuple[int, int]] = []
        for pos in np.flatnonzero(~manual).tolist():
            later = [(g, p) for g, p in rated_at.get(keys[pos], []) if g > generation[pos]]
            if later:
                found.append((pos, min(later)[1]))
        if not found:
            continue
        for g in sorted({generation[pos] for pos, _ in found}):
            here = [(pos, later) for pos, later in found if generation[pos] == g]
            rated_here = np.flatnonzero(manual & (generation == g))
            if rated_here.size == 0:
                continue
            ratings_here = s["fitness"].to_numpy(float)[rated_here]
            targets = genes[[pos for pos, _ in here]]
            recomputed = {
                m: estimate_fitness(targets, genes[rated_here], ratings_here, method=m)
                for m in methods
            }
            for i, (pos, rated_pos) in enumerate(here):
                row = s.iloc[pos]
                rows.append(
                    {
                        "session_id": session_id,
                        "participant_id": row["participant_id"],
                        "condition": row["condition"],
                        "generation": int(g),
                        "individual": int(row["individual"]),
                        "rated_generation": int(generation[rated_pos]),
                        "rated_individual": int(s.iloc[rated_pos]["individual"]),
                        "rating": float(s.iloc[rated_pos]["fitness"]),
                        f"estimate_{AS_RUN}": float(row["fitness"]),
                        **{f"estimate_{m}": float(recomputed[m][i]) for m in methods},
                    }
                )
    return _with_true_score(pd.DataFrame(rows), trials)


def _with_true_score(pairs: pd.DataFrame, trials: pd.DataFrame | None) -> pd.DataFrame:
    """`pairs` with the participant_score of the trial that rated each gene later."""
    if pairs.empty:
        return pairs
    keys = ["session_id", "generation", "individual"]
    if trials is None or "participant_score" not in trials or not set(keys) <= set(trials):
        return pairs.assign(participant_score=np.nan)
    truth = trials[[*keys, "participant_score"]].rename(
        columns={"generation": "rated_generation", "individual": "rated_individual"}
    )
    on = ["session_id", "rated_generation", "rated_individual"]
    merged = pairs.merge(truth.drop_duplicates(on), on=on, how="left")
    merged["participant_score"] = pd.to_numeric(merged["participant_score"], errors="coerce")
    return merged


def _accuracy(estimate: np.ndarray, truth: np.ndarray) -> tuple[float, float, float]:
    ok = ~(np.isnan(estimate) | np.isnan(truth))
    estimate, truth = estimate[ok], truth[ok]
    if estimate.size < MIN_PAIRS:
        return float("nan"), float("nan"), float("nan")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # constant input: rho is NaN, which is the honest answer
        rho, p = stats.spearmanr(estimate, truth)
    return float(rho), float(p), float(np.abs(estimate - truth).mean())


def estimation_accuracy(pairs: pd.DataFrame) -> tuple[pd.DataFrame, list[str]]:
    """condition, estimator, reference, n_pairs, n_sessions, spearman_rho, spearman_p, MAE."""
    notes: list[str] = []
    if pairs.empty:
        notes.append(
            "estimation accuracy: no estimated gene was rated in a later generation "
            "(needs HMHE sessions of at least two generations)"
        )
        return pd.DataFrame(columns=ACCURACY_COLUMNS), notes
    estimators = [c.removeprefix("estimate_") for c in pairs.columns if c.startswith("estimate_")]
    references = ["rating"] + (
        ["participant_score"] if pairs["participant_score"].notna().any() else []
    )
    rows = []
    for condition, part in pairs.groupby("condition", sort=True):
        for reference in references:
            truth = part[reference].to_numpy(float)
            for name in estimators:
                rho, p, mae = _accuracy(part[f"estimate_{name}"].to_numpy(float), truth)
                rows.append(
                    {
                        "condition": condition,
                        "estimator": name,
                        "reference": "later_rating" if reference == "rating" else reference,
                        "n_pairs": int(np.isfinite(truth).sum()),
                        "n_sessions": part["session_id"].nunique(),
                        "spearman_rho": rho,
                        "spearman_p": p,
                        "mean_abs_error": mae,
                    }
                )
        if len(part) < MIN_PAIRS:
            notes.append(
                f"estimation accuracy ({condition}): {len(part)} pairs, at least {MIN_PAIRS} needed"
            )
    return pd.DataFrame(rows, columns=ACCURACY_COLUMNS), notes
