"""The kernel's gamepad event formats: the joystick API (/dev/input/js*) and evdev
(/dev/input/event*), their constants and ioctl numbers, and packing and unpacking raw events."""

from __future__ import annotations

import struct

# The joystick API (linux/joystick.h).
JS_EVENT = struct.Struct("<IhBB")
JS_EVENT_BUTTON = 0x01
JS_EVENT_AXIS = 0x02
JS_EVENT_INIT = 0x80
JS_AXIS_MAX = 32767

# evdev (linux/input.h, linux/input-event-codes.h).
EV_EVENT = struct.Struct("@llHHi")  # 24 bytes on a 64-bit kernel
EV_SYN, EV_KEY, EV_ABS, EV_FF = 0x00, 0x01, 0x03, 0x15
FF_RUMBLE = 0x50
# evdev absolute axis code -> joystick API axis number (the usual gamepad order).
EVDEV_AXES: dict[int, int] = {
    0x00: 0,
    0x01: 1,
    0x02: 2,
    0x03: 3,
    0x04: 4,
    0x05: 5,
    0x10: 6,
    0x11: 7,
}
# evdev key code -> joystick API button number. Gamepads (BTN_SOUTH..BTN_THUMBR) in joydev's order
# for a typical pad; joysticks (BTN_TRIGGER..BTN_DEAD, 0x120..0x12f) number from 0 in code order.
EVDEV_BUTTONS: dict[int, int] = {
    0x130: 0,  # BTN_SOUTH (A)
    0x131: 1,  # BTN_EAST (B)
    0x133: 2,  # BTN_NORTH (X)
    0x134: 3,  # BTN_WEST (Y)
    0x136: 4,  # BTN_TL
    0x137: 5,  # BTN_TR
    0x13A: 6,  # BTN_SELECT
    0x13B: 7,  # BTN_START
    0x13C: 8,  # BTN_MODE
    0x13D: 9,  # BTN_THUMBL
    0x13E: 10,  # BTN_THUMBR
    **{0x120 + n: n for n in range(16)},
}
ABSINFO = struct.Struct("6i")  # value, minimum, maximum, fuzz, flat, resolution
# struct ff_effect on 64-bit: type, id, direction, trigger{button, interval}, replay{length,
# delay}, 2 bytes padding, then the 32-byte union (aligned to 8 by a pointer in ff_periodic)
# whose ff_rumble_effect is {strong_magnitude, weak_magnitude}.
FF_EFFECT = struct.Struct("@HhHHHHH2xHH28x")


def _ioc(direction: int, kind: int, number: int, size: int) -> int:
    return (direction << 30) | (size << 16) | (kind << 8) | number


def eviocgabs(axis: int) -> int:
    return _ioc(2, ord("E"), 0x40 + axis, ABSINFO.size)


EVIOCSFF = _ioc(1, ord("E"), 0x80, FF_EFFECT.size)


def encode_js(number: int, value: int, kind: int, time_ms: int = 0) -> bytes:
    """The bytes the kernel writes for one joystick-API event (tests feed these to a FIFO)."""
    return JS_EVENT.pack(time_ms & 0xFFFFFFFF, value, kind, number)


def encode_evdev(kind: int, code: int, value: int, sec: int = 0, usec: int = 0) -> bytes:
    """The bytes the kernel writes for one evdev event."""
    return EV_EVENT.pack(sec, usec, kind, code, value)


def parse_js(data: bytes) -> list[tuple[int, int, int]]:
    """Whole js events in `data` as (type, number, value); a trailing partial event is ignored."""
    whole = len(data) - len(data) % JS_EVENT.size
    return [(t, n, v) for _, v, t, n in JS_EVENT.iter_unpack(data[:whole])]


def parse_evdev(data: bytes) -> list[tuple[int, int, int]]:
    """Whole evdev events in `data` as (type, code, value)."""
    whole = len(data) - len(data) % EV_EVENT.size
    return [(t, c, v) for _, _, t, c, v in EV_EVENT.iter_unpack(data[:whole])]
