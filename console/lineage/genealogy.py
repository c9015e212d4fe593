"""The genealogy of a session's genes, from the parents each generation stores.

Each gene of generation g > 0 names where it came from in generation g - 1 (`parent_a`,
`parent_b`, pool indices): an elite copy names the elite itself and parent_b = -1; a child names
its two roulette parents (parent_b = -1 too when there is no crossover). Breeding puts the
elite copies first in the new pool (`hmhe.breeding.breed`), so a gene is an elite copy when its
pool index is below the previous generation's elite count and its parent_a is one of those
elites; that is how copies are told from one-parent children here.

Genes are keyed by (generation, individual). Every gene of every generation was either rated by
the participant (its fitness is the rating) or estimated (HMHE's estimate).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from console.errors import ConsoleError
from console.store.dataset import read_dataset
from console.store.rows import individual_rows

Key = tuple[int, int]
#: The columns of lineage.csv, in order (the first six are the issue's contract with R users).
CSV_COLUMNS = (
    "generation",
    "individual",
    "parent_a",
    "parent_b",
    "rated",
    "fitness",
    "kind",
    "elite",
    "final_elite_ancestor",
)


@dataclass(frozen=True, slots=True)
class Gene:
    """One gene of one generation, as the genealogy needs it."""

    generation: int
    individual: int
    parent_a: int
    parent_b: int
    rated: bool  # rated by the participant (else its fitness is an estimate)
    fitness: float
    elite: bool  # kept unchanged into the next generation
    kind: str  # "initial" (generation 0), "copy" (elite copy) or "child"

    @property
    def key(self) -> Key:
        return (self.generation, self.individual)

    def label(self, marks: bool = True) -> str:
        """`gen 3 #5 rated 0.72` / `gen 3 #5 est 0.65` (generations shown from 1, as on screen);
        without `marks`, `gen 3 #5 0.72`."""
        how = ("rated " if self.rated else "est ") if marks else ""
        return f"gen {self.generation + 1} #{self.individual} {how}{self.fitness:.2f}"


class Genealogy:
    """Every gene of a session and its parents. Build with `from_frame`, `from_history` or
    `from_session`."""

    def __init__(self, genes: Iterable[Gene]) -> None:
        self.genes: dict[Key, Gene] = {g.key: g for g in genes}
        if not self.genes:
            raise ConsoleError("no generation has completed yet: there is no lineage to draw")
        self.generations = sorted({g.generation for g in self.genes.values()})
        self.final_generation = self.generations[-1]

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_frame(cls, frame: pd.DataFrame) -> Genealogy:
        """From `individuals` table rows (one session's)."""
        if frame.empty:
            return cls([])
        need = {"generation", "individual", "parent_a", "parent_b", "fitness", "elite"}
        missing = sorted(need - set(frame.columns))
        if missing:
            raise ConsoleError(f"the individuals table has no {missing[0]} column")
        rated = (
            frame["fitness_source"].astype(str).eq("manual")
            if "fitness_source" in frame.columns
            else frame["representative"].astype(bool)
        )
        g = frame["generation"].to_numpy(dtype=np.int64)
        i = frame["individual"].to_numpy(dtype=np.int64)
        pa = frame["parent_a"].to_numpy(dtype=np.int64)
        pb = frame["parent_b"].to_numpy(dtype=np.int64)
        elite = frame["elite"].to_numpy(dtype=bool)
        fitness = frame["fitness"].to_numpy(dtype=float)
        # The previous generation's elites, to tell elite copies from one-parent children.
        elites_of = {int(gen): set(i[(g == gen) & elite].tolist()) for gen in np.unique(g).tolist()}
        genes = []
        for row in range(len(frame)):
            gen, ind = int(g[row]), int(i[row])
            before = elites_of.get(gen - 1, set())
            if gen == 0 or pa[row] < 0:
                kind = "initial"
            elif pb[row] < 0 and ind < len(before) and int(pa[row]) in before:
                kind = "copy"
            else:
                kind = "child"
            genes.append(
                Gene(
                    gen,
                    ind,
                    int(pa[row]),
                    int(pb[row]),
                    bool(rated.iloc[row]),
                    float(fitness[row]),
                    bool(elite[row]),
                    kind,
                )
            )
        return cls(genes)

    @classmethod
    def from_history(cls, history: Sequence[Any]) -> Genealogy:
        """From a strategy's `GenerationRecord`s (a session in progress or just finished)."""
        return cls.from_frame(pd.DataFrame(individual_rows(history)))

    @classmethod
    def from_session(cls, session_dir: str | Path) -> Genealogy:
        """From a session folder's `individuals` table (readable while the session runs)."""
        dataset = read_dataset(session_dir)
        if len(dataset.sessions) != 1:
            raise ConsoleError(f"{str(session_dir)!r}: expected one session folder")
        return cls.from_frame(dataset.table("individuals"))

    # -- reading -----------------------------------------------------------------------------
    def generation(self, g: int) -> list[Gene]:
        return sorted(
            (x for x in self.genes.values() if x.generation == g), key=lambda x: x.individual
        )

    def parents(self, gene: Gene) -> list[tuple[Gene, str]]:
        """(parent, role) with role "copy", "a" or "b"; none for generation 0."""
        out: list[tuple[Gene, str]] = []
        for index, role in (
            (gene.parent_a, "copy" if gene.kind == "copy" else "a"),
            (gene.parent_b, "b"),
        ):
            parent = self.genes.get((gene.generation - 1, index)) if index >= 0 else None
            if parent is not None:
                out.append((parent, role))
        return out

    def final_elites(self) -> list[Gene]:
        """The final generation's elites (what would be kept), best first."""
        last = self.generation(self.final_generation)
        chosen = [x for x in last if x.elite] or last
        return sorted(chosen, key=lambda x: (-x.fitness, x.individual))

    def best(self) -> Gene:
        """The final generation's fittest gene (lowest pool index on a tie)."""
        return min(self.generation(self.final_generation), key=lambda x: (-x.fitness, x.individual))

    def ancestors(self, roots: Iterable[Gene]) -> set[Key]:
        """The roots and every gene they descend from, back to generation 0."""
        seen: set[Key] = set()
        todo = [r.key for r in roots]
        while todo:
            key = todo.pop()
            if key in seen:
                continue
            seen.add(key)
            todo.extend(p.key for p, _ in self.parents(self.genes[key]))
        return seen

    def to_frame(self) -> pd.DataFrame:
        """lineage.csv: one row per gene per generation, the final elites' ancestry marked."""
        line = self.ancestors(self.final_elites())
        rows = [
            {
                "generation": x.generation,
                "individual": x.individual,
                "parent_a": x.parent_a,
                "parent_b": x.parent_b,
                "rated": x.rated,
                "fitness": x.fitness,
                "kind": x.kind,
                "elite": x.elite,
                "final_elite_ancestor": x.key in line,
            }
            for x in sorted(self.genes.values(), key=lambda x: x.key)
        ]
        return pd.DataFrame(rows, columns=list(CSV_COLUMNS))


def ancestry_text(
    genealogy: Genealogy,
    gene: Gene | None = None,
    *,
    depth: int = 3,
    max_lines: int = 9,
    marks: bool = True,
) -> list[str]:
    """The ancestry of `gene` (default: the best) as a short text tree, `depth` generations back.

    Drawn with ASCII branches (`+-`, `|`) so it reads the same in any terminal charset. Lines
    past `max_lines` are summed up in a last line, so the tree fits beside the summary's plots.
    `marks` False leaves out "rated"/"est" (see `console.analysis.session_summary`).
    """
    root = gene or genealogy.best()
    lines = [f"best: {root.label(marks)}"]
    hidden = 0

    def walk(node: Gene, prefix: str, level: int) -> None:
        nonlocal hidden
        parents = genealogy.parents(node)
        for n, (parent, role) in enumerate(parents):
            last = n == len(parents) - 1
            if level >= depth or len(lines) >= max_lines - 1:
                hidden += 1
                continue
            how = " (kept as elite)" if role == "copy" else ""
            lines.append(f"{prefix}{'`-' if last else '+-'} {parent.label(marks)}{how}")
            walk(parent, prefix + ("   " if last else "|  "), level + 1)

    walk(root, "", 0)
    back = root.generation - min(genealogy.generations)
    if hidden or back > depth:
        lines.append(
            f"... {len(genealogy.ancestors([root])) - 1} ancestors in all, "
            f"back to gen {min(genealogy.generations) + 1}"
        )
    return lines
