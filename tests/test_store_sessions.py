"""One finding of a store's sessions (`console.store.sessions`) and the readers built on it."""

from __future__ import annotations

import json
from pathlib import Path

from console.live.session_rows import scan_sessions
from console.plan.session_list import list_sessions
from console.plan.study_plan import sessions_of
from console.store import COMPLETE, STATUSES, UNFINISHED, iter_sessions


def _session(root: Path, name: str, **meta: object) -> None:
    (root / "sessions" / name).mkdir(parents=True)
    (root / "sessions" / name / "session.json").write_text(json.dumps(meta), encoding="utf-8")


def test_every_folder_is_found_with_its_description_or_the_reason_it_has_none(
    tmp_path: Path,
) -> None:
    _session(tmp_path, "b", session_id="S-b", participant_id="P01", status="complete")
    _session(tmp_path, "a", participant_id="P02", status="interrupted")
    (tmp_path / "sessions" / "c").mkdir()
    (tmp_path / "sessions" / "d").mkdir()
    (tmp_path / "sessions" / "d" / "session.json").write_text("[1, 2]")
    (tmp_path / "sessions" / "e").mkdir()
    (tmp_path / "sessions" / "e" / "session.json").write_text("{torn")
    (tmp_path / "sessions" / "stray.txt").write_text("not a session")
    entries = list(iter_sessions(tmp_path))
    assert [e.folder.name for e in entries] == ["a", "b", "c", "d", "e"]
    assert [e.session_id for e in entries] == ["a", "S-b", "c", "d", "e"]
    assert [e.status for e in entries] == ["interrupted", "complete", None, None, None]
    assert entries[2].problem == "no session.json"
    assert entries[3].problem == "unreadable session.json (not an object)"
    assert entries[4].problem is not None and entries[4].problem.startswith("unreadable")
    assert list(iter_sessions(tmp_path / "nowhere")) == []


def test_statuses_are_declared_once() -> None:
    assert set(UNFINISHED) | {COMPLETE} == set(STATUSES)
    assert COMPLETE not in UNFINISHED


def test_the_readers_agree_on_which_sessions_there_are(tmp_path: Path) -> None:
    _session(
        tmp_path,
        "x",
        session_id="x",
        participant_id="P01",
        condition="hmhe",
        status="aborted",
        started_at="2026-01-02",
    )
    _session(
        tmp_path,
        "y",
        session_id="y",
        participant_id="P01",
        condition="iec",
        status="complete",
        started_at="2026-01-01",
    )
    (tmp_path / "sessions" / "z").mkdir()
    (tmp_path / "sessions" / "z" / "session.json").write_text("{torn")
    assert [s.session_id for s in list_sessions(tmp_path)] == ["x", "y"]
    assert sorted(m["session_id"] for m in sessions_of(tmp_path, "P01")) == ["x", "y"]
    assert sorted(r.session_id for r in scan_sessions(tmp_path, 0.0)) == ["x", "y"]
