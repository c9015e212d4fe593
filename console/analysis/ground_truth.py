"""Ground truth of simulated participants: what did the evolution actually find?

A simulated participant may have `score(features)`, its noise-free, drift-free liking (see
`sim.participants.base`), stored with every rated trial as `trials.participant_score`. Ratings
carry noise, drift and boredom; the score does not, so it says whether a method bred robots the
participant likes or only robots that happened to be rated well. Two measures per session:

    rated_true_score       mean participant_score of the rated trials of the last generation
    final_elite_score      mean participant_score of the final elites, re-run headless
    final_elite_score_sd   sample SD (ddof 1) of those re-runs' scores, over every elite and trial
    final_elite_runs       how many re-runs the two summarise (n_elites x trials_per_elite)

Final elites: the genes of the last generation kept unchanged into the next (`elite`), best
fitness first; the top `n_elites` (default 3, the number plain IEC keeps of its 7) so both
conditions are judged on the same number of robots, each re-run for `trials_per_elite` seeded
trials (default 3: one re-run per robot is too noisy to carry a conclusion; the SD says how
noisy) of `seconds` simulated seconds (default: the session's
`protocol.trial_seconds`, at most 30) with the participant driving as in the session and its
state restored from the session's last saved state (so a participant whose criteria changed is
scored by its criteria at the end). World seeds are `derive_seed(session seed, "elite", rank,
trial)`: reproducible, and not the seeds of any trial of the session. Only sessions whose
participant has a score are re-run; this runs the physics (about 0.5 s per 20 s trial).
`rerun_scores` is the one re-run, also used for the elites of every generation
(`console.analysis.ratings_to_reach`) and for estimated genes
(`console.analysis.estimate_accuracy`).

Comparisons: paired over participants who ran both conditions within the same sweep cell (or
outside any sweep), with the statistics policy of every paired comparison of `analyze`
(`console.analysis.paired`: Wilcoxon signed-rank as R computes it, paired t, d_z, rank-biserial
r), differences a - b (hmhe - iec), one row per cell, measure and pair of conditions, Holm's
correction over the rows of one condition pair.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from console.analysis.aggregate import across_sessions
from console.analysis.generations import gene_columns
from console.analysis.paired import TEST_COLUMNS, compare, policy_columns
from console.store.dataset import Dataset, SessionInfo
from console.wording import count

TRUTH_MEASURES = ("rated_true_score", "final_elite_score")
# the spread of the final-elite re-runs: reported beside final_elite_score, not tested
SPREAD_COLUMNS = ("final_elite_score_sd", "final_elite_runs")
DEFAULT_ELITES = 3
DEFAULT_TRIALS_PER_ELITE = 3
MAX_ELITE_SECONDS = 30.0
COMPARISON_COLUMNS = ["cell", "measure", *TEST_COLUMNS]


@dataclass
class GroundTruth:
    """Per-session true scores, their summary per cell and condition (`truth_summary`), and
    the paired comparisons of conditions."""

    sessions: pd.DataFrame
    comparison: pd.DataFrame
    notes: list[str] = field(default_factory=list)
    summary: pd.DataFrame = field(default_factory=pd.DataFrame)


def session_cell(meta: dict[str, Any]) -> str:
    """The session's sweep cell as sweep/cell_id (`session.json` `sweep`), empty outside one."""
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


def generation_elites(
    individuals: pd.DataFrame, n_elites: int
) -> dict[tuple[str, int], np.ndarray]:
    """(session_id, generation) -> (k, 28) genes of that generation's top `n_elites` elites
    (kept unchanged into the next generation), best fitness first, ties by pool index."""
    loci = gene_columns(individuals)
    if individuals.empty or not loci or "elite" not in individuals:
        return {}
    elites = individuals[individuals["elite"].fillna(False).astype(bool)]
    elites = elites.sort_values(
        ["session_id", "generation", "fitness", "individual"],
        ascending=[True, True, False, True],
        kind="stable",
    )
    return {
        (str(sid), int(g)): part[loci].to_numpy(float)[:n_elites]
        for (sid, g), part in elites.groupby(["session_id", "generation"], sort=True)
    }


def final_elites(individuals: pd.DataFrame, n_elites: int) -> dict[str, np.ndarray]:
    """session_id -> (k, 28) genes of the last generation's top `n_elites` elites."""
    if individuals.empty or "generation" not in individuals:
        return {}
    last = individuals.groupby("session_id")["generation"].transform("max")
    return {
        sid: genes
        for (sid, _), genes in generation_elites(
            individuals[individuals["generation"] == last], n_elites
        ).items()
    }


def rerun_scores(
    session: SessionInfo,
    genes: np.ndarray,
    trials: int,
    seconds: float | None,
    state: Any = None,
    *,
    seed_keys: Sequence[tuple[Any, ...]] | None = None,
    slots: Sequence[int] | None = None,
) -> np.ndarray:
    """(k, trials) participant scores of `genes` (k, 28) re-run headless (see the module doc),
    the participant restored to STATE (its state at the session's end). Gene i's trial t has
    the world seed `derive_seed(session seed, *seed_keys[i], t)` and the participant's trial
    `begin_trial(10**6 + slots[i], t)` (which seeds its driving); by default
    `seed_keys[i] = ("elite", i)` and `slots[i] = i`, the final elites' re-runs."""
    from console.config import ExperimentConfig
    from console.seeds import derive_seed, participant_seed
    from sim import World
    from sim.features import behaviour_features
    from sim.participants import load_participant

    meta = session.meta
    config = ExperimentConfig.from_dict(meta["config"])
    length = seconds or min(float(config.protocol.trial_seconds), MAX_ELITE_SECONDS)
    keys = seed_keys if seed_keys is not None else [("elite", i) for i in range(len(genes))]
    slot = list(slots) if slots is not None else list(range(len(genes)))
    scores = np.full((len(genes), trials), np.nan)
    # The person the session played: built from the seed the session gave them
    # (console.run.headless), not the study seed; a participant whose state holds no seed of its
    # own would otherwise be someone else.
    person_seed = participant_seed(int(meta.get("study_seed") or 0), session.participant_id)
    with World(config.world, seed=int(meta["seed"])) as world:
        steps = max(1, int(round(length / world.control_dt)))
        for rank, genome in enumerate(genes):
            for k in range(trials):
                participant = load_participant(meta["subject"], person_seed)
                if state is not None:
                    participant.load_state_dict(state)
                participant.begin_trial(10**6 + slot[rank], k)  # a trial of no session generation
                snap = world.reset(
                    genome, trial_seed=derive_seed(int(meta["seed"]), *keys[rank], k)
                )
                snapshots = []
                for _ in range(steps):
                    snap = world.step(participant.command(snap.participant_view()))
                    snapshots.append(snap)
                score = participant.score(behaviour_features(snapshots))
                scores[rank, k] = float("nan") if score is None else score
    return scores


def rerun_elite_scores(
    session: SessionInfo,
    genes: np.ndarray,
    trials_per_elite: int,
    seconds: float | None,
    state: Any = None,
) -> float:
    """Mean participant score of `genes` (k, 28) re-run headless (`rerun_scores`)."""
    return float(np.mean(rerun_scores(session, genes, trials_per_elite, seconds, state)))


def has_score(subject: str | None) -> bool:
    """Whether the simulated participant SUBJECT has a ground truth (`score`)."""
    from sim.participants import SimulatedParticipant, load_participant

    if not subject:
        return False
    try:
        participant = load_participant(subject, 0)
    except ValueError:
        return False
    return type(participant).score is not SimulatedParticipant.score


def rerunnable(
    study: Dataset, session_ids: list[str], what: str
) -> tuple[dict[str, tuple[SessionInfo, Any]], list[str]]:
    """session_id -> (session, end-of-session participant state) of each of SESSION_IDS whose
    genes can be re-run, and a note naming each that cannot, and why (WHAT: the measure)."""
    info = {s.session_id: s for s in study.sessions}
    states = study.participant_states()
    ready: dict[str, tuple[SessionInfo, Any]] = {}
    lacking: dict[str, list[str]] = {}
    for sid in session_ids:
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
            ready[sid] = (info[sid], (states or {}).get(sid))
    notes = [
        f"{what} NOT computed for {count(len(sids), 'session')} ({', '.join(sids)}): {why}; "
        "its comparison leaves them out"
        for why, sids in lacking.items()
    ]
    return ready, notes


def scored_sessions(study: Dataset) -> set[str]:
    """The session ids whose simulated participant has a score."""
    subjects = {s.meta.get("subject") for s in study.sessions}
    scored = {s for s in subjects if has_score(s)}
    return {s.session_id for s in study.sessions if s.meta.get("subject") in scored}


def _elite_scores(
    study: Dataset,
    n_elites: int,
    trials_per_elite: int,
    seconds: float | None,
    rerun: bool,
) -> tuple[dict[str, np.ndarray], list[str]]:
    """session_id -> every re-run score of the final elites of every session whose participant
    has a score, and a note naming each such session whose score could not be computed, and
    why."""
    scored = scored_sessions(study)
    elites = {
        sid: genes
        for sid, genes in final_elites(study.table("individuals"), n_elites).items()
        if sid in scored
    }
    if not elites:
        return {}, []
    if not rerun:
        return {}, [
            f"final_elite_score not computed for {count(len(elites), 'session')}: the final "
            "elites were not re-run (--elite-trials 0)"
        ]
    ready, notes = rerunnable(study, list(elites), "final_elite_score")
    scores = {
        sid: rerun_scores(session, elites[sid], trials_per_elite, seconds, state).ravel()
        for sid, (session, state) in ready.items()
    }
    return scores, notes


def _sd(values: np.ndarray) -> float:
    return float(np.std(values, ddof=1)) if values.size >= 2 else float("nan")


def ground_truth(
    study: Dataset,
    *,
    n_elites: int = DEFAULT_ELITES,
    trials_per_elite: int = DEFAULT_TRIALS_PER_ELITE,
    seconds: float | None = None,
    rerun: bool = True,
) -> GroundTruth:
    """Per-session true scores (rated trials; final elites re-run when `rerun`, with their
    spread) and the paired comparisons of conditions (see the module doc)."""
    notes: list[str] = []
    rows = pd.DataFrame(
        [
            {
                "session_id": s.session_id,
                "participant_id": s.participant_id,
                "condition": s.condition,
                "cell": session_cell(s.meta),
                "subject": s.meta.get("subject"),
            }
            for s in study.sessions
        ],
        columns=["session_id", "participant_id", "condition", "cell", "subject"],
    )
    rows = rows.merge(rated_true_scores(study.table("trials")), on="session_id", how="left")
    elite_scores, elite_notes = _elite_scores(study, n_elites, trials_per_elite, seconds, rerun)
    notes += elite_notes
    sids = rows["session_id"]
    rows["final_elite_score"] = sids.map({k: np.mean(v) for k, v in elite_scores.items()})
    rows["final_elite_score"] = rows["final_elite_score"].astype(float)
    rows["final_elite_score_sd"] = sids.map({k: _sd(v) for k, v in elite_scores.items()})
    rows["final_elite_score_sd"] = rows["final_elite_score_sd"].astype(float)
    rows["final_elite_runs"] = sids.map({k: v.size for k, v in elite_scores.items()})
    rows["final_elite_runs"] = rows["final_elite_runs"].fillna(0).astype("int64")
    if rows["rated_true_score"].isna().all():
        notes.append(
            "ground truth: no trial has a participant_score (people, or simulated participants "
            "without score()); true-score comparisons not computed"
        )
    return GroundTruth(rows, truth_comparison(rows), notes, truth_summary(rows))


def truth_summary(sessions: pd.DataFrame) -> pd.DataFrame:
    """cell, condition, measure, mean, sd, se, n across sessions of the true scores and of the
    final elites' spread: for final_elite_score_sd, `mean` is the mean of the per-session SDs
    (the runs counted only where the elites were re-run)."""
    rerun = sessions["final_elite_score"].notna()
    sessions = sessions.assign(final_elite_runs=sessions["final_elite_runs"].where(rerun))
    return across_sessions(sessions, [*TRUTH_MEASURES, *SPREAD_COLUMNS], by=("cell", "condition"))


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
