"""A domain-randomised, labelled litter training set from the simulator.

Each shipped (or YAML) world gives its base geometry (walls, shelves, pillars, painted lines),
compiled once into a MuJoCo model together with a floor plane carrying a fixed-size texture, a
pool of litter geoms (cylinders, boxes, ellipsoids), a pool of distractor geoms (table and
chair legs, bins, cardboard boxes, cables, shoes, a wall with its skirting, a floor mat, a
shelf base), four lights and a few print textures. Per image nothing is compiled: the floor
texture's pixels are regenerated (:mod:`floorsight.sim.textures`) and uploaded, the pool geoms
are moved, resized, recoloured and given materials (unused ones parked far below the floor),
the lights, materials and camera are changed, and one colour + segmentation render gives the
image and the per-pixel geom ids. The ids become instance masks and tight boxes of the litter
that is visible enough; post-processing (blur, noise, exposure, white balance, saturation,
CLAHE, JPEG) makes the picture look like a camera's.

Everything comes from ``numpy.random.default_rng([seed, index])``: image ``index`` is the same
whatever else is made, in whatever order.

Example:
    >>> maker = DatasetMaker(["coloured_pillars"], size=(96, 72), seed=0, texture_size=128)
    >>> s = maker.sample(0)
    >>> s.bgr.shape, s.mask.dtype, int(s.mask.max()) == len(s.boxes)
    ((72, 96, 3), dtype('uint16'), True)
    >>> all(item.label is None or s.boxes[item.label] == tight_box(s.mask == item.label + 1)
    ...     for item in s.items)
    True
    >>> maker.close()
"""

from __future__ import annotations

import math
import os
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from floorsight.atomic import (
    ensure_folder,
    write_bytes_atomic,
    write_json_atomic,
    write_text_atomic,
)
from floorsight.checks import check_seed
from floorsight.errors import ConfigError, InvalidParameterError
from floorsight.geometry.transform import R_LINK_OPTICAL, rpy_to_matrix
from floorsight.io.images import write_image
from floorsight.robots import robot_profile
from floorsight.sim.render import RgbdRenderer
from floorsight.sim.scene import GROUP_FLOOR, GROUP_GARBAGE, GROUP_OBSTACLE, build_scene
from floorsight.sim.textures import FloorTexture, floor_texture, print_texture, random_floor_kind
from floorsight.sim.world import Floor, World, load_world
from floorsight.types import CameraInfo

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco

DEFAULT_SIZE = (416, 312)
MAX_IMAGES = 100_000
MIN_SIDE = 32
MAX_SIDE = 4096
TEXTURE_SIZE = 1024
PRINT_SIZE = 256
N_LIGHTS = 4
N_PRINTS = 4
#: Where unused pool geoms wait: far below the floor and beyond the far clipping plane.
PARKED_Z = -1000.0
#: Labelled when this many pixels are visible at 416 x 312 (scaled with the image area) …
MIN_PIXELS_416 = 25
#: … and at least this fraction of the item's silhouette inside the image is visible.
MIN_VISIBLE_FRACTION = 0.2
JPEG_QUALITY = 95
#: The litter pool (geoms of each shape) and the distractor pool.
LITTER_POOL = {"cylinder": 24, "box": 14, "ellipsoid": 10}
DISTRACTOR_POOL = {"cylinder": 12, "box": 10, "ellipsoid": 2}
_MJ_TYPE = {"cylinder": "cylinder", "box": "box", "ellipsoid": "ellipsoid"}
# The largest size (MuJoCo size triple) each pool shape is compiled with.
_MAX_SIZE = {"cylinder": (0.3, 2.0, 0.0), "box": (4.5, 0.8, 1.3), "ellipsoid": (0.2, 0.12, 0.08)}


# -- litter -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LitterKind:
    """One kind of litter: its shape and real size, how it lies, how often it is drawn.

    ``size`` holds half sizes at scale 1: cylinder (radius, half length), box (half x, y,
    z), ellipsoid (radii x, y, z).
    """

    shape: str
    size: tuple[float, ...]
    poses: tuple[str, ...]
    weight: float
    looks: dict[str, float]
    neck: bool = False


_BRIGHT = {"bright": 0.45, "white": 0.12, "black": 0.1, "floor_like": 0.08, "print": 0.25}
LITTER_KINDS: dict[str, LitterKind] = {
    "can": LitterKind("cylinder", (0.033, 0.06), ("upright", "lying", "lying"), 1.4,
                      {"metallic": 0.3, "bright": 0.25, "print": 0.3, "black": 0.05,
                       "white": 0.05, "floor_like": 0.05}),
    "bottle": LitterKind("cylinder", (0.034, 0.1), ("lying", "lying", "upright"), 1.2,
                         {"transparent": 0.35, "bright": 0.25, "print": 0.2, "white": 0.1,
                          "black": 0.05, "floor_like": 0.05}, neck=True),
    "cup": LitterKind("cylinder", (0.04, 0.047), ("upright", "lying"), 0.8,
                      {"white": 0.35, "bright": 0.3, "print": 0.2, "transparent": 0.1,
                       "floor_like": 0.05}),
    "cap": LitterKind("cylinder", (0.015, 0.007), ("upright",), 0.4,
                      {"bright": 0.6, "white": 0.15, "black": 0.1, "metallic": 0.15}),
    "cigarette": LitterKind("cylinder", (0.0045, 0.016), ("lying",), 0.2,
                            {"white": 0.6, "kraft": 0.4}),
    "paper_crumpled": LitterKind("ellipsoid", (0.035, 0.03, 0.026), ("rest",), 1.2,
                                 {"white": 0.4, "print": 0.3, "kraft": 0.15, "bright": 0.1,
                                  "floor_like": 0.05}),
    "bag": LitterKind("ellipsoid", (0.13, 0.09, 0.018), ("flat",), 0.7,
                      {"bright": 0.3, "white": 0.25, "black": 0.15, "transparent": 0.15,
                       "print": 0.15}),
    "peel": LitterKind("ellipsoid", (0.06, 0.022, 0.01), ("flat",), 0.4,
                       {"peel": 0.8, "kraft": 0.2}),
    "paper_flat": LitterKind("box", (0.1, 0.07, 0.001), ("flat",), 0.9,
                             {"white": 0.45, "print": 0.35, "kraft": 0.1, "floor_like": 0.1}),
    "receipt": LitterKind("box", (0.035, 0.09, 0.001), ("flat",), 0.4,
                          {"white": 0.8, "print": 0.2}),
    "wrapper": LitterKind("box", (0.06, 0.035, 0.002), ("flat",), 1.0,
                          {"print": 0.4, "metallic": 0.25, "bright": 0.3, "black": 0.05}),
    "packet": LitterKind("box", (0.05, 0.035, 0.012), ("flat", "tilted"), 0.8, _BRIGHT),
    "carton": LitterKind("box", (0.035, 0.035, 0.09), ("lying", "upright"), 0.5,
                         {"print": 0.5, "white": 0.25, "bright": 0.25}),
}


@dataclass
class ItemTruth:
    """One placed litter item and what the camera saw of it.

    Attributes:
        kind: a :data:`LITTER_KINDS` name.
        pose: ``upright``, ``lying``, ``flat``, ``tilted`` or ``rest``.
        centre: its centre in the world (m).
        geoms: the MuJoCo geom ids it is made of.
        look: how it is coloured (``bright``, ``metallic``, ``print`` …).
        scale: its size relative to the real thing's (0.5 to 1.5).
        visible_px: its visible pixels.
        visible_fraction: visible pixels over the pixels of its silhouette inside the image
            (as if nothing hid it; 1 when it cannot be computed, e.g. partly behind the
            camera).
        label: its line in the label file (0-based), or None when not labelled.
    """

    kind: str
    pose: str
    centre: tuple[float, float, float]
    geoms: tuple[int, ...]
    look: str
    scale: float
    visible_px: int = 0
    visible_fraction: float = 0.0
    label: int | None = None


@dataclass
class Sample:
    """One generated image with its labels and the simulator's truth.

    Attributes:
        index: the image's number.
        world: the world's name.
        bgr: the post-processed image (BGR uint8).
        mask: uint16 instance mask, k for the k-th box's pixels (1-based), 0 elsewhere.
        boxes: tight pixel boxes ``(x, y, w, h)`` of the labelled items, in label order.
        items: every placed item (labelled or not).
        camera: the camera model (pinhole, no distortion).
        T_world_camera: 4 x 4 transform from the optical frame (x right, y down, z ahead)
            into the world.
        geom_ids: the per-pixel MuJoCo geom ids of the render (-1 for none).
        params: the randomised parameters, JSON-friendly (as in ``dataset.json``).
    """

    index: int
    world: str
    bgr: np.ndarray
    mask: np.ndarray
    boxes: list[tuple[int, int, int, int]]
    items: list[ItemTruth]
    camera: CameraInfo
    T_world_camera: np.ndarray
    geom_ids: np.ndarray
    params: dict[str, object] = field(default_factory=dict)


def tight_box(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    """The tight box ``(x, y, w, h)`` of a boolean mask's pixels, or None when it has none.

    Example:
        >>> m = np.zeros((5, 6), bool); m[1:3, 2:5] = True
        >>> tight_box(m)
        (2, 1, 3, 2)
    """
    ys = np.flatnonzero(mask.any(axis=1))
    if ys.size == 0:
        return None
    xs = np.flatnonzero(mask.any(axis=0))
    return int(xs[0]), int(ys[0]), int(xs[-1] - xs[0] + 1), int(ys[-1] - ys[0] + 1)


def min_pixels(width: int, height: int) -> int:
    """Fewest visible pixels for a label: 25 at 416 x 312, scaled with the area (at least 6).

    Example:
        >>> min_pixels(416, 312), min_pixels(832, 624), min_pixels(160, 120)
        (25, 100, 6)
    """
    return max(6, round(MIN_PIXELS_416 * width * height / (416 * 312)))


# -- 2-D footprints (oriented rectangles on the floor) --------------------------------------------


@dataclass(frozen=True)
class _Box2:
    x: float
    y: float
    hx: float
    hy: float
    yaw: float = 0.0

    def overlaps(self, o: _Box2) -> bool:
        """Separating-axis test of two oriented rectangles."""
        d = np.array([o.x - self.x, o.y - self.y])
        axes = []
        for b in (self, o):
            c, s = math.cos(b.yaw), math.sin(b.yaw)
            axes += [np.array([c, s]), np.array([-s, c])]
        for ax in axes:
            ra = self._radius(ax)
            rb = o._radius(ax)
            if abs(float(d @ ax)) > ra + rb:
                return False
        return True

    def _radius(self, ax: np.ndarray) -> float:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.hx * abs(ax[0] * c + ax[1] * s) + self.hy * abs(-ax[0] * s + ax[1] * c)


def _hits(box: _Box2, others: Sequence[_Box2]) -> bool:
    return any(box.overlaps(o) for o in others)


# -- the scene of one world -----------------------------------------------------------------------


def _f(*v: float) -> str:
    return " ".join(f"{x:.6g}" for x in v)


def _rz(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, np.float64).ravel())
    return q


def _tint(rng: np.random.Generator, strength: float = 1.0) -> np.ndarray:
    """A light colour from warm (about 2700 K) to cool (about 6500 K)."""
    t = rng.uniform(-1.0, 1.0) * strength
    warm = np.array([1.0, 0.82, 0.62])
    cool = np.array([0.8, 0.9, 1.0])
    neutral = np.array([1.0, 1.0, 1.0])
    c = neutral + (warm - neutral) * max(-t, 0) + (cool - neutral) * max(t, 0)
    return c / c.max()


@dataclass
class _Geom:
    """One pool geom of the compiled model."""

    id: int
    shape: str


class DatasetScene:
    """One world compiled with the pools, lights and textures, and its renderer.

    Args:
        world: the world (its garbage is dropped; its geometry stays).
        size: image (width, height).
        texture_size: side of the floor texture in pixels.
    """

    def __init__(self, world: World, size: tuple[int, int],
                 texture_size: int = TEXTURE_SIZE) -> None:
        self.world = world
        self.width, self.height = size
        self.texture_size = texture_size
        w = world.model_copy(update={
            "garbage": [], "scatter_garbage": None,
            "floor": Floor(size=(max(world.floor.size) + 60.0,) * 2),
        })
        scene = build_scene(w, robot_profile("waffle", size))
        self.objects = scene.objects
        xml = self._extend(scene.xml)
        try:
            self.model = mujoco.MjModel.from_xml_string(xml)
        except ValueError as err:
            reason = " ".join(str(err).split())[:200]
            raise ConfigError(f"world {world.name!r}: MuJoCo cannot build it ({reason})"
                              ) from err
        m = self.model
        m.vis.quality.offsamples = 0
        m.vis.quality.shadowsize = 512
        m.vis.map.shadowclip = 6.0
        m.vis.global_.offwidth = max(self.width, 640)
        m.vis.global_.offheight = max(self.height, 480)
        self.data = mujoco.MjData(m)
        self.renderer = RgbdRenderer(m, self.width, self.height)

        def gid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name))

        self.floor_geom = gid("floor")
        self.litter: list[_Geom] = [
            _Geom(gid(f"litter_{shape}{i}"), shape)
            for shape, count in LITTER_POOL.items() for i in range(count)]
        self.distractors: list[_Geom] = [
            _Geom(gid(f"distractor_{shape}{i}"), shape)
            for shape, count in DISTRACTOR_POOL.items() for i in range(count)]
        self.pool = self.litter + self.distractors
        self.litter_ids = frozenset(g.id for g in self.litter)
        self.distractor_ids = frozenset(g.id for g in self.distractors)

        def tex(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TEXTURE, name))

        def mat(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, name))

        self.floor_tex = tex("ds_floor")
        self.print_tex = [tex(f"ds_print{i}") for i in range(N_PRINTS)]
        self.mat = {n: mat(n) for n in ("floor", "lit_matte", "lit_plastic", "lit_metal",
                                        "dis_matte", "dis_glossy", "dis_print")}
        self.mat.update({f"lit_print{i}": mat(f"lit_print{i}") for i in range(N_PRINTS)})
        self.lights = [int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_LIGHT, f"ds_light{i}"))
                       for i in range(N_LIGHTS)]
        for i in range(m.nlight):
            if i not in self.lights:
                m.light_active[i] = 0          # the world's own light: ours replace it
        self.camera_id = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, "rgbd"))
        body = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot"))
        self.mocap = int(m.body_mocapid[body])
        self.obstacles = [
            _Box2(o.position[0], o.position[1], o.size[0] / 2, o.size[1] / 2, o.yaw)
            for o in self.objects if o.category in ("pillar", "obstacle", "shelf", "wall")]
        hx, hy = world.floor.size[0] / 2, world.floor.size[1] / 2
        self.area = (-hx, -hy, hx, hy)
        self.floor_like_groups = np.zeros(6, np.uint8)
        self.floor_like_groups[[GROUP_OBSTACLE, GROUP_FLOOR]] = 1

    def _extend(self, xml: str) -> str:
        """The world's MJCF with the floor texture, prints, materials, lights and pools."""
        s = self.texture_size
        assets = [
            f'<texture name="ds_floor" type="2d" builtin="flat" rgb1="0.5 0.5 0.5" '
            f'width="{s}" height="{s}"/>',
            '<material name="floor" texture="ds_floor" texuniform="true" texrepeat="1 1"/>',
            '<material name="lit_matte" specular="0.05" shininess="0.1"/>',
            '<material name="lit_plastic" specular="0.5" shininess="0.6"/>',
            '<material name="lit_metal" specular="0.9" shininess="0.9"/>',
            '<material name="dis_matte" specular="0.05" shininess="0.1"/>',
            '<material name="dis_glossy" specular="0.5" shininess="0.7"/>',
        ]
        for i in range(N_PRINTS):
            assets.append(f'<texture name="ds_print{i}" type="2d" builtin="flat" '
                          f'rgb1="0.8 0.8 0.8" width="{PRINT_SIZE}" height="{PRINT_SIZE}"/>')
            assets.append(f'<material name="lit_print{i}" texture="ds_print{i}" '
                          'specular="0.3" shininess="0.4"/>')
        assets.append('<material name="dis_print" texture="ds_print0" specular="0.1" '
                      'shininess="0.2"/>')
        body = [f'<light name="ds_light{i}" pos="0 0 3" dir="0 0 -1" type="spot" '
                'cutoff="60" castshadow="true" active="false"/>' for i in range(N_LIGHTS)]
        parked = _f(0, 0, PARKED_Z)
        for prefix, pool, group in (("litter", LITTER_POOL, GROUP_GARBAGE),
                                    ("distractor", DISTRACTOR_POOL, GROUP_OBSTACLE)):
            for shape, count in pool.items():
                size = _MAX_SIZE[shape][:2] if shape == "cylinder" else _MAX_SIZE[shape]
                for i in range(count):
                    body.append(
                        f'<geom name="{prefix}_{shape}{i}" type="{_MJ_TYPE[shape]}" '
                        f'size="{_f(*size)}" pos="{parked}" material="lit_matte" '
                        f'rgba="0.6 0.6 0.6 1" group="{group}" contype="0" conaffinity="0"/>')
        new, n = re.subn(r'<material name="floor"[^>]*/>', "", xml, count=1)
        if n != 1:
            raise RuntimeError("the scene has no floor material to replace")
        new = new.replace("</asset>", "\n    ".join(assets) + "\n  </asset>", 1)
        return new.replace("</worldbody>", "\n    ".join(body) + "\n  </worldbody>", 1)

    def close(self) -> None:
        """Free the renderer."""
        self.renderer.close()


# -- one image --------------------------------------------------------------------------------


@dataclass
class _Placed:
    """A geom's placement for one image."""

    pos: np.ndarray
    R: np.ndarray
    size: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    material: str


class _Image:
    """The state of one image while it is being set up (positions, footprints, records)."""

    def __init__(self, scene: DatasetScene, rng: np.random.Generator) -> None:
        self.scene = scene
        self.rng = rng
        self.footprints: list[_Box2] = list(scene.obstacles)
        self.placed: dict[str, list[tuple[_Placed, int]]] = {}   # shape -> (placement, owner)
        self.items: list[ItemTruth] = []
        self.distractor_names: list[str] = []


def _look(kind: LitterKind, rng: np.random.Generator, floor_rgb: tuple[float, float, float],
          ) -> tuple[str, tuple[float, float, float, float], str]:
    """(look, rgba, material) for one litter item."""
    names = list(kind.looks)
    p = np.array([kind.looks[n] for n in names])
    look = names[int(rng.choice(len(names), p=p / p.sum()))]
    hsv = _hsv_drawer(rng)
    if look == "bright":
        rgb = hsv((0, 1), (0.3, 0.95), (0.35, 1.0))
        mat = "lit_plastic" if rng.random() < 0.6 else "lit_matte"
    elif look == "white":
        v = rng.uniform(0.82, 1.0)
        rgb = (v, v * rng.uniform(0.96, 1.0), v * rng.uniform(0.92, 1.0))
        mat = "lit_matte" if rng.random() < 0.7 else "lit_plastic"
    elif look == "black":
        v = rng.uniform(0.02, 0.14)
        rgb = (v, v, v * rng.uniform(0.9, 1.1))
        mat = "lit_plastic"
    elif look == "metallic":
        v = rng.uniform(0.5, 0.9)
        rgb = (v, v * rng.uniform(0.95, 1.02), v * rng.uniform(0.92, 1.05))
        mat = "lit_metal"
    elif look == "floor_like":
        f = rng.uniform(0.75, 1.3, 3) * np.array(floor_rgb)
        fc = np.clip(f, 0.02, 1.0)
        rgb = (float(fc[0]), float(fc[1]), float(fc[2]))
        mat = "lit_matte"
    elif look == "kraft":
        rgb = hsv((0.06, 0.11), (0.3, 0.6), (0.35, 0.75))
        mat = "lit_matte"
    elif look == "peel":
        rgb = hsv((0.1, 0.16), (0.6, 0.95), (0.5, 0.95)) if rng.random() < 0.7 \
            else hsv((0.05, 0.1), (0.5, 0.9), (0.2, 0.45))
        mat = "lit_matte"
    elif look == "transparent":
        rgb = hsv((0.25, 0.6), (0.0, 0.35), (0.7, 1.0))
        return look, (*rgb, float(rng.uniform(0.35, 0.75))), "lit_plastic"
    else:  # print
        v = rng.uniform(0.8, 1.0)
        rgb = (v, v, v)
        mat = f"lit_print{int(rng.integers(N_PRINTS))}"
    return look, (float(rgb[0]), float(rgb[1]), float(rgb[2]), 1.0), mat


def _hsv_drawer(rng: np.random.Generator) -> Callable[..., tuple[float, float, float]]:
    """A function drawing an RGB colour from hue, saturation and value ranges with ``rng``."""
    import colorsys

    def draw(h: tuple[float, float], s: tuple[float, float], v: tuple[float, float]
             ) -> tuple[float, float, float]:
        return colorsys.hsv_to_rgb(float(rng.uniform(*h)) % 1.0, float(rng.uniform(*s)),
                                   float(rng.uniform(*v)))

    return draw


def _tilt(rng: np.random.Generator, sd: float) -> np.ndarray:
    """A small random tilt (roll and pitch with standard deviation ``sd`` rad)."""
    return rpy_to_matrix(float(rng.normal(0, sd)), float(rng.normal(0, sd)), 0.0)


def _support_z(shape: str, R: np.ndarray, size: tuple[float, float, float]) -> float:
    """Height of the centre above the floor when the lowest point of the geom touches it."""
    r2 = R[2]
    if shape == "box":
        return float(sum(abs(r2[i]) * size[i] for i in range(3)))
    if shape == "ellipsoid":
        return float(math.sqrt(sum((r2[i] * size[i]) ** 2 for i in range(3))))
    radius, half = size[0], size[1]
    cz = abs(float(r2[2]))
    return half * cz + radius * math.sqrt(max(0.0, 1 - cz * cz))


def _litter_geoms(kind: LitterKind, pose: str, scale: float, x: float, y: float,
                  yaw: float, rng: np.random.Generator
                  ) -> tuple[list[tuple[str, np.ndarray, np.ndarray, tuple[float, float, float]]],
                             _Box2, np.ndarray]:
    """The geoms (shape, position, rotation, MuJoCo size) of one item, its footprint and
    its centre."""
    s = tuple(max(v * scale, 0.001) for v in kind.size)
    if kind.shape == "cylinder":
        size = (s[0], s[1], 0.0)
        if pose == "upright":
            R = _rz(yaw) @ _tilt(rng, 0.02)
        else:
            R = _rz(yaw) @ rpy_to_matrix(float(rng.normal(0, 0.03)), math.pi / 2, 0.0)
    else:
        size = (s[0], s[1], s[2])
        if pose == "rest":
            R = _rz(yaw) @ rpy_to_matrix(float(rng.uniform(-math.pi, math.pi)),
                                         float(rng.uniform(-math.pi, math.pi)), 0.0)
        elif pose == "lying":
            R = _rz(yaw) @ rpy_to_matrix(math.pi / 2, 0.0, 0.0)
        elif pose == "tilted":
            R = _rz(yaw) @ rpy_to_matrix(float(rng.uniform(-0.2, 0.2)),
                                         float(rng.uniform(-0.2, 0.2)), 0.0)
        elif pose == "upright":
            R = _rz(yaw)
        else:  # flat
            R = _rz(yaw) @ _tilt(rng, 0.03)
    z = _support_z(kind.shape, R, size) + 0.0003
    centre = np.array([x, y, z])
    geoms = [(kind.shape, centre, R, size)]
    if kind.neck:
        nr, nh = size[0] * rng.uniform(0.3, 0.42), size[1] * rng.uniform(0.25, 0.4)
        axis = R[:, 2]
        npos = centre + axis * (size[1] + nh)
        geoms.append(("cylinder", npos, R, (nr, nh, 0.0)))
    # footprint: the rotated extents of every part
    pts = []
    for shape, pos, Rg, sz in geoms:
        half = np.array([sz[0], sz[0], sz[1]]) if shape == "cylinder" else np.array(sz)
        ext = np.abs(Rg) @ half
        pts += [pos[:2] - ext[:2], pos[:2] + ext[:2]]
    arr = np.array(pts)
    lo, hi = arr.min(axis=0), arr.max(axis=0)
    foot = _Box2(float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2),
                 float((hi[0] - lo[0]) / 2), float((hi[1] - lo[1]) / 2))
    return geoms, foot, centre


def _surface_points(shape: str, pos: np.ndarray, R: np.ndarray,
                    size: tuple[float, float, float]) -> np.ndarray:
    """Points on a geom's surface whose convex hull is its silhouette (N x 3, world)."""
    if shape == "box":
        c = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                     float) * np.array(size)
    elif shape == "cylinder":
        a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
        ring = np.stack([np.cos(a) * size[0], np.sin(a) * size[0]], axis=1)
        c = np.vstack([np.column_stack([ring, np.full(24, z)]) for z in (-size[1], size[1])])
    else:
        th, ph = np.meshgrid(np.linspace(0, math.pi, 9), np.linspace(0, 2 * math.pi, 16,
                                                                    endpoint=False))
        c = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)],
                     axis=-1).reshape(-1, 3) * np.array(size)
    return c @ R.T + pos


class DatasetMaker:
    """Makes the images of a dataset, one world model (and renderer) per world, built on first
    use.

    Args:
        worlds: world names or YAML paths, or :class:`World` objects; image ``i`` uses world
            ``i % len(worlds)``.
        size: image (width, height).
        seed: the dataset's seed.
        texture_size: floor texture side in pixels (1024; smaller for quick tests).
    """

    def __init__(self, worlds: Sequence[str | Path | World], size: tuple[int, int] = DEFAULT_SIZE,
                 seed: int = 0, texture_size: int = TEXTURE_SIZE) -> None:
        if not worlds:
            raise InvalidParameterError("give at least one world")
        self.worlds = [w if isinstance(w, World) else load_world(w) for w in worlds]
        self.size = check_size(size)
        self.seed = check_seed(seed)
        self.texture_size = texture_size
        self._scenes: dict[int, DatasetScene] = {}

    def scene(self, index: int) -> DatasetScene:
        """The compiled scene of world number ``index`` (built on first use)."""
        if index not in self._scenes:
            self._scenes[index] = DatasetScene(self.worlds[index], self.size,
                                               self.texture_size)
        return self._scenes[index]

    def sample(self, index: int, clean: bool = False) -> Sample:
        """Image ``index``: randomise the scene, render, label, post-process.

        Args:
            index: the image's number (it seeds everything about the image).
            clean: no litter at all (a negative example).

        Returns:
            The image, its mask, boxes, items and parameters.
        """
        rng = np.random.default_rng([self.seed, index])
        world_index = index % len(self.worlds)
        scene = self.scene(world_index)
        return _make_sample(scene, rng, index, clean)

    def close(self) -> None:
        """Free every renderer."""
        for s in self._scenes.values():
            s.close()
        self._scenes.clear()

    def __enter__(self) -> DatasetMaker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def check_size(size: tuple[int, int]) -> tuple[int, int]:
    """Check an image size for the dataset (each side 32 to 4096 pixels).

    Example:
        >>> check_size((416, 312))
        (416, 312)
    """
    w, h = size
    if not (MIN_SIDE <= w <= MAX_SIDE and MIN_SIDE <= h <= MAX_SIDE):
        raise InvalidParameterError(
            f"--size {w}x{h}: each side must be from {MIN_SIDE} to {MAX_SIDE} pixels")
    return int(w), int(h)


# -- the randomisation -----------------------------------------------------------------------------


def _make_sample(scene: DatasetScene, rng: np.random.Generator, index: int,
                 clean: bool) -> Sample:
    m, d = scene.model, scene.data
    # 1. park the pools, so that the camera's check sees the world alone
    for g in scene.pool:
        m.geom_pos[g.id] = (0.0, 0.0, PARKED_Z)
    mujoco.mj_kinematics(m, d)
    # 2. floor
    floor = floor_texture(random_floor_kind(rng), rng, scene.texture_size)
    floor_params = _set_floor(scene, floor, rng)
    # 3. camera
    cam_params, R_wo, origin, cam = _set_camera(scene, rng)
    # 4. lights
    light_params = _set_lights(scene, rng, origin, R_wo, cam)
    # 5. prints for litter and the mat
    prints = _set_prints(scene, rng)
    img = _Image(scene, rng)
    # 6. distractors, then litter, then an occluder in front of some litter
    _place_distractors(img, rng, origin, R_wo, cam)
    n_items = 0 if clean else int(rng.integers(1, 13))
    _place_litter(img, rng, n_items, origin, R_wo, cam, floor.mean_rgb)
    if img.items and rng.random() < 0.3:
        _place_occluder(img, rng, origin)
    _apply(scene, img)
    mujoco.mj_forward(m, d)
    rgb, _, ids = scene.renderer.render(d, scene.camera_id, segmentation=True)
    assert ids is not None
    mask, boxes = _label(scene, img.items, ids, origin, R_wo, cam)
    bgr, post = postprocess(rgb, rng)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R_wo, origin
    labelled = [it for it in img.items if it.label is not None]
    params: dict[str, object] = {
        "world": scene.world.name, "clean": clean, "floor": floor_params,
        "camera": cam_params, "lights": light_params, "prints": prints, "post": post,
        "items": len(labelled), "placed": len(img.items),
        "kinds": [it.kind for it in labelled],
        "distractors": img.distractor_names,
    }
    return Sample(index, scene.world.name, bgr, mask, boxes, img.items, cam, T, ids, params)


def _set_floor(scene: DatasetScene, floor: FloorTexture, rng: np.random.Generator
               ) -> dict[str, object]:
    m = scene.model
    t = scene.floor_tex
    adr, n = int(m.tex_adr[t]), int(m.tex_width[t] * m.tex_height[t] * m.tex_nchannel[t])
    m.tex_data[adr:adr + n] = floor.rgb.ravel()
    scene.renderer.upload_texture(t)
    k = scene.mat["floor"]
    if floor.glossy:
        refl, spec, shin = rng.uniform(0.1, 0.5), rng.uniform(0.5, 1.0), rng.uniform(0.5, 1.0)
    else:
        refl, spec, shin = 0.0, rng.uniform(0.0, 0.2), rng.uniform(0.0, 0.3)
    m.mat_reflectance[k] = refl
    m.mat_specular[k] = spec
    m.mat_shininess[k] = shin
    m.mat_texrepeat[k] = (2.0 / floor.span_m, 2.0 / floor.span_m)   # a plane: 2 / period
    m.mat_texuniform[k] = 1
    return {"kind": floor.kind, "span_m": floor.span_m, "glossy": floor.glossy,
            "reflectance": round(float(refl), 3), "specular": round(float(spec), 3),
            "shininess": round(float(shin), 3), "extras": floor.extras, **floor.params}


def _camera_model(W: int, H: int, fovy: float) -> CameraInfo:
    hfov = 2 * math.atan(math.tan(fovy / 2) * W / H)
    return CameraInfo.from_fov(W, H, hfov, "camera_optical_frame")


def _rays(cam: CameraInfo, R_wo: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit world directions of pixel rays (N x 3)."""
    d = np.stack([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones_like(u)], axis=-1)
    w = d @ R_wo.T
    return w / np.linalg.norm(w, axis=-1, keepdims=True)


def _set_camera(scene: DatasetScene, rng: np.random.Generator
                ) -> tuple[dict[str, object], np.ndarray, np.ndarray, CameraInfo]:
    m, d = scene.model, scene.data
    W, H = scene.width, scene.height
    h = float(rng.uniform(0.1, 1.5))
    t = (h - 0.1) / 1.4
    pitch = math.radians(rng.uniform(10 + 25 * t, 40 + 40 * t))
    roll = math.radians(rng.uniform(-5, 5))
    fovy = math.radians(rng.uniform(40, 75))
    cam = _camera_model(W, H, fovy)
    R_bo = rpy_to_matrix(roll, pitch, 0.0) @ R_LINK_OPTICAL       # body -> optical
    uu, vv = np.meshgrid(np.linspace(0.05, 0.95, 10) * W, np.linspace(0.55, 0.97, 6) * H)
    x0, y0, x1, y1 = scene.area
    best: tuple[float, float, float, float] | None = None
    geomid = np.zeros(uu.size, np.int32)
    dist = np.zeros(uu.size)
    for _ in range(40):
        x, y = rng.uniform(x0 + 0.2, x1 - 0.2), rng.uniform(y0 + 0.2, y1 - 0.2)
        yaw = rng.uniform(-math.pi, math.pi)
        if _hits(_Box2(x, y, 0.2, 0.2), scene.obstacles):
            continue
        R_wo = _rz(yaw) @ R_bo
        dirs = _rays(cam, R_wo, uu.ravel(), vv.ravel())
        mujoco.mj_multiRay(m, d, np.array([x, y, h]), dirs.ravel(), scene.floor_like_groups,
                           1, -1, geomid, dist, None, uu.size, 15.0)
        floorish = (geomid >= 0) & (m.geom_group[np.clip(geomid, 0, None)] == GROUP_FLOOR)
        score = float(np.mean(floorish & (dist < 12.0)))
        if best is None or score > best[0]:
            best = (score, x, y, yaw)
        if score >= 0.75:
            break
    if best is None:
        raise ConfigError(f"world {scene.world.name!r}: no free floor for the camera")
    score, x, y, yaw = best
    d.mocap_pos[scene.mocap] = (x, y, 0.0)
    d.mocap_quat[scene.mocap] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    m.cam_pos[scene.camera_id] = (0.0, 0.0, h)
    m.cam_quat[scene.camera_id] = _quat(R_bo @ np.diag([1.0, -1.0, -1.0]))
    m.cam_fovy[scene.camera_id] = math.degrees(fovy)
    R_wo = _rz(yaw) @ R_bo
    params: dict[str, object] = {
              "x": round(x, 3), "y": round(y, 3), "yaw_deg": round(math.degrees(yaw), 2),
              "height_m": round(h, 3), "pitch_deg": round(math.degrees(pitch), 2),
              "roll_deg": round(math.degrees(roll), 2),
              "fovy_deg": round(math.degrees(fovy), 2), "floor_in_view": round(score, 2)}
    return params, R_wo, np.array([x, y, h]), cam


def _view_centre(origin: np.ndarray, R_wo: np.ndarray, cam: CameraInfo) -> np.ndarray:
    """Where the image's lower-middle ray meets the floor (capped at 6 m)."""
    ray = _rays(cam, R_wo, np.array([cam.cx]), np.array([cam.height * 0.7]))[0]
    t = origin[2] / max(-ray[2], 1e-3)
    p = origin + ray * t
    off = p[:2] - origin[:2]
    dist = float(np.linalg.norm(off))
    if dist > 6.0:
        p[:2] = origin[:2] + off / dist * 6.0
    return p


def _set_lights(scene: DatasetScene, rng: np.random.Generator, origin: np.ndarray,
                R_wo: np.ndarray, cam: CameraInfo) -> dict[str, object]:
    m = scene.model
    centre = _view_centre(origin, R_wo, cam)
    n = int(rng.integers(1, N_LIGHTS + 1))
    shadows = 0
    out = []
    directional_used = False
    for k, li in enumerate(scene.lights):
        if k >= n:
            m.light_active[li] = 0
            continue
        m.light_active[li] = 1
        directional = not directional_used and rng.random() < 0.25
        directional_used |= directional
        tint = _tint(rng)
        power = rng.uniform(0.35, 0.9) / math.sqrt(n)
        m.light_diffuse[li] = tint * power
        m.light_specular[li] = tint * rng.uniform(0.1, 0.5)
        m.light_ambient[li] = 0.0
        cast = shadows < 1 and rng.random() < 0.5
        shadows += int(cast)
        m.light_castshadow[li] = cast
        m.light_attenuation[li] = (1.0, 0.0, 0.0)
        if directional:
            m.light_type[li] = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
            az, el = rng.uniform(-math.pi, math.pi), rng.uniform(math.radians(25),
                                                                 math.radians(85))
            dirv = -np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                              math.sin(el)])
            pos = centre - dirv * 5
        else:
            m.light_type[li] = mujoco.mjtLightType.mjLIGHT_SPOT
            pos = centre + np.array([*rng.uniform(-3, 3, 2), rng.uniform(2.0, 4.5)])
            target = centre + np.array([*rng.uniform(-1.5, 1.5, 2), 0.0])
            dirv = target - pos
            dirv /= np.linalg.norm(dirv)
            m.light_cutoff[li] = rng.uniform(45, 85)
            m.light_exponent[li] = rng.uniform(1, 8)
        m.light_pos[li] = pos
        m.light_dir[li] = dirv
        out.append({"type": "directional" if directional else "spot",
                    "diffuse": [round(float(c), 3) for c in tint * power],
                    "castshadow": bool(cast),
                    "pos": [round(float(c), 2) for c in pos]})
    amb = rng.uniform(0.08, 0.4)
    head_tint = _tint(rng, 0.5)
    m.vis.headlight.ambient = head_tint * amb
    m.vis.headlight.diffuse = head_tint * rng.uniform(0.0, 0.3)
    m.vis.headlight.specular = (0.0, 0.0, 0.0)
    return {"count": n, "shadows": shadows, "headlight_ambient": round(float(amb), 3),
            "lights": out}


def _set_prints(scene: DatasetScene, rng: np.random.Generator) -> list[str]:
    m = scene.model
    kinds = []
    for i, t in enumerate(scene.print_tex):
        img, kind = print_texture(rng, PRINT_SIZE, "ribbed" if i == 0 and rng.random() < 0.4
                                  else None)
        adr, n = int(m.tex_adr[t]), int(m.tex_width[t] * m.tex_height[t] * m.tex_nchannel[t])
        m.tex_data[adr:adr + n] = img.ravel()
        scene.renderer.upload_texture(t)
        kinds.append(kind)
        k = scene.mat[f"lit_print{i}"]
        m.mat_texrepeat[k] = rng.uniform(0.5, 3.0, 2)
        m.mat_specular[k] = rng.uniform(0.0, 0.7)
        m.mat_shininess[k] = rng.uniform(0.1, 0.8)
    for name, spec in (("lit_matte", (0.0, 0.15)), ("lit_plastic", (0.3, 0.8)),
                       ("lit_metal", (0.7, 1.0))):
        m.mat_specular[scene.mat[name]] = rng.uniform(*spec)
        m.mat_shininess[scene.mat[name]] = rng.uniform(0.1, 1.0)
    return kinds


def _floor_point(origin: np.ndarray, R_wo: np.ndarray, cam: CameraInfo, u: float, v: float
                 ) -> np.ndarray | None:
    """Where pixel (u, v)'s ray meets the floor, or None when it looks up."""
    ray = _rays(cam, R_wo, np.array([u]), np.array([v]))[0]
    if ray[2] > -1e-3:
        return None
    return origin + ray * (origin[2] / -ray[2])


def _sample_floor_point(img: _Image, rng: np.random.Generator, origin: np.ndarray,
                        R_wo: np.ndarray, cam: CameraInfo, near: float, far: float,
                        margin: float = 0.08) -> np.ndarray | None:
    """A random floor point in view (a pixel a little past the image edges allowed),
    ``near``..``far`` metres from the camera and inside the world's floor."""
    W, H = cam.width, cam.height
    horizon = cam.cy - cam.fy * math.tan(_pitch(R_wo))
    v0 = max(-margin * H, horizon + 0.04 * H)
    x0, y0, x1, y1 = img.scene.area
    for _ in range(12):
        u = rng.uniform(-margin * W, (1 + margin) * W)
        v = rng.uniform(v0, (1 + margin) * H)
        p = _floor_point(origin, R_wo, cam, u, v)
        if p is None:
            continue
        dist = float(np.hypot(*(p[:2] - origin[:2])))
        if near <= dist <= far and x0 + 0.05 < p[0] < x1 - 0.05 and y0 + 0.05 < p[1] < y1 - 0.05:
            return p
    return None


def _pitch(R_wo: np.ndarray) -> float:
    """How far the optical axis looks below the horizon (rad)."""
    return math.asin(float(np.clip(-R_wo[2, 2], -1.0, 1.0)))


def _add(img: _Image, shape: str, pos: np.ndarray, R: np.ndarray,
         size: tuple[float, float, float], rgba: tuple[float, float, float, float],
         material: str, owner: int) -> bool:
    """Book a pool geom of ``shape`` for this image; False when the pool is used up."""
    litter = owner >= 0
    pool = LITTER_POOL if litter else DISTRACTOR_POOL
    used = [p for p in img.placed.get(shape, []) if (p[1] >= 0) == litter]
    if len(used) >= pool[shape]:
        return False
    img.placed.setdefault(shape, []).append((_Placed(pos, R, size, rgba, material), owner))
    return True


def _free(img: _Image, shape: str, count: int, litter: bool) -> bool:
    pool = LITTER_POOL if litter else DISTRACTOR_POOL
    used = [p for p in img.placed.get(shape, []) if (p[1] >= 0) == litter]
    return len(used) + count <= pool[shape]


def _grey(rng: np.random.Generator, lo: float, hi: float) -> tuple[float, float, float, float]:
    v = float(rng.uniform(lo, hi))
    return (v, v, v * float(rng.uniform(0.95, 1.05)), 1.0)


def _any_colour(rng: np.random.Generator, sat: tuple[float, float] = (0.0, 0.8),
                val: tuple[float, float] = (0.1, 0.95)) -> tuple[float, float, float, float]:
    r, g, b = _hsv_drawer(rng)((0.0, 1.0), sat, val)
    return (r, g, b, 1.0)


def _place_distractors(img: _Image, rng: np.random.Generator, origin: np.ndarray,
                       R_wo: np.ndarray, cam: CameraInfo) -> None:
    chances = {"chair": 0.2, "table": 0.12, "bin": 0.3, "cardboard": 0.3, "cable": 0.25,
               "shoes": 0.1, "wall": 0.2, "mat": 0.2, "shelf_base": 0.15}
    for name, p in chances.items():
        if rng.random() >= p:
            continue
        count = int(rng.integers(1, 3)) if name in ("bin", "cardboard", "cable") else 1
        for _ in range(count):
            far = 7.0 if name == "wall" else 5.0
            near = 2.5 if name == "wall" else 0.4
            at = _sample_floor_point(img, rng, origin, R_wo, cam, near, far, margin=0.15)
            if at is not None and _distractor(img, rng, name, at, origin):
                img.distractor_names.append(name)


def _distractor(img: _Image, rng: np.random.Generator, name: str, at: np.ndarray,
                origin: np.ndarray) -> bool:
    """Place distractor ``name`` at floor point ``at``; False when it does not fit."""
    x, y = float(at[0]), float(at[1])
    yaw = float(rng.uniform(-math.pi, math.pi))
    parts: list[tuple[str, np.ndarray, np.ndarray, tuple[float, float, float],
                      tuple[float, float, float, float], str]] = []
    R = _rz(yaw)
    mat = "dis_matte" if rng.random() < 0.6 else "dis_glossy"
    if name in ("chair", "table"):
        chair = name == "chair"
        r = rng.uniform(0.01, 0.02) if chair else rng.uniform(0.015, 0.035)
        hh = rng.uniform(0.21, 0.24) if chair else rng.uniform(0.35, 0.38)
        ax = rng.uniform(0.36, 0.46) if chair else rng.uniform(0.5, 1.4)
        ay = ax if chair else rng.uniform(0.5, 0.9)
        colour = _grey(rng, 0.05, 0.85) if rng.random() < 0.6 else \
            _any_colour(rng, (0.2, 0.7), (0.2, 0.7))
        for sx in (-1, 1):
            for sy in (-1, 1):
                p = np.array([x, y, hh]) + R @ np.array([sx * ax / 2, sy * ay / 2, 0.0])
                parts.append(("cylinder", p, R, (r, hh, 0.0), colour, "dis_glossy"))
        top = (ax / 2 + 0.03, ay / 2 + 0.03, 0.015)
        parts.append(("box", np.array([x, y, 2 * hh + 0.015]), R, top,
                      _any_colour(rng, (0.0, 0.5), (0.1, 0.9)), mat))
        foot = _Box2(x, y, ax / 2 + r, ay / 2 + r, yaw)
    elif name == "bin":
        r, hh = rng.uniform(0.12, 0.25), rng.uniform(0.15, 0.4)
        parts.append(("cylinder", np.array([x, y, hh]), R, (r, hh, 0.0),
                      _any_colour(rng, (0.0, 0.8), (0.1, 0.8)), mat))
        foot = _Box2(x, y, r, r)
    elif name == "cardboard":
        half = (rng.uniform(0.1, 0.3), rng.uniform(0.1, 0.25), rng.uniform(0.08, 0.25))
        kraft = _hsv_drawer(rng)((0.06, 0.1), (0.35, 0.6), (0.35, 0.7))
        printed = rng.random() < 0.3
        parts.append(("box", np.array([x, y, half[2]]), R, half, (*kraft, 1.0),
                      "dis_print" if printed else "dis_matte"))
        foot = _Box2(x, y, half[0], half[1], yaw)
    elif name == "cable":
        r, hl = rng.uniform(0.003, 0.008), rng.uniform(0.4, 1.5)
        Rc = R @ rpy_to_matrix(0.0, math.pi / 2, 0.0)
        colour = _grey(rng, 0.02, 0.9) if rng.random() < 0.7 else _any_colour(rng, (0.6, 1))
        parts.append(("cylinder", np.array([x, y, r]), Rc, (r, hl, 0.0), colour, "dis_glossy"))
        foot = _Box2(x, y, hl, r, yaw)
    elif name == "shoes":
        s = rng.uniform(0.85, 1.15)
        half = (0.13 * s, 0.045 * s, 0.04 * s)
        colour = _grey(rng, 0.02, 0.25) if rng.random() < 0.85 else \
            _any_colour(rng, (0.2, 0.8), (0.1, 0.45))
        for side in (-1, 1):
            p = np.array([x, y, half[2]]) + R @ np.array([0.0, side * 0.065 * s, 0.0])
            parts.append(("ellipsoid", p, R, half, colour, "dis_glossy"))
        foot = _Box2(x, y, half[0], 0.12 * s, yaw)
    elif name == "wall":
        # across the view: facing the camera within +-35 degrees
        to_cam = math.atan2(origin[1] - y, origin[0] - x)
        yaw = to_cam + math.pi / 2 + rng.uniform(-0.6, 0.6)
        R = _rz(yaw)
        half = (rng.uniform(1.0, 4.0), 0.06, rng.uniform(0.25, 1.2))
        axis = np.array([math.cos(yaw), math.sin(yaw)])
        rel = origin[:2] - np.array([x, y])
        along = float(np.clip(rel @ axis, -half[0], half[0]))
        if float(np.linalg.norm(rel - along * axis)) < 1.5:
            return False                                  # not this close to the camera
        parts.append(("box", np.array([x, y, half[2]]), R, half,
                      _any_colour(rng, (0.0, 0.35), (0.45, 0.95)), "dis_matte"))
        sk = (half[0], 0.07, rng.uniform(0.03, 0.06))
        parts.append(("box", np.array([x, y, sk[2]]), R, sk,
                      _grey(rng, 0.05, 0.6) if rng.random() < 0.6 else
                      (*_hsv_drawer(rng)((0.05, 0.1), (0.4, 0.7), (0.25, 0.6)), 1.0),
                      "dis_glossy"))
        foot = _Box2(x, y, half[0], 0.07, yaw)
    elif name == "mat":
        half = (rng.uniform(0.3, 0.9), rng.uniform(0.25, 0.6), rng.uniform(0.002, 0.005))
        parts.append(("box", np.array([x, y, half[2]]), R, half,
                      _any_colour(rng, (0.0, 0.6), (0.3, 1.0)), "dis_print"))
        foot = _Box2(x, y, half[0], half[1], yaw)
    else:  # shelf_base: a kick plate and the shelf's lowest part above it
        half = (rng.uniform(0.5, 1.5), rng.uniform(0.2, 0.3), rng.uniform(0.04, 0.08))
        parts.append(("box", np.array([x, y, half[2]]), R, half, _grey(rng, 0.05, 0.5),
                      "dis_glossy"))
        if rng.random() < 0.6:
            body = (half[0], half[1] + 0.02, rng.uniform(0.2, 0.6))
            parts.append(("box", np.array([x, y, 2 * half[2] + body[2]]), R, body,
                          _grey(rng, 0.3, 0.9), "dis_matte"))
        foot = _Box2(x, y, half[0], half[1] + 0.02, yaw)
    near_cam = _Box2(float(origin[0]), float(origin[1]), 0.3, 0.3)
    if _hits(foot, img.footprints) or foot.overlaps(near_cam):
        return False
    need: dict[str, int] = {}
    for p in parts:
        need[p[0]] = need.get(p[0], 0) + 1
    if not all(_free(img, shape, k, False) for shape, k in need.items()):
        return False
    for shape, pos, Rg, size, rgba, material in parts:
        _add(img, shape, pos, Rg, size, rgba, material, -1)
    img.footprints.append(foot)
    return True


def _place_litter(img: _Image, rng: np.random.Generator, n: int, origin: np.ndarray,
                  R_wo: np.ndarray, cam: CameraInfo,
                  floor_rgb: tuple[float, float, float]) -> None:
    kinds = list(LITTER_KINDS)
    weights = np.array([LITTER_KINDS[k].weight for k in kinds])
    weights /= weights.sum()
    clustered = rng.random() < 0.5
    centres = []
    if clustered:
        for _ in range(int(rng.integers(1, 4))):
            p = _sample_floor_point(img, rng, origin, R_wo, cam, 0.3, 6.0, margin=0.0)
            if p is not None:
                centres.append((p, rng.uniform(0.05, 0.5)))
    litter_feet: list[_Box2] = []
    for _ in range(n):
        name = kinds[int(rng.choice(len(kinds), p=weights))]
        kind = LITTER_KINDS[name]
        pose = str(rng.choice(kind.poses))
        scale = float(rng.uniform(0.5, 1.5))
        for _try in range(10):
            if centres:
                c, spread = centres[int(rng.integers(len(centres)))]
                at = c + np.array([*rng.normal(0, spread, 2), 0.0])
            else:
                at = _sample_floor_point(img, rng, origin, R_wo, cam, 0.25, 8.0)
            if at is None:
                continue
            x0, y0, x1, y1 = img.scene.area
            if not (x0 < at[0] < x1 and y0 < at[1] < y1):
                continue
            yaw = float(rng.uniform(-math.pi, math.pi))
            geoms, foot, centre = _litter_geoms(kind, pose, scale, float(at[0]),
                                                float(at[1]), yaw, rng)
            if _hits(foot, img.footprints) or _hits(foot, litter_feet):
                continue
            if float(np.hypot(*(centre[:2] - origin[:2]))) < 0.2:
                continue
            need: dict[str, int] = {}
            for g in geoms:
                need[g[0]] = need.get(g[0], 0) + 1
            if not all(_free(img, s, k, True) for s, k in need.items()):
                break
            look, rgba, material = _look(kind, rng, floor_rgb)
            owner = len(img.items)
            for shape, pos, R, size in geoms:
                _add(img, shape, pos, R, size, rgba, material, owner)
            litter_feet.append(foot)
            img.items.append(ItemTruth(name, pose, (float(centre[0]), float(centre[1]),
                                                    float(centre[2])), (), look, scale))
            break
    img.footprints.extend(litter_feet)


def _place_occluder(img: _Image, rng: np.random.Generator, origin: np.ndarray) -> None:
    """A bin, box or shoes between the camera and one litter item (hiding part of it)."""
    item = img.items[int(rng.integers(len(img.items)))]
    target = np.array(item.centre)
    f = rng.uniform(0.35, 0.8)
    at = origin + (target - origin) * f
    at[2] = 0.0
    side = np.cross([0.0, 0.0, 1.0], target - origin)
    side /= max(float(np.linalg.norm(side)), 1e-6)
    at += side * rng.normal(0, 0.08)
    name = str(rng.choice(["bin", "cardboard", "shoes", "chair"]))
    if _distractor(img, rng, name, at, origin):
        img.distractor_names.append(f"{name} (in front of litter)")


def _apply(scene: DatasetScene, img: _Image) -> None:
    """Write this image's placements into the model; map geoms to items."""
    m = scene.model
    by_shape: dict[tuple[str, bool], list[_Geom]] = {}
    for g in scene.litter:
        by_shape.setdefault((g.shape, True), []).append(g)
    for g in scene.distractors:
        by_shape.setdefault((g.shape, False), []).append(g)
    taken: dict[tuple[str, bool], int] = {}
    owners: dict[int, list[int]] = {}
    for shape, entries in img.placed.items():
        for placed, owner in entries:
            key = (shape, owner >= 0)
            k = taken.get(key, 0)
            taken[key] = k + 1
            g = by_shape[key][k]
            sz = placed.size
            m.geom_pos[g.id] = placed.pos
            m.geom_quat[g.id] = _quat(placed.R)
            m.geom_size[g.id] = sz
            m.geom_rgba[g.id] = placed.rgba
            m.geom_matid[g.id] = scene.mat[placed.material]
            half = np.array([sz[0], sz[0], sz[1]]) if shape == "cylinder" else np.array(sz)
            m.geom_rbound[g.id] = float(np.linalg.norm(half))
            m.geom_aabb[g.id] = (0.0, 0.0, 0.0, *half)
            if owner >= 0:
                owners.setdefault(owner, []).append(g.id)
    for owner, ids in owners.items():
        img.items[owner].geoms = tuple(ids)


def _silhouette_area(scene: DatasetScene, item: ItemTruth, origin: np.ndarray,
                     R_wo: np.ndarray, cam: CameraInfo) -> float | None:
    """Pixels of the item's silhouette inside the image, as if nothing hid it (None when a
    part is behind or very close to the camera)."""
    m = scene.model
    pts = []
    shapes = {int(mujoco.mjtGeom.mjGEOM_BOX): "box", int(mujoco.mjtGeom.mjGEOM_CYLINDER):
              "cylinder", int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid"}
    for g in item.geoms:
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.geom_quat[g])
        sz = m.geom_size[g]
        pts.append(_surface_points(shapes[int(m.geom_type[g])], m.geom_pos[g].copy(),
                                   R.reshape(3, 3), (float(sz[0]), float(sz[1]),
                                                     float(sz[2]))))
    p = (np.vstack(pts) - origin) @ R_wo
    if np.any(p[:, 2] < 0.05):
        return None
    uv = np.stack([cam.fx * p[:, 0] / p[:, 2] + cam.cx, cam.fy * p[:, 1] / p[:, 2] + cam.cy],
                  axis=1).astype(np.float32)
    hull = cv2.convexHull(uv)
    W, H = cam.width, cam.height
    rect = np.array([[-0.5, -0.5], [W - 0.5, -0.5], [W - 0.5, H - 0.5], [-0.5, H - 0.5]],
                    np.float32)
    area, _ = cv2.intersectConvexConvex(hull, rect)
    return float(area)


def _label(scene: DatasetScene, items: list[ItemTruth], ids: np.ndarray, origin: np.ndarray,
           R_wo: np.ndarray, cam: CameraInfo
           ) -> tuple[np.ndarray, list[tuple[int, int, int, int]]]:
    """Instance mask and boxes of the litter visible enough (see :func:`min_pixels`)."""
    H, W = ids.shape
    table = np.full(scene.model.ngeom + 1, -1, np.int32)
    for k, it in enumerate(items):
        table[list(it.geoms)] = k
    owner = table[ids]                       # ids of -1 read table[-1]: the spare -1 entry
    counts = np.bincount(owner[owner >= 0].ravel(), minlength=len(items)) if items \
        else np.zeros(0, np.int64)
    mask = np.zeros((H, W), np.uint16)
    boxes: list[tuple[int, int, int, int]] = []
    need = min_pixels(W, H)
    for k, it in enumerate(items):
        it.visible_px = int(counts[k])
        if it.visible_px == 0:
            it.visible_fraction = 0.0
            continue
        area = _silhouette_area(scene, it, origin, R_wo, cam)
        it.visible_fraction = 1.0 if area is None or area <= 0 else \
            round(min(1.0, it.visible_px / area), 3)
        if it.visible_px < need or it.visible_fraction < MIN_VISIBLE_FRACTION:
            continue
        sel = owner == k
        box = tight_box(sel)
        assert box is not None
        it.label = len(boxes)
        boxes.append(box)
        mask[sel] = it.label + 1
    return mask, boxes


# -- post-processing -------------------------------------------------------------------------------


def postprocess(rgb: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, list[dict]]:
    """A rendered RGB image made to look like a camera's: lens softness, auto exposure and
    gamma, white balance, sometimes blur (Gaussian or motion), saturation, CLAHE, sensor
    noise and JPEG recompression.

    Args:
        rgb: H x W x 3 RGB uint8.
        rng: the generator.

    Returns:
        ``(bgr uint8, steps)``: the image and what was applied, with its parameters.

    Example:
        >>> img = np.full((24, 32, 3), 120, np.uint8)
        >>> out, steps = postprocess(img, np.random.default_rng(0))
        >>> out.shape, steps[0]["step"]
        ((24, 32, 3), 'lens')
    """
    W = rgb.shape[1]
    px = W / 416.0
    steps: list[dict] = []
    img: np.ndarray = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR).astype(np.float32) / 255.0
    sigma = float(rng.uniform(0.3, 0.8)) * max(px, 0.4)
    img = cv2.GaussianBlur(img, (0, 0), sigma)
    steps.append({"step": "lens", "sigma_px": round(sigma, 2)})
    r = rng.random()
    if r < 0.2:
        s = float(rng.uniform(0.8, 2.0)) * px
        img = cv2.GaussianBlur(img, (0, 0), s)
        steps.append({"step": "gaussian_blur", "sigma_px": round(s, 2)})
    elif r < 0.35:
        length = max(3, round(float(rng.uniform(3, 12)) * px))
        angle = float(rng.uniform(0, 180))
        line = np.zeros((length, length), np.float32)
        line[length // 2, :] = 1.0
        rot = cv2.getRotationMatrix2D(((length - 1) / 2, (length - 1) / 2), angle, 1.0)
        kernel = np.asarray(cv2.warpAffine(line, rot, (length, length)), np.float32)
        kernel *= np.float32(1.0 / max(float(kernel.sum()), 1e-6))
        img = cv2.filter2D(img, -1, kernel)
        steps.append({"step": "motion_blur", "length_px": length, "angle_deg": round(angle)})
    # auto exposure: the mean luminance to a target, then a gamma
    lum = float(np.mean(img @ np.array([0.114, 0.587, 0.299], np.float32)))
    target = float(rng.uniform(0.3, 0.55))
    gain = float(np.clip(target / max(lum, 1e-3), 0.5, 4.0))
    gamma = float(rng.uniform(0.8, 1.25))
    img = np.clip(img * gain, 0, 1) ** np.float32(gamma)
    steps.append({"step": "exposure", "gain": round(gain, 3), "gamma": round(gamma, 3)})
    if rng.random() < 0.6:
        wb = rng.uniform(0.88, 1.12, 3).astype(np.float32)
        img = np.clip(img * wb, 0, 1)
        steps.append({"step": "white_balance", "bgr_gain": [round(float(v), 3) for v in wb]})
    out = (img * 255 + 0.5).astype(np.uint8)
    if rng.random() < 0.3:
        f = float(rng.uniform(0.5, 1.6))
        hsv = cv2.cvtColor(out, cv2.COLOR_BGR2HSV)
        hsv[..., 1] = np.clip(hsv[..., 1].astype(np.float32) * f, 0, 255).astype(np.uint8)
        out = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)
        steps.append({"step": "saturation", "factor": round(f, 3)})
    if rng.random() < 0.15:
        clip = float(rng.uniform(2.0, 6.0))
        lab = cv2.cvtColor(out, cv2.COLOR_BGR2LAB)
        tiles = max(2, round(8 * px))
        lab[..., 0] = cv2.createCLAHE(clipLimit=clip, tileGridSize=(tiles, tiles)).apply(
            np.ascontiguousarray(lab[..., 0]))
        out = cv2.cvtColor(lab, cv2.COLOR_LAB2BGR)
        steps.append({"step": "clahe", "clip": round(clip, 2)})
    if rng.random() < 0.75:
        sd = float(rng.uniform(1.0, 8.0))
        shot = float(rng.uniform(0.0, 0.04))
        o = out.astype(np.float32)
        noise = rng.standard_normal(o.shape, dtype=np.float32)
        o += noise * (np.float32(sd) + np.float32(shot) * o)
        out = np.clip(o + 0.5, 0, 255).astype(np.uint8)
        steps.append({"step": "noise", "sigma": round(sd, 2), "shot": round(shot, 3)})
    if rng.random() < 0.5:
        q = int(rng.integers(30, 96))
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, q])
        if ok:
            out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
            steps.append({"step": "jpeg", "quality": q})
    return out, steps


# -- files -----------------------------------------------------------------------------------------


def yolo_lines(boxes: Sequence[tuple[int, int, int, int]], width: int, height: int) -> str:
    """The YOLO label text of pixel boxes: ``0 cx cy w h`` normalised, one line each.

    Args:
        boxes: ``(x, y, w, h)`` pixel boxes (a pixel's box is 1 x 1).
        width: image width.
        height: image height.

    Returns:
        The file's text (empty for no boxes).

    Example:
        >>> yolo_lines([(10, 20, 30, 40)], 100, 200)
        '0 0.250000 0.200000 0.300000 0.200000\\n'
    """
    return "".join(f"0 {(x + w / 2) / width:.6f} {(y + h / 2) / height:.6f} "
                   f"{w / width:.6f} {h / height:.6f}\n" for x, y, w, h in boxes)


def clean_indices(n: int, fraction: float, seed: int) -> set[int]:
    """Which of ``n`` images are clean (no litter): ``round(n * fraction)`` of them, chosen
    with ``seed``.

    Args:
        n: how many images.
        fraction: the clean fraction (0 to 1).
        seed: the dataset's seed.

    Returns:
        The clean images' numbers.

    Example:
        >>> len(clean_indices(20, 0.15, 1))
        3
    """
    k = round(n * fraction)
    order = np.random.default_rng([seed, 2**31 - 1]).permutation(n)
    return {int(i) for i in order[:k]}


@dataclass(frozen=True)
class DatasetSummary:
    """What :func:`make_dataset` made."""

    images: int
    items: int
    clean: int
    seconds: float
    folder: Path

    @property
    def seconds_per_image(self) -> float:
        """Mean wall time per image."""
        return self.seconds / max(self.images, 1)


_NUMBERED = re.compile(r"^(\d{6,})\.(jpg|txt|png)$")


def _remove_stale(out: Path, n: int) -> int:
    """Numbered files of an earlier, larger dataset in ``out`` (index >= n): removed, so that
    the folder holds one dataset. Only in a folder with a ``dataset.json``."""
    if not (out / "dataset.json").is_file():
        return 0
    removed = 0
    for sub, ext in (("images", "jpg"), ("labels", "txt"), ("masks", "png")):
        folder = out / sub
        if not folder.is_dir():
            continue
        for p in folder.iterdir():
            mt = _NUMBERED.match(p.name)
            if mt and mt.group(2) == ext and int(mt.group(1)) >= n:
                p.unlink(missing_ok=True)
                removed += 1
    return removed


def make_dataset(worlds: Sequence[str | Path | World], n: int, out: str | Path, *,
                 seed: int = 0, size: tuple[int, int] = DEFAULT_SIZE,
                 clean_fraction: float = 0.15, command: str = "",
                 texture_size: int = TEXTURE_SIZE,
                 progress: Callable[[int, int], None] | None = None) -> DatasetSummary:
    """Make ``n`` labelled images in ``out``: ``images/``, ``labels/`` (YOLO), ``masks/``
    (uint16 instance PNGs), ``coco.json`` and ``dataset.json``.

    Args:
        worlds: world names or YAML paths (image ``i`` uses world ``i % len(worlds)``).
        n: how many images (1 to 100000).
        out: the output folder (created).
        seed: the dataset's seed; the same seed gives the same files.
        size: image (width, height).
        clean_fraction: the fraction of images with no litter (0 to 1).
        command: the command line, recorded in ``dataset.json``.
        texture_size: floor texture side in pixels.
        progress: called as ``progress(done, n)`` after each image.

    Returns:
        The counts and the time taken.

    Raises:
        InvalidParameterError: ``n``, ``size`` or ``clean_fraction`` out of range.
        ConfigError: an unknown world or a bad world file.
        OutputError: ``out`` cannot be used.
    """
    if not 1 <= n <= MAX_IMAGES:
        raise InvalidParameterError(f"--n {n}: must be from 1 to {MAX_IMAGES}")
    if not 0.0 <= clean_fraction <= 1.0:
        raise InvalidParameterError(f"--clean-fraction {clean_fraction:g}: must be 0 to 1")
    size = check_size(size)
    t0 = time.perf_counter()
    folder = ensure_folder(Path(out), "--out")
    with DatasetMaker(worlds, size, seed, texture_size) as maker:
        for sub in ("images", "labels", "masks"):
            ensure_folder(folder / sub, "--out")
        removed = _remove_stale(folder, n)
        clean = clean_indices(n, clean_fraction, seed)
        W, H = size
        records = []
        coco_images: list[dict[str, object]] = []
        coco_anns: list[dict[str, object]] = []
        n_items = 0
        for i in range(n):
            s = maker.sample(i, clean=i in clean)
            name = f"{i:06d}"
            ok, buf = cv2.imencode(".jpg", s.bgr, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
            if not ok:
                raise RuntimeError("OpenCV could not encode a JPEG")
            write_bytes_atomic(folder / "images" / f"{name}.jpg", buf.tobytes())
            write_text_atomic(folder / "labels" / f"{name}.txt", yolo_lines(s.boxes, W, H))
            write_image(folder / "masks" / f"{name}.png", s.mask)
            coco_images.append({"id": i + 1, "file_name": f"{name}.jpg", "width": W,
                                "height": H})
            for k, (x, y, w, h) in enumerate(s.boxes):
                coco_anns.append({"id": len(coco_anns) + 1, "image_id": i + 1,
                                  "category_id": 1, "bbox": [x, y, w, h],
                                  "area": int(np.count_nonzero(s.mask == k + 1)),
                                  "iscrowd": 0})
            n_items += len(s.boxes)
            labelled = [it for it in s.items if it.label is not None]
            records.append({"file": f"{name}.jpg", **s.params,
                            "labels": [{"kind": it.kind, "pose": it.pose, "look": it.look,
                                        "centre": [round(c, 4) for c in it.centre],
                                        "visible_px": it.visible_px,
                                        "visible_fraction": it.visible_fraction}
                                       for it in labelled]})
            if progress is not None:
                progress(i + 1, n)
    seconds = time.perf_counter() - t0
    write_json_atomic(folder / "coco.json", {
        "info": {"description": "floorsight simulated litter", "seed": seed},
        "images": coco_images, "annotations": coco_anns,
        "categories": [{"id": 1, "name": "litter", "supercategory": "litter"}]})
    from floorsight import __version__

    write_json_atomic(folder / "dataset.json", {
        "command": command, "floorsight": __version__, "seed": seed, "n": n,
        "worlds": [w.name for w in maker.worlds], "size": [W, H],
        "clean_fraction": clean_fraction, "clean_images": len(clean),
        "labelled_items": n_items, "seconds": round(seconds, 1),
        "min_pixels": min_pixels(W, H), "min_visible_fraction": MIN_VISIBLE_FRACTION,
        "stale_files_removed": removed,
        "layout": {"images": "images/NNNNNN.jpg (BGR JPEG, quality 95)",
                   "labels": "labels/NNNNNN.txt (YOLO: 0 cx cy w h, normalised)",
                   "masks": "masks/NNNNNN.png (uint16; k = the k-th label line, 0 = none)",
                   "coco": "coco.json (category 1 = litter)"},
        "images": records})
    return DatasetSummary(n, n_items, len(clean), seconds, folder)


def example_sheet(folder: str | Path, indices: Sequence[int], columns: int = 4,
                  thumb_width: int = 312) -> np.ndarray:
    """A contact sheet of made images with their labelled boxes drawn (green), each captioned
    with its world, floor and item count, for looking at a dataset.

    Args:
        folder: a folder :func:`make_dataset` wrote.
        indices: the images to show.
        columns: thumbnails per row.
        thumb_width: each thumbnail's width in pixels.

    Returns:
        The sheet, BGR.
    """
    import json

    from floorsight.io.images import read_image
    from floorsight.io.labels import read_yolo

    root = Path(folder)
    record = json.loads((root / "dataset.json").read_text())
    thumbs = []
    for i in indices:
        info = record["images"][i]
        img = read_image(root / "images" / info["file"])
        h, w = img.shape[:2]
        scale = thumb_width / w
        t = cv2.resize(img, (thumb_width, round(h * scale)), interpolation=cv2.INTER_AREA)
        for b in read_yolo(root / "labels" / (info["file"][:-4] + ".txt"), w, h):
            p0 = (round((b.cx - b.w / 2) * scale), round((b.cy - b.h / 2) * scale))
            p1 = (round((b.cx + b.w / 2) * scale), round((b.cy + b.h / 2) * scale))
            cv2.rectangle(t, p0, p1, (60, 220, 60), 1)
        text = f"{info['world']}, {info['floor']['kind']}, {info['items']} items"
        cv2.rectangle(t, (0, 0), (thumb_width, 15), (0, 0, 0), -1)
        cv2.putText(t, text, (3, 11), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (255, 255, 255), 1,
                    cv2.LINE_AA)
        thumbs.append(t)
    if not thumbs:
        return np.full((16, thumb_width, 3), 255, np.uint8)
    th = max(t.shape[0] for t in thumbs)
    cols = max(1, min(columns, len(thumbs)))
    rows = []
    for r in range(0, len(thumbs), cols):
        row = np.full((th, cols * thumb_width, 3), 255, np.uint8)
        for j, t in enumerate(thumbs[r:r + cols]):
            row[:t.shape[0], j * thumb_width:(j + 1) * thumb_width] = t
        rows.append(row)
    return np.vstack(rows)

