"""Accuracy of HMHE's estimates, per session, beside the paper estimator's.

For every HMHE session and generation, every estimated gene (`individuals.fitness_source` =
"estimated", or an `estimated` column where the table has one) and two estimates of it:

    estimate_as_run   `individuals.fitness`: what breeding used, whatever the session's
                      estimator, estimation pool, scaling or trust
    estimate_paper    `hmhe.estimate_fitness(unrated genes, rated genes, ratings, "paper")`
                      recomputed from that generation's rated genes (in presentation order) and
                      their ratings (`individuals.rating`): what the paper's eq. 1-2 (normalised)
                      makes of the same ratings. For a session run with the paper estimator on
                      the generation's ratings (`estimate_scale = "none"`) it is the as-run
                      estimate, bit for bit.

Each is compared with two references:

    later_rating      the rating the same genome got when rated in a later generation (the
                      first such; `console.analysis.estimation.estimation_pairs` finds them:
                      elite copies). It also carries the participant's noise and drift.
    true_score        simulated participants with a score only, and only when asked
                      (`truth_runs` > 0, `analyze --estimate-truth N`): the participant's score
                      of the gene re-run headless `truth_runs` seeded trials (their mean), as
                      `console.analysis.ground_truth` re-runs the final elites and with its
                      code: trial length min(trial_seconds, 30 s), the participant restored to
                      its end-of-session state (a participant whose criteria change scores an
                      early estimate by its final criteria), world seeds `derive_seed(session
                      seed, "estimate", generation, individual, trial)`. A genome estimated in
                      several generations of a session is re-run once, with the seeds of its
                      first estimate. This runs the physics: truth_runs x (pool - rated) x
                      generations trials per session, less the repeated genomes.

Per session, estimator (as_run, paper) and reference: `n_pairs` (estimated genes with a value of
the reference), Spearman's `spearman_rho` (`scipy.stats.spearmanr`; NaN below 3 pairs or for a
constant estimate: it says nothing, e.g. under the no-selection control) and `mean_abs_error`
(mean |estimate - reference|, NaN without pairs). Rho is what breeding needs (roulette and
elitism use the ranks and ratios of fitness); MAE also counts the estimates' level. The summary
per condition is `console.analysis.aggregate.across_sessions` over the sessions (mean, SD, SE,
n). Plain IEC rates every gene: its sessions have no rows.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import stats

from console.analysis.aggregate import across_sessions
from console.analysis.estimation import MIN_PAIRS, estimation_pairs
from console.analysis.generations import gene_columns
from console.analysis.ground_truth import rerun_scores, rerunnable, scored_sessions, session_cell
from console.store.dataset import Dataset

ESTIMATES = ("as_run", "paper")
REFERENCES = ("later_rating", "true_score")
GENE_COLUMNS = [
    "session_id",
    "participant_id",
    "condition",
    "generation",
    "individual",
    "estimate_as_run",
    "estimate_paper",
    "rated_generation",
    "later_rating",
    "true_score",
]
SESSION_COLUMNS = [
    "session_id",
    "participant_id",
    "condition",
    "cell",
    "reference",
    "estimator",
    "n_pairs",
    "spearman_rho",
    "mean_abs_error",
]
SUMMARY_MEASURES = ("spearman_rho", "mean_abs_error", "n_pairs")


@dataclass
class EstimateAccuracy:
    """Per estimated gene, per session, the summary per condition, and notes."""

    genes: pd.DataFrame
    sessions: pd.DataFrame
    summary: pd.DataFrame
    notes: list[str] = field(default_factory=list)
    truth_runs: int = 0


def estimated_mask(individuals: pd.DataFrame) -> pd.Series:
    """True for the rows whose fitness was estimated."""
    if "estimated" in individuals:
        return individuals["estimated"].fillna(False).astype(bool)
    return individuals["fitness_source"].eq("estimated")


def _generation_estimates(part: pd.DataFrame, loci: list[str]) -> pd.DataFrame:
    """One generation of one session: its estimated rows with the paper's estimate of them."""
    from hmhe import estimate_fitness

    part = part.sort_values("individual", kind="stable")  # the strategy's order of the unrated
    unrated = part[part["_estimated"]]
    rated = part[~part["_estimated"]]
    if "presentation" in rated:  # the order the strategy was told the ratings in
        rated = rated.sort_values(["presentation", "individual"], kind="stable")
    ratings = rated["rating"] if "rating" in rated else rated["fitness"]
    ratings = pd.to_numeric(ratings, errors="coerce").fillna(rated["fitness"]).to_numpy(float)
    paper = (
        estimate_fitness(unrated[loci].to_numpy(float), rated[loci].to_numpy(float), ratings)
        if len(rated) and len(unrated)
        else np.full(len(unrated), np.nan)
    )
    return unrated.assign(estimate_as_run=unrated["fitness"].astype(float), estimate_paper=paper)


def estimate_rows(individuals: pd.DataFrame) -> pd.DataFrame:
    """Every estimated gene of every session and generation: keys, the 28 loci, estimate_as_run
    and estimate_paper (see the module doc)."""
    loci = gene_columns(individuals)
    needed = {"session_id", "generation", "individual", "fitness"}
    if individuals.empty or not loci or not needed <= set(individuals):
        return pd.DataFrame(columns=[*GENE_COLUMNS[:5], *loci, *GENE_COLUMNS[5:7]])
    if "fitness_source" not in individuals and "estimated" not in individuals:
        return pd.DataFrame(columns=[*GENE_COLUMNS[:5], *loci, *GENE_COLUMNS[5:7]])
    frame = individuals.assign(_estimated=estimated_mask(individuals))
    touched = frame.groupby("session_id")["_estimated"].transform("any")
    parts = [
        _generation_estimates(part, loci)
        for _, part in frame[touched].groupby(["session_id", "generation"], sort=True)
    ]
    keys = GENE_COLUMNS[:5]
    columns = [*keys, *loci, "estimate_as_run", "estimate_paper"]
    if not parts:
        return pd.DataFrame(columns=columns)
    return pd.concat(parts, ignore_index=True)[columns]


def _later_ratings(individuals: pd.DataFrame, pairs: pd.DataFrame) -> pd.DataFrame:
    """session_id, generation, individual -> rated_generation, later_rating (the rating itself,
    `individuals.rating`, where stored: under the no-selection control fitness is not it)."""
    keys = ["session_id", "generation", "individual"]
    if pairs.empty:
        return pd.DataFrame(columns=[*keys, "rated_generation", "later_rating"])
    out = pairs[[*keys, "rated_generation", "rated_individual", "rating"]]
    if "rating" in individuals:
        stored = individuals[["session_id", "generation", "individual", "rating"]].rename(
            columns={
                "generation": "rated_generation",
                "individual": "rated_individual",
                "rating": "stored",
            }
        )
        on = ["session_id", "rated_generation", "rated_individual"]
        out = out.merge(stored.drop_duplicates(on), on=on, how="left")
        out = out.assign(rating=pd.to_numeric(out["stored"], errors="coerce").fillna(out["rating"]))
    return out.rename(columns={"rating": "later_rating"})[
        [*keys, "rated_generation", "later_rating"]
    ]


def _true_scores(
    study: Dataset, rows: pd.DataFrame, truth_runs: int, seconds: float | None
) -> tuple[pd.Series, list[str]]:
    """The true score of every row (NaN where not re-run) and notes on sessions left out."""
    truth = pd.Series(np.nan, index=rows.index)
    scored = scored_sessions(study)
    wanted = sorted(set(rows["session_id"]) & scored)
    if truth_runs <= 0 or not wanted:
        return truth, []
    loci = gene_columns(rows)
    ready, notes = rerunnable(study, wanted, "true_score of the estimates")
    for sid, (session, state) in ready.items():
        mine = rows[rows["session_id"] == sid]
        genes = mine[loci].to_numpy(float)
        # one re-run per distinct genome: elite copies are estimated again and again
        _, first, back = np.unique(genes, axis=0, return_index=True, return_inverse=True)
        firsts = mine.iloc[first]
        scores = rerun_scores(
            session,
            genes[first],
            truth_runs,
            seconds,
            state,
            seed_keys=[
                ("estimate", int(g), int(i))
                for g, i in zip(firsts["generation"], firsts["individual"], strict=True)
            ],
            slots=firsts["individual"].astype(int).tolist(),
        )
        truth.loc[mine.index] = scores.mean(axis=1)[back.ravel()]
    return truth, notes


def _rho_mae(estimate: np.ndarray, reference: np.ndarray) -> tuple[int, float, float]:
    ok = np.isfinite(estimate) & np.isfinite(reference)
    estimate, reference = estimate[ok], reference[ok]
    mae = float(np.abs(estimate - reference).mean()) if ok.any() else float("nan")
    if ok.sum() < MIN_PAIRS:
        return int(ok.sum()), float("nan"), mae
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # constant input: rho is NaN, the honest answer
        rho = float(stats.spearmanr(estimate, reference)[0])
    return int(ok.sum()), rho, mae


def session_accuracy(genes: pd.DataFrame, cells: dict[str, str] | None = None) -> pd.DataFrame:
    """Per session, reference and estimator: n_pairs, spearman_rho, mean_abs_error; the
    true-score rows only for sessions whose genes were re-run."""
    rows = []
    for sid, part in genes.groupby("session_id", sort=True):
        first = part.iloc[0]
        for reference in REFERENCES:
            values = part[reference].to_numpy(float)
            if reference == "true_score" and not np.isfinite(values).any():
                continue
            for name in ESTIMATES:
                n, rho, mae = _rho_mae(part[f"estimate_{name}"].to_numpy(float), values)
                rows.append(
                    {
                        "session_id": sid,
                        "participant_id": first["participant_id"],
                        "condition": first["condition"],
                        "cell": (cells or {}).get(str(sid), ""),
                        "reference": reference,
                        "estimator": name,
                        "n_pairs": n,
                        "spearman_rho": rho,
                        "mean_abs_error": mae,
                    }
                )
    return pd.DataFrame(rows, columns=SESSION_COLUMNS)


def estimate_accuracy(
    study: Dataset,
    *,
    truth_runs: int = 0,
    seconds: float | None = None,
    pairs: pd.DataFrame | None = None,
) -> EstimateAccuracy:
    """The estimates of every HMHE session against the later rating and, when `truth_runs` > 0,
    the true score (see the module doc). PAIRS: `estimation_pairs` of the study, if computed."""
    individuals = study.table("individuals")
    rows = estimate_rows(individuals)
    if pairs is None:
        pairs = estimation_pairs(individuals)
    keys = ["session_id", "generation", "individual"]
    rows = rows.merge(_later_ratings(individuals, pairs), on=keys, how="left")
    truth, notes = _true_scores(study, rows, truth_runs, seconds)
    genes = rows.assign(true_score=truth)[GENE_COLUMNS]
    for column in ("generation", "individual"):
        genes[column] = genes[column].astype("int64")
    genes["rated_generation"] = genes["rated_generation"].astype("Int64")
    cells = {s.session_id: session_cell(s.meta) for s in study.sessions}
    sessions = session_accuracy(genes, cells)
    summary = across_sessions(
        sessions, SUMMARY_MEASURES, by=("condition", "reference", "estimator")
    )
    return EstimateAccuracy(genes, sessions, summary, notes, truth_runs)
