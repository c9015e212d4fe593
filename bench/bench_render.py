"""Benchmark of the console's rendering: the arena frame, terminal traffic, and CPU.

1. Arena frame render time at the arena's size in an 80x24 and a 160x50 terminal (the HUD takes
   29 columns and the key footer one row), ours against drawille drawing the same scene in the
   same run. "Arena frame render" is: from a snapshot (and the lingering effects) to a full
   frame of text, one string per cell row, for the arena's cell grid: rasterise the scene
   (walls, sound ripples, the neck and eye gaze lines, the charge beam, both oriented
   footprints with heading, the participant's solid, the contact flash) and pack it into
   braille characters. That is
   what drawille's `Canvas.frame` gives; ours gives a colour per cell as well. Both run the same
   20 scenes, in interleaved blocks (so a burst of load on the machine hits both alike), and
   the median and best block are reported. drawille is used the way it is meant to be: a new
   `Canvas` per frame, the shapes through its own `line` and `set`. Ours keeps what the size
   alone decides (the walls, the footprint's strokes, the lookup tables) between frames, as the
   arena widget does. A check before timing: the cells each inks must agree.
   Reported separately: building Textual strips for every row (a full redraw), and what the
   widget does per frame of a trial (changed rows only, through its row cache).
2. Terminal traffic: `hmhe-console run` in a real pty (160x50 and 80x24) with the real pybullet
   world, the participant driving and turning for the whole window; bytes the app writes to the
   terminal per second, its CPU share (psutil, user+system over the window), and the time from a
   key press to the HUD showing its effect (median and worst of 8 presses). At --fps 25 (the
   default) and 30; at 80x24 also on a terminal that answers the synchronized-output query
   (so every update is wrapped in DEC mode 2026) and under LC_ALL=C with NO_COLOR (ASCII).
3. The first-person camera (`--camera-only` runs this section alone): for a drive that turns
   and moves past the program robot (whose head and eyes turn), at the camera's size in an
   80x24 and a 160x50 terminal, side by side in one run: the camera image's own cost
   (`sim.camera.HeadCamera.render`, pybullet's TinyRenderer: the floor), our frame on top of
   it (cells, the changed spans, the strips of changed rows, and the bytes Textual writes for
   those spans), and a naive baseline that repaints every cell with its full truecolor escape
   each frame; bytes per second at the camera's default 20 fps. Then the libraries weighed for
   it, each turning the same images into terminal text: chafa.py (libchafa, its full symbol set
   and half blocks only), rich-pixels (half cells) and textual-image (its half-cell fallback);
   each gives a whole frame of escapes, never a diff. Then `hmhe-console run --view
   first-person` in a real pty at 80x24 and 160x50, driving and turning: bytes/s and CPU share.

    .venv/bin/python bench/bench_render.py                 # about three minutes
    .venv/bin/python bench/bench_render.py --skip-pty      # the frame times only, 30 s
    .venv/bin/python bench/bench_render.py --camera-only   # section 3 alone
"""

from __future__ import annotations

import argparse
import fcntl
import math
import os
import platform
import pty
import select
import signal
import struct
import subprocess
import sys
import tempfile
import termios
import time
from pathlib import Path

import drawille
import numpy as np
import psutil

from console.display import DisplayConfig
from console.render.camera_cells import CellFrame, CellPacker
from console.render.scene import (
    BODY_LENGTH_M,
    BODY_WIDTH_M,
    ArenaGeometry,
    ArenaRenderer,
    SceneEffects,
    SceneStyle,
    Viewport,
)
from console.tui.widgets.arena_view import frame_strips
from console.tui.widgets.first_person_view import CellStrips
from sim.types import Events, RobotState, Sensors, Snapshot

HUD_COLS, FOOTER_ROWS = 29, 1


def scene_at(t: float) -> tuple[Snapshot, SceneEffects]:
    """A busy moment: both robots moving, a ripple, the beam on, gaze lines crossing, and the
    contact flash (both footprints in the flash colour; drawille, without colour, draws the
    same dots)."""

    def body(x: float, y: float, yaw: float, neck: float = 0.0) -> RobotState:
        return RobotState(x, y, yaw, 0.3, 0.1, 0.2, neck, 0.25, -0.2, 0.7)

    a = 0.4 * t
    snap = Snapshot(
        tick=int(t * 20),
        t=t,
        human=body(-1.5 + 0.5 * math.cos(a), -1.0 + 0.5 * math.sin(a), a),
        robot=body(1.2 * math.cos(-a), 1.2 * math.sin(-a), -a + 2.0, 0.5 * math.sin(3 * a)),
        sensors=Sensors(*([0.0] * 10)),
        events=Events(sound=True, charge=True, contact=True),
    )
    effects = SceneEffects()
    effects.observe(
        Snapshot(
            snap.tick - 10, t - 0.5, snap.human, snap.robot, snap.sensors, events=Events(sound=True)
        )
    )
    effects.observe(snap)
    return snap, effects


def ours_text(snap: Snapshot, effects: SceneEffects, renderer: ArenaRenderer):
    """Scene to braille text, one string per row, and a colour per cell."""
    frame = renderer.render(snap, effects)
    return frame, frame.text_rows()


def ours_strips(snap: Snapshot, effects: SceneEffects, renderer: ArenaRenderer):
    """...and on to Textual strips for every row (no row cache: every row built)."""
    frame, text = ours_text(snap, effects, renderer)
    return frame_strips(frame, np.arange(frame.rows), text=text)


def drawille_render(
    snap: Snapshot, effects: SceneEffects, cols: int, rows: int, geometry, style: SceneStyle
) -> str:
    """The same scene with drawille (its `line` and `set`), same viewport and sizes."""
    canvas = drawille.Canvas()
    view = Viewport.fit(geometry, cols * 2, rows * 4)

    def dots(x: float, y: float) -> tuple[float, float]:
        dx, dy = view.to_dots(x, y)
        return float(dx), float(dy)

    def line(x0: float, y0: float, x1: float, y1: float, step: int = 1) -> None:
        for i, (x, y) in enumerate(drawille.line(x0, y0, x1, y1)):
            if i % step == 0:
                canvas.set(x, y)

    g = geometry
    corners = [
        dots(g.x_min, g.y_max),
        dots(g.x_max, g.y_max),
        dots(g.x_max, g.y_min),
        dots(g.x_min, g.y_min),
    ]
    for (x0, y0), (x1, y1) in zip(corners, corners[1:] + corners[:1], strict=True):
        line(x0, y0, x1, y1)
    (left, top), (right, bottom) = corners[0], corners[2]
    hx, hy = dots(snap.human.x, snap.human.y)
    ages = effects.ripple_ages(snap.t)
    radii = [float((style.ripple_start_m + style.ripple_speed_mps * a) * view.scale) for a in ages]
    n = max(8, math.ceil(2 * math.pi * max(radii))) if radii else 0
    for r in radii:
        for k in range(0, n, 2):
            x, y = hx + r * math.cos(2 * math.pi * k / n), hy + r * math.sin(2 * math.pi * k / n)
            # Sound stays within the walls.
            if left + 1 <= x <= right - 1 and top + 1 <= y <= bottom - 1:
                canvas.set(x, y)
    robot = snap.robot
    rx, ry = dots(robot.x, robot.y)
    length = style.gaze_length_m * view.scale
    head = robot.yaw + robot.neck
    line(rx, ry, rx + length * math.cos(head), ry - length * math.sin(head), step=3)
    for side, eye in ((1.0, robot.eye_left), (-1.0, robot.eye_right)):
        ex = rx - side * style.eye_offset_m * view.scale * math.sin(head)
        ey = ry - side * style.eye_offset_m * view.scale * math.cos(head)
        line(ex, ey, ex + length * math.cos(head + eye), ey - length * math.sin(head + eye), 2)
    c, s = math.cos(snap.human.yaw), math.sin(snap.human.yaw)
    start, end = BODY_LENGTH_M / 2 * view.scale, (BODY_LENGTH_M / 2 + style.charge_range_m)
    end *= view.scale
    line(hx + start * c, hy - start * s, hx + end * c, hy - end * s)
    # The participant's footprint solid, the program robot's rear half lightly filled.
    for body, solid in ((snap.human, True), (robot, False)):
        cx, cy = dots(body.x, body.y)
        hl, hw = BODY_LENGTH_M / 2 * view.scale, BODY_WIDTH_M / 2 * view.scale
        c, s = math.cos(body.yaw), math.sin(body.yaw)
        pts = [
            (cx + u * c - v * s, cy - (u * s + v * c))
            for u, v in ((hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw))
        ]
        for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1], strict=True):
            line(x0, y0, x1, y1)
        reach = hl + style.nose_length_m * view.scale
        line(cx, cy, cx + reach * c, cy - reach * s)
        back, half_u, hv = (0.0, hl, hw) if solid else (hl / 2, hl / 4, hw * 0.35)
        bx, by = cx - back * c, cy + back * s
        r = math.hypot(half_u, hv)
        for yy in range(int(by - r), int(by + r) + 1):
            for xx in range(int(bx - r), int(bx + r) + 1):
                dx, dy = xx - bx, yy - by
                if abs(dx * c - dy * s) <= half_u and abs(dx * s + dy * c) <= hv:
                    canvas.set(xx, yy)
    return canvas.frame(0, 0, cols * 2, rows * 4)


def time_block(fn, per_block: int = 20) -> float:
    """Seconds per call over one block of `per_block` calls (call i draws scene i)."""
    t0 = time.perf_counter()
    for i in range(per_block):
        fn(i)
    return (time.perf_counter() - t0) / per_block


def inked_agreement(cols: int, rows: int) -> float:
    """Cells inked by both renders over cells inked by either, over the 20 scenes: the two draw
    the same scene (the dots of a slanted line may differ by rounding, the cells hardly)."""
    geometry, style = ArenaGeometry(), SceneStyle()
    renderer = ArenaRenderer(cols, rows, geometry, style)
    both = either = 0
    for i in range(20):
        snap, effects = scene_at(0.05 * i)
        ours = np.array([[c != " " for c in row] for row in ours_text(snap, effects, renderer)[1]])
        text = drawille_render(snap, effects, cols, rows, geometry, style).split(os.linesep)
        assert len(text) == rows, "drawille must give the whole grid"
        theirs = np.array([[c not in " \u2800" for c in row.ljust(cols)] for row in text])
        both += int((ours & theirs).sum())
        either += int((ours | theirs).sum())
    return both / either


def bench_size(cols: int, rows: int, repeats: int) -> dict[str, tuple[float, float]]:
    """(median, best) seconds per frame: ours to text+colour, ours to all strips, the widget's
    frame (changed rows only, row cache), drawille."""
    geometry, style = ArenaGeometry(), SceneStyle()
    scenes = [scene_at(0.05 * i) for i in range(20)]
    renderer = ArenaRenderer(cols, rows, geometry, style)
    widget_renderer = ArenaRenderer(cols, rows, geometry, style)
    state: dict = {"frame": None, "cache": {}}

    def text(i: int) -> None:
        ours_text(*scenes[i], renderer)

    def strips(i: int) -> None:
        ours_strips(*scenes[i], renderer)

    def widget(i: int) -> None:
        # What ArenaView.redraw does each frame of a trial: render, find the rows that
        # changed since the last frame, build strips only for those (through the row cache).
        frame, lines = ours_text(*scenes[i], widget_renderer)
        changed = frame.changed_rows(state["frame"])
        state["frame"] = frame
        frame_strips(frame, changed, state["cache"], lines)

    def base(i: int) -> None:
        drawille_render(*scenes[i], cols, rows, geometry, style)

    fns = {"text": text, "strips": strips, "widget": widget, "drawille": base}
    for fn in fns.values():  # warm up: first-call costs are not a frame's
        time_block(fn, 2)
    # Interleaved, so a burst of load on the shared machine hits all of them alike.
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            times[name].append(time_block(fn))
    return {name: (float(np.median(t)), float(np.min(t))) for name, t in times.items()}


def render_bench(repeats: int) -> list[tuple[str, float, dict[str, tuple[float, float]]]]:
    out = []
    for term_cols, term_rows in ((80, 24), (160, 50)):
        cols, rows = term_cols - HUD_COLS, term_rows - FOOTER_ROWS
        label = f"{term_cols}x{term_rows} (arena {cols}x{rows})"
        out.append((label, inked_agreement(cols, rows), bench_size(cols, rows, repeats)))
    return out


# --- a real pty ---------------------------------------------------------------------------
CONFIG = """
[protocol]
generations = 1
trial_seconds = 600.0
[evolution]
pool_size = 4
n_rated = 2
"""


# The terminals the traffic is measured on: (label, environment, answers the synchronized-output
# query). A UTF-8 colour terminal that does not answer (tmux, most SSH terminals today), the
# same answering "supported" (then Textual wraps every update in DEC mode 2026), and a C locale
# without colour (ASCII arena, monochrome).
_UTF8_COLOUR = {"LANG": "C.UTF-8", "TERM": "xterm-256color", "COLORTERM": "truecolor"}
TERMINALS: dict[str, tuple[dict[str, str], bool]] = {
    "utf-8, colour": (_UTF8_COLOUR, False),
    "utf-8, colour, sync": (_UTF8_COLOUR, True),
    "LC_ALL=C, NO_COLOR": ({"LC_ALL": "C", "NO_COLOR": "1", "TERM": "xterm-256color"}, False),
}
SYNC_QUERY, SYNC_SUPPORTED = b"\x1b[?2026$p", b"\x1b[?2026;2$y"
# The HUD's forward command after 3 and 2 presses of w (max_speed 0.8, 4 steps).
KEY_SHOWS = [(b"w", b"forward 0.60"), (b"s", b"forward 0.40")]


def pty_bench(
    cols: int,
    rows: int,
    fps: int,
    seconds: float,
    warmup: float,
    terminal: str = "utf-8, colour",
    config: str = CONFIG,
) -> dict[str, float]:
    tmp = Path(tempfile.mkdtemp(prefix="hmhe-bench-"))
    (tmp / "c.toml").write_text(config)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    term_env, answers_sync = TERMINALS[terminal]
    keep = {k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "NO_COLOR"))}
    env = {**keep, **term_env}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "console.cli",
            "run",
            "--participant",
            "B01",
            "--condition",
            "hmhe",
            "--config",
            str(tmp / "c.toml"),
            "--data",
            str(tmp / "data"),
            "--fps",
            str(fps),
        ],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        env=env,
        start_new_session=True,
    )
    os.close(slave)
    ps = psutil.Process(proc.pid)

    def read_for(duration: float, until: bytes | None = None) -> tuple[int, float | None]:
        total, found, buf = 0, None, b""
        end = time.monotonic() + duration
        t0 = time.monotonic()
        while (now := time.monotonic()) < end:
            ready, _, _ = select.select([master], [], [], end - now)
            if not ready:
                continue
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if answers_sync and SYNC_QUERY in chunk:
                os.write(master, SYNC_SUPPORTED)
            total += len(chunk)
            if until is not None and found is None:
                buf = (buf + chunk)[-4096:]
                if until in buf:
                    found = time.monotonic() - t0
                    break
        return total, found

    try:
        read_for(warmup)  # start-up, first full paint, the world's first steps
        os.write(master, b"ww")
        read_for(0.5)
        os.write(master, b"q")  # turning: the whole arena keeps changing
        read_for(1.0)
        cpu0, t0 = ps.cpu_times(), time.monotonic()
        nbytes, _ = read_for(seconds)
        cpu1, t1 = ps.cpu_times(), time.monotonic()
        # Key to screen: w and s in turn move the forward setpoint between +0.60 and +0.40;
        # each press is timed until the HUD shows its value.
        latencies = []
        for key, shows in KEY_SHOWS * 4:
            read_for(0.3)
            os.write(master, key)
            _, latency = read_for(2.0, until=shows)
            latencies.append(latency if latency is not None else float("nan"))
        cpu = (cpu1.user - cpu0.user + cpu1.system - cpu0.system) / (t1 - t0)
        return {
            "bytes_per_s": nbytes / (t1 - t0),
            "cpu": cpu,
            "latency_s": float(np.median(latencies)),
            "latency_max_s": float(np.max(latencies)),
        }
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        os.close(master)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="timed blocks of 20 frames")
    parser.add_argument("--seconds", type=float, default=10.0, help="pty measuring window")
    parser.add_argument("--warmup", type=float, default=6.0)
    parser.add_argument("--skip-pty", action="store_true")
    parser.add_argument("--camera-only", action="store_true", help="section 3 alone")
    args = parser.parse_args()
    print(f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cpus")
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) at the start")
    if args.camera_only:
        camera_report(args)
        return
    print(
        "\narena frame, ms (median / best of blocks)   ours: text+colour   +all strips"
        "    widget frame       drawille    drawille/ours (median, best)  cells agree"
    )
    for label, agree, t in render_bench(args.repeats):
        (tm, tb), (sm, sb), (wm, wb), (dm, db) = (
            t[k] for k in ("text", "strips", "widget", "drawille")
        )
        print(
            f"  {label:40s} {tm * 1e3:6.3f} / {tb * 1e3:5.3f}  {sm * 1e3:6.3f} / {sb * 1e3:5.3f}"
            f"  {wm * 1e3:6.3f} / {wb * 1e3:5.3f}  {dm * 1e3:6.3f} / {db * 1e3:5.3f}"
            f"   {dm / tm:5.1f}x, {db / tb:5.1f}x  (strips {dm / sm:4.1f}x)   {agree:6.1%}"
        )
    if not args.skip_pty:
        traffic_bench(args.seconds, args.warmup)
    camera_report(args)


# The terminal sizes, frame rates and terminals of the traffic table.
TRAFFIC_RUNS = (
    (160, 50, 25, "utf-8, colour"),
    (160, 50, 30, "utf-8, colour"),
    (80, 24, 30, "utf-8, colour"),
    (80, 24, 30, "utf-8, colour, sync"),
    (80, 24, 30, "LC_ALL=C, NO_COLOR"),
)


def traffic_bench(seconds: float, warmup: float) -> None:
    """The terminal traffic table: bytes/s, CPU share and key-to-screen time per run."""
    print(
        "\nreal pty, trial driving and turning            bytes/s    CPU share"
        "   key->screen (median, max)"
    )
    for cols, rows, fps, terminal in TRAFFIC_RUNS:
        r = pty_bench(cols, rows, fps, seconds, warmup, terminal)
        print(
            f"  {cols}x{rows} at {fps} fps, {terminal:20s} {r['bytes_per_s'] / 1e3:7.1f} KB/s"
            f"  {r['cpu']:8.1%}   {r['latency_s'] * 1e3:6.0f} ms,"
            f" {r['latency_max_s'] * 1e3:4.0f} ms"
        )


# --- 3. the first-person camera ------------------------------------------------------------
CAMERA_FPS = DisplayConfig().camera_fps  # the camera's default rate


def camera_drive(n: int = 60) -> list[Snapshot]:
    """A drive at the world's 20 Hz: the participant turns while passing the program robot,
    which moves and turns its neck and eyes, so every frame differs."""
    out = []
    for k in range(n):
        t = k / 20
        a = 0.6 * t
        # Turning at 0.6 rad/s (a step of q or e) while edging forward: the walls' edges and the
        # robot sweep across the picture.
        human = RobotState(-1.8 + 0.3 * t, -0.4 + 0.1 * t, -0.9 + a, 0, 0, 0, 0, 0, 0, 1)
        robot = RobotState(
            1.0 + 0.2 * math.cos(a),
            0.3 * math.sin(a),
            math.pi + 0.3 * math.sin(0.5 * a),
            0,
            0,
            0,
            0.8 * math.sin(1.3 * a),
            0.5 * math.sin(2.1 * a),
            -0.5 * math.sin(1.7 * a),
            1.0,
        )
        out.append(Snapshot(k, t, human, robot, Sensors(*([0.0] * 10))))
    return out


def textual_bytes(frame: CellFrame, strips: dict, spans: list[tuple[int, int, int]]) -> int:
    """Bytes Textual writes to refresh `spans` of these strips: a cursor move per span, then
    each segment that overlaps it as SGR + text + reset (`ChopsUpdate`, `Strip.render_style`)."""
    from rich.color import ColorSystem
    from textual.strip import Strip

    total = 0
    for r, c0, c1 in spans:
        total += len(f"\x1b[{r + 1};{c0 + 1}H")
        x = 0
        for seg in strips[r]:
            end = x + len(seg.text)
            if end > c0 and x < c1:
                text = seg.text[max(c0, x) - x : min(c1, end) - x]
                style = seg.style
                out = (
                    text
                    if style is None
                    else Strip.render_style(style, text, ColorSystem.TRUECOLOR)
                )
                total += len(out.encode())
            x = end
    return total


def naive_repaint(image: np.ndarray) -> bytes:
    """Every cell with its full truecolor escape (fg = top pixel, bg = bottom), every frame."""
    top, bottom = image[0::2].tolist(), image[1::2].tolist()
    lines = []
    for y, (t_row, b_row) in enumerate(zip(top, bottom, strict=True)):
        cells = "".join(
            f"\x1b[38;2;{a[0]};{a[1]};{a[2]};48;2;{b[0]};{b[1]};{b[2]}m\u2580"
            for a, b in zip(t_row, b_row, strict=True)
        )
        lines.append(f"\x1b[{y + 1};1H{cells}\x1b[0m")
    return "".join(lines).encode()


def library_renderers(cols: int, rows: int) -> dict:
    """Image -> terminal text by each library weighed (None where it is not installed)."""
    import io

    from PIL import Image
    from rich.console import Console

    out: dict = {}

    def console_text(renderable) -> bytes:
        buf = io.StringIO()
        Console(file=buf, color_system="truecolor", width=cols, force_terminal=True).print(
            renderable
        )
        return buf.getvalue().encode()

    try:
        from chafa import Canvas, CanvasConfig, CanvasMode, PixelType, SymbolMap, SymbolTags

        def chafa_fn(tags):
            config = CanvasConfig()
            config.width, config.height = cols, rows
            config.canvas_mode = CanvasMode.CHAFA_CANVAS_MODE_TRUECOLOR
            symbols = SymbolMap()
            symbols.add_by_tags(tags)
            config.set_symbol_map(symbols)

            def run(image: np.ndarray) -> bytes:
                canvas = Canvas(config)
                h, w = image.shape[:2]
                canvas.draw_all_pixels(PixelType.CHAFA_PIXEL_RGB8, image.tobytes(), w, h, w * 3)
                return bytes(canvas.print())

            return run

        out["chafa.py, all symbols"] = chafa_fn(SymbolTags.CHAFA_SYMBOL_TAG_ALL)
        out["chafa.py, half blocks"] = chafa_fn(SymbolTags.CHAFA_SYMBOL_TAG_VHALF)
    except ImportError:
        out["chafa.py"] = None
    try:
        from rich_pixels import HalfcellRenderer, Pixels

        out["rich-pixels, half cells"] = lambda im: console_text(
            Pixels.from_image(Image.fromarray(im), renderer=HalfcellRenderer())
        )
    except ImportError:
        out["rich-pixels"] = None
    try:
        from textual_image.renderable import HalfcellImage

        out["textual-image, half cells"] = lambda im: console_text(
            HalfcellImage(Image.fromarray(im), width=cols, height=rows)
        )
    except ImportError:
        out["textual-image"] = None
    return out


def camera_bench(cols: int, rows: int, repeats: int) -> dict:
    """Per frame over the drive (median of `repeats` passes): camera image s, our frame s and
    bytes, naive s and bytes, and each library's s and bytes."""
    from sim.camera import HeadCamera

    drive = camera_drive()
    camera = HeadCamera()
    # Frames as the camera shows them: every world tick at the default 20 fps.
    shown = drive
    images = [camera.render(s, cols, 2 * rows) for s in shown]
    packer = CellPacker("truecolor")
    res: dict[str, list[float]] = {}

    def timed(name: str, fn, items) -> list:
        t0 = time.perf_counter()
        outs = [fn(x) for x in items]
        res.setdefault(name, []).append((time.perf_counter() - t0) / len(items))
        return outs

    our_bytes = naive_bytes = 0
    lib_bytes: dict[str, int] = {}
    libraries = {k: v for k, v in library_renderers(cols, rows).items() if v is not None}
    for _ in range(repeats):
        timed("image", lambda s: camera.render(s, cols, 2 * rows), shown)
        state: dict = {"prev": None, "bytes": 0, "strips": {}}
        builder = CellStrips("truecolor")

        def ours(image: np.ndarray, state=state, builder=builder) -> None:
            frame = packer.pack(image)
            spans = frame.changed_spans(state["prev"])
            state["prev"] = frame
            state["strips"].update(builder.rows(frame, sorted({r for r, _, _ in spans})))
            state["bytes"] += textual_bytes(frame, state["strips"], spans)

        timed("ours", ours, images)
        our_bytes = state["bytes"]
        naive_bytes = sum(len(b) for b in timed("naive", naive_repaint, images))
        for name, fn in libraries.items():
            lib_bytes[name] = sum(len(b) for b in timed(name, fn, images))
    camera.close()
    n = len(images)
    # The first frame is a full paint for everyone; the steady state is what the wire carries.
    return {
        "cost": {k: float(np.median(v)) for k, v in res.items()},
        "bytes": {"ours": our_bytes / n, "naive": naive_bytes / n}
        | {k: v / n for k, v in lib_bytes.items()},
        "missing": [k for k, v in library_renderers(cols, rows).items() if v is None],
    }


FIRST_PERSON_CONFIG = CONFIG + '[display]\nview = "first-person"\n'


def camera_rate(cols: int, rows: int, seconds: float) -> dict[str, float]:
    """The app in-process (Textual's headless driver, so no terminal output) with the real
    world on the real clock, in first-person view, driving and turning: camera frames per
    second the view actually drew and the process's CPU share over the window."""
    import asyncio

    from console.config import load_config
    from console.protocol import ExperimentProtocol
    from console.tui.app import create_app

    async def run() -> dict[str, float]:
        tmp = Path(tempfile.mkdtemp(prefix="hmhe-bench-"))
        (tmp / "c.toml").write_text(FIRST_PERSON_CONFIG)
        proto = ExperimentProtocol.create(tmp / "d", "B02", "hmhe", load_config(tmp / "c.toml"))
        app = create_app(data_dir=tmp / "d", protocol=proto)
        async with app.run_test(size=(cols, rows)) as pilot:
            await pilot.press("w", "w", "q")
            await asyncio.sleep(2.0)
            camera = app.screen.query_one("#camera")
            n0, c0, t0 = camera.frames_rendered, time.process_time(), time.monotonic()
            await asyncio.sleep(seconds)
            n1, c1, t1 = camera.frames_rendered, time.process_time(), time.monotonic()
        proto.close()
        return {"fps": (n1 - n0) / (t1 - t0), "cpu": (c1 - c0) / (t1 - t0)}

    return asyncio.run(run())


def camera_report(args: argparse.Namespace) -> None:
    print(
        f"\nfirst-person camera, per frame (median of {args.repeats} passes over 60 frames "
        f"of a drive); KB/s at {CAMERA_FPS:g} camera fps"
    )
    for term_cols, term_rows in ((80, 24), (160, 50)):
        cols, rows = term_cols - HUD_COLS, term_rows - FOOTER_ROWS
        r = camera_bench(cols, rows, args.repeats)
        cost, nbytes = r["cost"], r["bytes"]
        print(f"  {term_cols}x{term_rows} (camera {cols}x{rows} cells, {cols}x{2 * rows} px)")
        print(f"    camera image (TinyRenderer)     {cost['image'] * 1e3:7.3f} ms")
        print(
            f"    ours on top: cells+diff+strips  {cost['ours'] * 1e3:7.3f} ms"
            f"  {nbytes['ours'] / 1e3:7.2f} KB/frame  {nbytes['ours'] * CAMERA_FPS / 1e3:7.1f} KB/s"
        )
        print(
            f"    naive full repaint              {cost['naive'] * 1e3:7.3f} ms"
            f"  {nbytes['naive'] / 1e3:7.2f} KB/frame  {nbytes['naive'] * CAMERA_FPS / 1e3:7.1f}"
            f" KB/s   naive/ours bytes {nbytes['naive'] / max(nbytes['ours'], 1):5.1f}x"
        )
        for name in [k for k in cost if k not in ("image", "ours", "naive")]:
            print(
                f"    {name:31s} {cost[name] * 1e3:7.3f} ms  {nbytes[name] / 1e3:7.2f} KB/frame"
                f"  {nbytes[name] * CAMERA_FPS / 1e3:7.1f} KB/s   (whole frames)"
            )
        for name in r["missing"]:
            print(f"    {name}: not installed (pip install it to compare)")
    if args.skip_pty:
        return
    print("\nin-process (headless driver), real world and clock, first-person, driving and turning")
    for cols, rows in ((80, 24), (160, 50)):
        r = camera_rate(cols, rows, args.seconds)
        print(f"  {cols}x{rows}: camera {r['fps']:5.1f} frames/s drawn, CPU share {r['cpu']:6.1%}")
    print("\nreal pty, --view first-person, driving and turning   bytes/s    CPU share")
    for cols, rows in ((80, 24), (160, 50)):
        r = pty_bench(
            cols, rows, 25, args.seconds, args.warmup, "utf-8, colour", FIRST_PERSON_CONFIG
        )
        print(
            f"  {cols}x{rows} at 25 fps, camera {CAMERA_FPS:g} fps{'':12s}"
            f" {r['bytes_per_s'] / 1e3:7.1f} KB/s  {r['cpu']:8.1%}"
        )


if __name__ == "__main__":
    main()
