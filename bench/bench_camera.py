"""Benchmark of the first-person camera: for a drive that turns and moves past the program
robot (whose head and eyes turn), at the camera's size in an 80x24 and a 160x50 terminal, side by
side in one run: the camera image's own cost (`sim.camera.HeadCamera.render`, pybullet's
TinyRenderer: the floor), our frame on top of it (cells, the changed spans, the strips of
changed rows, and the bytes Textual writes for those spans), and a naive baseline that repaints
every cell with its full truecolor escape each frame; bytes per second at the camera's default
20 fps. Then the libraries weighed for it, each turning the same images into terminal text:
chafa.py (libchafa, its full symbol set and half blocks only), rich-pixels (half cells) and
textual-image (its half-cell fallback); each gives a whole frame of escapes, never a diff. Then
the app in-process (Textual's headless driver) and `hmhe-console run --view first-person` in a
real pty at 80x24 and 160x50, driving and turning: frames drawn, bytes/s and CPU share.

    .venv/bin/python bench/bench_camera.py              # about five minutes on a busy machine
    .venv/bin/python bench/bench_camera.py --skip-pty   # the per-frame costs only
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np
from render_pty import CONFIG, FOOTER_ROWS, HUD_COLS, print_machine, pty_bench

from console.display import DisplayConfig
from console.render.camera_cells import CellFrame, CellPacker
from console.tui.widgets.first_person_view import CellStrips
from sim.types import RobotState, Sensors, Snapshot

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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="passes over the drive")
    parser.add_argument("--seconds", type=float, default=10.0, help="pty measuring window")
    parser.add_argument("--warmup", type=float, default=6.0)
    parser.add_argument("--skip-pty", action="store_true", help="the per-frame costs only")
    args = parser.parse_args()
    print_machine()
    camera_report(args)


if __name__ == "__main__":
    main()
