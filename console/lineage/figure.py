"""The lineage figure: the final generation's elites traced back to generation 0.

x is the generation, y the gene's pool index (elite copies sit at the top of each pool, so a
gene kept for several generations is a straight run along the top). Every gene of the pool is a
faint dot; the ancestry is drawn over it: filled markers were rated by the participant, open
ones estimated, each labelled with its rating or estimate (`~` marks an estimate); solid lines
lead to the first parent, dashed to the second, thick blue ones are elite copies; the final
elites are ringed. Drawn on matplotlib's Agg canvas (no display, no pyplot state).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from console.errors import ConsoleError
from console.export.writer import atomic_path
from console.lineage.genealogy import Gene, Genealogy, Key

FORMATS = (".png", ".svg")
_EDGE = {"copy": ("tab:blue", "-", 2.2), "a": ("0.35", "-", 0.8), "b": ("0.35", "--", 0.8)}


def figure_format(path: Path) -> str:
    """The figure's format from its suffix, or a one-line ConsoleError."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ConsoleError(f"{str(path)!r}: the lineage figure must end in .png or .svg")
    return suffix[1:]


def lineage_figure(genealogy: Genealogy, title: str = "") -> Figure:
    """The figure (see the module's docstring), not yet saved."""
    gens = genealogy.generations
    pool = 1 + max(g.individual for g in genealogy.genes.values())
    fig = Figure(figsize=(max(6.0, 1.1 * len(gens) + 2.0), max(4.0, 0.2 * pool + 1.5)))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    _draw_pool(ax, genealogy)
    finals = genealogy.final_elites()
    line = genealogy.ancestors(finals)
    _draw_edges(ax, genealogy, line)
    _draw_nodes(ax, [genealogy.genes[k] for k in sorted(line)])
    _scatter(ax, finals, s=150, facecolors="none", edgecolors="black", linewidths=1.0, zorder=3)
    ax.set_xlabel("generation")
    ax.set_ylabel("pool index")
    ax.set_xlim(min(gens) + 0.5, max(gens) + 1.9)
    ax.set_ylim(pool - 0.5, -0.8)  # index 0 at the top
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.legend(
        handles=_legend_handles(),
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=7,
        frameon=False,
    )
    ax.set_title(title or "Lineage of the final generation's elites", fontsize=9)
    fig.tight_layout()
    return fig


def _scatter(ax: Axes, genes: Iterable[Gene], **style: Any) -> None:
    """GENES at (generation, pool index); x counts generations from 1."""
    points = list(genes)
    ax.scatter([g.generation + 1 for g in points], [g.individual for g in points], **style)


def _draw_pool(ax: Axes, genealogy: Genealogy) -> None:
    """Every gene of every pool, a faint dot."""
    _scatter(ax, genealogy.genes.values(), s=4, color="0.85", zorder=1)


def _draw_edges(ax: Axes, genealogy: Genealogy, line: Iterable[Key]) -> None:
    """Each gene of the ancestry joined to its parents, styled by the parent's role."""
    for key in line:
        gene = genealogy.genes[key]
        for parent, role in genealogy.parents(gene):
            colour, style, width = _EDGE[role]
            ax.plot(
                [parent.generation + 1, gene.generation + 1],
                [parent.individual, gene.individual],
                color=colour,
                linestyle=style,
                linewidth=width,
                zorder=2,
            )


def _draw_nodes(ax: Axes, nodes: list[Gene]) -> None:
    """The ancestry's genes: filled if rated, open if estimated, each with its fitness."""
    for rated in (True, False):
        _scatter(
            ax,
            (g for g in nodes if g.rated == rated),
            s=36,
            marker="o",
            facecolors="tab:red" if rated else "white",
            edgecolors="tab:red",
            linewidths=1.2,
            zorder=3,
        )
    for g in nodes:
        text = f"{g.fitness:.2f}" if g.rated else f"~{g.fitness:.2f}"
        ax.annotate(
            text,
            (g.generation + 1, g.individual),
            xytext=(4, 3),
            textcoords="offset points",
            fontsize=6,
            zorder=4,
        )


def _legend_handles() -> list[Line2D]:
    """One proxy line per kind of marker and edge (new ones per figure: artists are not shared)."""
    return [
        Line2D([], [], marker="o", color="tab:red", linestyle="", label="rated (rating)"),
        Line2D(
            [],
            [],
            marker="o",
            color="tab:red",
            markerfacecolor="white",
            linestyle="",
            label="estimated (~estimate)",
        ),
        Line2D(
            [],
            [],
            marker="o",
            color="black",
            markerfacecolor="none",
            markersize=11,
            linestyle="",
            label="final elite",
        ),
        Line2D([], [], color="tab:blue", linewidth=2.2, label="elite copy"),
        Line2D([], [], color="0.35", label="first parent"),
        Line2D([], [], color="0.35", linestyle="--", label="second parent"),
    ]


def draw_lineage(genealogy: Genealogy, out: str | Path, title: str = "") -> Path:
    """Write the figure to OUT (.png or .svg), atomically and owner-only."""
    path = Path(out)
    fmt = figure_format(path)
    fig = lineage_figure(genealogy, title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=150)
    return path
