"""The dictionary of the analysis CSVs (`analysis_dictionary.csv`): file, name, type, unit,
description, one row per column of every CSV `analyze` writes.

A column's description is the file's own entry, else the shared analysis entry, else the export
dictionary's (the columns analyze copies from the store: session_id, rated_gene_sd, ...). A
column nobody described is still listed, and says so.
"""

from __future__ import annotations

import pandas as pd

from console.export.dictionary import describe

_TEST = {
    "condition_a": "first condition of the comparison; differences are a - b (hmhe - iec)",
    "condition_b": "second condition (empty: one condition only, no comparison)",
    "mean_a": "mean over participants in condition a",
    "sd_a": "sample SD (ddof 1) over participants in condition a",
    "n_a": "participants with a value in condition a",
    "mean_b": "mean over participants in condition b",
    "sd_b": "sample SD (ddof 1) over participants in condition b",
    "n_b": "participants with a value in condition b",
    "n_pairs": "participants with a value in both conditions (the paired tests' n)",
    "mean_diff": "mean of the paired differences a - b",
    "n_zero_diffs": "paired differences that are exactly 0 (dropped by the signed-rank test)",
    "ties": "TRUE when some non-zero |a - b| are tied (mid-ranks, normal approximation)",
    "wilcoxon_V": "Wilcoxon signed-rank statistic V = R+, sum of ranks of positive a - b (R's V)",
    "wilcoxon_method": "exact, or normal approximation, continuity corrected (see exact_rule)",
    "wilcoxon_p": "two-sided p of the signed-rank test, unadjusted",
    "wilcoxon_p_holm": "wilcoxon_p, Holm-adjusted within the family named in correction",
    "t_statistic": "paired t statistic, mean(d) / (SD(d) / sqrt(n))",
    "t_df": "degrees of freedom of the paired t test, n_pairs - 1",
    "t_p": "two-sided p of the paired t test, unadjusted",
    "cohens_dz": "Cohen's d_z, mean(d) / SD(d)",
    "rank_biserial": "matched-pairs rank-biserial r, (R+ - R-) / (R+ + R-)",
    "testable": "FALSE when no test could run (fewer than 2 pairs, or every difference 0)",
    "note": "why a test did not run, or what it dropped",
    "statistic_convention": "the statistics policy: which signed-rank statistic is reported",
    "zero_handling": "the statistics policy: what is done with zero differences",
    "tie_handling": "the statistics policy: what is done with tied differences",
    "exact_rule": "the statistics policy: when the exact p is used",
    "correction": "the multiple-comparison correction and its family",
    "scipy_version": "scipy version that computed the numbers",
    "numpy_version": "numpy version that computed the numbers",
}
_SUMMARY = {
    "measure": "the measure summarised",
    "mean": "mean across sessions (participants for the questionnaire)",
    "sd": "sample SD (ddof 1); empty when n < 2",
    "se": "standard error, sd / sqrt(n): the figures' error bars (±1 SE)",
    "n": "sessions (participants for the questionnaire) with a value",
    "generation_number": "generation as participants counted it (1 = the first): the figures' x",
}
SHARED: dict[str, str] = {
    **_TEST,
    **_SUMMARY,
    "summary": "the per-participant summary tested (see description)",
    "description": "how the summary is computed from a session's curve",
    "value": "the participant's summary in that condition (mean over their sessions in it)",
    "generations": "generations the summary covers",
    "label": "the category's label in the instrument (what the figure titles show)",
    "scale_min": "lowest score the category can take (the figure's y range)",
    "scale_max": "highest score the category can take (the figure's y range)",
    "score": "category score (instrument's rule; Haga: sum of two 0..100 items, 0..200)",
    "included": "TRUE when the session's numbers are in this analysis",
    "reason": "why the session stopped before its end (empty if it did not)",
    "generations_done": "generations completed and stored",
    # behaviour_split
    "n_trials": "rated trials in the group",
    "n_sessions": "sessions contributing to the row",
    "n_approaching": "rated trials where the robot approached the participant",
    "n_evading": "rated trials where the robot evaded the participant",
    "n_neutral": "rated trials neither approaching nor evading (within the band)",
    "fraction_approaching": "n_approaching / n_trials",
    "fraction_evading": "n_evading / n_trials",
    "fraction_neutral": "n_neutral / n_trials",
    "mean_approach_speed": "mean robot velocity towards the participant (m/s; + approaches)",
    "mean_rating_approaching": "mean rating of the approaching trials (0 to 1)",
    "mean_rating_evading": "mean rating of the evading trials (0 to 1)",
    "mean_rating_neutral": "mean rating of the neutral trials (0 to 1)",
    # estimation_pairs / estimation_accuracy
    "estimator": "fitness estimator (as_run: the estimate the session used)",
    "reference": "what the estimate is compared with (e.g. the later rating)",
    "spearman_rho": "Spearman's rank correlation of estimate and reference",
    "spearman_p": "two-sided p of Spearman's rho",
    "mean_abs_error": "mean |estimate - reference|",
    "rated_generation": "generation in which the estimated gene was later rated",
    "rated_individual": "its pool index in that generation",
    "participant_score": "the simulated participant's own score of the behaviour (ground truth)",
    # estimator_diagnostics / estimator_correlations / true_scores (their module docs)
    "estimate_sd": "SD (ddof 1) of the fitness estimates of the unrated genes",
    "rating_sd": "SD (ddof 1) of the ratings of the rated genes",
    "sd_ratio": "estimate_sd / rating_sd (near 0: every unrated gene looks the same)",
    "unrated_elite_share": "share of the elites (kept unchanged) that were never rated",
    "unrated_roulette_mass": "share of the pool's total fitness (the roulette) on unrated genes",
    "n_pairs_rho": "estimated genes later rated, in the correlation",
    "cell": "sweep/cell_id of the session's sweep cell (empty outside a sweep)",
    "subject": "the simulated participant (name or module:Class)",
    "rated_true_score": "mean participant_score of the last generation's rated trials",
    "final_elite_score": "mean participant_score of the top final elites, re-run headless",
    "final_elite_score_sd": "sample SD (ddof 1) of the final elites' re-run scores, over every "
    "elite and trial of the session (per method: the mean of the per-session SDs)",
    "final_elite_runs": "re-runs of the final elites behind final_elite_score (elites x trials)",
}
FILE_SPECIFIC: dict[tuple[str, str], str] = {
    ("estimate_accuracy_genes", "generation"): "generation whose ratings the estimate came from",
    ("estimate_accuracy_genes", "individual"): "the estimated gene's pool index in it",
    ("estimate_accuracy_genes", "estimate_as_run"): "the estimate breeding used "
    "(individuals.fitness)",
    ("estimate_accuracy_genes", "estimate_paper"): "the paper's eq. 1-2 (normalised) recomputed "
    "from the generation's rated genes and ratings",
    ("estimate_accuracy_genes", "rated_generation"): "first later generation that rated the same "
    "genome (empty: never rated later)",
    ("estimate_accuracy_genes", "later_rating"): "the rating it got then (empty: never rated "
    "later)",
    ("estimate_accuracy_genes", "true_score"): "the simulated participant's score of the gene "
    "re-run headless, mean over --estimate-truth trials (empty: not re-run)",
    ("estimate_accuracy_sessions", "reference"): "later_rating or true_score (see "
    "estimate_accuracy_genes.csv)",
    ("estimate_accuracy_sessions", "estimator"): "as_run (the estimate breeding used) or paper "
    "(eq. 1-2 recomputed)",
    ("estimate_accuracy_sessions", "n_pairs"): "estimated genes of the session with a value of "
    "the reference",
    ("estimate_accuracy_sessions", "spearman_rho"): "Spearman's rho of estimate and reference "
    "over the session's pairs (empty below 3 pairs or for a constant estimate)",
    ("estimate_accuracy_sessions", "mean_abs_error"): "mean |estimate - reference| over the "
    "session's pairs",
    ("estimate_accuracy_summary", "measure"): "the per-session measure summarised "
    "(estimate_accuracy_sessions.csv)",
    ("estimate_accuracy_summary", "mean"): "mean across sessions",
    ("estimate_accuracy_summary", "n"): "sessions with a value",
    ("fig6_participant_scores", "measure"): "the generations table's measure summarised",
    ("fig7_participant_scores", "measure"): "the generations table's measure summarised",
    ("fig8_participant_scores", "score"): "category score, mean over administrations and "
    "sessions of the participant in the condition",
}


def _type(series: pd.Series) -> str:
    if pd.api.types.is_bool_dtype(series) or (
        series.dtype == object and len(s := series.dropna()) and s.map(type).eq(bool).all()
    ):
        return "boolean"
    if pd.api.types.is_integer_dtype(series):
        return "integer"
    if pd.api.types.is_float_dtype(series):
        return "number"
    return "string"


def analysis_dictionary(frames: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """One row per column of every analysis CSV: file, name, type, unit, description."""
    rows = []
    for name, frame in frames.items():
        for column in frame.columns:
            text = FILE_SPECIFIC.get((name, column)) or SHARED.get(column)
            unit, exported = describe("", str(column))
            if str(column).startswith("estimate_") and not text:
                text = f"estimate of the {str(column)[9:]} estimator"
            if exported.endswith("(recorded by the session store)"):
                exported = f"{column} (see the module docs of console.analysis)"
            rows.append(
                {
                    "file": f"{name}.csv",
                    "name": column,
                    "type": _type(frame[column]),
                    "unit": "" if text else unit,
                    "description": text or exported,
                }
            )
    return pd.DataFrame(rows, columns=["file", "name", "type", "unit", "description"])
