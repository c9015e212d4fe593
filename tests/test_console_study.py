"""The counterbalanced study plan and the checks made before a session starts."""

from __future__ import annotations

import json
import stat

import pytest
from console_fakes import FakeClock, drive, small_config

from console.cli import main
from console.errors import ConsoleError
from console.plan.study_plan import (
    StudyPlan,
    check_new_session,
    load_plan,
    next_condition,
    write_plan,
)
from console.protocol import ExperimentProtocol


def session(data, pid, condition, finish=True):
    clock = FakeClock()
    proto = ExperimentProtocol.create(
        data,
        pid,
        condition,
        small_config(**{"protocol.generations": 1}),
        seed=1,
        clock=clock,
        session_id=f"{pid}_{condition}",
    )
    drive(proto, clock, max_steps=None if finish else 2)
    proto.close()
    return proto


def test_plan_alternates_orders_and_is_private(tmp_path, capsys) -> None:
    assert main(["study", "--data", str(tmp_path), "init", "--participants", "P01..P04"]) == 0
    plan = load_plan(tmp_path)
    assert plan.orders == {
        "P01": ("hmhe", "iec"), "P02": ("iec", "hmhe"),
        "P03": ("hmhe", "iec"), "P04": ("iec", "hmhe"),
    }  # fmt: skip
    assert stat.S_IMODE((tmp_path / "study.json").stat().st_mode) == 0o600
    assert "P02: iec then hmhe" in capsys.readouterr().out
    assert main(["study", "init", "--data", str(tmp_path), "--participants", "P01"]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["study", "init", "--data", str(tmp_path), "--participants", "P09", "--force"]) == 0
    assert list(load_plan(tmp_path).orders) == ["P09"]


def test_next_session_follows_the_plan(tmp_path, capsys) -> None:
    write_plan(tmp_path, StudyPlan.counterbalanced(["P01", "P02"], ["hmhe", "iec"]))
    assert next_condition(tmp_path, "P02") == "iec"
    session(tmp_path, "P02", "iec")
    assert next_condition(tmp_path, "P02") == "hmhe"
    assert main(["study", "next", "--data", str(tmp_path), "--participant", "P02"]) == 0
    assert capsys.readouterr().out.strip() == "hmhe"
    session(tmp_path, "P02", "hmhe")
    assert next_condition(tmp_path, "P02") is None
    assert main(["study", "show", "--data", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "P02" in out and "done" in out


def test_unfinished_session_must_be_resumed_not_restarted(tmp_path) -> None:
    write_plan(tmp_path, StudyPlan.counterbalanced(["P01"], ["hmhe", "iec"]))
    session(tmp_path, "P01", "hmhe", finish=False)
    with pytest.raises(ConsoleError, match="unfinished hmhe session.*resume"):
        next_condition(tmp_path, "P01")


def test_second_session_of_a_participant_and_condition_is_refused_unless_forced(tmp_path):
    session(tmp_path, "P01", "iec")
    with pytest.raises(ConsoleError, match="already has a iec session"):
        check_new_session(tmp_path, "P01", "iec")
    check_new_session(tmp_path, "P01", "iec", force=True)
    check_new_session(tmp_path, "P01", "hmhe")  # no plan: any condition not yet done


def test_plan_refuses_strangers_and_out_of_order_sessions(tmp_path) -> None:
    write_plan(tmp_path, StudyPlan.counterbalanced(["P01", "P02"], ["hmhe", "iec"]))
    with pytest.raises(ConsoleError, match="not in the study plan"):
        check_new_session(tmp_path, "P07", "hmhe")
    with pytest.raises(ConsoleError, match="gives P01 hmhe next"):
        check_new_session(tmp_path, "P01", "iec")
    check_new_session(tmp_path, "P01", "hmhe")
    check_new_session(tmp_path, "P01", "iec", force=True)


@pytest.mark.parametrize("bad", ["../P01", "P01,P/2", "P01..Q03", "P05..P01"])
def test_bad_participants_are_refused_before_a_file_is_written(tmp_path, capsys, bad) -> None:
    assert main(["study", "init", "--data", str(tmp_path / "d"), "--participants", bad]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not (tmp_path / "d").exists()


def test_damaged_plan_is_a_clear_error(tmp_path) -> None:
    (tmp_path / "study.json").write_text(json.dumps({"format": "hmhe-study-plan"}))
    with pytest.raises(ConsoleError, match="bad study plan"):
        load_plan(tmp_path)
