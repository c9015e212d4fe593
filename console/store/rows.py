"""One table row from one record: a trial, an individual, a generation, and the helpers the
rows share (a questionnaire item's category, a slider's first move)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


def _nan_to_none(v: float) -> float | None:
    v = float(v)
    return None if np.isnan(v) else v


def individual_rows(history: Sequence[Any]) -> list[dict[str, Any]]:
    """One row per gene per generation, from the strategy's GenerationRecords."""
    rows: list[dict[str, Any]] = []
    for rec in history:
        g = int(rec.generation)
        presentation = {int(ind): k for k, ind in enumerate(rec.rated)}
        rating_of = {int(ind): float(r) for ind, r in zip(rec.rated, rec.ratings, strict=True)}
        for i, genes in enumerate(np.asarray(rec.genes)):
            row: dict[str, Any] = {"generation": g, "individual": i}
            row.update({f"w{j:02d}": float(w) for j, w in enumerate(genes)})
            row.update(
                fitness=float(rec.fitness[i]),
                fitness_source="estimated" if bool(rec.estimated[i]) else "manual",
                representative=i in presentation,
                presentation=presentation.get(i, -1),
                rating=rating_of.get(i),
                som_node=int(rec.som_node[i]),
                elite=bool(rec.elite[i]),
                parent_a=int(rec.parent_a[i]),
                parent_b=int(rec.parent_b[i]),
            )
            rows.append(row)
    return rows


def behaviour_rows(rec: Any, observed: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per gene of a generation whose pool was run in the background: the features
    its `behaviour_observed` record gave, and the estimator's SD from the generation's record."""
    names = [str(n) for n in observed["names"]]
    partner = dict(observed.get("partner") or {})
    common = {
        "generation": int(rec.generation),
        "partner": str(partner.get("kind", "")),
        "partner_json": json.dumps(partner, sort_keys=True),
        "runs": int(observed["runs"]),
        "run_seconds": float(observed["seconds"]),
        "traces": int(observed["traces"]),
    }
    rows = []
    for i, (values, sd) in enumerate(zip(rec.features, rec.estimate_sd, strict=True)):
        row = {**common, "individual": i, "estimate_sd": _nan_to_none(float(sd))}
        row.update({n: float(v) for n, v in zip(names, values, strict=True)})
        rows.append(row)
    return rows


def generation_rows(history: Sequence[Any]) -> list[dict[str, Any]]:
    """One row per generation, from the strategy's GenerationRecords."""
    rows = []
    for rec in history:
        fitness = np.asarray(rec.fitness, dtype=float)
        ratings = np.asarray(rec.ratings, dtype=float)
        rows.append(
            {
                "generation": int(rec.generation),
                "pool_size": int(len(fitness)),
                "n_rated": int(len(ratings)),
                "rated_gene_sd": _nan_to_none(rec.rated_gene_sd),
                "pool_gene_sd": _nan_to_none(rec.pool_gene_sd),
                "mean_fitness": float(fitness.mean()),
                "max_fitness": float(fitness.max()),
                "mean_rating": float(ratings.mean()),
                "max_rating": float(ratings.max()),
                "representative_spread": _nan_to_none(rec.representative_spread),
                "representative_coverage": _nan_to_none(rec.representative_coverage),
            }
        )
    return rows


def trial_row(
    record: Mapping[str, Any],
    rating: float,
    rt: float | None,
    at: str,
    slider: Sequence[Sequence[Any]] | None = None,
    participant_score: float | None = None,
) -> dict[str, Any]:
    """The trials row of a trial (its journalled `trial_record`) rated `rating` at `at`."""
    g, k = int(record["generation"]), int(record["trial"])
    return {
        "generation": g,
        "trial": k,
        "individual": int(record["individual"]),
        "started_at": record["started_at"],
        "ended_at": record["ended_at"],
        "rated_at": at,
        "duration_s": float(record["duration_s"]),
        "wall_duration_s": float(record["wall_duration_s"]),
        "paused_s": float(record["paused_s"]),
        "ticks": int(record["ticks"]),
        "ended_by": record["ended_by"],
        "rating": rating,
        "rating_rt_s": rt,
        "rating_first_move_s": first_move_s(slider),
        "participant_score": participant_score,
        "world_seed": int(record["world_seed"]),
        "restarts": int(record["restarts"]),
        **{name: float(v) for name, v in record["features"].items()},
    }


def category_of(instrument: Any, item_id: str) -> str | None:
    """The instrument's category (subscale) of an item, None when it has none."""
    cats = getattr(instrument, "categories", None) or {}
    for name, ids in cats.items():
        if item_id in {str(i) for i in ids}:
            return str(name)
    return None


def optional_float(value: Any) -> float | None:
    """A journalled number that may be null (a response time nobody measured)."""
    return None if value is None else float(value)


def first_move_s(changes: Sequence[Sequence[Any]] | None) -> float | None:
    """Seconds from the prompt to the slider's first change (None: none was recorded)."""
    return float(changes[0][0]) if changes else None
