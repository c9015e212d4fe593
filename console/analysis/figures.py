"""The report's PNG figures, drawn with matplotlib's Agg canvas (no display, no pyplot state).

Each function takes the tidy table that `analyze` also writes as CSV, so a figure shows exactly
the numbers of its CSV: curves are means with ±1 SE bars (no bar when n = 1), the legend says so
and gives n. Generations are numbered as participants counted them (1 = the first; the CSVs'
`generation_number` and `after_generation`). Fig. 8 prints the Holm-adjusted p of its CSV, uses
the instrument's category labels and one y range per scale (the category's possible scores),
draws the two conditions a little apart so equal curves do not hide each other, and marks a
category that could not be tested.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from console.export.writer import atomic_path

# As the paper draws them: open markers for plain IEC, filled for HMHE; circles for means and
# triangles for maxima (Fig. 7). One colour per condition.
_LABEL = {"iec": "IEC", "hmhe": "IEC with HMHE"}
_COLOUR = {"hmhe": "tab:blue", "iec": "tab:orange"}
_OTHER_COLOURS = ("tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive")


def _colour(condition: str) -> str:
    if condition in _COLOUR:
        return _COLOUR[condition]
    return _OTHER_COLOURS[sum(map(ord, condition)) % len(_OTHER_COLOURS)]


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    # Through the export's atomic, owner-only writer, like every file analyze writes.
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    return path


def _n_text(n: pd.Series) -> str:
    lo, hi = int(n.min()), int(n.max())
    return f"n = {lo}" if lo == hi else f"n = {lo}-{hi}"


def _curves(
    ax: Any,
    summary: pd.DataFrame,
    measure: str,
    marker: str = "o",
    linestyle: str = "-",
    suffix: str = "",
    x: str = "generation_number",
    dodge: float = 0.0,
) -> None:
    """Mean ± 1 SE per condition against X; DODGE shifts the conditions apart by that much."""
    part = summary[summary["measure"] == measure]
    conditions = sorted(part["condition"].unique())
    for k, (condition, rows) in enumerate(part.groupby("condition", sort=True)):
        condition = str(condition)
        colour = _colour(condition)
        shift = dodge * (k - (len(conditions) - 1) / 2)
        ax.errorbar(
            rows[x] + shift,
            rows["mean"],
            yerr=rows["se"],
            capsize=3,
            color=colour,
            marker=marker,
            markerfacecolor="white" if condition == "iec" else colour,
            linestyle=linestyle,
            label=f"{_LABEL.get(condition, condition)}{suffix} ({_n_text(rows['n'])})",
        )
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(alpha=0.3)


_SE_NOTE = "points: mean across {what}; bars: ±1 SE; n: {what}"


def _test_line(tests: pd.DataFrame | None, summaries: dict[str, str]) -> str:
    """One line per tested summary of TESTS (fig6/fig7_tests.csv): its Holm-adjusted p."""
    if tests is None or tests.empty or not tests["condition_b"].astype(bool).any():
        return ""
    parts = []
    for name, label in summaries.items():
        row = tests[tests["summary"] == name]
        if row.empty:
            continue
        row = row.iloc[0]
        if not row["testable"]:
            parts.append(f"{label} not testable")
        else:
            parts.append(f"{label} {row['wilcoxon_p_holm']:.3g}")
    a, b = tests["condition_a"].iloc[0], tests["condition_b"].iloc[0]
    return f"\n{a} vs {b}, Wilcoxon p (Holm):\n" + "; ".join(parts) if parts else ""


def fig6_figure(summary: pd.DataFrame, path: Path, tests: pd.DataFrame | None = None) -> Path:
    """Fig. 6 curves; with TESTS (fig6_tests.csv) the tested claim's Holm p in the title."""
    fig = Figure(figsize=(9, 4.0), layout="constrained")
    line = _test_line(tests, {"diversity_mean": "mean over generations"})
    for ax, measure, title in zip(
        fig.subplots(1, 2, sharey=True),
        ("rated_gene_sd", "pool_gene_sd"),
        (f"rated genes (paper Fig. 6){line}", "whole pool"),
        strict=True,
    ):
        _curves(ax, summary, measure)
        ax.set_title(title, fontsize="medium")
        ax.set_xlabel("generation")
        ax.set_ylabel("mean SD across genes")
        ax.legend(fontsize="small")
    fig.supxlabel(_SE_NOTE.format(what="sessions"), fontsize="small")
    return _save(fig, path)


def fig7_figure(summary: pd.DataFrame, path: Path, tests: pd.DataFrame | None = None) -> Path:
    """Fig. 7 curves; with TESTS (fig7_tests.csv) the final-generation and area tests of the
    mean's curve in each panel's title (all 8 are in the CSV)."""
    fig = Figure(figsize=(9, 4.2), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    for ax, kind, title in zip(
        axes,
        ("fitness", "rating"),
        ("fitness (paper Fig. 7)", "participant's ratings"),
        strict=True,
    ):
        _curves(ax, summary, f"mean_{kind}", "o", "-", " mean")
        _curves(ax, summary, f"max_{kind}", "^", "--", " max")
        line = _test_line(
            tests, {f"final_mean_{kind}": "final mean", f"auc_mean_{kind}": "area of mean"}
        )
        ax.set_title(title + line, fontsize="medium")
        ax.set_xlabel("generation")
        ax.set_ylabel(kind)
        ax.legend(fontsize="small")
    fig.supxlabel(_SE_NOTE.format(what="sessions"), fontsize="small")
    return _save(fig, path)


def _fig8_subtitle(row: pd.Series | None) -> str:
    if row is None or not row["condition_b"]:
        return "no paired test"
    if not row["testable"]:
        return "NOT TESTABLE: " + str(row["note"]).split(": not testable")[0]
    return f"Wilcoxon p (Holm) = {row['wilcoxon_p_holm']:.3g}, {int(row['n_pairs'])} pairs"


def fig8_figure(by_generation: pd.DataFrame, comparison: pd.DataFrame, path: Path) -> Path:
    return _save(fig8_plot(by_generation, comparison), path)


def fig8_plot(by_generation: pd.DataFrame, comparison: pd.DataFrame) -> Figure:
    """The Fig. 8 panels (one per instrument category) as a matplotlib Figure."""
    keys = list(
        dict.fromkeys(zip(by_generation["instrument"], by_generation["category"], strict=True))
    )
    keys = keys or [("", "(none)")]
    cols = min(4, len(keys))
    rows = math.ceil(len(keys) / cols)
    fig = Figure(figsize=(3.4 * cols, 3.0 * rows + 0.4), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    first: dict[tuple[object, object], pd.Series] = {}
    for _, row in comparison.iterrows():
        first.setdefault((row["instrument"], row["category"]), row)
    for ax, key in zip(axes, keys, strict=False):
        instrument, category = key
        mine = by_generation["instrument"].eq(instrument) & by_generation["category"].eq(category)
        part = by_generation[mine].assign(measure="score")
        _curves(ax, part, "score", x="after_generation", dodge=0.3)
        row = first.get(key)
        label = row["label"] if row is not None else category
        ax.set_title(f"{label}\n{_fig8_subtitle(row)}", fontsize="medium")
        if row is not None and row["scale_min"] == row["scale_min"]:
            lo, hi = float(row["scale_min"]), float(row["scale_max"])
            pad = (hi - lo) * 0.03
            ax.set_ylim(lo - pad, hi + pad)
        if row is not None and row["condition_b"] and not row["testable"]:
            ax.set_facecolor("#eeeeee")
        ax.set_xticks(sorted(part["after_generation"].unique()))
        ax.set_xlabel("after generation")
        ax.set_ylabel(f"score ({instrument})" if instrument else "score")
    for ax in axes[len(keys) :]:
        ax.set_visible(False)
    axes[0].legend(fontsize="small")
    fig.supxlabel(
        _SE_NOTE.format(what="participants") + "; p: Holm-adjusted across the categories",
        fontsize="small",
    )
    return fig


def behaviour_figure(split: pd.DataFrame, path: Path) -> Path:
    conditions = sorted(split["condition"].unique()) or ["(none)"]
    fig = Figure(figsize=(4.5 * len(conditions), 3.6), layout="constrained")
    axes = fig.subplots(1, len(conditions), squeeze=False, sharey=True).ravel()
    colours = {"approaching": "tab:green", "evading": "tab:red", "neutral": "tab:gray"}
    for ax, condition in zip(axes, conditions, strict=True):
        part = split[split["condition"] == condition]
        bottom = pd.Series(0.0, index=part.index)
        for c, colour in colours.items():
            ax.bar(
                part["generation_number"],
                part[f"fraction_{c}"],
                bottom=bottom,
                color=colour,
                label=c,
            )
            bottom = bottom + part[f"fraction_{c}"]
        ax.set_title(_LABEL.get(str(condition), str(condition)))
        ax.set_xlabel("generation")
        ax.set_ylabel("fraction of rated trials")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0].legend(fontsize="small")
    return _save(fig, path)
