"""Keyboard drive model, world pacing, and gamepads through a FIFO (real kernel event bytes)."""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import pytest

from console.input.drive import DriveLimits, KeyDrive, describe_command
from console.input.gamepad import (
    GamepadMapping,
    GamepadReader,
    GamepadState,
    detect_kind,
    human_command,
)
from console.input.gamepad_events import (
    EV_ABS,
    EV_KEY,
    EV_SYN,
    JS_EVENT_AXIS,
    JS_EVENT_BUTTON,
    JS_EVENT_INIT,
    encode_evdev,
    encode_js,
    parse_evdev,
    parse_js,
)
from console.run.clocks import FakeClock
from console.run.pacing import WorldPacer


# --- keyboard ------------------------------------------------------------------------------
def test_presses_step_setpoints_and_space_stops() -> None:
    drive = KeyDrive(DriveLimits(max_vx=0.8, steps=4), clock=FakeClock())
    assert drive.press("w") and drive.press("w")
    assert drive.peek().vx == pytest.approx(0.4)
    for _ in range(10):  # auto-repeat saturates at the limit
        drive.press("up")
    assert drive.peek().vx == pytest.approx(0.8)
    drive.press("s")
    assert drive.peek().vx == pytest.approx(0.6)
    drive.press("a")
    drive.press("e")
    cmd = drive.peek()
    assert cmd.vy > 0 and cmd.yaw_rate < 0
    drive.press("space")
    cmd = drive.peek()
    assert (cmd.vx, cmd.vy, cmd.yaw_rate) == (0.0, 0.0, 0.0)
    assert not drive.press("enter")  # not a drive key: left to the screen


def test_sound_goes_out_once_and_charge_holds_while_repeating() -> None:
    clock = FakeClock()
    drive = KeyDrive(clock=clock, charge_hold_s=0.5)
    drive.press("f")
    assert drive.command().sound
    assert not drive.command().sound
    drive.press("c")
    clock.advance(0.4)
    assert drive.command().charge
    drive.press("c")  # auto-repeat keeps it on
    clock.advance(0.4)
    assert drive.command().charge
    clock.advance(0.2)
    assert not drive.command().charge
    assert "fwd 0" in describe_command(drive.peek())


# --- pacing --------------------------------------------------------------------------------
def test_pacer_steps_at_real_time_whatever_the_frame_rate() -> None:
    clock = FakeClock()
    pacer = WorldPacer(0.05, clock)
    pacer.start()
    total = 0
    for _ in range(30):  # 30 frames of 1/30 s: one second, 20 world steps
        clock.advance(1 / 30)
        total += pacer.due()
    assert total == 20


def test_a_slow_frame_is_caught_up_but_a_stall_is_capped_and_counted() -> None:
    clock = FakeClock()
    pacer = WorldPacer(0.05, clock, max_catch_up_s=0.25)
    pacer.start()
    clock.advance(0.2)
    assert pacer.due() == 4  # a 200 ms frame: caught up in full
    clock.advance(3.0)
    assert pacer.due() == 5  # a 3 s stall: capped
    assert pacer.dropped_s == pytest.approx(2.75)


def test_paused_time_is_not_owed() -> None:
    clock = FakeClock()
    pacer = WorldPacer(0.05, clock)
    pacer.start()
    clock.advance(0.1)
    pacer.pause()
    clock.advance(10.0)
    assert pacer.due() == 2
    pacer.start()
    clock.advance(0.05)
    assert pacer.due() == 1


# --- gamepad parsing -----------------------------------------------------------------------
def test_js_and_evdev_events_parse_from_their_kernel_layouts() -> None:
    data = encode_js(1, -32767, JS_EVENT_AXIS, 1234) + encode_js(0, 1, JS_EVENT_BUTTON)
    assert len(data) == 16
    assert parse_js(data + b"\x01\x02") == [(JS_EVENT_AXIS, 1, -32767), (JS_EVENT_BUTTON, 0, 1)]
    ev = encode_evdev(EV_ABS, 0x03, 16384, 5, 7) + encode_evdev(EV_SYN, 0, 0)
    assert len(ev) == 48
    assert parse_evdev(ev) == [(EV_ABS, 3, 16384), (EV_SYN, 0, 0)]


def test_state_scales_axes_ignores_init_presses_and_repeat() -> None:
    state = GamepadState()
    assert state.apply_js(JS_EVENT_BUTTON | JS_EVENT_INIT, 3, 1) is None
    assert state.buttons[3]
    assert state.apply_js(JS_EVENT_AXIS, 0, 32767).value == pytest.approx(1.0)
    state.abs_ranges[0x01] = (0, 255)
    assert state.apply_evdev(EV_ABS, 0x01, 0).value == pytest.approx(-1.0)
    assert state.apply_evdev(EV_KEY, 0x13B, 1).number == 7  # BTN_START -> button 7
    assert state.apply_evdev(EV_KEY, 0x13B, 2) is None  # key repeat is no new press
    released = state.reset()
    assert {(e.kind, e.number) for e in released} >= {("button", 3), ("button", 7)}


def test_sticks_drive_with_a_dead_zone() -> None:
    mapping = GamepadMapping(deadzone=0.2)
    cmd = human_command({1: -1.0, 0: 0.1, 3: 0.6}, mapping, (0.5, 0.5, 1.0))
    assert cmd.vx == pytest.approx(0.5)  # stick up: forward
    assert cmd.vy == 0.0  # inside the dead zone
    assert cmd.yaw_rate == pytest.approx(-0.5)  # right: clockwise


def test_device_kind_from_its_name() -> None:
    assert detect_kind(Path("/dev/input/js0")) == "js"
    assert detect_kind(Path("/dev/input/event7")) == "evdev"
    assert detect_kind(Path("/dev/input/by-id/usb-pad-event-joystick")) == "evdev"
    with pytest.raises(ValueError):
        detect_kind(Path("/tmp/pad"))


# --- gamepad through a FIFO ----------------------------------------------------------------
def _wait(predicate, timeout: float = 3.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return False


def _write(path: Path, data: bytes) -> int:
    """Open the FIFO as the kernel driver would, write, and hold it open until told."""
    fd = os.open(path, os.O_WRONLY)  # blocks until the reader has it open
    os.write(fd, data)
    return fd


def _collect(reader: GamepadReader, into: list) -> None:
    into.extend(reader.events())


@pytest.mark.parametrize("kind", ["js", "evdev"])
def test_fifo_gamepad_drives_and_survives_unplug_and_replug(tmp_path: Path, kind: str) -> None:
    path = tmp_path / ("js0" if kind == "js" else "event3")
    os.mkfifo(path)
    if kind == "js":
        push = encode_js(1, -32767, JS_EVENT_AXIS) + encode_js(0, 1, JS_EVENT_BUTTON)
        again = encode_js(7, 1, JS_EVENT_BUTTON)
    else:
        push = encode_evdev(EV_ABS, 0x01, -32768) + encode_evdev(EV_KEY, 0x130, 1)
        push += encode_evdev(EV_SYN, 0, 0)
        again = encode_evdev(EV_KEY, 0x13B, 1) + encode_evdev(EV_SYN, 0, 0)
    links: list[bool] = []
    seen: list = []
    with GamepadReader(path, reopen_s=0.02, on_connect=links.append) as reader:
        fd = _write(path, push)
        assert _wait(lambda: reader.axes().get(1, 0.0) < -0.99)
        _collect(reader, seen)
        assert ("button", 0, 1.0) in [(e.kind, e.number, e.value) for e in seen]
        assert human_command(reader.axes(), GamepadMapping(), (0.5, 0.5, 1.0)).vx > 0.45
        assert reader.rumble() is False  # a FIFO has no force feedback: silently skipped
        os.close(fd)  # unplugged: the stick must let go
        assert _wait(lambda: not reader.connected)
        assert reader.axes() == {}
        fd = _write(path, again)  # plugged back in
        assert _wait(lambda: 7 in reader.axes() or reader.state.buttons.get(7, False))
        os.close(fd)
        assert _wait(lambda: links[-1:] == [False])
    assert links[:3] == [True, False, True]
    assert reader.connections >= 2


def test_reader_waits_for_a_missing_device(tmp_path: Path) -> None:
    path = tmp_path / "js1"
    with GamepadReader(path, reopen_s=0.02) as reader:
        time.sleep(0.1)
        assert not reader.connected
        os.mkfifo(path)
        result: list[int] = []
        t = threading.Thread(target=lambda: result.append(_write(path, encode_js(2, 1, 1))))
        t.start()
        t.join(3.0)
        assert _wait(lambda: reader.state.buttons.get(2, False) or reader.connections > 0)
        os.close(result[0])


def test_evdev_ioctl_numbers_and_rumble_layout_match_the_kernel() -> None:
    # linux/input.h on x86_64: EVIOCGABS(ABS_X) = _IOR('E', 0x40, struct input_absinfo) and
    # EVIOCSFF = _IOW('E', 0x80, struct ff_effect) with sizeof(struct ff_effect) == 48.
    from console.input import gamepad_events as kernel

    assert kernel.eviocgabs(0) == 0x80184540
    assert kernel.EVIOCSFF == 0x40304580
    effect = kernel.FF_EFFECT.pack(kernel.FF_RUMBLE, -1, 0, 0, 0, 250, 0, 0xFFFF, 0x8000)
    assert len(effect) == 48
    assert effect[16:20] == (0xFFFF).to_bytes(2, "little") + (0x8000).to_bytes(2, "little")
