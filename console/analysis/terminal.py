"""The key tables of an analysis, printed with rich (the full numbers are in the CSVs)."""

from __future__ import annotations

import pandas as pd
from rich.console import Console
from rich.table import Table

from console.analysis.report_text import fmt_value
from console.analysis.results import Analysis


def rich_table(frame: pd.DataFrame, columns: list[str], title: str) -> Table:
    table = Table(title=title, title_justify="left")
    for c in columns:
        numeric = pd.api.types.is_numeric_dtype(frame[c].dtype)
        table.add_column(c, justify="right" if numeric else "left", overflow="fold")
    for _, row in frame[columns].iterrows():
        table.add_row(*(fmt_value(row[c]) for c in columns))
    return table


def _last_generation(summary: pd.DataFrame) -> pd.DataFrame:
    if summary.empty:
        return summary
    last = summary.groupby("condition")["generation"].transform("max")
    return summary[summary["generation"] == last]


def comparison_table(comparison: pd.DataFrame, key: str, name: str) -> Table:
    """A paired-test table: condition means, pairs, Holm-adjusted Wilcoxon p, t p and d_z."""
    a, b = comparison["condition_a"].iloc[0], comparison["condition_b"].iloc[0]
    if not b:  # one condition: its means only
        return rich_table(comparison, [key, "condition_a", "mean_a", "sd_a", "n_a"], name)
    shown = comparison.rename(
        columns={
            "mean_a": f"{a} mean",
            "mean_b": f"{b} mean",
            "n_pairs": "pairs",
            "wilcoxon_p_holm": "Wilcoxon p (Holm)",
        }
    )
    columns = [key, f"{a} mean", f"{b} mean", "pairs", "wilcoxon_V", "Wilcoxon p (Holm)"]
    return rich_table(shown, [*columns, "t_p", "cohens_dz"], f"{name} ({a} - {b})")


def print_analysis(analysis: Analysis, console: Console | None = None) -> None:
    console = console or Console()
    summary = ["measure", "condition", "generation", "mean", "se", "n"]
    for name, frame in (
        ("Fig. 6 diversity, last generation", analysis.fig6),
        ("Fig. 7 fitness, last generation", analysis.fig7),
    ):
        if not frame.empty:
            console.print(rich_table(_last_generation(frame), summary, name))
    for key, frame, name in (
        ("summary", analysis.fig6_tests.tests, "Fig. 6 diversity"),
        ("summary", analysis.fig7_tests.tests, "Fig. 7 fitness"),
        ("label", analysis.fig8.comparison, "Fig. 8 questionnaire"),
    ):
        if not frame.empty:
            console.print(comparison_table(frame, key, name))
    if not analysis.behaviour.empty:
        totals = analysis.behaviour.groupby("condition", as_index=False)[
            ["n_trials", "n_approaching", "n_evading", "n_neutral"]
        ].sum()
        console.print(rich_table(totals, list(totals.columns), "Approach / evade, all generations"))
    if not analysis.estimation.empty:
        columns = ["condition", "estimator", "reference", "n_pairs", "spearman_rho", "spearman_p"]
        console.print(rich_table(analysis.estimation, columns, "Estimation accuracy"))
    for note in analysis.notes:
        console.print(f"[yellow]note:[/] {note}", soft_wrap=True)
    console.print(f"report: {analysis.out / 'report.md'}", soft_wrap=True)
