"""The "reactive" partner: the driving policy (`sim.participants.driving`), its style fitted to
the participant's traces, so it reacts to each robot the way the participant drove.

Each command (row k) is read against the poses the participant saw when giving it (row k - 1):
its velocity turned into the world frame by their heading at k - 1 and split into a radial part
(towards the robot) and a tangential one, against the distance d between the robots.

- `preferred_distance`, `approach_gain`, `retreat_gain`: the policy's radial speed is
  `approach_gain * (d - P)` beyond P and `retreat_gain * (d - P)` inside it; a hinge through
  (P, 0) is fitted by least squares, P on a grid over the distances seen and each gain in
  closed form from running sums (`_hinge_fit`).
- `orbit_speed`: the median tangential speed; `orbit_switch_s`: seconds per change of its sign.
- `max_speed`, `max_yaw_rate`: the fastest command and turn, when the participant was seen at
  that limit (it is the top value of at least `LIMIT_TICKS` ticks); a top value reached once
  is no limit, so the default stays unless it was exceeded. `yaw_gain`: the slope of the turn
  rate on the heading error (the bearing to the robot minus the heading) below the limit.
- `sound_rate`: sound onsets per second of silence (a press while the button is held is no
  onset, so held seconds are not counted); `sound_hold_s`: seconds held per press.
- `charge_range`, `charge_aim`: the farthest and widest-aimed shot, when the participant fired
  the charging gun at all. When they charge (`charge_below`) is not in the commands and poses
  (the battery is not), so it keeps its default.

The radial and turning fits leave out the ticks where the command was at its top speed (its
size is then the limit's, not the gap's), near a wall (pushed back inside), or charging. Every
parameter is clipped to `FIT_BOUNDS`, inside the style's valid ranges; one the traces cannot
tell (too few ticks, no sound, no shot, no traces at all) keeps `DrivingStyle()`'s default, and
`describe()` lists which ones were fitted.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any, ClassVar

import numpy as np

from sim.angles import wrap_angle
from sim.participants.driving import DrivingStyle
from sim.partners.base import PolicyPartner
from sim.partners.trace import PartnerTrace

FIT_BOUNDS: dict[str, tuple[float, float]] = {
    "preferred_distance": (0.2, 8.0),
    "approach_gain": (0.0, 5.0),
    "retreat_gain": (0.0, 5.0),
    "orbit_speed": (0.0, 2.0),
    "orbit_switch_s": (0.5, 600.0),
    "max_speed": (0.05, 3.0),
    "max_yaw_rate": (0.05, 6.0),
    "yaw_gain": (0.0, 20.0),
    "sound_rate": (0.0, 5.0),
    "sound_hold_s": (0.0, 5.0),
    "charge_range": (0.1, 8.0),
    "charge_aim": (0.0, float(np.pi)),
}
MIN_SAMPLES = 20  # ticks a slope needs to be fitted
LIMIT_TICKS = 3  # ticks at the same top value that show a limit (a one-off peak does not)
_GRID = 400  # breakpoints per pass of the hinge fit (two passes)
_AT_LIMIT = 1.0 - 1e-6  # a command at this share of the fastest one is taken as clipped


class ReactivePartner(PolicyPartner):
    """`DrivingPolicy` with a style fitted to the traces (`fit`), defaults where they are silent."""

    kind: ClassVar[str] = "reactive"

    def __init__(
        self, style: DrivingStyle, fitted: Sequence[str] = (), traces: int = 0, seconds: float = 0
    ) -> None:
        super().__init__(style)
        self.fitted = tuple(sorted(fitted))
        self.n_traces = int(traces)
        self.seconds = float(seconds)

    @classmethod
    def fit(cls, traces: Sequence[PartnerTrace]) -> ReactivePartner:
        fitted = fit_style(traces)
        seconds = float(sum(tr.duration for tr in traces))
        return cls(replace(DrivingStyle(), **fitted), tuple(fitted), len(traces), seconds)

    def describe(self) -> dict[str, Any]:
        return {
            **super().describe(),
            "fitted": list(self.fitted),
            "traces": self.n_traces,
            "seconds": round(self.seconds, 6),
        }


def fit_style(traces: Sequence[PartnerTrace]) -> dict[str, float]:
    """The `DrivingStyle` fields the traces tell, each within `FIT_BOUNDS`."""
    if not traces:
        return {}
    s = _samples(traces)
    fit: dict[str, float] = {}
    top = float(s["speed"].max())
    fit.update(_limit("max_speed", s["speed"]))
    free = (s["speed"] < _AT_LIMIT * top) & ~s["wall"] & ~s["charge"]
    hinge = _hinge_fit(s["d"][free], s["radial"][free])
    fit.update(hinge)
    if free.sum() >= MIN_SAMPLES:
        fit["orbit_speed"] = float(np.median(np.abs(s["tangential"][free])))
        switches = _sign_changes(s["tangential"], s["trace"], ~s["wall"], fit["orbit_speed"])
        if switches > 0:
            fit["orbit_switch_s"] = s["seconds"] / switches
    fit.update(_turning(s["yaw_rate"], s["heading_error"], ~s["charge"]))
    fit.update(_sound(traces))
    if s["charge"].any():
        fit["charge_range"] = float(s["d"][s["charge"]].max())
        fit["charge_aim"] = float(np.abs(s["heading_error"][s["charge"]]).max())
    return {k: float(np.clip(v, *FIT_BOUNDS[k])) for k, v in fit.items()}


def _samples(traces: Sequence[PartnerTrace]) -> dict[str, Any]:
    """Every command of the traces (but each trace's first) against the poses seen before it."""
    inside = DrivingStyle.arena_half - DrivingStyle.wall_margin
    parts: list[dict[str, np.ndarray]] = []
    for i, tr in enumerate(traces):
        hx, hy, yaw = tr.human_x[:-1], tr.human_y[:-1], tr.human_yaw[:-1]
        dx, dy = tr.robot_x[:-1] - hx, tr.robot_y[:-1] - hy
        d = np.hypot(dx, dy)
        ux = np.divide(dx, d, out=np.cos(yaw), where=d > 1e-9)
        uy = np.divide(dy, d, out=np.sin(yaw), where=d > 1e-9)
        vx, vy = tr.cmd_vx[1:], tr.cmd_vy[1:]
        wx, wy = np.cos(yaw) * vx - np.sin(yaw) * vy, np.sin(yaw) * vx + np.cos(yaw) * vy
        parts.append({
            "d": d,
            "radial": wx * ux + wy * uy,
            "tangential": -wx * uy + wy * ux,
            "speed": np.hypot(vx, vy),
            "heading_error": wrap_angle(np.arctan2(uy, ux) - yaw),
            "yaw_rate": tr.cmd_yaw_rate[1:],
            "charge": tr.cmd_charge[1:],
            "wall": np.maximum(np.abs(hx), np.abs(hy)) > inside,
            "trace": np.full(d.size, i),
        })  # fmt: skip
    pooled: dict[str, Any] = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    pooled["seconds"] = float(sum(tr.duration for tr in traces))
    return pooled


def _hinge_fit(d: np.ndarray, r: np.ndarray) -> dict[str, float]:
    """preferred_distance P and the two gains of r = g * (d - P), g the approach gain beyond P
    and the retreat gain inside it, by least squares; a gain with fewer than `MIN_SAMPLES`
    ticks on its side is left out (and P with it when neither side has enough)."""
    if d.size < MIN_SAMPLES or np.ptp(d) <= 0:
        return {}
    order = np.argsort(d)
    d, r = d[order], r[order]
    # Running sums of 1, d, d^2, r, d r: each side's fit at any P in closed form.
    sums = np.vstack([np.zeros(5), np.cumsum(np.stack([d**0, d, d * d, r, d * r], 1), 0)])

    def sides(p: np.ndarray) -> tuple[np.ndarray, ...]:
        left = sums[np.searchsorted(d, p, side="right")]
        right = sums[-1] - left
        out = []
        for n, sd, sdd, sr, sdr in (left.T, right.T):
            xx = sdd - 2 * p * sd + n * p * p  # sum of (d - P)^2
            out += [n, xx, sdr - p * sr]  # and sum of (d - P) r
        return tuple(out)

    def explained(p: np.ndarray) -> np.ndarray:
        _, lxx, lxr, _, rxx, rxr = sides(p)
        total: np.ndarray = _ratio(lxr * lxr, lxx) + _ratio(rxr * rxr, rxx)
        return total

    grid = np.linspace(d[0], d[-1], _GRID)
    best = grid[np.argmax(explained(grid))]
    step = grid[1] - grid[0]
    fine = np.linspace(max(d[0], best - step), min(d[-1], best + step), _GRID)
    p = fine[np.argmax(explained(fine))]
    n_in, lxx, lxr, n_out, rxx, rxr = (float(v[0]) for v in sides(np.array([p])))
    fit = {}
    if n_out >= MIN_SAMPLES:
        fit["approach_gain"] = float(_ratio(np.array(rxr), np.array(rxx)))
    if n_in >= MIN_SAMPLES:
        fit["retreat_gain"] = float(_ratio(np.array(lxr), np.array(lxx)))
    if fit:
        fit["preferred_distance"] = float(p)
    return fit


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """num / den, 0 where den is 0 (a side with no spread explains nothing)."""
    out: np.ndarray = np.divide(num, den, out=np.zeros_like(num, dtype=float), where=den > 1e-12)
    return out


def _sign_changes(v: np.ndarray, trace: np.ndarray, ok: np.ndarray, speed: float) -> int:
    """How often v changes sign within a trace, over the ticks with |v| above half `speed`."""
    keep = ok & (np.abs(v) > 0.5 * speed) if speed > 0 else np.zeros(v.size, bool)
    sign, tr = np.sign(v[keep]), trace[keep]
    return int(np.count_nonzero((sign[1:] != sign[:-1]) & (tr[1:] == tr[:-1])))


def _turning(w: np.ndarray, error: np.ndarray, ok: np.ndarray) -> dict[str, float]:
    """max_yaw_rate (the fastest turn) and yaw_gain (turn rate per radian of heading error,
    through the origin, over the ticks below the fastest turn)."""
    top = float(np.abs(w).max())
    if top <= 0:
        return {}
    free = ok & (np.abs(w) < _AT_LIMIT * top)
    fit = _limit("max_yaw_rate", np.abs(w))
    ee = float(error[free] @ error[free])
    if free.sum() >= MIN_SAMPLES and ee > 1e-12:
        fit["yaw_gain"] = float(error[free] @ w[free]) / ee
    return fit


def _limit(name: str, values: np.ndarray) -> dict[str, float]:
    """The style's limit `name` from the sizes a participant commanded: their top value when
    at least `LIMIT_TICKS` ticks reached it, else the default unless the top exceeds it."""
    top = float(values.max())
    at_top = int(np.count_nonzero(values >= _AT_LIMIT * top))
    default = float(getattr(DrivingStyle(), name))
    if top > 0 and (at_top >= LIMIT_TICKS or top > default):
        return {name: top}
    return {}


def _sound(traces: Sequence[PartnerTrace]) -> dict[str, float]:
    """sound_rate (onsets per second of silence) and sound_hold_s (seconds held per press)."""
    onsets = held = 0.0
    for tr in traces:
        s = tr.cmd_sound
        onsets += np.count_nonzero(s[1:] & ~s[:-1]) + int(s[0])
        held += np.count_nonzero(s) * tr.dt
    silent = sum(tr.duration for tr in traces) - held
    fit = {"sound_rate": onsets / silent if silent > 0 else FIT_BOUNDS["sound_rate"][1]}
    if onsets:
        fit["sound_hold_s"] = held / onsets
    return fit
