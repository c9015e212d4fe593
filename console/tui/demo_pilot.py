"""A demo's simulated participant at the console's screens: when it moves a slider, chooses and
confirms, so a watcher sees each answer given. What it answers is the one policy of
`console.run.player.SimulatedPlayer`, the headless runner's too."""

from __future__ import annotations

from typing import Any

from textual.screen import Screen

from console.run.player import Answer, Rating, SimulatedPlayer
from console.run.schedule import Schedule
from console.tui.screens.comparison_screen import ComparisonScreen
from console.tui.screens.questionnaire_screen import QuestionnaireScreen
from console.tui.screens.rating_screen import RatingScreen
from console.tui.screens.ready_screen import ReadyScreen
from console.tui.widgets.slider import FloatSlider


class DemoPilot:
    """Plans the simulated participant's moves on `schedule`, `think_s` apart."""

    def __init__(self, player: SimulatedPlayer, schedule: Schedule, think_s: float) -> None:
        self.player = player
        self.schedule = schedule
        self.think_s = think_s
        self._ratings: dict[str, Rating] = {}  # step id -> the rating planned for it
        self._answers: dict[str, Answer] = {}

    def rating_for(self, step_id: str | None) -> Rating | None:
        """The planned rating of a step (its ground truth and state go with the slider's value)."""
        return self._ratings.get(str(step_id))

    def answer_for(self, step_id: str | None) -> Answer | None:
        return self._answers.get(str(step_id))

    def plan(self, screen: Screen[Any]) -> None:
        """Plan the moves on a rating, questionnaire, comparison or ready screen."""
        if isinstance(screen, RatingScreen):
            self.plan_rating(screen)
        elif isinstance(screen, QuestionnaireScreen):
            self.plan_answer(screen)
        elif isinstance(screen, ComparisonScreen):
            self.plan_comparison(screen)
        elif isinstance(screen, ReadyScreen):
            self.plan_ready(screen)

    def plan_rating(self, screen: RatingScreen) -> None:
        rating = self.player.rating(screen.step)
        self._ratings[screen.step.step_id] = rating
        self._move_and_confirm(screen, rating.value, self.think_s)

    def plan_answer(self, screen: QuestionnaireScreen) -> None:
        step, item = screen.step, screen.step.item
        answer = self.player.answer(step)
        self._answers[step.step_id] = answer
        fraction = (answer.value - item.min) / (item.max - item.min)
        self._move_and_confirm(screen, fraction, self.think_s / 2)

    def plan_comparison(self, screen: ComparisonScreen) -> None:
        index = screen.step.pair.index(self.player.choice(screen.step))
        self.schedule.after(self.think_s / 2, lambda: screen.action_choose(index))
        self.schedule.after(self.think_s, screen.action_confirm)

    def plan_ready(self, screen: ReadyScreen) -> None:
        """The trial starts after a moment."""
        self.schedule.after(self.think_s, screen.action_start)

    def _move_and_confirm(self, screen: Screen[Any], fraction: float, think_s: float) -> None:
        """The screen's slider goes to `fraction` after `think_s`, is confirmed as long after."""
        slider = screen.query_one(FloatSlider)
        self.schedule.after(think_s, lambda: slider.set_fraction(fraction))
        self.schedule.after(2 * think_s, slider.action_confirm)
