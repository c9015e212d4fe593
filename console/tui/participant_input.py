"""A person's input in a session: the keyboard's stepped setpoints (`KeyDrive`) and a gamepad's
stick and buttons. `PersonDriver` drives a person's trial (`console.run.trial_run`) with them."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from textual.screen import Screen

from console.input.drive import CHARGE_KEY, KeyDrive
from console.input.gamepad import GamepadMapping, GamepadReader, human_command
from console.tui.screens.trial_screen import TrialScreen
from sim.types import HumanCommand, ParticipantView


class PersonDriver:
    """The command a person's keys and stick give; a person ends a trial with a key, so the
    driver itself never asks to rate."""

    def __init__(
        self, drive: KeyDrive, gamepad: GamepadReader | None, mapping: GamepadMapping
    ) -> None:
        self.drive = drive
        self.gamepad = gamepad
        self.mapping = mapping

    @property
    def limits_tuple(self) -> tuple[float, float, float]:
        lim = self.drive.limits
        return (lim.max_vx, lim.max_vy, lim.max_yaw_rate)

    def command(self, view: ParticipantView) -> HumanCommand:
        """The command for the next control tick (a pending sound is used up)."""
        return self._with_stick(self.drive.command())

    def wants_to_rate(self, view: ParticipantView) -> bool:
        return False

    def command_in_force(self) -> HumanCommand:
        """What the input commands now, whichever device gives it (for the HUD): the rule of
        `command`, without using up a pending sound."""
        return self._with_stick(self.drive.peek())

    def _with_stick(self, cmd: HumanCommand) -> HumanCommand:
        pad = self.gamepad
        if pad is not None and pad.connected:
            stick = human_command(pad.axes(), self.mapping, self.limits_tuple)
            # A deflected stick wins; centred sticks leave the keyboard's setpoints in force.
            if (stick.vx, stick.vy, stick.yaw_rate) != (0.0, 0.0, 0.0):
                return HumanCommand(stick.vx, stick.vy, stick.yaw_rate, cmd.sound, cmd.charge)
        return cmd

    def poll_gamepad(
        self,
        screen: Screen[Any],
        dt: float,
        admit: Callable[[str], bool],
        noticed: Callable[[], None],
    ) -> None:
        """Deliver the gamepad's presses and slider axis to `screen` (`admit(what)`: whether a
        press may reach it now; `noticed()`: the participant gave some input)."""
        pad, m = self.gamepad, self.mapping
        if pad is None:
            return
        pad_events = pad.events()
        if pad_events:
            noticed()
        if not screen.is_mounted:
            return  # a screen still being built: its events are dropped, not misdelivered
        for event in pad_events:
            if event.kind != "button" or event.value < 0.5:
                continue
            if not admit(f"gamepad button {event.number}"):
                continue
            if isinstance(screen, TrialScreen):
                roles = {
                    m.button_sound: "sound",
                    m.button_charge: "charge",
                    m.button_end_trial: "end_trial",
                }
                role = roles.get(event.number)
            else:
                role = "confirm" if event.number in (m.button_confirm, m.button_end_trial) else None
            handler = getattr(screen, "gamepad_button", None)
            if role is not None and handler is not None:
                handler(role)
        if pad.state.buttons.get(m.button_charge) and isinstance(screen, TrialScreen):
            self.drive.press(CHARGE_KEY)  # a held trigger keeps the gun on
        axis_handler = getattr(screen, "gamepad_axis", None)
        value = pad.axes().get(m.axis_slider, 0.0)
        if axis_handler is not None and abs(value) > m.deadzone:
            axis_handler(value * 0.5, dt)  # full deflection crosses the scale in 2 s
