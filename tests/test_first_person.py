"""The first-person camera: the image (sim.camera), its cells (camera_cells), the view's config,
and that the view never changes the experiment."""

from __future__ import annotations

import math
import random
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from tui_helpers import advance_frames, short_protocol, sync

from console.config import ConfigError, load_config
from console.render.camera_cells import GLYPHS, NO_COLOUR, RAMP, CellPacker, mode_for
from console.render.terminal_caps import TerminalCaps
from console.run.clocks import FakeClock
from console.tui.app import create_app
from sim import World, WorldConfig, genome_of
from sim.camera import BEAM_RGB, BODY_RGB, HEAD_RGB, RIPPLE_RGB, CameraOptions, HeadCamera
from sim.types import HumanCommand, RobotState, Sensors, Snapshot


def pose(hx=-0.3, hy=0.0, hyaw=0.0, rx=1.0, ry=0.0, ryaw=math.pi, neck=0.0, el=0.0, er=0.0):
    human = RobotState(hx, hy, hyaw, 0, 0, 0, 0, 0, 0, 1.0)
    robot = RobotState(rx, ry, ryaw, 0, 0, 0, neck, el, er, 1.0)
    return Snapshot(0, 0.0, human, robot, Sensors(*([0.0] * 10)))


@pytest.fixture(scope="module")
def camera():
    with HeadCamera() as cam:
        yield cam


def near(image: np.ndarray, rgb, tol: float = 0.25) -> np.ndarray:
    """Pixels whose colour is a shade of `rgb` (its direction in RGB, any brightness)."""
    ref = np.asarray(rgb) / np.linalg.norm(rgb)
    px = image.reshape(-1, 3).astype(float) + 1e-6
    cos = px @ ref / np.linalg.norm(px, axis=1)
    return (cos > 1 - tol * 0.1) & (px.sum(1) > 60)


# --- the image -------------------------------------------------------------------------------
def test_the_robot_facing_the_camera_shows_body_head_and_eyes(camera) -> None:
    image = camera.render(pose(), 51, 46)
    assert image.shape == (46, 51, 3) and image.dtype == np.uint8
    body, head = near(image, BODY_RGB).sum(), near(image, HEAD_RGB).sum()
    white = (image.reshape(-1, 3).min(1) > 200).sum()
    assert body > 200 and head > 20 and white >= 2, (body, head, white)
    # Looking away from it, none of its colours.
    away = camera.render(pose(hyaw=math.pi), 51, 46)
    assert near(away, BODY_RGB).sum() == 0 and near(away, HEAD_RGB).sum() == 0


def test_neck_and_eye_turns_change_the_picture(camera) -> None:
    still = camera.render(pose(), 51, 46)
    neck = camera.render(pose(neck=0.8), 51, 46)
    eyes = camera.render(pose(el=0.6, er=-0.6), 51, 46)
    changed = lambda a, b: int((a != b).any(axis=2).sum())  # noqa: E731
    assert changed(still, neck) > 10
    assert changed(still, eyes) > 2
    # A turned neck moves the head's pixels sideways: their mean column shifts.
    cols = lambda im: np.nonzero(near(im, HEAD_RGB).reshape(46, 51))[1].mean()  # noqa: E731
    assert abs(cols(neck) - cols(still)) > 1.0


def test_beam_ripples_and_grid_are_drawn(camera) -> None:
    base = camera.render(pose(), 51, 46)
    beam = camera.render(pose(), 51, 46, beam=True)
    assert near(beam, BEAM_RGB).sum() > near(base, BEAM_RGB).sum() + 3
    rings = camera.render(pose(), 51, 46, ripple_radii=(1.6,))
    assert near(rings, RIPPLE_RGB).sum() > near(base, RIPPLE_RGB).sum() + 5
    # The beam is put away again.
    assert np.array_equal(camera.render(pose(), 51, 46), base)
    with HeadCamera(options=CameraOptions(grid=True)) as gridded:
        assert (gridded.render(pose(), 51, 46) != base).any(axis=2).sum() > 20


def test_rendering_touches_no_world_and_draws_no_random_numbers() -> None:
    genome = genome_of({("neck", "vehicle_x"): 0.8, ("vehicle_x", "sonar_front"): -0.6})
    command = HumanCommand(vx=0.5, yaw_rate=0.4, sound=True)

    def run(with_camera: bool) -> list[Snapshot]:
        with World(WorldConfig(), seed=3) as world:
            snaps = [world.reset(genome)]
            cam = HeadCamera(world.config) if with_camera else None
            for _ in range(40):
                snaps.append(world.step(command))
                if cam is not None:
                    state = (np.random.get_state()[1].copy(), random.getstate())
                    cam.render(snaps[-1], 51, 46, beam=True, ripple_radii=(1.0,))
                    assert np.array_equal(np.random.get_state()[1], state[0])
                    assert random.getstate() == state[1]
            if cam is not None:
                cam.close()
            return snaps

    assert run(True) == run(False)


# --- the cells --------------------------------------------------------------------------------
def test_mode_follows_the_terminal_rule() -> None:
    assert mode_for("unicode", "truecolor") == "truecolor"
    assert mode_for("unicode", "256") == "256"
    assert mode_for("unicode", "16") == "256"
    assert mode_for("unicode", "none") == "ramp"
    assert mode_for("ascii", "truecolor") == "ramp"
    ascii_colour = CellPacker.for_terminal("ascii", "256")
    assert (ascii_colour.mode, ascii_colour.ramp_colour) == ("ramp", "256")
    assert CellPacker.for_terminal("unicode", "none").ramp_colour == "none"


def test_half_blocks_quantise_and_blank_equal_pairs() -> None:
    image = np.zeros((4, 2, 3), dtype=np.uint8)
    image[0, 0] = (200, 10, 10)  # top red, bottom black: a half block
    image[2:, 1] = (90, 90, 90)  # both grey: a space on grey
    frame = CellPacker("truecolor").pack(image)
    assert GLYPHS[frame.glyph[0, 0]] == "\u2580"
    assert frame.fg[0, 0] == (0xCC << 16) | (0x0C << 8) | 0x0C  # 32 levels: bucket centres
    assert GLYPHS[frame.glyph[1, 1]] == " " and frame.fg[1, 1] == NO_COLOUR
    assert frame.bg[1, 1] == 0x5C5C5C
    # A wobble within a quantisation step repaints nothing; a real change repaints its cell.
    wobble = image.copy()
    wobble[3, 1] = (93, 91, 89)
    assert CellPacker("truecolor").pack(wobble).changed_spans(frame) == []
    moved = image.copy()
    moved[1, 1] = (250, 250, 250)
    assert CellPacker("truecolor").pack(moved).changed_spans(frame) == [(0, 1, 2)]


def test_256_colours_use_the_cube_and_the_greys() -> None:
    image = np.array([[[255, 0, 0], [120, 120, 120]], [[255, 0, 0], [120, 120, 120]]], np.uint8)
    frame = CellPacker("256").pack(image)
    assert frame.bg[0, 0] == 196  # pure red in the cube
    assert 232 <= frame.bg[0, 1] <= 255  # mid grey from the 24 greys


def test_luminance_ramp_runs_dark_to_light() -> None:
    levels = np.linspace(0, 255, 10).astype(np.uint8)
    image = np.repeat(np.repeat(levels[None, :, None], 2, axis=0), 3, axis=2)
    frame = CellPacker("ramp").pack(image)
    text = "".join(GLYPHS[g] for g in frame.glyph[0])
    assert text[0] == " " and text[-1] == "@" and set(text) <= set(RAMP)
    assert (frame.fg == NO_COLOUR).all() and (frame.bg == NO_COLOUR).all()


def test_changed_spans_join_close_runs() -> None:
    a = CellPacker("truecolor").pack(np.zeros((2, 20, 3), np.uint8))
    image = np.zeros((2, 20, 3), np.uint8)
    image[0, [2, 4, 15]] = 255
    b = CellPacker("truecolor").pack(image)
    assert b.changed_spans(a, gap=4) == [(0, 2, 5), (0, 15, 16)]
    assert b.changed_spans(None)[0] == (0, 0, 20)


# --- the config -------------------------------------------------------------------------------
def test_display_section_defaults_validates_and_is_stored(tmp_path: Path) -> None:
    config = load_config(None)
    assert config.display.view == "top-down" and config.display.floor_grid is False
    assert config.to_dict()["display"]["fov_deg"] == 70.0
    with pytest.raises(ConfigError, match=r"display\.view: must be one of"):
        load_config(None, {"display.view": "3d"})
    with pytest.raises(ConfigError, match=r"display\.fov_deg"):
        load_config(None, {"display.fov_deg": 5})
    with pytest.raises(ConfigError, match=r"display\.grid: unknown key"):
        load_config(None, {"display.grid": True})
    proto = short_protocol(tmp_path / "data", FakeClock(), **{"display.view": "split"})
    assert proto.meta["config"]["display"]["view"] == "split"
    proto.close()


# --- the view never changes the experiment ----------------------------------------------------
async def _play(data: Path, view: str, size: tuple[int, int]) -> Path:
    clock = FakeClock(10.0)
    proto = short_protocol(data, clock, **{"display.view": view})
    caps = TerminalCaps("unicode", "truecolor")
    app = create_app(data_dir=data, protocol=proto, clock=clock, transition_s=0.1, caps=caps)
    async with app.run_test(size=size) as pilot:
        await pilot.press("space")  # the ready screen before the session's first trial
        for i, key in enumerate(("w", "w", "q", "f", "c", None, "enter", "6", "enter")):
            advance_frames(app, clock, 0.6)
            await pilot.pause()
            if i == 2:  # mid-trial: the camera has been drawing (or is absent in top-down)
                cameras = app.screen.query("#camera")
                assert (len(cameras) == 0) == (view == "top-down")
                assert view == "top-down" or cameras.first().frames_rendered >= 20
            if key is not None:
                await pilot.press(key)
        session = proto.session_dir
        proto.close()
    return session


TABLES = ("trials", "individuals", "generations", "telemetry", "events")


@sync
async def test_tables_are_identical_whichever_view(tmp_path: Path) -> None:
    """The real world, stepped by the app, gives the same tables in every view."""
    sessions = {
        view: await _play(tmp_path / view, view, size)
        for view, size in (("top-down", (80, 24)), ("first-person", (80, 24)), ("split", (160, 50)))
    }
    base = sessions["top-down"]
    compared = 0
    for view in ("first-person", "split"):
        for name in TABLES:
            a, b = base / f"{name}.parquet", sessions[view] / f"{name}.parquet"
            if not a.exists():
                assert not b.exists()
                continue
            pd.testing.assert_frame_equal(pd.read_parquet(a), pd.read_parquet(b))
            compared += 1
    assert compared >= 4


def test_view_option_on_run_and_demo() -> None:
    from console.cli import build_parser, main
    from console.display import view_override

    for command in ("run", "demo"):
        parser = build_parser(only=command)
        extra = ["--participant", "P01", "--condition", "hmhe"] if command == "run" else []
        args = parser.parse_args([command, *extra, "--view", "split"])
        assert args.view == "split"
        assert parser.parse_args([command, *extra]).view is None
    assert view_override(None) == {} and view_override("first-person") == {
        "display.view": "first-person"
    }
    assert main(["demo", "--view", "3d"]) == 2  # one line, no traceback


def test_contact_frames_the_picture_in_red_while_it_lingers() -> None:
    from dataclasses import replace

    from console.display import DisplayConfig
    from console.tui.widgets.first_person_view import CONTACT_RGB, FirstPersonView
    from sim.types import Events

    view = FirstPersonView(WorldConfig(), DisplayConfig(view="first-person"), TerminalCaps())
    try:
        touch = replace(pose(), t=1.0, events=Events(contact=True))
        view.observe(touch)
        framed = view.image(51, 23)
        assert (framed[0] == CONTACT_RGB).all() and (framed[:, -1] == CONTACT_RGB).all()
        view.observe(replace(pose(), t=1.0 + view.effects.flash_s + 0.05))
        plain = view.image(51, 23)
        assert not (plain[0] == CONTACT_RGB).all(axis=1).any()
    finally:
        view.on_unmount()
