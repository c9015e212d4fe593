"""The analysis of a dataset as one value (`compute_analysis`): every table `analyze` writes,
and the notes, computed apart from writing any file (`console.analysis.report` writes them)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from console.analysis.aggregate import with_generation_number
from console.analysis.behaviour import DEFAULT_BAND, approach_evade
from console.analysis.diversity import fig6_diversity
from console.analysis.estimate_accuracy import EstimateAccuracy, estimate_accuracy
from console.analysis.estimation import estimation_accuracy, estimation_pairs
from console.analysis.estimator_diagnostics import (
    estimate_correlations,
    estimator_measures,
    estimator_summary,
)
from console.analysis.figure_statistics import FigureTests, fig6_tests, fig7_tests
from console.analysis.fitness import fig7_fitness
from console.analysis.generations import generation_measures
from console.analysis.ground_truth import DEFAULT_TRIALS_PER_ELITE, GroundTruth, ground_truth
from console.analysis.questionnaire_stats import Fig8, fig8_questionnaire
from console.analysis.study_notes import study_notes
from console.errors import ConsoleError
from console.store.dataset import Dataset

_SESSION_COLUMNS = [
    "session_id",
    "participant_id",
    "condition",
    "status",
    "reason",
    "generations_done",
]


@dataclass
class Analysis:
    """Everything `compute_analysis` computed (and, once written, where: `out`, `files`)."""

    out: Path
    sessions: pd.DataFrame
    measures: pd.DataFrame
    fig6: pd.DataFrame
    fig7: pd.DataFrame
    fig8: Fig8
    fig6_tests: FigureTests
    fig7_tests: FigureTests
    behaviour: pd.DataFrame
    estimation_pairs: pd.DataFrame
    estimation: pd.DataFrame
    diagnostics: pd.DataFrame = field(default_factory=pd.DataFrame)
    diagnostics_summary: pd.DataFrame = field(default_factory=pd.DataFrame)
    correlations: pd.DataFrame = field(default_factory=pd.DataFrame)
    truth: GroundTruth | None = None
    estimates: EstimateAccuracy | None = None
    notes: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    band: float = DEFAULT_BAND

    def tables(self) -> dict[str, pd.DataFrame]:
        """Every CSV of the analysis by its name (without .csv), in the order written."""
        truth = self.truth
        empty = pd.DataFrame()
        estimates = self.estimates or EstimateAccuracy(empty, empty, empty)
        return {
            "sessions": self.sessions,
            "generation_measures": self.measures,
            "fig6_diversity": self.fig6,
            "fig6_tests": self.fig6_tests.tests,
            "fig6_participant_scores": self.fig6_tests.participant_scores,
            "fig7_fitness": self.fig7,
            "fig7_tests": self.fig7_tests.tests,
            "fig7_participant_scores": self.fig7_tests.participant_scores,
            "fig8_questionnaire": self.fig8.comparison,
            "fig8_participant_scores": self.fig8.participant_scores,
            "fig8_questionnaire_by_generation": self.fig8.by_generation,
            "behaviour_split": self.behaviour,
            "estimation_pairs": self.estimation_pairs,
            "estimation_accuracy": self.estimation,
            "estimator_diagnostics": self.diagnostics,
            "estimator_diagnostics_summary": self.diagnostics_summary,
            "estimator_correlations": self.correlations,
            "estimate_accuracy_genes": estimates.genes,
            "estimate_accuracy_sessions": estimates.sessions,
            "estimate_accuracy_summary": estimates.summary,
            "true_scores": pd.DataFrame() if truth is None else truth.sessions,
            "true_score_summary": pd.DataFrame() if truth is None else truth.summary,
            "true_score_comparison": pd.DataFrame() if truth is None else truth.comparison,
        }


def chosen_sessions(study: Dataset, include_incomplete: bool) -> Dataset:
    """The sessions analysed; ConsoleError when there is none."""
    chosen = study.select(include_incomplete=include_incomplete)
    if not chosen.sessions:
        listed = ", ".join(f"{s.session_id} ({s.status})" for s in study.incomplete)
        raise ConsoleError(
            f"no complete sessions to analyse ({listed}); --include-incomplete analyses them"
        )
    return chosen


def compute_analysis(
    study: Dataset,
    *,
    include_incomplete: bool = False,
    band: float = DEFAULT_BAND,
    elite_trials: int = DEFAULT_TRIALS_PER_ELITE,
    estimate_truth: int = 0,
) -> Analysis:
    """Every table and note of the analysis of STUDY (see `console.analysis.report`);
    `estimate_truth`: seeded re-runs of every estimated gene for its true score (0: none),
    `console.analysis.estimate_accuracy`."""
    chosen = chosen_sessions(study, include_incomplete)
    notes = study_notes(study, chosen, include_incomplete)
    chosen_ids = {s.session_id for s in chosen.sessions}
    sessions = study.session_frame[_SESSION_COLUMNS]
    sessions = sessions.assign(included=sessions["session_id"].isin(chosen_ids))
    measures = generation_measures(chosen)
    if measures.empty:
        notes.append("no generation was recorded: Fig. 6 and Fig. 7 not computed")
    tests6, tests7 = fig6_tests(measures), fig7_tests(measures)
    fig8 = fig8_questionnaire(chosen.table("questionnaire"))
    behaviour, behaviour_notes = approach_evade(chosen.table("trials"), band)
    if not behaviour.empty:
        behaviour = with_generation_number(behaviour)
    pairs = estimation_pairs(chosen.table("individuals"), chosen.table("trials"))
    accuracy, accuracy_notes = estimation_accuracy(pairs)
    diagnostics = estimator_measures(chosen.table("individuals"))
    truth = ground_truth(chosen, trials_per_elite=elite_trials, rerun=elite_trials > 0)
    estimates = estimate_accuracy(chosen, truth_runs=estimate_truth, pairs=pairs)
    notes += tests6.notes + tests7.notes + fig8.notes + behaviour_notes + accuracy_notes
    notes += truth.notes + estimates.notes
    return Analysis(
        Path(),
        sessions,
        measures,
        fig6_diversity(measures),
        fig7_fitness(measures),
        fig8,
        tests6,
        tests7,
        behaviour,
        pairs,
        accuracy,
        diagnostics=diagnostics,
        diagnostics_summary=estimator_summary(diagnostics),
        correlations=estimate_correlations(pairs),
        truth=truth,
        estimates=estimates,
        notes=notes,
        band=band,
    )
