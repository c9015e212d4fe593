"""Base classes of the session's screens: access to the app, the settle time, the slider's
history and gamepad input on a slider.

The screens know the app only as a `SessionHost` (what they call on it), never by importing
`console.tui.app`, which imports them: no import circle between the app and its screens.

Every session screen settles (`console.input.settle`) each time it becomes the current
screen: when it is first shown, and again when a pause, the help or a dialog over it closes. The
app asks `admit_key()` before it delivers a participant's key or gamepad button to it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from textual import events, on
from textual.geometry import Size
from textual.screen import Screen

from console.input.drive import KeyDrive
from console.input.settle import Settle
from console.protocol import ExperimentProtocol, TrialStep
from console.render.terminal_caps import TerminalCaps
from console.run.pacing import WorldPacer
from console.run.player import Driver
from console.run.trial_run import World
from console.seeds import derive_seed
from console.tui.widgets.slider import FloatSlider
from sim.types import HumanCommand

Slider = list[tuple[float, float, str]]  # a slider's changes: (clock time, value, key)


class SessionHost(Protocol):
    """What the session's screens use of the app that shows them (`console.tui.app.ConsoleApp`),
    and all they use."""

    @property
    def protocol(self) -> ExperimentProtocol: ...  # the open session (None only under the
    # summary of a stored session, shown from the start screen: SummaryScreen checks)
    @property
    def clock(self) -> Callable[[], float]: ...  # monotonic seconds
    @property
    def caps(self) -> TerminalCaps: ...  # what the terminal shows
    @property
    def size(self) -> Size: ...  # the terminal's
    @property
    def drive(self) -> KeyDrive: ...  # the person's keys
    @property
    def pacer(self) -> WorldPacer: ...  # the world's real-time steps
    @property
    def demo_drives(self) -> bool: ...  # a demo's simulated participant drives, not a person
    @property
    def drive_limits_tuple(self) -> tuple[float, float, float]: ...

    def show_next(self) -> None: ...
    def finish(self) -> None: ...
    def world_for(self, step: TrialStep) -> World: ...
    def driver_for(self, step: TrialStep) -> Driver: ...
    def pacer_for(self, control_dt: float) -> WorldPacer: ...
    def command_in_force(self) -> HumanCommand: ...  # a person's, keyboard or gamepad
    def input_note(self) -> str: ...
    def rumble(self) -> None: ...
    def submit_rating(self, step_id: str | None, value: float, slider: Slider) -> None: ...
    def submit_answer(
        self, step_id: str | None, item_id: str, score: float, slider: Slider
    ) -> None: ...
    def questionnaire_back(self, step_id: str | None) -> None: ...
    def submit_comparison(self, step_id: str | None, chosen: str) -> None: ...
    # The demo's simulated participant plans its moves on the screen just shown (no-ops for a
    # person): the rating, questionnaire, comparison and ready screen.
    def demo_plan_rating(self, screen: SliderScreen) -> None: ...
    def demo_plan_answer(self, screen: SliderScreen) -> None: ...
    def demo_plan_comparison(self, screen: SessionScreen) -> None: ...
    def demo_plan_ready(self, screen: SessionScreen) -> None: ...


class SessionScreen(Screen[None]):
    """A screen of a running session (the app drives it through the protocol)."""

    def __init__(self) -> None:
        super().__init__(classes="session-screen")

    @property
    def console_app(self) -> SessionHost:
        return self.app  # type: ignore[return-value]

    @property
    def settle(self) -> Settle:
        if getattr(self, "_settle", None) is None:
            app = self.console_app
            protocol = app.protocol
            seconds = protocol.config.protocol.settle_seconds if protocol is not None else 0.0
            self._settle = Settle(seconds, app.clock)
        return self._settle

    def _on_screen_resume(self, event: events.ScreenResume) -> None:
        self.settle.restart()

    def admit_key(self) -> bool:
        """Whether a participant's key (or gamepad button) arriving now reaches this screen."""
        return self.settle.admit()

    @property
    def step_id(self) -> str | None:
        """The protocol step this screen answers (None: it answers none)."""
        step = getattr(self, "step", None)
        return getattr(step, "step_id", None)


class SliderScreen(SessionScreen):
    """A screen answered on one `FloatSlider`: the slider's history, the gamepad's confirm
    button and slider axis.

    Every change of the slider is kept as (clock time, value, key) and goes to the protocol with
    the confirmed value, which stores it as the `slider` table (one row per change).
    """

    def reset_history(self) -> None:
        self.slider_log: list[tuple[float, float, str]] = []

    @on(FloatSlider.Changed)
    def _slider_changed(self, message: FloatSlider.Changed) -> None:
        if not hasattr(self, "slider_log"):
            self.reset_history()
        self.slider_log.append((float(self.console_app.clock()), float(message.value), message.key))

    def start_seed(self) -> int:
        """The seed of the slider's random start for this prompt: the session's seed and the
        step, so a replayed session draws the same start."""
        return derive_seed(int(self.console_app.protocol.seed), "slider", str(self.step_id))

    def gamepad_button(self, role: str) -> None:
        sliders = self.query(FloatSlider)
        if role == "confirm" and sliders:
            sliders.first().action_confirm()

    def gamepad_axis(self, fraction_per_s: float, dt: float) -> None:
        sliders = self.query(FloatSlider)
        if sliders:
            sliders.first().nudge(fraction_per_s * dt)
