"""Ratings needed to reach plain IEC's final true score.

The robots a method delivers if stopped after generation g are that generation's elites (kept
unchanged into the next generation), best fitness first. `elite_trajectory` gives, per session
and generation, the participant's true score of the top `n_elites` (3, the number plain IEC keeps
of its 7): each re-run `trials` seeded trials (default 1), with the code and seeds of the final
elites' re-run (`console.analysis.ground_truth.rerun_scores`: world seed `derive_seed(session
seed, "elite", rank, trial)`, the participant restored to its end-of-session state). Every
generation meets the same worlds, so generations differ by their genes alone, and the last
generation's value is `final_elite_score` when `trials` equals its `trials_per_elite`. A genome
kept at the same rank in several generations is re-run once (same seeds, same score). Cost per
session: generations x n_elites x trials re-runs, less those repeats.

Why the elites, not the rated trials: HMHE rates genes chosen to be spread out over its pool (the
SOM's corners, paper Fig. 2), on purpose not its best ones, so what it rated says how widely it
asked, not what it would deliver; plain IEC rates its whole pool. The elites are what either
method would hand over, and so the one fair comparison.

`ratings_to_reach(trajectory, baseline)`: each session is paired with the BASELINE method's
session (plain IEC) of the same participant: same sweep name, participant id and study seed
(the same simulated person, as `console.analysis.method_comparison.compare_to` pairs them). The
threshold is the baseline session's elite true score after its LAST generation (measured as
above); `reached_generation` is the first generation, counted from 1, whose elite true score is
>= the threshold, and `ratings_to_reach` the ratings given up to and including it (n_rated x
that generation); both empty when no generation reaches it. The baseline reaches its own
threshold by its last generation at the latest.

`reach_summary`, per method: participants paired, the share that reached the threshold, the
median of ratings_to_reach with "never reached" counted as more than any number (so empty when
half or more never reached), and the median over those that reached it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from console.analysis.ground_truth import (
    DEFAULT_ELITES,
    generation_elites,
    rerun_scores,
    rerunnable,
    scored_sessions,
)
from console.store.dataset import Dataset, SessionInfo

TRAJECTORY_COLUMNS = [
    "session_id",
    "generation",
    "generation_number",
    "ratings",
    "elite_true_score",
]
PAIR_KEYS = ["sweep", "participant_id", "study_seed"]
REACH_COLUMNS = [
    "session_id",
    *PAIR_KEYS,
    "method",
    "baseline",
    "baseline_final_score",
    "reached_generation",
    "ratings_to_reach",
]
SUMMARY_COLUMNS = [
    "method",
    "baseline",
    "n_participants",
    "share_reached",
    "median_ratings_to_reach",
    "median_ratings_if_reached",
]


def _ratings_so_far(individuals: pd.DataFrame) -> pd.Series:
    """(session_id, generation) -> ratings given up to and including that generation."""
    rated = individuals["fitness_source"].eq("manual")
    per = rated.groupby([individuals["session_id"], individuals["generation"]]).sum()
    return per.groupby(level="session_id").cumsum()


def _session_trajectory(
    session: SessionInfo,
    state: Any,
    elites: dict[int, np.ndarray],
    trials: int,
    seconds: float | None,
) -> dict[int, float]:
    """generation -> mean true score of its elites, each distinct (genome, rank) re-run once."""
    index: dict[tuple[bytes, int], int] = {}
    genomes: list[np.ndarray] = []
    ranks: list[int] = []
    picks: dict[int, list[int]] = {}
    for g, genes in elites.items():
        picks[g] = []
        for rank, genome in enumerate(genes):
            key = (genome.tobytes(), rank)
            if key not in index:
                index[key] = len(genomes)
                genomes.append(genome)
                ranks.append(rank)
            picks[g].append(index[key])
    seeds = [("elite", rank) for rank in ranks]
    runs = rerun_scores(
        session, np.array(genomes), trials, seconds, state, seed_keys=seeds, slots=ranks
    )
    scores = runs.mean(axis=1)
    return {g: float(scores[pick].mean()) for g, pick in picks.items()}


def elite_trajectory(
    study: Dataset,
    *,
    n_elites: int = DEFAULT_ELITES,
    trials: int = 1,
    seconds: float | None = None,
) -> tuple[pd.DataFrame, list[str]]:
    """Per session (simulated participants with a score) and generation: the ratings given so
    far and the elites' true score (see the module doc); and notes on sessions left out."""
    individuals = study.table("individuals")
    elites = generation_elites(individuals, n_elites)
    wanted = sorted({sid for sid, _ in elites} & scored_sessions(study))
    if not wanted or trials <= 0:
        return pd.DataFrame(columns=TRAJECTORY_COLUMNS), []
    ready, notes = rerunnable(study, wanted, "elite_true_score")
    so_far = _ratings_so_far(individuals)
    rows = []
    for sid, (session, state) in ready.items():
        mine = {g: genes for (s, g), genes in elites.items() if s == sid}
        for g, score in _session_trajectory(session, state, mine, trials, seconds).items():
            rows.append(
                {
                    "session_id": sid,
                    "generation": g,
                    "generation_number": g + 1,
                    "ratings": int(so_far.get((sid, g), 0)),
                    "elite_true_score": score,
                }
            )
    return pd.DataFrame(rows, columns=TRAJECTORY_COLUMNS), notes


def ratings_to_reach(trajectory: pd.DataFrame, baseline: str) -> pd.DataFrame:
    """Per session paired with a BASELINE session: the baseline's final elite true score, the
    first generation (from 1) that reached it and the ratings given by then (see the module
    doc). TRAJECTORY: `elite_trajectory` with the sessions' method and `PAIR_KEYS`."""
    if trajectory.empty:
        return pd.DataFrame(columns=REACH_COLUMNS)
    frame = trajectory.sort_values(["session_id", "generation"], kind="stable")
    last = frame.groupby("session_id").tail(1)
    base = last[last["method"] == baseline].groupby(PAIR_KEYS, dropna=False)["elite_true_score"]
    thresholds = base.mean().rename("baseline_final_score").reset_index()
    paired = frame.merge(thresholds, on=PAIR_KEYS, how="inner")
    rows = []
    for sid, part in paired.groupby("session_id", sort=True):
        reached = part[part["elite_true_score"] >= part["baseline_final_score"]]
        first = part.iloc[0]
        rows.append(
            {
                "session_id": sid,
                **{k: first[k] for k in PAIR_KEYS},
                "method": first["method"],
                "baseline": baseline,
                "baseline_final_score": float(first["baseline_final_score"]),
                "reached_generation": (
                    int(reached["generation_number"].iloc[0]) if len(reached) else pd.NA
                ),
                "ratings_to_reach": float(reached["ratings"].iloc[0]) if len(reached) else np.nan,
            }
        )
    out = pd.DataFrame(rows, columns=REACH_COLUMNS)
    out["reached_generation"] = out["reached_generation"].astype("Int64")
    return out


def reach_summary(reach: pd.DataFrame) -> pd.DataFrame:
    """Per method: n_participants, share_reached, the median of ratings_to_reach with never
    reached counted as more than any (NaN when half or more never reached), and the median over
    those that reached it."""
    rows = []
    for (method, baseline), part in reach.groupby(["method", "baseline"], sort=True):
        values = part["ratings_to_reach"].to_numpy(float)
        reached = values[np.isfinite(values)]
        median = float(np.median(np.where(np.isfinite(values), values, np.inf)))
        rows.append(
            {
                "method": method,
                "baseline": baseline,
                "n_participants": len(values),
                "share_reached": reached.size / len(values),
                "median_ratings_to_reach": median if np.isfinite(median) else np.nan,
                "median_ratings_if_reached": float(np.median(reached)) if reached.size else np.nan,
            }
        )
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
