"""`analyze`: the paper's comparisons from a study's tables, as CSVs, PNGs and report.md.

Every number in report.md is in one of the CSVs written beside it:

    sessions.csv                          every session found, its status, whether it was included
    generation_measures.csv               per session and generation: diversity, fitness, rating
    fig6_diversity.csv                    per condition and generation: mean, SD, SE, n
    fig6_tests.csv                        Fig. 6's claim tested: paired tests, effect sizes, Holm
    fig6_participant_scores.csv           the per-participant summaries those tests use
    fig7_fitness.csv                      per condition and generation: mean, SD, SE, n
    fig7_tests.csv                        Fig. 7's claims tested (final generation, area)
    fig7_participant_scores.csv           the per-participant summaries those tests use
    fig8_questionnaire.csv                per category: condition means/SDs and the paired tests
    fig8_participant_scores.csv           the per-participant vectors those tests use
    fig8_questionnaire_by_generation.csv  per category, condition and generation: mean, SD, SE, n
    analysis_dictionary.csv               every column of every CSV here: type, unit, meaning
    behaviour_split.csv                   approaching / evading / neutral by condition, generation
    estimation_pairs.csv                  estimated genes rated later: estimates and rating
    estimation_accuracy.csv               rank correlation of each estimator with the rating
    estimator_diagnostics.csv             per session and generation: estimate vs rating SD,
                                          unrated share of elites and of the roulette mass
    estimator_diagnostics_summary.csv     the same per condition and generation (mean, SD, SE, n)
    estimator_correlations.csv            per condition and generation: rho of the estimate with
                                          the later rating and the true score
    true_scores.csv                       per session: true score of the last generation's rated
                                          trials and of the final elites (simulated participants)
    true_score_comparison.csv             paired tests of the true scores between conditions

Sessions that did not complete (interrupted, still running) are left out by default, and the
report and the terminal say which; `include_incomplete=True` (`--include-incomplete`) keeps them,
and then every n counts what was actually there. A study too small for a part (one participant,
one condition) gets the parts that can be computed and a note for each that cannot.

Every paired test follows one policy, `console.analysis.paired` (stated in report.md and on every
row of the test CSVs). Generations in the figures are numbered as participants counted them
(1 = the first); the CSVs keep the stored 0-based `generation` beside `generation_number` /
`after_generation`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from console.analysis.aggregate import with_generation_number
from console.analysis.behaviour import DEFAULT_BAND, approach_evade
from console.analysis.dictionary import analysis_dictionary
from console.analysis.diversity import fig6_diversity
from console.analysis.estimation import estimation_accuracy, estimation_pairs
from console.analysis.estimator_diagnostics import (
    estimate_correlations,
    estimator_measures,
    estimator_summary,
)
from console.analysis.figure_statistics import FigureTests, fig6_tests, fig7_tests
from console.analysis.fitness import fig7_fitness
from console.analysis.generations import generation_measures
from console.analysis.ground_truth import GroundTruth, ground_truth
from console.analysis.paired import TEST_COLUMNS, policy_text
from console.analysis.questionnaire_stats import Fig8, fig8_questionnaire
from console.errors import ConsoleError
from console.export.writer import (
    atomic_path,
    ensure_writable,
    refuse_non_empty,
    write_frame_csv,
)
from console.store.dataset import Dataset

FIGURES = ("fig6_diversity", "fig7_fitness", "fig8_questionnaire", "behaviour_split")


@dataclass
class Analysis:
    """Everything `analyze_study` computed and wrote."""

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
    notes: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)


def _fmt(value: object) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def markdown_table(frame: pd.DataFrame, columns: list[str] | None = None) -> str:
    columns = columns or list(frame.columns)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for _, row in frame[columns].iterrows():
        lines.append("| " + " | ".join(_fmt(row[c]) for c in columns) + " |")
    return "\n".join(lines)


def curve_table(summary: pd.DataFrame) -> pd.DataFrame:
    """Wide view of a long summary: generation x (condition, measure) -> "mean ± se (n)"."""
    if summary.empty:
        return pd.DataFrame(columns=["generation (1 = first)"])
    cell = summary.assign(
        cell=[
            f"{_fmt(m)} ± {_fmt(s)} (n={n})"
            for m, s, n in zip(summary["mean"], summary["se"], summary["n"], strict=True)
        ],
        column=summary["condition"] + " " + summary["measure"],
    )
    # numbered as the figures and the participants number them
    wide = cell.pivot(index="generation_number", columns="column", values="cell").fillna("–")
    return wide.reset_index().rename(columns={"generation_number": "generation (1 = first)"})


def _flatten(config: object, prefix: str = "") -> dict[str, str]:
    if not isinstance(config, dict):
        return {prefix: json.dumps(config, sort_keys=True)}
    out: dict[str, str] = {}
    for key, value in config.items():
        out.update(_flatten(value, f"{prefix}.{key}" if prefix else str(key)))
    return out


def config_differences(study: Dataset) -> dict[str, dict[str, list[str]]]:
    """Per condition, the config keys whose values differ between its sessions."""
    by_condition: dict[str, list[dict[str, str]]] = {}
    for s in study.sessions:
        by_condition.setdefault(s.condition, []).append(_flatten(s.meta.get("config") or {}))
    out: dict[str, dict[str, list[str]]] = {}
    for condition, configs in sorted(by_condition.items()):
        keys = sorted(set().union(*configs))
        differ = {
            k: sorted({c.get(k, "(unset)") for c in configs})
            for k in keys
            if len({c.get(k, "(unset)") for c in configs}) > 1
        }
        if differ:
            out[condition] = differ
    return out


def study_notes(study: Dataset, chosen: Dataset, include_incomplete: bool) -> list[str]:
    """What the reader must know about which sessions the numbers come from."""
    notes = list(study.notes)
    incomplete = study.incomplete
    if incomplete:
        listed = ", ".join(f"{s.session_id} ({s.status})" for s in incomplete)
        if include_incomplete:
            notes.append(f"{len(incomplete)} incomplete sessions INCLUDED: {listed}")
        else:
            notes.append(
                f"{len(incomplete)} incomplete sessions left out: {listed} "
                "(--include-incomplete to analyse them)"
            )
    participants = {s.participant_id for s in chosen.sessions}
    conditions = sorted({s.condition for s in chosen.sessions})
    if len(participants) == 1:
        notes.append("only one participant: no SE across sessions and no paired tests")
    if len(conditions) == 1:
        notes.append(f"only one condition ({conditions[0]}): curves only, no comparison")
    # Sessions of one condition run under different configs (a sweep, a changed config file)
    # are pooled by condition here; say so, naming the keys, so it is never silent.
    for condition, differ in config_differences(chosen).items():
        listed = "; ".join(f"{k}: {', '.join(v)}" for k, v in differ.items())
        notes.append(
            f"{condition} sessions ran under different configs, pooled here ({listed}); "
            "a sweep's per-cell report separates them"
        )
    return notes


def analyze_study(
    study: Dataset,
    out: str | Path,
    *,
    include_incomplete: bool = False,
    band: float = DEFAULT_BAND,
    figures: bool = True,
    force: bool = False,
    elite_trials: int = 1,
) -> Analysis:
    """Compute everything, write the CSVs, figures and report.md into OUT (empty or new, unless
    FORCE: then this run's files replace an earlier run's).

    `elite_trials`: seeded re-runs of each final elite for its true score (simulated
    participants with a score only; 0 skips them), `console.analysis.ground_truth`."""
    out = Path(out)
    refuse_non_empty(out, force, "analysis output")
    chosen = study.select(include_incomplete=include_incomplete)
    if not chosen.sessions:
        listed = ", ".join(f"{s.session_id} ({s.status})" for s in study.incomplete)
        raise ConsoleError(
            f"no complete sessions to analyse ({listed}); --include-incomplete analyses them"
        )
    ensure_writable(out)
    notes = study_notes(study, chosen, include_incomplete)
    chosen_ids = {s.session_id for s in chosen.sessions}
    columns = ["session_id", "participant_id", "condition", "status", "reason", "generations_done"]
    sessions = study.session_frame[columns]
    sessions = sessions.assign(included=sessions["session_id"].isin(chosen_ids))

    measures = generation_measures(chosen)
    fig6 = fig6_diversity(measures)
    fig7 = fig7_fitness(measures)
    if measures.empty:
        notes.append("no generation was recorded: Fig. 6 and Fig. 7 not computed")
    tests6, tests7 = fig6_tests(measures), fig7_tests(measures)
    notes += tests6.notes + tests7.notes
    fig8 = fig8_questionnaire(chosen.table("questionnaire"))
    notes += fig8.notes
    behaviour, behaviour_notes = approach_evade(chosen.table("trials"), band)
    if not behaviour.empty:
        behaviour = with_generation_number(behaviour)
    notes += behaviour_notes
    pairs = estimation_pairs(chosen.table("individuals"), chosen.table("trials"))
    accuracy, accuracy_notes = estimation_accuracy(pairs)
    notes += accuracy_notes
    diagnostics = estimator_measures(chosen.table("individuals"))
    truth = ground_truth(chosen, trials_per_elite=elite_trials, rerun=elite_trials > 0)
    notes += truth.notes

    analysis = Analysis(
        out,
        sessions,
        measures,
        fig6,
        fig7,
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
        notes=notes,
    )
    written: dict[str, pd.DataFrame] = {}
    for name, frame in (
        ("sessions", sessions),
        ("generation_measures", measures),
        ("fig6_diversity", fig6),
        ("fig6_tests", tests6.tests),
        ("fig6_participant_scores", tests6.participant_scores),
        ("fig7_fitness", fig7),
        ("fig7_tests", tests7.tests),
        ("fig7_participant_scores", tests7.participant_scores),
        ("fig8_questionnaire", fig8.comparison),
        ("fig8_participant_scores", fig8.participant_scores),
        ("fig8_questionnaire_by_generation", fig8.by_generation),
        ("behaviour_split", behaviour),
        ("estimation_pairs", pairs),
        ("estimation_accuracy", accuracy),
        ("estimator_diagnostics", analysis.diagnostics),
        ("estimator_diagnostics_summary", analysis.diagnostics_summary),
        ("estimator_correlations", analysis.correlations),
        ("true_scores", truth.sessions),
        ("true_score_comparison", truth.comparison),
    ):
        analysis.files.append(write_frame_csv(frame, out / f"{name}.csv"))
        written[name] = frame
    dictionary = analysis_dictionary(written)
    analysis.files.append(write_frame_csv(dictionary, out / "analysis_dictionary.csv"))
    if figures:
        analysis.files += _write_figures(analysis)
    # A figure of an earlier run that this one could not draw must not pass for this run's.
    for name in FIGURES:
        stale = out / f"{name}.png"
        if stale not in analysis.files:
            stale.unlink(missing_ok=True)
    analysis.files.append(_write_report(analysis, band))
    return analysis


def _write_figures(analysis: Analysis) -> list[Path]:
    from console.analysis import figures

    out = analysis.out
    written = []
    if not analysis.fig6.empty:
        written.append(
            figures.fig6_figure(
                analysis.fig6, out / "fig6_diversity.png", analysis.fig6_tests.tests
            )
        )
    if not analysis.fig7.empty:
        written.append(
            figures.fig7_figure(analysis.fig7, out / "fig7_fitness.png", analysis.fig7_tests.tests)
        )
    if not analysis.fig8.by_generation.empty:
        written.append(
            figures.fig8_figure(
                analysis.fig8.by_generation,
                analysis.fig8.comparison,
                out / "fig8_questionnaire.png",
            )
        )
    if not analysis.behaviour.empty:
        written.append(figures.behaviour_figure(analysis.behaviour, out / "behaviour_split.png"))
    return written


def _section(title: str, body: list[str]) -> list[str]:
    return [f"## {title}", "", *body, ""]


def _figure_link(analysis: Analysis, name: str) -> list[str]:
    return [f"![{name}]({name}.png)", ""] if analysis.out / f"{name}.png" in analysis.files else []


# the report's view of a test row: TEST_COLUMNS without the SDs, n per condition, ties, flags
_TEST_COLUMNS = [
    c
    for c in TEST_COLUMNS
    if c not in ("sd_a", "n_a", "sd_b", "n_b", "n_zero_diffs", "ties", "testable")
]


def _tests_table(frame: pd.DataFrame, keys: list[str], what: str) -> list[str]:
    if frame.empty:
        return [f"No {what} to compare."]
    if not frame["condition_b"].astype(bool).any():
        return ["One condition only: no paired comparison.", ""] + [
            markdown_table(frame, [*keys, "condition_a", "mean_a", "sd_a", "n_a"])
        ]
    return [markdown_table(frame, [*keys, *_TEST_COLUMNS])]


def _write_report(analysis: Analysis, band: float) -> Path:
    s = analysis.sessions
    included = s[s["included"]]
    lines = [
        "# HMHE study analysis",
        "",
        f"{len(included)} of {len(s)} sessions analysed, "
        f"{included['participant_id'].nunique()} participants, conditions: "
        f"{', '.join(sorted(included['condition'].unique()))}. Sessions: `sessions.csv`. "
        "Every column of every CSV: `analysis_dictionary.csv`.",
        "",
    ]
    if analysis.notes:
        lines += ["**Notes**", "", *[f"- {n}" for n in analysis.notes], ""]
    lines += _section("Statistics", policy_text())
    lines += _section(
        "Diversity of the genes (paper Fig. 6)",
        [
            "Mean over the 28 loci of the sample SD across the rated genes (and the whole pool);",
            "mean ± 1 SE across sessions (n sessions), by generation as participants counted",
            "them (1 = the first). Data: `fig6_diversity.csv`.",
            "",
            *_figure_link(analysis, "fig6_diversity"),
            markdown_table(curve_table(analysis.fig6)),
            "",
            "**Test** (the paper's claim: rated genes stay more diverse with HMHE). Per",
            "participant and condition, the mean over generations of the rated genes' diversity;",
            "paired comparison, Holm within the figure. Data: `fig6_tests.csv`,",
            "`fig6_participant_scores.csv`.",
            "",
            *_tests_table(analysis.fig6_tests.tests, ["summary"], "diversity"),
        ],
    )
    lines += _section(
        "Fitness and ratings (paper Fig. 7)",
        [
            "Fitness is what breeding used (rating, or HMHE's estimate for unrated genes);",
            "mean ± 1 SE across sessions, by generation (1 = the first). Data: `fig7_fitness.csv`.",
            "",
            *_figure_link(analysis, "fig7_fitness"),
            markdown_table(curve_table(analysis.fig7)),
            "",
            "**Tests** (the paper's claim: fitness higher with HMHE). Per participant and",
            "condition, the final generation's mean and max of fitness and of rating, and the",
            "area under each curve (trapezoid, one unit per generation); paired comparisons, Holm",
            "over these 8 within the figure. Data: `fig7_tests.csv`,",
            "`fig7_participant_scores.csv`.",
            "",
            *_tests_table(analysis.fig7_tests.tests, ["summary"], "fitness"),
        ],
    )
    comparison = analysis.fig8.comparison
    untestable = comparison[comparison["condition_b"].astype(bool) & ~comparison["testable"]]
    lines += _section(
        "Questionnaire (paper Fig. 8)",
        [
            "Category scores per participant and condition (mean over administrations),",
            "condition means and SDs across participants, and the paired comparison over",
            "participants who did both conditions (difference a - b), Holm across the",
            "categories of each instrument. The figure shows mean ± 1 SE across participants",
            "after each questionnaire (numbered by the generations finished, as participants",
            "counted them) and prints the Holm-adjusted p. Data: `fig8_questionnaire.csv`,",
            "`fig8_participant_scores.csv`, `fig8_questionnaire_by_generation.csv`.",
            "",
            *(
                [
                    "Not testable (every participant's difference is 0): "
                    + ", ".join(untestable["label"].astype(str))
                    + ".",
                    "",
                ]
                if not untestable.empty
                else []
            ),
            *_figure_link(analysis, "fig8_questionnaire"),
            *_tests_table(comparison, ["instrument", "label"], "questionnaire answers"),
        ],
    )
    lines += _section(
        "Approaching and evading behaviour",
        [
            f"Rated trials classed by the robot's velocity towards the participant "
            f"(approaching > {band:g} m/s, evading < -{band:g} m/s, otherwise neutral).",
            "Data: `behaviour_split.csv`.",
            "",
            *_figure_link(analysis, "behaviour_split"),
            markdown_table(
                analysis.behaviour,
                [
                    "condition",
                    "generation",
                    "n_trials",
                    "fraction_approaching",
                    "fraction_evading",
                    "fraction_neutral",
                    "mean_rating_approaching",
                    "mean_rating_evading",
                ],
            )
            if not analysis.behaviour.empty
            else "Not computed (no trials with behaviour features).",
        ],
    )
    lines += _section(
        "Estimation accuracy",
        [
            "Genes whose fitness was estimated and that were rated in a later generation (elite",
            "copies): Spearman's rho between each estimator's estimate and the later rating.",
            "`as_run` is the estimate the session used; the others are recomputed from that",
            "generation's ratings. The later rating also carries the participant's drift.",
            "Data: `estimation_accuracy.csv`, `estimation_pairs.csv`.",
            "",
            markdown_table(analysis.estimation)
            if not analysis.estimation.empty
            else "Not computed (no estimated gene was rated later).",
        ],
    )
    lines += _estimator_sections(analysis)
    path = analysis.out / "report.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines), encoding="utf-8")
    return path


def _estimator_sections(analysis: Analysis) -> list[str]:
    """Estimator diagnostics and the ground truth (`estimator_diagnostics`, `ground_truth`)."""
    summary = analysis.diagnostics_summary
    wide = curve_table(summary) if not summary.empty else summary
    lines = _section(
        "Estimator diagnostics",
        [
            "Per generation and condition, mean ± SE across sessions (n): SD of the estimates of",
            "the unrated genes against the SD of the ratings (and their ratio); the share of the",
            "elites that were never rated and of the roulette mass held by unrated genes.",
            "Data: `estimator_diagnostics.csv`, `estimator_diagnostics_summary.csv`.",
            "",
            markdown_table(wide) if not wide.empty else "Not computed (no individuals table).",
            "",
            "Spearman's rho of the estimate as run with the gene's later rating and, where the",
            "simulated participant has one, its true score in that later trial.",
            "Data: `estimator_correlations.csv`.",
            "",
            markdown_table(analysis.correlations)
            if not analysis.correlations.empty
            else "Not computed (no estimated gene was rated later).",
        ],
    )
    truth = analysis.truth
    if truth is None or truth.sessions[["rated_true_score", "final_elite_score"]].isna().all(
        axis=None
    ):
        return lines
    comparison = truth.comparison
    lines += _section(
        "True score (simulated participants)",
        [
            "The participant's noise-free, drift-free score: mean over the last generation's",
            "rated trials, and of the final elites re-run headless (top elites by fitness, the",
            "number plain IEC keeps; see `console/analysis/ground_truth.py`). Paired over",
            "participants within a sweep cell, with the statistics policy above; Holm over the",
            "cells and measures of one condition pair.",
            "Data: `true_scores.csv`, `true_score_comparison.csv`.",
            "",
            markdown_table(
                comparison,
                [
                    "cell",
                    "measure",
                    "condition_a",
                    "mean_a",
                    "condition_b",
                    "mean_b",
                    "n_pairs",
                    "mean_diff",
                    "wilcoxon_V",
                    "wilcoxon_p",
                    "wilcoxon_p_holm",
                    "t_p",
                    "cohens_dz",
                ],
            )
            if not comparison.empty
            else "No condition pairs.",
        ],
    )
    return lines
