"""Gamepads and joysticks on Linux, read straight from the kernel's device files.

Two kernel interfaces, both parsed with `struct` (no third-party library, nothing to build):

- the joystick API, `/dev/input/js*`: 8-byte `struct js_event {u32 time_ms; s16 value; u8 type;
  u8 number;}`, axes already scaled to -32767..32767, buttons and axes numbered by the driver;
- evdev, `/dev/input/event*`: 24-byte `struct input_event {struct timeval time; u16 type; u16 code;
  s32 value;}` (64-bit), axes in the device's own range (asked with the EVIOCGABS ioctl, a
  full 16-bit range assumed when the file cannot answer), buttons by key code. Evdev codes are
  mapped onto the joystick API's numbering (the order joydev itself uses for a gamepad), so one
  `GamepadMapping` serves both.

`GamepadReader` reads on a background thread and survives unplugging: a read error or end of
file closes the device, every axis returns to centre and every button to up (an unplugged pad
must not leave the robot driving), and the reader reopens the path every `reopen_s` until it is
back. The screen polls `axes()` / `events()` each frame.

Rumble (force feedback on contact, as the paper's joystick gave) goes through evdev's FF_RUMBLE:
the effect is uploaded once with EVIOCSFF and played by writing an EV_FF event. Any failure (the
joystick API has no force feedback, the device lacks it, the file is read-only or not a device)
turns rumble off for that connection without a word, as the issue asks.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import queue
import select
import stat
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from console.input.gamepad_events import (
    ABSINFO,
    EV_ABS,
    EV_EVENT,
    EV_FF,
    EV_KEY,
    EVDEV_AXES,
    EVDEV_BUTTONS,
    EVIOCSFF,
    FF_EFFECT,
    FF_RUMBLE,
    JS_AXIS_MAX,
    JS_EVENT,
    JS_EVENT_AXIS,
    JS_EVENT_BUTTON,
    JS_EVENT_INIT,
    encode_evdev,
    eviocgabs,
    parse_evdev,
    parse_js,
)
from sim.types import HumanCommand


@dataclass(frozen=True, slots=True)
class GamepadEvent:
    """A logical event: `kind` is "axis" (value -1..1) or "button" (value 1 pressed, 0 up)."""

    kind: str
    number: int
    value: float


@dataclass
class GamepadState:
    """Axes (-1..1) and buttons of one device, fed raw kernel events of either interface."""

    abs_ranges: dict[int, tuple[int, int]] = field(default_factory=dict)  # evdev code -> range
    axes: dict[int, float] = field(default_factory=dict)
    buttons: dict[int, bool] = field(default_factory=dict)

    def reset(self) -> list[GamepadEvent]:
        """Centre every axis and release every button; the events that this amounts to."""
        out = [GamepadEvent("axis", n, 0.0) for n, v in self.axes.items() if v != 0.0]
        out += [GamepadEvent("button", n, 0.0) for n, down in self.buttons.items() if down]
        self.axes.clear()
        self.buttons.clear()
        return out

    def apply_js(self, kind: int, number: int, value: int) -> GamepadEvent | None:
        initial = bool(kind & JS_EVENT_INIT)
        kind &= ~JS_EVENT_INIT
        if kind == JS_EVENT_AXIS:
            self.axes[number] = max(-1.0, min(1.0, value / JS_AXIS_MAX))
            event = GamepadEvent("axis", number, self.axes[number])
        elif kind == JS_EVENT_BUTTON:
            self.buttons[number] = bool(value)
            event = GamepadEvent("button", number, float(bool(value)))
        else:
            return None
        # The driver's initial-state burst sets the state but is no press.
        return None if initial else event

    def apply_evdev(self, kind: int, code: int, value: int) -> GamepadEvent | None:
        if kind == EV_ABS and code in EVDEV_AXES:
            number = EVDEV_AXES[code]
            low, high = self.abs_ranges.get(code, (-1, 1) if code >= 0x10 else (-32768, 32767))
            scaled = 2.0 * (value - low) / (high - low) - 1.0 if high > low else 0.0
            self.axes[number] = max(-1.0, min(1.0, scaled))
            return GamepadEvent("axis", number, self.axes[number])
        if kind == EV_KEY and code in EVDEV_BUTTONS:
            number = EVDEV_BUTTONS[code]
            if value == 2:  # auto-repeat of a held key: no new press
                return None
            self.buttons[number] = bool(value)
            return GamepadEvent("button", number, float(bool(value)))
        return None


@dataclass(frozen=True, slots=True)
class GamepadMapping:
    """Which axis and button does what, in joystick-API numbers (evdev is mapped onto them).

    The default suits a common twin-stick pad: left stick translates, right stick turns,
    A sounds, B charges, Start ends the trial, A confirms a rating, the left stick's x moves the
    rating marker.
    """

    axis_forward: int = 1  # pushed up reads negative
    axis_side: int = 0  # pushed right reads positive
    axis_turn: int = 3
    axis_slider: int = 0
    button_sound: int = 0
    button_charge: int = 1
    button_end_trial: int = 7
    button_confirm: int = 0
    deadzone: float = 0.15


class GamepadReader:
    """Reads one device path on a daemon thread, reconnecting after an unplug.

    `kind` is "js", "evdev" or "auto" (from the file name: `js*` or `event*`).
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        kind: str = "auto",
        reopen_s: float = 0.5,
        on_connect: Callable[[bool], None] | None = None,
    ) -> None:
        self.path = Path(path)
        self.kind = detect_kind(self.path) if kind == "auto" else kind
        if self.kind not in ("js", "evdev"):
            raise ValueError(f"gamepad kind must be 'js' or 'evdev', not {kind!r}")
        self.reopen_s = reopen_s
        self.on_connect = on_connect
        self.state = GamepadState()
        self.connected = False
        self.connections = 0  # how many times the device has been opened
        self._events: queue.SimpleQueue[GamepadEvent] = queue.SimpleQueue()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._wake_r, self._wake_w = os.pipe()
        self._fd: int | None = None
        self._writable = False
        self._rumble_id: int | None = None
        self._rumble_ok = False
        self._thread = threading.Thread(target=self._run, name="gamepad", daemon=True)

    def start(self) -> GamepadReader:
        self._thread.start()
        return self

    def close(self) -> None:
        self._stop.set()
        with contextlib.suppress(OSError):
            os.write(self._wake_w, b"x")
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        for fd in (self._wake_r, self._wake_w):
            with contextlib.suppress(OSError):
                os.close(fd)

    def __enter__(self) -> GamepadReader:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def axes(self) -> dict[int, float]:
        with self._lock:
            return dict(self.state.axes)

    def events(self) -> list[GamepadEvent]:
        """Every event since the last call, oldest first."""
        out = []
        while True:
            try:
                out.append(self._events.get_nowait())
            except queue.Empty:
                return out

    def rumble(self, strength: float = 0.8, duration_ms: int = 250) -> bool:
        """Shake the device if it can; False (and nothing raised) when it cannot."""
        fd = self._fd
        if fd is None or not self._rumble_ok:
            return False
        try:
            if self._rumble_id is None:
                magnitude = int(max(0.0, min(1.0, strength)) * 0xFFFF)
                buf = bytearray(
                    FF_EFFECT.pack(FF_RUMBLE, -1, 0, 0, 0, duration_ms, 0, magnitude, magnitude)
                )
                fcntl.ioctl(fd, EVIOCSFF, buf, True)
                self._rumble_id = FF_EFFECT.unpack(bytes(buf))[1]
            os.write(fd, encode_evdev(EV_FF, self._rumble_id, 1))
            return True
        except OSError:
            self._rumble_ok = False
            return False

    def _open(self) -> int | None:
        # Read-write only for a real device (rumble writes to it); a FIFO opened read-write
        # would be its own writer and never see the other end go away.
        try:
            is_device = stat.S_ISCHR(os.stat(self.path).st_mode)
        except OSError:
            return None
        fd = None
        if is_device:
            with contextlib.suppress(OSError):
                fd = os.open(self.path, os.O_RDWR | os.O_NONBLOCK)
        self._writable = fd is not None
        if fd is None:
            try:
                fd = os.open(self.path, os.O_RDONLY | os.O_NONBLOCK)
            except OSError:
                return None
        ranges: dict[int, tuple[int, int]] = {}
        if self.kind == "evdev":
            for code in EVDEV_AXES:
                buf = bytearray(ABSINFO.size)
                try:
                    fcntl.ioctl(fd, eviocgabs(code), buf, True)
                except OSError:
                    continue  # not a device (a FIFO in tests) or no such axis: keep the default
                _, low, high, *_ = ABSINFO.unpack(bytes(buf))
                ranges[code] = (low, high)
        with self._lock:
            self.state.abs_ranges = ranges
        self._rumble_id = None
        self._rumble_ok = self.kind == "evdev" and self._writable
        return fd

    def _set_connected(self, connected: bool) -> None:
        if self.connected != connected:
            self.connected = connected
            if self.on_connect:
                self.on_connect(connected)

    def _disconnect(self) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.close(self._fd)
        self._fd = None
        with self._lock:
            released = self.state.reset()
        for event in released:
            self._events.put(event)
        self._set_connected(False)

    def _run(self) -> None:
        size = JS_EVENT.size if self.kind == "js" else EV_EVENT.size
        while not self._stop.is_set():
            fd = self._open()
            if fd is None:
                self._stop.wait(self.reopen_s)
                continue
            self._fd = fd
            self.connections += 1
            pending = b""
            # A device is there once opened; a FIFO (tests) only once its writer sends.
            if stat.S_ISCHR(os.fstat(fd).st_mode):
                self._set_connected(True)
            while not self._stop.is_set():
                ready, _, _ = select.select([fd, self._wake_r], [], [], 1.0)
                if self._wake_r in ready:
                    break
                if fd not in ready:
                    continue
                try:
                    data = os.read(fd, 64 * size)
                except BlockingIOError:
                    continue
                except OSError:  # ENODEV: unplugged
                    break
                if not data:  # end of file: the writer (a FIFO in tests) went away
                    break
                self._set_connected(True)
                pending += data
                whole = len(pending) - len(pending) % size
                chunk, pending = pending[:whole], pending[whole:]
                self._apply(chunk)
            self._disconnect()
            if not self._stop.is_set():
                self._stop.wait(self.reopen_s)

    def _apply(self, chunk: bytes) -> None:
        with self._lock:
            if self.kind == "js":
                events = [self.state.apply_js(*raw) for raw in parse_js(chunk)]
            else:
                events = [self.state.apply_evdev(*raw) for raw in parse_evdev(chunk)]
        for event in events:
            if event is not None:
                self._events.put(event)


def detect_kind(path: Path) -> str:
    """ "js" for `js*`, "evdev" for `event*` (including the udev `*-joystick`/`*-event-joystick`
    names under /dev/input/by-id); anything else must be named with the kind option."""
    name = path.name
    if name.startswith("js") or name.endswith("-joystick") and "-event-" not in name:
        return "js"
    if name.startswith("event") or "-event-" in name:
        return "evdev"
    raise ValueError(
        f"cannot tell whether {str(path)!r} is a joystick-API (js*) or evdev (event*) device"
    )


def human_command(
    axes: dict[int, float],
    mapping: GamepadMapping,
    limits: tuple[float, float, float],
    sound: bool = False,
    charge: bool = False,
) -> HumanCommand:
    """The command from stick positions; `limits` = (max vx, max vy, max yaw rate).

    The dead zone is rescaled so motion starts from zero at its edge. Stick up reads negative in
    both interfaces and right positive, while vy and yaw are positive to the left.
    """

    def axis(number: int) -> float:
        v = axes.get(number, 0.0)
        if abs(v) <= mapping.deadzone:
            return 0.0
        return (abs(v) - mapping.deadzone) / (1.0 - mapping.deadzone) * (1.0 if v > 0 else -1.0)

    max_vx, max_vy, max_yaw = limits
    return HumanCommand(
        vx=-axis(mapping.axis_forward) * max_vx,
        vy=-axis(mapping.axis_side) * max_vy,
        yaw_rate=-axis(mapping.axis_turn) * max_yaw,
        sound=sound,
        charge=charge,
    )
