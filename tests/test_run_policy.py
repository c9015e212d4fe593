"""The one simulated-participant policy (`console.run.player.SimulatedPlayer`) and the one trial
loop (`console.run.trial_run.TrialRun`): headless and the demo take their answers from the same
policy, a demo session stores the ground truth and answers on each item's scale, and the pure
pieces the console uses work without a terminal."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pyarrow.parquet as pq
import pytest
from console_fakes import small_config
from tui_helpers import KinematicWorld, run_demo, short_demo, sync

from console.config import load_config
from console.protocol import ExperimentProtocol, QuestionnaireStep, RatingStep, TrialStep
from console.render.world_geometry import world_geometry
from console.run.clocks import FakeClock, SimulatedWallClock
from console.run.exit_notes import describe_exit, describe_exit_for_experimenter
from console.run.headless import run_session
from console.run.opening import DemoSettings
from console.run.player import SimulatedPlayer, StillDriver
from console.run.schedule import Schedule
from console.run.trial_run import TrialRun
from console.run.worlds import WorldKeeper
from sim.types import ParticipantView


class PolicyLog:
    """Wraps SimulatedPlayer's answering methods to record what the policy returned."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.players: list[SimulatedPlayer] = []
        self.ratings: list[Any] = []
        self.answers: list[Any] = []
        rating, answer, init = (
            SimulatedPlayer.rating,
            SimulatedPlayer.answer,
            SimulatedPlayer.__init__,
        )

        def logged_init(player: SimulatedPlayer, participant: Any) -> None:
            init(player, participant)
            self.players.append(player)

        def logged_rating(player: SimulatedPlayer, step: RatingStep) -> Any:
            self.ratings.append(rating(player, step))
            return self.ratings[-1]

        def logged_answer(player: SimulatedPlayer, step: QuestionnaireStep) -> Any:
            self.answers.append(answer(player, step))
            return self.answers[-1]

        monkeypatch.setattr(SimulatedPlayer, "__init__", logged_init)
        monkeypatch.setattr(SimulatedPlayer, "rating", logged_rating)
        monkeypatch.setattr(SimulatedPlayer, "answer", logged_answer)


def _items() -> dict[str, Any]:
    """The demo's questionnaire items, by id."""
    return {
        str(item.id): item
        for item in load_config(None, short_demo("socialite").overrides).load_instrument().items
    }


@sync
async def test_a_demo_session_stores_the_ground_truth_and_answers_on_each_items_scale(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = PolicyLog(monkeypatch)
    session = await run_demo(tmp_path, "socialite")
    trials = pq.read_table(session / "trials.parquet").to_pylist()
    assert len(trials) == 2
    truths = [t["participant_score"] for t in trials]
    assert all(s is not None and 0.0 <= s <= 1.0 for s in truths)
    assert truths == [r.participant_score for r in log.ratings]
    answers = pq.read_table(session / "questionnaire.parquet").to_pylist()
    assert [a["score"] for a in answers] == [a.value for a in log.answers]
    items = _items()
    for row in answers:
        item = items[row["item"]]
        assert item.snap(row["score"]) == row["score"]


@sync
async def test_headless_and_the_demo_answer_through_the_same_policy(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = PolicyLog(monkeypatch)
    result = run_session(tmp_path / "h", "P01", "hmhe", "socialite", small_config(), seed=3)
    headless = pq.read_table(result.path / "trials.parquet").column("rating").to_pylist()
    assert len(log.players) == 1
    assert headless == [r.value for r in log.ratings]
    n_headless = len(log.ratings)
    session = await run_demo(tmp_path / "d", "socialite")
    assert len(log.players) == 2  # one SimulatedPlayer for each front end, the same class
    demo = pq.read_table(session / "trials.parquet").column("rating").to_pylist()
    # the demo's slider shows the policy's rating on its 0.01 grid
    assert demo == [round(r.value, 2) for r in log.ratings[n_headless:]]


def test_the_policy_snaps_answers_and_keeps_its_state_for_the_last_item() -> None:
    player = SimulatedPlayer.load("socialite", 5)
    item = SimpleNamespace(id="a", text="?", min=0.0, max=100.0, step=5.0)
    item.snap = lambda v: min(100.0, max(0.0, round(v / 5.0) * 5.0))
    items = (item, SimpleNamespace(**{**vars(item), "id": "b"}))
    steps = [QuestionnaireStep(0, None, items[k], k, items, {}, step_id=f"q{k}") for k in range(2)]
    first, last = player.answer(steps[0]), player.answer(steps[1])
    assert first.value % 5 == 0 and last.value % 5 == 0
    assert first.frontend_state is None and last.frontend_state is not None
    assert player.answer(steps[0]) == first  # one draw per administration


def test_trial_run_ends_at_the_time_limit_or_when_the_driver_wants_to_rate(
    tmp_path: Path,
) -> None:
    clock = FakeClock()
    config = small_config(**{"protocol.trial_seconds": 1.0, "protocol.min_trial_seconds": 0.0})
    proto = ExperimentProtocol.create(tmp_path, "P01", "hmhe", config, 1, clock=clock)
    world = KinematicWorld()
    step = proto.next_step()
    assert isinstance(step, TrialStep)
    run = TrialRun.start(proto, world, step, StillDriver(), on_step=lambda: clock.advance(0.05))
    assert run is not None and run.run_to_end()
    assert run.ended_by == "time_limit" and run.ticks == 20 and math.isclose(clock(), 1.0)
    assert TrialRun.start(proto, world, step, StillDriver()) is None  # stale: rated next
    proto.submit_rating(0.5)

    class Eager(StillDriver):
        def wants_to_rate(self, view: Any) -> bool:
            # The driver is given what a person perceives, not the program robot's sensors.
            assert isinstance(view, ParticipantView)
            return view.tick >= 3

    step = proto.next_step()
    assert isinstance(step, TrialStep)
    run = TrialRun.start(proto, world, step, Eager())
    assert run is not None and run.run_to_end()
    assert run.ended_by == "participant" and run.ticks == 3
    proto.close()


def test_pure_pieces_of_the_console_need_no_terminal() -> None:
    geometry, style = world_geometry(SimpleNamespace(arena_length=6.0, charge_range=2.0))
    assert (
        style.charge_range_m == 2.0
        and geometry == world_geometry(SimpleNamespace(arena_length=6.0, arena_width=8.0))[0]
    )
    clock = FakeClock(10.0)
    wall = SimulatedWallClock(clock, 1.7e9)
    clock.advance(2.5)
    assert wall() == 1.7e9 + 12.5
    done: list[str] = []
    schedule = Schedule(clock)
    schedule.after(1.0, lambda: done.append("move"))
    schedule.after(2.0, lambda: done.append("confirm"))
    clock.advance(1.0)
    schedule.run_due()
    assert done == ["move"] and schedule
    schedule.clear()
    assert not schedule
    keeper = WorldKeeper(KinematicWorld)
    config = object()
    first = keeper.world_for(config, 1)
    assert keeper.world_for(config, 2) is first
    assert keeper.world_for(object(), 1) is not first and first.closed  # type: ignore[attr-defined]
    assert DemoSettings().overrides["protocol.generations"] == 3


@pytest.mark.parametrize("status", ["complete", "aborted", "interrupted"])
def test_exit_notes_name_the_session_only_for_the_experimenter(status: str) -> None:
    proto: Any = SimpleNamespace(
        status=status, session_id="P07_hmhe_x", session_dir=Path("DATA/sessions/P07_hmhe_x")
    )
    note = describe_exit(proto)
    assert "hmhe" not in note and "P07" not in note
    assert "P07_hmhe_x" in describe_exit_for_experimenter(proto)
