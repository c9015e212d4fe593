"""Ground truth of simulated participants: what did the evolution actually find?

A simulated participant may have `score(features)`, its noise-free, drift-free liking (see
`sim.participants.base`), stored with every rated trial as `trials.participant_score`. Ratings
carry noise, drift and boredom; the score does not, so it says whether a method bred robots the
participant likes or only robots that happened to be rated well. Two measures per session:

    rated_true_score       mean participant_score of the rated trials of the last generation
    final_elite_score      mean participant_score of the final elites, re-run headless

Final elites: the genes of the last generation kept unchanged into the next (`elite`), best
fitness first; the top `n_elites` (default 3, the number plain IEC keeps of its 7) so both
conditions are judged on the same number of robots, each re-run for `trials_per_elite` seeded
trials (default 1) of `seconds` simulated seconds (default: the session's
`protocol.trial_seconds`, at most 30) with the participant driving as in the session and its
state restored from the session's last saved state (so a participant whose criteria changed is
scored by its criteria at the end). World seeds are `derive_seed(session seed, "elite", rank,
trial)`: reproducible, and not the seeds of any trial of the session. Only sessions whose
participant has a score are re-run; this runs the physics (about 0.5 s per 20 s trial).

Comparisons: paired over participants who ran both conditions within the same sweep cell (or
outside any sweep), with the statistics policy of every paired comparison of `analyze`
(`console.analysis.paired`: Wilcoxon signed-rank as R computes it, paired t, d_z, rank-biserial
r), differences a - b (hmhe - iec), one row per cell, measure and pair of conditions, Holm's
correction over the rows of one condition pair.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from console.analysis.generations import gene_columns
from console.analysis.paired import TEST_COLUMNS, compare, policy_columns
from console.store.dataset import Dataset, SessionInfo

TRUTH_MEASURES = ("rated_true_score", "final_elite_score")
DEFAULT_ELITES = 3
DEFAULT_TRIALS_PER_ELITE = 1
MAX_ELITE_SECONDS = 30.0
COMPARISON_COLUMNS = ["cell", "measure", *TEST_COLUMNS]


@dataclass
class GroundTruth:
    """Per-session true scores and the paired comparisons of conditions."""

    sessions: pd.DataFrame
    comparison: pd.DataFrame
    notes: list[str] = field(default_factory=list)


def _cell(meta: dict[str, Any]) -> str:
    sweep = meta.get("sweep")
    if isinstance(sweep, dict):
        return f"{sweep.get('sweep', '')}/{sweep.get('cell_id', '')}"
    return ""


def rated_true_scores(trials: pd.DataFrame) -> pd.DataFrame:
    """session_id, rated_true_score (mean over the last generation's rated trials)."""
    if trials.empty or "participant_score" not in trials:
        return pd.DataFrame(columns=["session_id", "rated_true_score"])
    scored = trials.assign(
        participant_score=pd.to_numeric(trials["participant_score"], errors="coerce")
    ).dropna(subset=["participant_score"])
    if scored.empty:
        return pd.DataFrame(columns=["session_id", "rated_true_score"])
    last = scored["generation"] == scored.groupby("session_id")["generation"].transform("max")
    return (
        scored[last]
        .groupby("session_id", sort=True)["participant_score"]
        .mean()
        .rename("rated_true_score")
        .reset_index()
    )


def final_elites(individuals: pd.DataFrame, n_elites: int) -> dict[str, np.ndarray]:
    """session_id -> (k, 28) genes of the last generation's top `n_elites` elites."""
    loci = gene_columns(individuals)
    if individuals.empty or not loci or "elite" not in individuals:
        return {}
    out = {}
    for session_id, s in individuals.groupby("session_id", sort=True):
        last = s[(s["generation"] == s["generation"].max()) & s["elite"].fillna(False)]
        last = last.sort_values(["fitness", "individual"], ascending=[False, True], kind="stable")
        if not last.empty:
            out[str(session_id)] = last[loci].to_numpy(float)[:n_elites]
    return out


def rerun_elite_scores(
    session: SessionInfo,
    genes: np.ndarray,
    trials_per_elite: int,
    seconds: float | None,
    state: Any = None,
) -> float:
    """Mean participant score of `genes` (k, 28) re-run headless (see the module doc), the
    participant restored to STATE (its state at the session's end)."""
    from console.config import ExperimentConfig
    from console.seeds import derive_seed, participant_seed
    from sim import World
    from sim.features import behaviour_features
    from sim.participants import load_participant

    meta = session.meta
    config = ExperimentConfig.from_dict(meta["config"])
    length = seconds or min(float(config.protocol.trial_seconds), MAX_ELITE_SECONDS)
    scores: list[float] = []
    # The person the session played: built from the seed the session gave them
    # (console.run.headless), not the study seed; a participant whose state holds no seed of its
    # own would otherwise be someone else.
    person_seed = participant_seed(int(meta.get("study_seed") or 0), session.participant_id)
    with World(config.world, seed=int(meta["seed"])) as world:
        steps = max(1, int(round(length / world.control_dt)))
        for rank, genome in enumerate(genes):
            for k in range(trials_per_elite):
                participant = load_participant(meta["subject"], person_seed)
                if state is not None:
                    participant.load_state_dict(state)
                participant.begin_trial(10**6 + rank, k)  # a trial of no session generation
                snap = world.reset(
                    genome, trial_seed=derive_seed(int(meta["seed"]), "elite", rank, k)
                )
                snapshots = []
                for _ in range(steps):
                    snap = world.step(participant.command(snap.participant_view()))
                    snapshots.append(snap)
                score = participant.score(behaviour_features(snapshots))
                scores.append(float("nan") if score is None else score)
    return float(np.mean(scores))


def _has_score(subject: str | None) -> bool:
    from sim.participants import SimulatedParticipant, load_participant

    if not subject:
        return False
    try:
        participant = load_participant(subject, 0)
    except ValueError:
        return False
    return type(participant).score is not SimulatedParticipant.score


def _elite_scores(
    study: Dataset,
    scored: set[str],
    n_elites: int,
    trials_per_elite: int,
    seconds: float | None,
    rerun: bool,
) -> tuple[dict[str, float], list[str]]:
    """session_id -> final_elite_score of every session whose participant has a score, and a
    note naming each such session whose score could not be computed, and why."""
    info = {s.session_id: s for s in study.sessions}
    elites = {
        sid: genes
        for sid, genes in final_elites(study.table("individuals"), n_elites).items()
        if sid in info and info[sid].meta.get("subject") in scored
    }
    if not elites:
        return {}, []
    if not rerun:
        return {}, [
            f"final_elite_score not computed for {len(elites)} sessions: the final elites were "
            "not re-run (--elite-trials 0)"
        ]
    states = study.participant_states()
    scores: dict[str, float] = {}
    lacking: dict[str, list[str]] = {}
    for sid, genes in elites.items():
        meta = info[sid].meta
        why = (
            "the export holds no participant state (export it again)"
            if states is None
            else "no config or seed recorded"
            if not meta.get("config") or meta.get("seed") is None
            else None
        )
        if why is not None:
            lacking.setdefault(why, []).append(sid)
        else:
            scores[sid] = rerun_elite_scores(
                info[sid], genes, trials_per_elite, seconds, (states or {}).get(sid)
            )
    notes = [
        f"final_elite_score NOT computed for {len(sids)} sessions ({', '.join(sids)}): {why}; "
        "its comparison leaves them out"
        for why, sids in lacking.items()
    ]
    return scores, notes


def ground_truth(
    study: Dataset,
    *,
    n_elites: int = DEFAULT_ELITES,
    trials_per_elite: int = DEFAULT_TRIALS_PER_ELITE,
    seconds: float | None = None,
    rerun: bool = True,
) -> GroundTruth:
    """Per-session true scores (rated trials; final elites re-run when `rerun`) and the paired
    comparisons of conditions (see the module doc)."""
    notes: list[str] = []
    rows = pd.DataFrame(
        [
            {
                "session_id": s.session_id,
                "participant_id": s.participant_id,
                "condition": s.condition,
                "cell": _cell(s.meta),
                "subject": s.meta.get("subject"),
            }
            for s in study.sessions
        ],
        columns=["session_id", "participant_id", "condition", "cell", "subject"],
    )
    rows = rows.merge(rated_true_scores(study.table("trials")), on="session_id", how="left")
    scored = {s for s in rows["subject"].dropna().unique() if _has_score(s)}
    elite_scores, elite_notes = _elite_scores(
        study, scored, n_elites, trials_per_elite, seconds, rerun
    )
    notes += elite_notes
    rows["final_elite_score"] = rows["session_id"].map(elite_scores).astype(float)
    if rows["rated_true_score"].isna().all():
        notes.append(
            "ground truth: no trial has a participant_score (people, or simulated participants "
            "without score()); true-score comparisons not computed"
        )
    return GroundTruth(rows, truth_comparison(rows), notes)


def truth_comparison(sessions: pd.DataFrame) -> pd.DataFrame:
    """Paired tests of every truth measure between conditions, within each cell
    (`console.analysis.paired.compare`: Holm over the cells and measures of one pair)."""
    long = pd.concat(
        [
            sessions[["participant_id", "condition", "cell"]].assign(
                measure=measure, value=pd.to_numeric(sessions[measure], errors="coerce")
            )
            for measure in TRUTH_MEASURES
        ],
        ignore_index=True,
    ).dropna(subset=["value"])
    if long.empty:
        return pd.DataFrame(columns=COMPARISON_COLUMNS)
    keys = sorted(set(zip(long["cell"], long["measure"], strict=True)))
    rows = compare(long, ["cell", "measure"], keys)
    policy = policy_columns("Holm over the cells and measures of one condition pair")
    return pd.DataFrame([{**r, **policy} for r in rows], columns=[*COMPARISON_COLUMNS, *policy])
