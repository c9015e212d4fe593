"""The participant's own camera: what their robot's head sees, rendered by pybullet's TinyRenderer.

In the paper "the vision captured by the camera of the human-controlled robot was displayed":
`HeadCamera` gives that image for any `Snapshot`, as an (height, width, 3) uint8 RGB array.

It renders a scene of its own, in a pybullet DIRECT client it owns, never the `World`'s: each
frame the program robot's pose, neck and eye angles are copied from the snapshot (joint resets
in that client only) and `getCameraImage` is called with `ER_TINY_RENDERER`, the client id
always passed. So rendering cannot step, touch or reorder anything in the physics, draws no
random numbers, and works from recorded snapshots as well as live ones (tests draw it from a
kinematic stand-in). The scene is built from the same `WorldConfig` and the same robot URDF as
the physics (`sim.robot.robot_urdf`, with `<visual>` elements added), so the program robot is
where and as large as the physics says.

What the scene holds, and why:
- The arena as plain as the paper's (no objects, no textures): a floor and four walls in two
  greys, told apart by the light alone (a directional light from above one corner shades each
  wall face differently); above the walls, a dark background.
- The program robot: body, head and two eyes in distinct colours (amber, blue, white with a
  dark lens ring) so that its neck and eye turns read at 50x46 pixels. The eyes are drawn as
  short lenses along their gaze axes, larger than a real camera's: a turned eye shows its side.
- The participant's own robot is not in the scene: the camera sits at the front of its head.
- Overlays for what the participant does (the same cues as the top-down view): the charging
  gun's beam as a thin green rod along the body axis, rendered with depth like any object; sound
  ripples as magenta rings on the floor around the participant's robot; an optional faint floor
  grid, 1 m, for one's own motion (off by default). Rings and grid are painted on the floor's
  pixels from the floor's coordinates (one ray-plane intersection per pixel, worked out once per
  image size), not as geometry, because lines a few centimetres wide alias into dots at this
  resolution while a painted band keeps its width in pixels.

The camera looks along the participant robot's heading, `pitch_deg` below the horizontal (a
level camera at head height spends the top half of the image above the walls), with a
horizontal field of view of `fov_deg`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sim.arena import wall_boxes
from sim.bullet import OwnedClient
from sim.bullet import pybullet as p
from sim.config import WorldConfig
from sim.robot import ALL_JOINTS, RobotGeometry, load_robot
from sim.types import Snapshot

# Colours (0..1 RGB), chosen apart in hue and in lightness, so they also separate in the
# 256-colour cube and, as luminance, on a monochrome ramp.
FLOOR_RGB = (0.34, 0.36, 0.38)
WALL_RGB = (0.80, 0.80, 0.78)
SKY_RGB = (0.08, 0.09, 0.12)
BODY_RGB = (0.93, 0.62, 0.15)  # amber, as the top-down view's robot
HEAD_RGB = (0.20, 0.42, 0.90)
EYE_RGB = (0.97, 0.97, 0.97)
LENS_RGB = (0.05, 0.05, 0.08)
BEAM_RGB = (0.25, 0.95, 0.35)
RIPPLE_RGB = np.array([1.0, 0.55, 1.0])
GRID_DARKEN = 0.88  # the grid's lines: the floor's colour times this

_LIGHT = dict(
    lightDirection=(-0.55, 0.35, 1.0),
    lightColor=(1.0, 1.0, 1.0),
    lightAmbientCoeff=0.55,
    lightDiffuseCoeff=0.5,
    lightSpecularCoeff=0.0,
)
_RIPPLE_WIDTH_M = 0.12
_GRID_SPACING_M = 1.0


@dataclass(frozen=True)
class CameraOptions:
    """How the camera sees. fov_deg: horizontal field of view. pitch_deg: how far below the
    horizontal it looks. grid: the faint 1 m floor grid. near_m: nearest distance drawn.
    (`console.display.DisplayConfig` checks the ranges a session may use.)"""

    fov_deg: float = 70.0
    pitch_deg: float = 20.0
    grid: bool = False
    near_m: float = 0.05


def _visual(
    geometry: str, name: str, rgb: Sequence[float], xyz: str = "0 0 0", rpy: str = "0 0 0"
) -> str:
    r, g, b = rgb
    return (
        f'<visual><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{geometry}</geometry>'
        f'<material name="{name}"><color rgba="{r} {g} {b} 1"/></material></visual>'
    )


def robot_visuals(geometry: RobotGeometry) -> dict[str, str]:
    """`<visual>` elements for the program robot's body, head and eyes (`robot_urdf` visuals)."""
    g = geometry
    hx, hy, hz = g.head_size
    # An eye: a lens along its gaze axis, reaching past the head's face; a dark ring at its tip.
    radius = min(0.45 * g.eye_spacing, 0.3 * hz)
    face = 0.5 * hx - g.eye_forward  # from the eye's pivot to the head's face
    length = face + 1.4 * radius
    lens = f'<cylinder radius="{radius:.4f}" length="{length:.4f}"/>'
    ring = f'<cylinder radius="{0.6 * radius:.4f}" length="0.012"/>'
    eye = _visual(lens, "eye", EYE_RGB, xyz=f"{0.5 * length:.4f} 0 0", rpy="0 1.5707963 0")
    eye += _visual(ring, "lens", LENS_RGB, xyz=f"{length + 0.004:.4f} 0 0", rpy="0 1.5707963 0")
    return {
        "body": _visual(
            f'<box size="{g.length:.4f} {g.width:.4f} {g.body_height:.4f}"/>',
            "body",
            BODY_RGB,
            xyz=f"0 0 {g.body_centre_z:.4f}",
        ),
        "head": _visual(
            f'<box size="{hx:.4f} {hy:.4f} {hz:.4f}"/>', "head", HEAD_RGB, xyz=f"0 0 {0.5 * hz:.4f}"
        ),
        "eye_left": eye,
        "eye_right": eye,
    }


class HeadCamera(OwnedClient):
    """`HeadCamera(world_config, options)`; `render(snapshot, width, height, ...)`; `close()`."""

    _what = "the camera"

    def __init__(self, config: WorldConfig | None = None, options: CameraOptions | None = None):
        self.config = config if config is not None else WorldConfig()
        self.options = options if options is not None else CameraOptions()
        self.geometry = RobotGeometry.from_config(self.config)
        g = self.geometry
        self.height_m = g.body_bottom + g.body_height + 0.6 * g.head_size[2]  # eye height
        self.forward_m = 0.5 * g.head_size[0]  # the head's face, from the body's centre
        self._client: int | None = p.connect(p.DIRECT)
        self._build()
        self._size: tuple[int, int] | None = None

    def _build(self) -> None:
        c, cfg = self.client, self.config
        box = p.GEOM_BOX
        # The floor: a slab under z = 0 a little larger than the walls' outline.
        half = (0.5 * cfg.arena_length + 2.0, 0.5 * cfg.arena_width + 2.0, 0.01)
        shape = p.createVisualShape(
            box, halfExtents=half, rgbaColor=(*FLOOR_RGB, 1.0), physicsClientId=c
        )
        self.floor_id = p.createMultiBody(
            0.0, -1, shape, basePosition=(0.0, 0.0, -0.01), physicsClientId=c
        )
        h = cfg.wall_height
        for cx, cy, ex, ey in wall_boxes(cfg).tolist():
            shape = p.createVisualShape(
                box, halfExtents=(ex, ey, 0.5 * h), rgbaColor=(*WALL_RGB, 1.0), physicsClientId=c
            )
            p.createMultiBody(0.0, -1, shape, basePosition=(cx, cy, 0.5 * h), physicsClientId=c)
        self.robot_id = load_robot(cfg, c, head=True, visuals=robot_visuals(self.geometry))
        shape = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=0.015,
            length=cfg.charge_range,
            rgbaColor=(*BEAM_RGB, 1.0),
            physicsClientId=c,
        )
        self.beam_id = p.createMultiBody(
            0.0, -1, shape, basePosition=(0, 0, -50), physicsClientId=c
        )
        self._beam_shown = False

    def _prepare(self, width: int, height: int) -> None:
        """What the image size alone decides: projection, and each pixel's floor point in the
        camera's own level frame (forward, left), or NaN where its ray misses the floor."""
        o = self.options
        aspect = width / height
        tan_h = math.tan(math.radians(o.fov_deg) / 2)
        tan_v = tan_h / aspect
        fov_v = math.degrees(2 * math.atan(tan_v))
        far = math.hypot(self.config.arena_length, self.config.arena_width) + 4.0
        self._proj = p.computeProjectionMatrixFOV(fov_v, aspect, o.near_m, far)
        # Pixel centres as rays in the camera frame (x forward, y left, z up), then pitched.
        u = (2 * (np.arange(width) + 0.5) / width - 1) * tan_h  # right positive
        v = (1 - 2 * (np.arange(height) + 0.5) / height) * tan_v  # up positive
        uu, vv = np.meshgrid(u, v)
        pitch = math.radians(o.pitch_deg)
        cp, sp = math.cos(pitch), math.sin(pitch)
        # The camera's axes: forward (cos, 0, -sin), up (sin, 0, cos) in its level frame.
        fwd = cp + vv * sp
        up = vv * cp - sp
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(up < 0, self.height_m / -up, np.nan)
        self._floor_fwd = t * fwd
        self._floor_left = t * -uu
        self._size = (width, height)

    def _pose(self, snapshot: Snapshot) -> tuple[list[float], list[float], float, float]:
        h = snapshot.human
        c, s = math.cos(h.yaw), math.sin(h.yaw)
        eye = [h.x + self.forward_m * c, h.y + self.forward_m * s, self.height_m]
        pitch = math.radians(self.options.pitch_deg)
        level = math.cos(pitch)
        target = [eye[0] + c * level, eye[1] + s * level, eye[2] - math.sin(pitch)]
        return eye, target, c, s

    def render(
        self,
        snapshot: Snapshot,
        width: int,
        height: int,
        *,
        beam: bool = False,
        ripple_radii: Sequence[float] = (),
    ) -> np.ndarray:
        """The camera image at `snapshot`, (height, width, 3) uint8 RGB. `beam`: show the
        charging gun's beam; `ripple_radii`: sound rings around the participant's robot (m)."""
        c = self.client
        if self._size != (width, height):
            self._prepare(width, height)
        r = snapshot.robot
        for joint, value in zip(
            ALL_JOINTS, (r.x, r.y, r.yaw, r.neck, r.eye_left, r.eye_right), strict=True
        ):
            p.resetJointState(self.robot_id, joint, value, 0.0, physicsClientId=c)
        eye, target, cy, sy = self._pose(snapshot)
        self._place_beam(beam, snapshot, cy, sy)
        view = p.computeViewMatrix(eye, target, (0.0, 0.0, 1.0), physicsClientId=c)
        _, _, rgba, _, seg = p.getCameraImage(
            width,
            height,
            view,
            self._proj,
            renderer=p.ER_TINY_RENDERER,
            physicsClientId=c,
            **_LIGHT,
        )
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
        seg = np.asarray(seg).reshape(height, width)
        image = rgba[:, :, :3].copy()
        image[seg < 0] = np.round(np.array(SKY_RGB) * 255).astype(np.uint8)
        if ripple_radii or self.options.grid:
            self._paint_floor(image, seg == self.floor_id, snapshot, cy, sy, ripple_radii)
        return image

    def _place_beam(self, beam: bool, snapshot: Snapshot, c: float, s: float) -> None:
        if not beam and not self._beam_shown:
            return
        h = snapshot.human
        if beam:
            mid = 0.5 * self.geometry.length + 0.5 * self.config.charge_range
            pos = (h.x + mid * c, h.y + mid * s, 0.55 * self.height_m)
            orn = p.getQuaternionFromEuler((0.0, math.pi / 2, h.yaw))
        else:
            pos, orn = (0.0, 0.0, -50.0), (0.0, 0.0, 0.0, 1.0)
        p.resetBasePositionAndOrientation(self.beam_id, pos, orn, physicsClientId=self.client)
        self._beam_shown = beam

    def _paint_floor(
        self,
        image: np.ndarray,
        floor: np.ndarray,
        snapshot: Snapshot,
        c: float,
        s: float,
        ripple_radii: Sequence[float],
    ) -> None:
        fwd, left = self._floor_fwd[floor], self._floor_left[floor]
        colours = image[floor].astype(np.float32)
        if self.options.grid:
            eye_x = snapshot.human.x + self.forward_m * c
            eye_y = snapshot.human.y + self.forward_m * s
            wx = eye_x + fwd * c - left * s
            wy = eye_y + fwd * s + left * c
            # Lines a constant few centimetres wide, thinning with distance as lines do.
            near_x = np.abs((wx / _GRID_SPACING_M + 0.5) % 1.0 - 0.5) * _GRID_SPACING_M
            near_y = np.abs((wy / _GRID_SPACING_M + 0.5) % 1.0 - 0.5) * _GRID_SPACING_M
            on = np.minimum(near_x, near_y) < 0.015 + 0.008 * np.hypot(fwd, left)
            colours[on] *= GRID_DARKEN
        if ripple_radii:
            # Distance from the participant robot's centre, in the camera's level frame.
            dist = np.hypot(fwd + self.forward_m, left)
            ring = np.zeros(dist.shape, dtype=bool)
            for radius in ripple_radii:
                ring |= np.abs(dist - radius) < 0.5 * _RIPPLE_WIDTH_M + 0.01 * dist
            colours[ring] = 0.35 * colours[ring] + 0.65 * RIPPLE_RGB * 255
        image[floor] = np.clip(colours, 0, 255).astype(np.uint8)
