"""Per-session, per-generation measures: diversity (paper Fig. 6) and fitness (Fig. 7).

The store's `generations` table is the source. Where it lacks a measure (an older store, or a
session killed before its generations table was written), the measure is recomputed from the rows
it summarises, with the evolutionary core's definitions: `rated_gene_sd` / `pool_gene_sd` with
`hmhe.record.gene_sd` over the `individuals` genes (all of them, or those rated), fitness from
`individuals.fitness`, ratings from `trials.rating`.
"""

from __future__ import annotations

import re

import pandas as pd

from console.store.dataset import Dataset

DIVERSITY = ("rated_gene_sd", "pool_gene_sd")
FITNESS = ("mean_fitness", "max_fitness", "mean_rating", "max_rating")
MEASURES = (*DIVERSITY, *FITNESS)
_KEYS = ["session_id", "participant_id", "condition", "session_status", "generation"]
_LOCUS = re.compile(r"w\d\d")


def gene_columns(individuals: pd.DataFrame) -> list[str]:
    """The genome's loci in an `individuals` table (w00..w27, in locus order)."""
    return sorted(c for c in individuals.columns if _LOCUS.fullmatch(str(c)))


def _from_individuals(individuals: pd.DataFrame) -> pd.DataFrame:
    from hmhe.record import gene_sd

    loci = gene_columns(individuals)
    rows = []
    for key, part in individuals.groupby(_KEYS, sort=True):
        row = dict(zip(_KEYS, key, strict=True))
        if loci:
            row["pool_gene_sd"] = gene_sd(part[loci].to_numpy(float))
            if "fitness_source" in part:
                rated = part[part["fitness_source"] == "manual"]
                row["rated_gene_sd"] = gene_sd(rated[loci].to_numpy(float))
        if "fitness" in part:
            row["mean_fitness"] = part["fitness"].mean()
            row["max_fitness"] = part["fitness"].max()
        rows.append(row)
    return pd.DataFrame(rows, columns=[*_KEYS, *MEASURES])


def _from_trials(trials: pd.DataFrame) -> pd.DataFrame:
    if "rating" not in trials:
        return pd.DataFrame(columns=[*_KEYS, "mean_rating", "max_rating"])
    grouped = trials.dropna(subset=["rating"]).groupby(_KEYS, sort=True)["rating"]
    return grouped.agg(mean_rating="mean", max_rating="max").reset_index()


def generation_measures(study: Dataset) -> pd.DataFrame:
    """One row per session and generation: the keys and the six measures (NaN where unknown)."""
    table = study.table("generations")
    base = table[[c for c in (*_KEYS, *MEASURES) if c in table.columns]].copy()
    missing = [m for m in MEASURES if m not in base.columns or base[m].isna().any()]
    if missing:
        derived = _from_individuals(study.table("individuals"))
        ratings = _from_trials(study.table("trials"))
        derived = derived.drop(columns=["mean_rating", "max_rating"]).merge(
            ratings, on=_KEYS, how="outer"
        )
        if base.empty:
            base = derived
        else:
            merged = base.merge(derived, on=_KEYS, how="outer", suffixes=("", "_derived"))
            for m in MEASURES:
                if f"{m}_derived" in merged:
                    if m in merged:
                        merged[m] = merged[m].fillna(merged[f"{m}_derived"])
                    else:
                        merged[m] = merged[f"{m}_derived"]
                    merged = merged.drop(columns=[f"{m}_derived"])
            base = merged
    for m in MEASURES:
        if m not in base:
            base[m] = float("nan")
    base = base[[*_KEYS, *MEASURES]]
    if base.empty:
        return base
    base["generation"] = base["generation"].astype("int64")
    return base.sort_values(["session_id", "generation"], kind="stable").reset_index(drop=True)
