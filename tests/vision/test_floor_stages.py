"""The floor pipeline's cheap stages against the plain computations they replace: the
shrunk-median floor level, the two-step shrink and the per-component statistics."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from floorsight.geometry.camera import floor_depth
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform, rpy_to_matrix
from floorsight.types import CameraInfo
from floorsight.vision import garbage as fg


def _floor_scene(seed: int = 0) -> tuple[np.ndarray, CameraInfo, Transform, np.ndarray]:
    """A dark floor with a lamp's glow, a few bright, dark and coloured items and a
    standing box, seen by a camera 0.45 m up looking 35 degrees down, with exact depth."""
    w, h = 424, 240
    cam = CameraInfo(w, h, np.array([[300.0, 0, 211.5], [0, 300.0, 119.5], [0, 0, 1]]))
    R = rpy_to_matrix(0.0, np.radians(35), 0.0) @ R_LINK_OPTICAL
    T = Transform(R, np.array([0.0, 0.0, 0.45]))
    depth = floor_depth(cam, T).astype(np.float32)
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    glow = 60 * np.exp(-((xx - 300) ** 2 + (yy - 60) ** 2) / (2 * 40.0 ** 2))
    grey = (35 + glow + rng.normal(0, 2, (h, w))).clip(0, 255).astype(np.uint8)
    bgr = cv2.merge([grey, grey, grey])
    cv2.rectangle(bgr, (60, 150), (75, 160), (235, 235, 235), -1)      # paper
    cv2.circle(bgr, (200, 190), 8, (5, 5, 5), -1)                       # dark item
    cv2.rectangle(bgr, (330, 170), (345, 180), (30, 160, 220), -1)     # orange peel
    cv2.rectangle(bgr, (120, 80), (135, 110), (200, 200, 200), -1)     # standing box ...
    depth[80:111, 120:136] -= 0.06                                     # ... nearer than the floor
    return bgr, cam, T, depth


def test_floor_background_is_near_the_full_size_median_and_ignores_small_items():
    bgr, *_ = _floor_scene()
    grey = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    full = cv2.medianBlur(grey, 31).astype(int)
    fast = fg.floor_background(grey, 31).astype(int)
    assert np.abs(fast - full).mean() < 2.0
    assert abs(int(fast[155, 67]) - int(full[155, 67])) <= 4      # the paper does not lift it
    assert fast[155, 67] < 80 and grey[155, 67] > 200


def test_floor_background_of_a_small_window_is_the_plain_median():
    g = np.random.default_rng(1).integers(0, 255, (30, 40)).astype(np.uint8)
    assert np.array_equal(fg.floor_background(g, 5), cv2.medianBlur(g, 5))


@pytest.mark.parametrize("size", [(1920, 1080), (1280, 720), (848, 480), (640, 480)])
def test_shrink_is_close_to_one_area_resize(size):
    rng = np.random.default_rng(2)
    small = rng.integers(0, 255, (size[1] // 24, size[0] // 24, 3)).astype(np.uint8)
    img = cv2.resize(small, size, interpolation=cv2.INTER_LINEAR)   # smooth texture
    target = (424, round(424 * size[1] / size[0]))
    fast = fg.shrink(img, target).astype(int)
    ref = cv2.resize(img, target, interpolation=cv2.INTER_AREA).astype(int)
    assert fast.shape == ref.shape
    assert np.abs(fast - ref).mean() < 3.0


def test_component_statistics_match_a_per_component_loop():
    bgr, cam, T, depth = _floor_scene()
    p = fg.FloorParams()
    work = fg.work_image(bgr, cam, depth, p.work_width)
    geo = fg.floor_geometry(work, T, p)
    mask = (cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY) > 150).astype(np.uint8) * 255
    n, labels, _, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    px = fg._ComponentPixels(mask, labels, n, geo)
    pts = geo.points
    for i in range(1, n):
        p_i = pts[labels == i]
        p_i = p_i[np.isfinite(p_i).all(axis=1)]
        for q in (95.0, 50.0, 0.0, 100.0):
            assert px.height_percentile(i, q) == pytest.approx(
                float(np.percentile(p_i[:, 2], q)), abs=1e-6)
        far = np.hypot(p_i[:, 0] - geo.camera_xyz[0], p_i[:, 1] - geo.camera_xyz[1]).max()
        assert px.far[i] == pytest.approx(float(far), abs=1e-5)
        assert np.allclose(px.points(i, most=10 ** 6), p_i, atol=1e-5)
        rows = len(np.unique(np.nonzero(labels == i)[0]))
        assert len(px.points(i, most=50)) <= 50 + 2 * rows      # a sample + row ends


def test_the_scene_segments_into_its_items():
    bgr, cam, T, depth = _floor_scene()
    seg = fg.segment_floor(bgr, cam, T, depth)
    found = sorted((round(c.blob.cx), round(c.blob.cy), c.cue) for c in seg.candidates)
    centres = [(67, 155), (200, 190), (337, 175), (127, 95)]
    for u, v in centres:
        assert any(abs(x - u) <= 4 and abs(y - v) <= 8 for x, y, _ in found), (u, v, found)
    standing = [c for c in seg.candidates if (c.height_m or 0) > 0.02]
    assert len(standing) == 1 and standing[0].floor_xy is not None


def test_flat_nonzero_and_median_match_numpy():
    rng = np.random.default_rng(5)
    for shape in ((37, 53), (1, 9), (4, 4)):
        m = rng.random(shape) > 0.6
        assert np.array_equal(fg._flat_nonzero(m), np.flatnonzero(m))
        assert np.array_equal(fg._flat_nonzero(m.astype(np.uint8) * 255), np.flatnonzero(m))
    assert len(fg._flat_nonzero(np.zeros((3, 4), bool))) == 0
    for n in (1, 2, 3, 10, 11):
        v = rng.integers(0, 256, n).astype(np.uint8)       # no uint8 overflow
        assert fg._median(v) == pytest.approx(float(np.median(v)))
        f = rng.normal(size=n).astype(np.float32)
        assert fg._median(f) == pytest.approx(float(np.median(f)), abs=1e-6)


def test_a_large_components_sample_spans_its_whole_outline():
    """A 40 x 120 px sheet (4800 px, sampled every 5th pixel): the sample keeps each row's
    ends, so the footprint is the full one and a 41 x 11 cm sheet is not called a line."""
    _, cam, T, depth = _floor_scene()
    p = fg.FloorParams()
    work = fg.work_image(np.zeros((240, 424, 3), np.uint8), cam, depth, p.work_width)
    geo = fg.floor_geometry(work, T, p)
    mask = np.zeros((240, 424), np.uint8)
    mask[150:190, 200:320] = 255
    n, labels, _, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    px = fg._ComponentPixels(mask, labels, n, geo)
    full = fg._footprint(px.points(1, most=10 ** 6))
    sampled_pts = px.points(1)
    assert len(sampled_pts) < 4800 / 2
    assert fg._footprint(sampled_pts) == pytest.approx(full, abs=1e-3)


def test_negative_depth_counts_as_far_not_near():
    _, cam, T, depth = _floor_scene()
    depth = depth.copy()
    depth[100:110, 100:110] = -3.5                    # garbage in: still measured far
    p = fg.FloorParams()
    work = fg.work_image(np.zeros((240, 424, 3), np.uint8), cam, depth, p.work_width)
    geo = fg.floor_geometry(work, T, p)
    idx = np.array([105 * 424 + 105])
    assert geo.horizontal_range_at(idx)[0] > 3.0


def test_rgb_only_geometry_is_made_once_per_mount():
    _, cam, T, _ = _floor_scene()
    p = fg.FloorParams()
    work = fg.work_image(np.zeros((240, 424, 3), np.uint8), cam, None, p.work_width)
    a, b = fg.floor_geometry(work, T, p), fg.floor_geometry(work, T, p)
    assert a.plane_points is b.plane_points and a.region is b.region
    assert not a.plane_points.flags.writeable
    finite = np.isfinite(a.plane_points).all(axis=2)
    assert np.allclose(a.plane_points[finite][:, 2], 0.0, atol=1e-5)   # on the floor


def test_mirror_images_are_judged_on_the_right_side_of_a_sight_line_across_pi():
    """A standing item straight behind the base (its sight line straddles +-pi) drops the
    flat blob in front of it on the same line of sight, and no flat blob elsewhere."""
    from floorsight.vision.blobs import Blob

    def flat(x: float, y: float) -> fg.Candidate:
        blob = Blob(10.0, 0.0, 0.0, (0, 0, 1, 1), np.zeros((1, 2), np.int32))
        return fg.Candidate(blob, (0.0, 0.0, 0.0), "bright", np.array([[x, y, 0.0]] * 3),
                            0.05, 0.05, 0.0, (x, y))

    d = np.array([[-1.5, 0.01], [-1.5, -0.01]])             # the item, 1.5 m behind
    sight = [fg._sight_line(np.column_stack([d, [0.05, 0.05]]), np.zeros(2))]
    assert sight[0][2] - sight[0][1] < 0.1                   # not a whole-circle span
    mirror, beside = flat(-1.3, 0.0), flat(-1.3, 0.8)
    kept, dropped = fg._drop_mirror_images([mirror, beside], sight, np.zeros(2),
                                           fg.FloorParams())
    assert dropped == 1 and kept == [beside]
