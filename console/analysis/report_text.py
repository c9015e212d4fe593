"""report.md: the analysis as text, every number in it from one of the CSVs beside it."""

from __future__ import annotations

import math

import pandas as pd

from console.analysis.ground_truth import SPREAD_COLUMNS
from console.analysis.paired import TEST_COLUMNS, policy_text
from console.analysis.results import Analysis
from console.wording import count


def fmt_value(value: object) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def markdown_table(
    frame: pd.DataFrame, columns: list[str] | None = None, *, empty: str | None = None
) -> str:
    """`frame` as a Markdown table; `empty`, when given, is said instead of an empty table."""
    if empty is not None and frame.empty:
        return empty
    columns = columns or list(frame.columns)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for _, row in frame[columns].iterrows():
        lines.append("| " + " | ".join(fmt_value(row[c]) for c in columns) + " |")
    return "\n".join(lines)


def curve_table(summary: pd.DataFrame) -> pd.DataFrame:
    """Wide view of a long summary: generation x (condition, measure) -> "mean ± se (n)"."""
    if summary.empty:
        return pd.DataFrame(columns=["generation (1 = first)"])
    cell = summary.assign(
        cell=[
            f"{fmt_value(m)} ± {fmt_value(s)} (n={n})"
            for m, s, n in zip(summary["mean"], summary["se"], summary["n"], strict=True)
        ],
        column=summary["condition"] + " " + summary["measure"],
    )
    # numbered as the figures and the participants number them
    wide = cell.pivot(index="generation_number", columns="column", values="cell").fillna("–")
    return wide.reset_index().rename(columns={"generation_number": "generation (1 = first)"})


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


def _heading(analysis: Analysis) -> list[str]:
    """The title, what was analysed, and the notes."""
    s = analysis.sessions
    included = s[s["included"]]
    lines = [
        "# HMHE study analysis",
        "",
        f"{len(included)} of {count(len(s), 'session')} analysed, "
        f"{count(included['participant_id'].nunique(), 'participant')}, conditions: "
        f"{', '.join(sorted(included['condition'].unique()))}. Sessions: `sessions.csv`. "
        "Every column of every CSV: `analysis_dictionary.csv`.",
        "",
    ]
    if analysis.notes:
        lines += ["**Notes**", "", *[f"- {n}" for n in analysis.notes], ""]
    return lines


def _diversity_section(analysis: Analysis) -> list[str]:
    """Paper Fig. 6: the curves and the test."""
    return _section(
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


def _fitness_section(analysis: Analysis) -> list[str]:
    """Paper Fig. 7: the curves and the tests."""
    return _section(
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


def _questionnaire_section(analysis: Analysis) -> list[str]:
    """Paper Fig. 8: the categories' paired comparisons."""
    comparison = analysis.fig8.comparison
    untestable = comparison[comparison["condition_b"].astype(bool) & ~comparison["testable"]]
    return _section(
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


def _behaviour_section(analysis: Analysis) -> list[str]:
    """The approach / evade split of the rated trials."""
    return _section(
        "Approaching and evading behaviour",
        [
            f"Rated trials classed by the robot's velocity towards the participant "
            f"(approaching > {analysis.band:g} m/s, evading < -{analysis.band:g} m/s, "
            "otherwise neutral).",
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
                empty="Not computed (no trials with behaviour features).",
            ),
        ],
    )


def _estimation_section(analysis: Analysis) -> list[str]:
    """Each estimator's rank correlation with the later rating."""
    return _section(
        "Estimation accuracy",
        [
            "Genes whose fitness was estimated and that were rated in a later generation (elite",
            "copies): Spearman's rho between each estimator's estimate and the later rating.",
            "`as_run` is the estimate the session used; the others are recomputed from that",
            "generation's ratings. The later rating also carries the participant's drift.",
            "Data: `estimation_accuracy.csv`, `estimation_pairs.csv`.",
            "",
            markdown_table(
                analysis.estimation, empty="Not computed (no estimated gene was rated later)."
            ),
        ],
    )


def _diagnostics_section(analysis: Analysis) -> list[str]:
    """The estimates' spread, the unrated elites and their correlations
    (`estimator_diagnostics`)."""
    summary = analysis.diagnostics_summary
    wide = curve_table(summary) if not summary.empty else summary
    return _section(
        "Estimator diagnostics",
        [
            "Per generation and condition, mean ± SE across sessions (n): SD of the estimates of",
            "the unrated genes against the SD of the ratings (and their ratio); the share of the",
            "elites that were never rated and of the roulette mass held by unrated genes.",
            "Data: `estimator_diagnostics.csv`, `estimator_diagnostics_summary.csv`.",
            "",
            markdown_table(wide, empty="Not computed (no individuals table)."),
            "",
            "Spearman's rho of the estimate as run with the gene's later rating and, where the",
            "simulated participant has one, its true score in that later trial.",
            "Data: `estimator_correlations.csv`.",
            "",
            markdown_table(
                analysis.correlations, empty="Not computed (no estimated gene was rated later)."
            ),
        ],
    )


def _estimate_accuracy_section(analysis: Analysis) -> list[str]:
    """The estimates as run and the paper's, per session, against the later rating and the
    true score (`estimate_accuracy`)."""
    estimates = analysis.estimates
    if estimates is None:
        return []
    runs = estimates.truth_runs
    truth = (
        f"the true score (each estimated gene re-run, {runs} seeded trial{'s' * (runs != 1)})"
        if runs > 0
        else "the true score when `--estimate-truth N` re-runs each estimated gene (not run)"
    )
    return _section(
        "Accuracy of the estimates, per session",
        [
            "Every gene an HMHE session estimated: the estimate breeding used (`as_run`) and the",
            "paper's eq. 1-2 recomputed from the same generation's ratings (`paper`; equal to",
            "`as_run` where the session ran the paper's estimator), against the rating the same",
            "genome got when rated in a later generation (elite copies; it carries the",
            "participant's drift) and, for simulated participants with a score,",
            f"{truth}.",
            "Per session Spearman's rho (does the estimate order the unrated genes as the",
            "reference does: what roulette and elitism use; none below 3 pairs; near 0: no",
            "better than chance) and the mean absolute error (its level too); below, mean and",
            "SD across sessions and n sessions. Plain IEC rates every gene: its sessions have no",
            "rows. Data: `estimate_accuracy_summary.csv`, `estimate_accuracy_sessions.csv`,",
            "`estimate_accuracy_genes.csv`.",
            "",
            markdown_table(
                estimates.summary,
                ["condition", "reference", "estimator", "measure", "mean", "sd", "n"],
                empty="Not computed (no HMHE session estimated a gene).",
            ),
        ],
    )


def _truth_section(analysis: Analysis) -> list[str]:
    """The simulated participants' true scores (`ground_truth`); none when no session has one."""
    truth = analysis.truth
    if truth is None or truth.sessions[["rated_true_score", "final_elite_score"]].isna().all(
        axis=None
    ):
        return []
    comparison = truth.comparison
    summary = truth.summary
    if not summary.empty:
        summary = summary[summary["measure"].isin(["final_elite_score", *SPREAD_COLUMNS])]
    return _section(
        "True score (simulated participants)",
        [
            "The participant's noise-free, drift-free score: mean over the last generation's",
            "rated trials, and of the final elites re-run headless (top elites by fitness, the",
            "number plain IEC keeps, each re-run in several seeded trials; see",
            "`console/analysis/ground_truth.py`).",
            "",
            "Final elites, per cell and condition across sessions: `final_elite_score`, its",
            "spread `final_elite_score_sd` (per session the SD over all its elite re-runs, elites",
            "and trials together; here the mean of those SDs) and `final_elite_runs` (re-runs",
            "per session); the SD holds the differences between the elites as well as between",
            "the trials of one elite. Data: `true_scores.csv`, `true_score_summary.csv`.",
            "",
            markdown_table(
                summary,
                ["cell", "condition", "measure", "mean", "sd", "n"],
                empty="Final elites not re-run.",
            ),
            "",
            "Paired over participants within a sweep cell, with the statistics policy above; Holm",
            "over the cells and measures of one condition pair. Data: `true_score_comparison.csv`.",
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
                empty="No condition pairs.",
            ),
        ],
    )


def report_lines(analysis: Analysis) -> list[str]:
    """report.md, line by line."""
    return [
        *_heading(analysis),
        *_section("Statistics", policy_text()),
        *_diversity_section(analysis),
        *_fitness_section(analysis),
        *_questionnaire_section(analysis),
        *_behaviour_section(analysis),
        *_estimation_section(analysis),
        *_diagnostics_section(analysis),
        *_estimate_accuracy_section(analysis),
        *_truth_section(analysis),
    ]
