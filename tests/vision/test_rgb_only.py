"""RGB-only measurement of floor-pipeline blobs (floorsight.vision.rgb_only) on synthetic
masks and images with a known camera and mount: a standing box, a painted lane line and a
flat paper, for the Waffle Pi's level camera 10 cm above the floor and the cleaning robot's
D435 0.45 m up and 35 degrees down."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from floorsight.errors import ConfigError
from floorsight.geometry.camera import project
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform
from floorsight.mapping.localise import localise
from floorsight.pipeline.garbage import mount_from_height_pitch
from floorsight.pipeline.params import garbage_params_from_dict
from floorsight.types import CameraInfo
from floorsight.vision.garbage import FloorParams, segment_floor
from floorsight.vision.rgb_only import (
    FloorLimits,
    RgbOnlyParams,
    filled,
    floor_rays,
    measure_component,
    standing_box_mask,
    without_dark_mirror,
    without_mirror_image,
)

PI_CAM = CameraInfo.from_fov(424, 318, math.radians(62.2))
PI_MOUNT = Transform(R_LINK_OPTICAL, np.array([0.0, 0.0, 0.103]))
D435_CAM = CameraInfo.from_fov(424, 240, math.radians(85.2))
D435_MOUNT = mount_from_height_pitch(0.45, math.radians(35.0))
CAMERAS = {"waffle_pi": (PI_CAM, PI_MOUNT), "d435": (D435_CAM, D435_MOUNT)}


def box_mask(cam: CameraInfo, mount: Transform, centre: tuple[float, float], length: float,
             width: float, height: float) -> np.ndarray:
    """Image mask of an axis-aligned box (length along x, width along y) on the floor."""
    cx, cy = centre
    corners = np.array([[cx + dx, cy + dy, z] for dx in (-length / 2, length / 2)
                        for dy in (-width / 2, width / 2) for z in {0.0, height}])
    uv = project(cam, mount.inverse().apply(corners))
    m = np.zeros((cam.height, cam.width), np.uint8)
    cv2.fillConvexPoly(m, cv2.convexHull(np.round(uv).astype(np.int32)), 1)
    return m.astype(bool)


def measure(mask: np.ndarray, cam: CameraInfo, mount: Transform,
            bgr: np.ndarray | None = None, limits: FloorLimits = FloorLimits()):
    dirs, points = floor_rays(cam, mount)
    rng = np.hypot(points[..., 0] - mount.t[0], points[..., 1] - mount.t[1])
    region = np.isfinite(rng) & (rng < limits.max_distance)
    ys, xs = np.nonzero(mask & region)
    x0, y0 = xs.min(), ys.min()
    inside = (mask & region)[y0 : ys.max() + 1, x0 : xs.max() + 1]
    return measure_component(inside, int(x0), int(y0), points, dirs, region, mount.t,
                             float(cam.K[0, 0]), limits, bgr)


@pytest.mark.parametrize("camera", sorted(CAMERAS))
@pytest.mark.parametrize("centre", [(0.8, 0.1), (1.5, -0.2), (2.2, 0.3)])
def test_a_standing_box_is_placed_by_where_it_meets_the_floor(camera, centre):
    cam, mount = CAMERAS[camera]
    m = measure(standing_box_mask(cam, mount, centre, 0.066, 0.12), cam, mount)
    assert m.rejected is None and m.standing
    err = float(np.hypot(*(m.position - np.array(centre))))
    # Half a row of floor at the contact (13 cm per row at 2.2 m for the Waffle Pi).
    _, points = floor_rays(cam, mount)
    r = np.hypot(points[:, 212, 0], points[:, 212, 1])
    row = np.nanmin(np.abs(np.diff(r))[np.abs(r[1:] - centre[0]) < 0.1])
    assert err < max(0.035, 0.6 * row), (m.position, centre, row)
    if camera == "d435":
        assert m.height_m == pytest.approx(0.12, rel=0.3)
    else:   # taller than the camera: cut at the working-distance row, a lower bound
        assert 0.01 < m.height_m < 0.13
    # Its width across the line of sight (a side of the measured size; the other is the
    # height, a lower bound when cut).
    assert min(abs(m.length_m - 0.066), abs(m.width_m - 0.066)) < 0.35 * 0.066
    assert m.sight_line is not None
    # The floor-plane footprint of the same pixels (what the pipeline used before) is far
    # behind the box: its top meets the floor beyond it, or not at all.
    p = points[standing_box_mask(cam, mount, centre, 0.066, 0.12)]
    p = p[np.isfinite(p).all(axis=1)]
    assert np.hypot(*(np.median(p[:, :2], axis=0) - np.array(centre))) > 0.1


@pytest.mark.parametrize("camera", sorted(CAMERAS))
def test_a_flat_paper_is_measured_on_the_floor(camera):
    cam, mount = CAMERAS[camera]
    across = measure(box_mask(cam, mount, (1.0, -0.1), 0.09, 0.15, 0.0), cam, mount)
    assert across.rejected is None and not across.standing
    assert float(np.hypot(*(across.position - np.array([1.0, -0.1])))) < 0.03
    assert across.length_m == pytest.approx(0.15, abs=0.04)
    assert across.height_m == 0.0 and across.sight_line is None
    # Lying along the line of sight its image is as deep as a small upright box's; the
    # call can go either way (the D435's does: standing), but it is placed right.
    along = measure(box_mask(cam, mount, (1.0, -0.1), 0.15, 0.09, 0.0), cam, mount)
    assert along.rejected is None
    assert float(np.hypot(*(along.position - np.array([1.0, -0.1])))) < 0.05


@pytest.mark.parametrize("camera", sorted(CAMERAS))
def test_a_painted_lane_line_stays_a_line(camera):
    cam, mount = CAMERAS[camera]
    line = box_mask(cam, mount, (1.3, 0.35), 1.6, 0.05, 0.0)     # 0.5 m to 2.1 m away
    m = measure(line, cam, mount)
    assert m.rejected == "line", m


def test_a_tall_item_standing_beyond_reach_is_cut_by_distance():
    m = measure(standing_box_mask(PI_CAM, PI_MOUNT, (2.75, 0.0), 0.066, 0.12), PI_CAM,
                PI_MOUNT)
    assert m.rejected == "cut_by_distance"


def item_with_reflection(cam: CameraInfo, mount: Transform, centre: tuple[float, float],
                         attached: bool) -> tuple[np.ndarray, np.ndarray]:
    """A grey image with a bright standing box and its dimmer mirror image below it (the
    box flipped about its contact row); returns the image and the candidate mask."""
    box = standing_box_mask(cam, mount, centre, 0.066, 0.12)
    ys = np.nonzero(box.any(axis=1))[0]
    top, bottom = int(ys.min()), int(ys.max())
    mirror = np.zeros_like(box)
    gap = 0 if attached else 2
    rows = np.arange(top, bottom + 1)
    dest = 2 * bottom + 1 + gap - rows
    keep = dest < box.shape[0]
    mirror[dest[keep]] = box[rows[keep]]
    img = np.full((*box.shape, 3), 40, np.uint8)
    shade = np.linspace(230, 150, bottom - top + 1).astype(np.uint8)   # lit from above
    for r, v in zip(rows, shade, strict=True):
        img[r][box[r]] = v
        if 2 * bottom + 1 + gap - r < box.shape[0]:
            rr = 2 * bottom + 1 + gap - r
            img[rr][mirror[rr]] = v // 2                                # glossy floor
    return img, box | mirror


def test_a_standing_items_mirror_image_is_cut_off_before_it_is_placed():
    centre = (1.2, 0.0)
    img, mask = item_with_reflection(PI_CAM, PI_MOUNT, centre, attached=True)
    with_mirror = measure(mask, PI_CAM, PI_MOUNT)               # no image: no mirror check
    cut = measure(mask, PI_CAM, PI_MOUNT, img)
    truth = np.array(centre)
    assert float(np.hypot(*(with_mirror.position - truth))) > 0.2   # placed far too near
    assert cut.rejected is None and cut.standing
    assert float(np.hypot(*(cut.position - truth))) < 0.045          # 4 cm a row here


def test_a_detached_mirror_image_below_a_brighter_item_is_rejected():
    img, mask = item_with_reflection(PI_CAM, PI_MOUNT, (1.2, 0.0), attached=False)
    box = standing_box_mask(PI_CAM, PI_MOUNT, (1.2, 0.0), 0.066, 0.12)
    reflection = mask & ~box
    assert measure(reflection, PI_CAM, PI_MOUNT, img).rejected == "reflection"
    assert measure(box, PI_CAM, PI_MOUNT, img).rejected is None


def test_mirror_split_needs_a_flipped_dimmer_copy():
    m = np.ones((10, 4), bool)
    uniform = np.full((10, 4), 200)
    assert without_mirror_image(m, uniform, RgbOnlyParams()) is m        # a flat paper
    fading = np.linspace(220, 120, 10)[:, None].repeat(4, 1)           # no flipped copy
    assert without_mirror_image(m, fading, RgbOnlyParams()) is m
    holed = np.ones((5, 3), bool)
    holed[1:4, 1] = False
    assert filled(holed).all()


def segment_pi_item(centre: tuple[float, float], params: FloorParams = FloorParams()):
    """The floor pipeline, RGB only, on a Waffle Pi view of a standing box with its mirror
    image (slightly blurred, as a lens would)."""
    img, _ = item_with_reflection(PI_CAM, PI_MOUNT, centre, attached=True)
    img = cv2.GaussianBlur(img, (3, 3), 0)
    return segment_floor(img, PI_CAM, PI_MOUNT, None, params)


def test_the_floor_pipeline_places_a_standing_item_without_depth():
    cam, mount = PI_CAM, PI_MOUNT
    # At 1.4 m the 12 cm box is 64 px tall. Nearer (76 px at 1.2 m) it is taller than the
    # brightness cue's local-floor window (~28 px at work size) and breaks up in the cue
    # before any RGB-only measurement: a known limit of the bright cue.
    centre = (1.4, 0.15)
    seg = segment_pi_item(centre)
    assert len(seg.candidates) == 1, seg.rejected
    c = seg.candidates[0]
    assert c.floor_xy is not None and c.height_m is not None and c.height_m > 0.02
    assert math.hypot(c.floor_xy[0] - centre[0], c.floor_xy[1] - centre[1]) < 0.06
    d = localise(seg.candidates, cam, mount, Transform.identity(), 1)[0]
    assert (d.x, d.y) == pytest.approx(c.floor_xy)
    # What localise did before: the blob's centroid ray on the floor, far behind the box.
    from floorsight.geometry.camera import floor_points
    old = floor_points(cam, mount, np.array([c.blob.cx]), np.array([c.blob.cy]))[0]
    assert math.hypot(old[0] - centre[0], old[1] - centre[1]) > 0.1
    assert d.confidence < 0.8                          # still a floor-plane (RGB) position


def test_rgb_only_params_are_checked_and_load_from_yaml_keys():
    with pytest.raises(ValueError, match="mirror_ratio"):
        RgbOnlyParams(mirror_ratio=1.5)
    with pytest.raises(ValueError, match="compact_ratio"):
        RgbOnlyParams(compact_ratio=0.5)
    with pytest.raises(ValueError, match="flat_slope"):
        RgbOnlyParams(flat_slope=0.5)
    p = garbage_params_from_dict({"floor": {"rgb_only": {"mirror_ratio": 0.6,
                                                         "min_width": 0.01}}})
    assert p.floor.rgb_only.mirror_ratio == 0.6 and p.floor.rgb_only.min_width == 0.01
    with pytest.raises(ConfigError, match=r"floor\.rgb_only\.top_touch"):
        garbage_params_from_dict({"floor": {"rgb_only": {"top_touch": 2.0}}}, "p.yaml")


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, math.pi])
def test_a_standing_item_is_measured_whichever_way_the_camera_looks(yaw):
    """Bearings are made contiguous: a camera looking backwards (its view straddling +-pi)
    measures a can as it does looking forwards (it was rejected as a line)."""
    from floorsight.geometry.transform import R_LINK_OPTICAL, rpy_to_matrix
    from floorsight.vision.rgb_only import FloorLimits, floor_rays, standing_box_mask

    cam = CameraInfo.from_fov(200, 150, np.deg2rad(60))
    mount = Transform(rpy_to_matrix(0, 0, yaw) @ R_LINK_OPTICAL, np.array([0.0, 0.0, 0.1]))
    dirs, points = floor_rays(cam, mount)
    region = np.isfinite(points[..., 0]) & (np.hypot(points[..., 0], points[..., 1]) < 2.8)
    centre = (math.cos(yaw), math.sin(yaw))
    box = standing_box_mask(cam, mount, centre, 0.06, 0.10)
    m = measure_component(box, 0, 0, points, dirs, region, mount.t, cam.K[0, 0],
                          FloorLimits())
    assert m.rejected is None and m.standing
    assert math.hypot(m.position[0] - centre[0], m.position[1] - centre[1]) < 0.05
    assert 0.04 < m.width_m < 0.09


def test_an_item_near_the_working_distance_is_seen_whole():
    """The floor is searched to ``search_distance`` (3.5 m), beyond the working distance
    (2.8 m): a can 2.3 m in front of a level camera 10 cm up, with its mirror image, is
    placed by its contact. Searched only to the working distance, the region cut it below
    its top and it was lost (cut by distance)."""
    centre = (2.3, 0.1)
    seg = segment_pi_item(centre)
    assert len(seg.candidates) == 1, seg.rejected
    xy = seg.candidates[0].floor_xy
    assert xy is not None and math.hypot(xy[0] - centre[0], xy[1] - centre[1]) < 0.06
    short = FloorParams(rgb_only=RgbOnlyParams(search_distance=2.8))
    assert segment_pi_item(centre, short).candidates == []
    with pytest.raises(ValueError, match="search_distance"):
        RgbOnlyParams(search_distance=0.0)


def dark_item_with_reflection(cam: CameraInfo, mount: Transform, centre: tuple[float, float]
                              ) -> tuple[np.ndarray, np.ndarray]:
    """A dark box 2.6 cm tall on a lighter floor, with its reflection below it: about as
    dark as the box, but a blend of the box and the floor (brighter, bluer)."""
    box = standing_box_mask(cam, mount, centre, 0.1, 0.026)
    ys = np.nonzero(box.any(axis=1))[0]
    top, bottom = int(ys.min()), int(ys.max())
    img = np.full((*box.shape, 3), 88, np.uint8)
    img[box] = (12, 17, 25)
    mirror = np.zeros_like(box)
    for r in range(top, bottom + 1):
        rr = 2 * bottom + 1 - r
        if rr < box.shape[0]:
            mirror[rr] = box[r]
    img[mirror & ~box] = (26, 26, 30)
    return img, box | mirror


@pytest.mark.parametrize("distance", [1.0, 1.4, 1.8])
def test_a_dark_items_reflection_is_cut_off_by_its_colour(distance):
    """A dark item's mirror image is as dark as the item, so the flipped-and-dimmer test
    cannot find it; it is told by the step in colour down the blob. Left on, it put the
    item 20-30 cm too near (the mirror's bottom taken for the contact)."""
    cam, mount = PI_CAM, PI_MOUNT
    centre = (distance, 0.05)
    img, mask = dark_item_with_reflection(cam, mount, centre)
    m = measure(mask, cam, mount, img)
    assert m.rejected is None and m.standing
    assert float(np.hypot(*(m.position - np.array(centre)))) < 0.06
    off = FloorLimits(rgb_only=RgbOnlyParams(dark_mirror_step=1e6))    # no colour split
    m_off = measure(mask, cam, mount, img, off)
    assert m_off.rejected is not None or \
        float(np.hypot(*(m_off.position - np.array(centre)))) > 0.12


def test_a_uniform_dark_blob_is_not_split():
    m = np.ones((10, 3), bool)
    box = np.full((10, 3, 3), 20, np.uint8)
    assert without_dark_mirror(m, box, RgbOnlyParams()) is m
    with pytest.raises(ValueError, match="dark_mirror_fit"):
        RgbOnlyParams(dark_mirror_fit=1.5)


def test_a_dark_blob_that_brightens_gradually_or_darkens_below_is_not_split():
    """Only a step to a brighter run below is a dark item's mirror image: a sheen
    brightening smoothly down a flat dark wrapper is not, nor a run darker below."""
    m = np.ones((20, 3), bool)
    ramp = np.linspace(20, 40, 20)[:, None, None].repeat(3, 1).repeat(3, 2).astype(np.uint8)
    assert without_dark_mirror(m, ramp, RgbOnlyParams()) is m
    short = np.ones((10, 3), bool)
    darker_below = np.zeros((10, 3, 3), np.uint8)
    darker_below[:5], darker_below[5:] = (26, 26, 30), (12, 17, 25)
    assert without_dark_mirror(short, darker_below, RgbOnlyParams()) is short
    step = np.zeros((10, 3, 3), np.uint8)
    step[:5], step[5:] = (12, 17, 25), (26, 26, 30)
    assert without_dark_mirror(short, step, RgbOnlyParams()).sum(axis=1).tolist() == \
        [3] * 5 + [0] * 5
