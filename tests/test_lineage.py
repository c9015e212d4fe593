"""Lineage on a hand-built three-generation history whose genealogy is known, and the command."""

from __future__ import annotations

import stat
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from console_fakes import FakeClock, drive, small_config

from console.cli import main
from console.lineage import Genealogy, ancestry_text
from console.protocol import ExperimentProtocol
from console.store.rows import individual_rows
from console.store.tables import to_arrow
from hmhe.record import GenerationRecord

NAN = float("nan")


def record(g, fitness, rated, elite, parent_a, parent_b) -> GenerationRecord:
    n = len(fitness)
    estimated = np.ones(n, dtype=bool)
    estimated[rated] = False
    return GenerationRecord(
        generation=g,
        genes=np.full((n, 28), float(g)),
        fitness=fitness,
        rated=rated,
        ratings=[fitness[i] for i in rated],
        estimated=estimated,
        som_node=[-1] * n,
        elite=[i in elite for i in range(n)],
        parent_a=parent_a,
        parent_b=parent_b,
        rated_gene_sd=NAN,
        pool_gene_sd=NAN,
        representative_spread=NAN,
        representative_coverage=NAN,
    )


# Pool of 4, 2 elites. Generation 1: #0 copies g0#1, #1 copies g0#3, #2 is g0#1 x g0#2, #3 a
# one-parent child of g0#0. Generation 2: #0 copies g1#2, #1 copies g1#0, #2 is g1#2 x g1#3,
# #3 is g1#1 x g1#1. Final elites g2#0 and g2#1; their ancestry is known by hand below.
HISTORY = [
    record(0, [0.2, 0.9, 0.5, 0.7], [1, 2], {1, 3}, [-1] * 4, [-1] * 4),
    record(1, [0.8, 0.6, 0.95, 0.1], [0, 2], {2, 0}, [1, 3, 1, 0], [-1, -1, 2, -1]),
    record(2, [0.9, 0.85, 0.3, 0.7], [2, 3], {0, 1}, [2, 0, 2, 1], [-1, -1, 3, 1]),
]
LINE = {(2, 0), (2, 1), (1, 2), (1, 0), (0, 1), (0, 2)}


def test_genealogy_of_a_known_history() -> None:
    tree = Genealogy.from_history(HISTORY)
    assert [g.key for g in tree.final_elites()] == [(2, 0), (2, 1)]
    assert tree.best().key == (2, 0)
    assert tree.ancestors(tree.final_elites()) == LINE
    kinds = {k: g.kind for k, g in tree.genes.items()}
    assert [kinds[(1, i)] for i in range(4)] == ["copy", "copy", "child", "child"]
    assert [kinds[(2, i)] for i in range(4)] == ["copy", "copy", "child", "child"]
    assert kinds[(0, 0)] == "initial"
    assert [(p.key, role) for p, role in tree.parents(tree.genes[(1, 2)])] == [
        ((0, 1), "a"),
        ((0, 2), "b"),
    ]
    rated = {k for k, g in tree.genes.items() if g.rated}
    assert rated == {(0, 1), (0, 2), (1, 0), (1, 2), (2, 2), (2, 3)}

    frame = tree.to_frame()
    assert ",".join(frame.columns[:6]) == "generation,individual,parent_a,parent_b,rated,fitness"
    assert len(frame) == 12
    marked = {
        (int(r.generation), int(r.individual)) for r in frame.itertuples() if r.final_elite_ancestor
    }
    assert marked == LINE
    row = frame[(frame.generation == 1) & (frame.individual == 2)].iloc[0]
    assert (row.parent_a, row.parent_b, bool(row.rated), row.fitness) == (1, 2, True, 0.95)

    text = ancestry_text(tree)
    assert text == [
        "best: gen 3 #0 est 0.90",
        "`- gen 2 #2 rated 0.95 (kept as elite)",
        "   +- gen 1 #1 rated 0.90",
        "   `- gen 1 #2 rated 0.50",
    ]
    # A short tree: deeper ancestry is summed up in one line.
    assert ancestry_text(tree, depth=1)[-1] == "... 3 ancestors in all, back to gen 1"


@pytest.fixture
def session_with_history(tmp_path: Path) -> Path:
    """A real session folder whose individuals table is the hand-built history."""
    proto = ExperimentProtocol.create(tmp_path / "data", "P01", "hmhe", small_config(), seed=3)
    proto.close()
    keys = {"session_id": proto.session_id, "participant_id": "P01", "condition": "hmhe"}
    pq.write_table(
        to_arrow("individuals", individual_rows(HISTORY), keys),
        proto.session_dir / "individuals.parquet",
    )
    return proto.session_dir


def test_lineage_command_writes_figure_and_csv(
    session_with_history: Path, tmp_path: Path, capsys
) -> None:
    out = tmp_path / "out" / "lineage.png"
    assert main(["lineage", str(session_with_history), "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000 and out.read_bytes()[:4] == b"\x89PNG"
    csv = out.parent / "lineage.csv"
    assert stat.S_IMODE(out.stat().st_mode) == 0o600
    frame = pd.read_csv(csv)
    assert (
        set(
            map(
                tuple,
                frame[frame.final_elite_ancestor][["generation", "individual"]].to_numpy().tolist(),
            )
        )
        == LINE
    )
    assert "best: gen 3 #0 est 0.90" in capsys.readouterr().out
    svg = tmp_path / "out" / "lineage.svg"
    data = session_with_history.parent.parent
    assert (
        main(
            [
                "lineage",
                session_with_history.name,
                "--data",
                str(data),
                "--out",
                str(svg),
                "--csv",
                str(tmp_path / "l.csv"),
            ]
        )
        == 0
    )
    assert b"<svg" in svg.read_bytes()[:400]


def test_lineage_refuses_in_one_line(session_with_history: Path, tmp_path: Path, capsys) -> None:
    assert main(["lineage", str(session_with_history), "--out", str(tmp_path / "x.pdf")]) == 2
    assert main(["lineage", str(tmp_path / "nowhere"), "--out", str(tmp_path / "x.png")]) == 2
    fresh = ExperimentProtocol.create(tmp_path / "d2", "P02", "iec", small_config(), seed=1)
    fresh.close()
    assert main(["lineage", str(fresh.session_dir), "--out", str(tmp_path / "y.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("error: ") for line in err)
    assert "no generation has completed yet" in err[2]


def test_lineage_of_a_driven_session_follows_the_strategy(tmp_path: Path) -> None:
    clock = FakeClock()
    proto = ExperimentProtocol.create(
        tmp_path, "P03", "hmhe", small_config(), seed=5, clock=clock, wall_clock=clock
    )
    drive(proto, clock)
    history = proto.history
    proto.close()
    tree = Genealogy.from_session(proto.session_dir)
    assert tree.final_generation == len(history) - 1
    for rec in history:
        for i in range(len(rec.fitness)):
            gene = tree.genes[(rec.generation, i)]
            assert (gene.parent_a, gene.parent_b) == (rec.parent_a[i], rec.parent_b[i])
            assert gene.rated == (not rec.estimated[i])
    # Every final elite traces back to generation 0 through stored parents.
    line = tree.ancestors(tree.final_elites())
    assert {g for g, _ in line} == set(range(len(history)))
