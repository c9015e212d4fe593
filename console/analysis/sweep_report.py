"""A sweep's report: its per-cell tables as CSVs, the Fig. 6 and Fig. 7 curves per cell, the
ranking as report.md and on the terminal (the numbers: `console.analysis.sweep_cells`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from console.analysis.generations import DIVERSITY, FITNESS
from console.analysis.sweep_cells import (
    DEFAULT_RANK_BY,
    SweepData,
    cell_summary,
    list_sweeps,
    load_sweep,
    rank_cells,
    session_summaries,
    sweep_curves,
)
from console.export.writer import atomic_path, write_frame_csv
from console.store.dataset import Dataset
from console.store.files import make_private_dir


def _plot_curves(
    curves: pd.DataFrame,
    measures: Sequence[str],
    labels: dict[str, str],
    title: str,
    path: Path,
) -> None:
    # Drawn like the report's figures (console.analysis.figures): an Agg canvas, no pyplot state.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    conditions = sorted(curves["condition"].unique()) if not curves.empty else []
    fig = Figure(figsize=(5 * max(1, len(conditions)), 3.2 * len(measures)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(measures), max(1, len(conditions)), squeeze=False, sharex=True)
    for j, condition in enumerate(conditions):
        for i, measure in enumerate(measures):
            ax = axes[i][j]
            part = curves[(curves["condition"] == condition) & (curves["measure"] == measure)]
            for _, cell in part.groupby("cell_index", sort=True):
                cell = cell.sort_values("generation")
                x = cell["generation"].to_numpy() + 1
                y = cell["mean"].to_numpy(float)
                se = np.nan_to_num(cell["se"].to_numpy(float))
                cell_id = cell["cell_id"].iloc[0]
                (line,) = ax.plot(x, y, marker="o", ms=3, label=labels.get(cell_id, cell_id))
                ax.fill_between(x, y - se, y + se, color=line.get_color(), alpha=0.15)
            ax.set_title(f"{condition}: {measure} (mean ± SE)", fontsize=9)
            ax.set_xlabel("generation")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    if conditions:
        axes[0][-1].legend(fontsize=7, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")


def _markdown(frame: pd.DataFrame) -> str:
    def cell(v: object) -> str:
        if isinstance(v, float):
            return "" if math.isnan(v) else f"{v:.4g}"
        return str(v)

    head = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "|" + "---|" * len(frame.columns)
    body = ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([head, rule, *body])


def write_sweep_report(
    data: str | Path,
    out: str | Path,
    name: str,
    *,
    rank_by: str = DEFAULT_RANK_BY,
    confidence: float = 0.95,
    study: Dataset | None = None,
) -> tuple[SweepData, pd.DataFrame, list[Path]]:
    """Write OUT/sweep-<name>/: curves.csv, cells.csv, sessions.csv, ranking.csv, report.md,
    fig6_cells.png, fig7_cells.png. Returns the sweep, its ranking and the files written."""
    sweep = load_sweep(data, name, study)
    folder = Path(out) / f"sweep-{name}"
    make_private_dir(folder)
    curves = sweep_curves(sweep)
    cells = cell_summary(sweep, confidence=confidence)
    ranking = rank_cells(sweep, rank_by, confidence)
    files = {
        "curves.csv": curves,
        "cells.csv": cells,
        "sessions.csv": session_summaries(sweep),
        "ranking.csv": ranking,
    }
    written = []
    for filename, frame in files.items():
        written.append(write_frame_csv(frame, folder / filename))
    labels = {c["cell_id"]: c["label"] for c in sweep.manifest.cells}
    _plot_curves(curves, DIVERSITY, labels, f"Fig. 6 per cell: {name}", folder / "fig6_cells.png")
    _plot_curves(curves, FITNESS, labels, f"Fig. 7 per cell: {name}", folder / "fig7_cells.png")
    written += [folder / "fig6_cells.png", folder / "fig7_cells.png"]
    with atomic_path(folder / "report.md") as tmp:
        tmp.write_text(_report_text(sweep, ranking, rank_by, confidence), encoding="utf-8")
    written.append(folder / "report.md")
    return sweep, ranking, written


def _report_text(sweep: SweepData, ranking: pd.DataFrame, rank_by: str, confidence: float) -> str:
    """report.md: the sweep's cells, its ranking and its figures."""
    name = sweep.name
    counts = sweep.sessions["status"].value_counts().to_dict()
    cell_list = pd.DataFrame(
        [
            {"cell_id": c["cell_id"], "index": c["index"], **c["overrides"]}
            for c in sweep.manifest.cells
        ]
    )
    lines = [
        f"# Sweep {name}",
        "",
        f"{len(sweep.manifest.cells)} cells, {len(sweep.sessions)} planned sessions: "
        + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
        + ". Only complete sessions are summarised.",
        "",
        "## Cells",
        "",
        _markdown(cell_list),
        "",
        f"## Ranking by {rank_by} ({confidence:.0%} CI; difference from the best cell: "
        f"{'paired over subject and replicate' if sweep.common_seeds else 'Welch'})",
        "",
        _markdown(ranking),
        "",
        "![Fig. 6 per cell](fig6_cells.png)",
        "",
        "![Fig. 7 per cell](fig7_cells.png)",
        "",
    ]
    return "\n".join(lines)


def print_ranking(console: object, name: str, ranking: pd.DataFrame, by: str) -> None:
    """The ranking as a rich table that fits 80 columns: the keys that vary between cells (by
    their last name; the CSV has the dotted keys and cell ids), n, the measure with its CI, and
    the difference from the best cell with its CI."""
    from rich import box
    from rich.table import Table

    keys = [c for c in ranking.columns if "." in c and ranking[c].nunique(dropna=False) > 1]
    table = Table(
        title=f"sweep {name}: cells ranked by {by} (95% CI)",
        title_justify="left",
        box=box.SIMPLE_HEAD,
    )
    table.add_column("cond")
    table.add_column("#", justify="right")
    for key in keys:
        table.add_column(key.rpartition(".")[2], justify="right")
    table.add_column("n", justify="right")
    for column in (by, "vs best"):
        table.add_column(column, justify="right", no_wrap=True)

    def f(v: float) -> str:
        return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3f}"

    def ci(low: float, high: float) -> str:
        return "" if math.isnan(low) or math.isnan(high) else f" [{f(low)}, {f(high)}]"

    for row in ranking.to_dict("records"):
        table.add_row(
            row["condition"],
            str(row["rank"]),
            *(str(row[k]) for k in keys),
            str(row["n"]),
            f(row[by]) + ci(row["ci_low"], row["ci_high"]),
            "best"
            if row["rank"] == 1
            else f(row["diff_vs_best"]) + ci(row["diff_ci_low"], row["diff_ci_high"]),
        )
    console.print(table)  # type: ignore[attr-defined]


def write_sweep_reports(
    data: str | Path,
    out: str | Path,
    console: object | None = None,
    study: Dataset | None = None,
) -> list[Path]:
    """Every sweep under DATA/sweeps: its report under OUT (for `analyze`); [] when none.
    STUDY, DATA's store already loaded, is read once for all of them."""
    written: list[Path] = []
    for name in list_sweeps(data):
        _, ranking, files = write_sweep_report(data, out, name, study=study)
        written += files
        if console is not None:
            print_ranking(console, name, ranking, DEFAULT_RANK_BY)
    return written
