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
    estimate_accuracy_genes.csv           per estimated gene of every HMHE session: the estimate
                                          as run and the paper's, the later rating, true score
    estimate_accuracy_sessions.csv        per session: rho and MAE of each against each reference
    estimate_accuracy_summary.csv         the same per condition (mean, SD, SE, n sessions)
    true_scores.csv                       per session: true score of the last generation's rated
                                          trials and of the final elites (simulated participants),
                                          the SD and number of the final elites' re-runs
    true_score_summary.csv                the same per cell and condition (mean, SD, SE, n)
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

from pathlib import Path

from console.analysis.behaviour import DEFAULT_BAND
from console.analysis.dictionary import analysis_dictionary
from console.analysis.ground_truth import DEFAULT_TRIALS_PER_ELITE
from console.analysis.report_text import report_lines
from console.analysis.results import Analysis, chosen_sessions, compute_analysis
from console.export.writer import (
    atomic_path,
    ensure_writable,
    refuse_non_empty,
    write_frame_csv,
)
from console.store.dataset import Dataset

FIGURES = ("fig6_diversity", "fig7_fitness", "fig8_questionnaire", "behaviour_split")

__all__ = ["FIGURES", "Analysis", "analyze_study", "compute_analysis", "write_analysis"]


def analyze_study(
    study: Dataset,
    out: str | Path,
    *,
    include_incomplete: bool = False,
    band: float = DEFAULT_BAND,
    figures: bool = True,
    force: bool = False,
    elite_trials: int = DEFAULT_TRIALS_PER_ELITE,
    estimate_truth: int = 0,
) -> Analysis:
    """Compute everything, write the CSVs, figures and report.md into OUT (empty or new, unless
    FORCE: then this run's files replace an earlier run's).

    `elite_trials`: seeded re-runs of each final elite for its true score and their spread
    (simulated participants with a score only; 0 skips them), `console.analysis.ground_truth`;
    `estimate_truth`: the same for every estimated gene (default 0: none, they are many),
    `console.analysis.estimate_accuracy`."""
    out = Path(out)
    refuse_non_empty(out, force, "analysis output")
    chosen_sessions(study, include_incomplete)  # refused before anything is made
    ensure_writable(out)
    analysis = compute_analysis(
        study,
        include_incomplete=include_incomplete,
        band=band,
        elite_trials=elite_trials,
        estimate_truth=estimate_truth,
    )
    return write_analysis(analysis, out, figures=figures)


def write_analysis(analysis: Analysis, out: Path, *, figures: bool = True) -> Analysis:
    """Write ANALYSIS into OUT (which must exist): its CSVs, their dictionary, the figures and
    report.md; `analysis.out` and `analysis.files` say where."""
    analysis.out, analysis.files = out, []
    written = analysis.tables()
    for name, frame in written.items():
        analysis.files.append(write_frame_csv(frame, out / f"{name}.csv"))
    dictionary = analysis_dictionary(written)
    analysis.files.append(write_frame_csv(dictionary, out / "analysis_dictionary.csv"))
    if figures:
        analysis.files += _write_figures(analysis)
    # A figure of an earlier run that this one could not draw must not pass for this run's.
    for name in FIGURES:
        stale = out / f"{name}.png"
        if stale not in analysis.files:
            stale.unlink(missing_ok=True)
    path = out / "report.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(report_lines(analysis)), encoding="utf-8")
    analysis.files.append(path)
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
