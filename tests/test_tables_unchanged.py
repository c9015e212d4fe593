"""A fixed-seed `simulate` gives the same tables as before the one-house redesign.

The fixture was written by `tests/table_digest.py` from a run of the commit before the move
(`simulate --participants 2 --conditions hmhe,iec --generations 4 --trial-seconds 3 --seed 7`).
A change that means to alter what a session records regenerates it and says so in its commit.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from console.cli import main
from tests.table_digest import store_digest

FIXTURE = Path(__file__).parent / "fixtures" / "simulate-s7-g4-digest.json"
ARGS = "--participants 2 --conditions hmhe,iec --generations 4 --trial-seconds 3 --seed 7"


@pytest.mark.slow
def test_fixed_seed_simulate_tables_are_bit_identical_to_the_fixture(tmp_path: Path) -> None:
    data = tmp_path / "data"
    assert main(["simulate", *ARGS.split(), "--data", str(data), "--quiet"]) == 0
    expected = json.loads(FIXTURE.read_text())
    got = store_digest(data)
    assert sorted(got) == sorted(expected)
    changed = {
        f"{table}:{col}"
        for table, cols in expected.items()
        for col, digest in cols.items()
        if got[table].get(col) != digest
    }
    assert not changed, f"columns that differ: {sorted(changed)[:20]}"
    assert all(set(got[t]) == set(expected[t]) for t in expected)
