"""Localisation: robust depth, the transform chain, and what is never guessed."""

from __future__ import annotations

import numpy as np
import pytest

from floorsight.geometry.transform import R_LINK_OPTICAL, Transform
from floorsight.mapping.localise import localise
from floorsight.types import CameraInfo, Pose2D
from floorsight.vision.blobs import find_blobs
from floorsight.vision.garbage import Candidate

CAM = CameraInfo.from_fov(64, 48, np.deg2rad(90))
T_LEVEL = Transform(R_LINK_OPTICAL, np.array([0.1, 0.0, 0.0]))   # level camera, 10 cm ahead


def blob_candidate(x0: int, y0: int, size: int = 6) -> Candidate:
    m = np.zeros((48, 64), np.uint8)
    m[y0:y0 + size, x0:x0 + size] = 255
    return Candidate(find_blobs(m)[0], (200.0, 200.0, 200.0), "thesis")


def test_median_depth_ignores_nan_zero_and_one_wild_pixel():
    depth = np.full((48, 64), 2.0, np.float32)
    depth[20:23, 29:35] = np.nan
    depth[23, 29:32] = 0.0
    depth[24, 30] = 9.0
    c = blob_candidate(29, 20)   # centred on the optical axis
    T_map_base = Transform.from_pose2d(Pose2D(1.0, 2.0, np.pi / 2))
    d = localise([c], CAM, T_LEVEL, T_map_base, 5, depth)[0]
    # 2 m ahead of a camera 10 cm in front of a base at (1, 2) facing +y.
    assert (d.x, d.y) == pytest.approx((1.0, 2.0 + 0.1 + 2.0), abs=0.02)
    assert d.stamp_ns == 5 and d.frame_id == "map"
    assert d.cov.shape == (2, 2) and np.all(np.linalg.eigvalsh(d.cov) > 0)


def test_no_valid_depth_means_no_detection():
    depth = np.full((48, 64), np.nan, np.float32)
    assert localise([blob_candidate(29, 20)], CAM, T_LEVEL, Transform.identity(), 0,
                    depth) == []


def test_rgb_only_uses_the_floor_ray_with_lower_confidence():
    T_down = Transform(
        Transform.from_xyz_rpy((0, 0, 0), (0, np.deg2rad(45), 0)).R @ R_LINK_OPTICAL,
        np.array([0.0, 0.0, 0.5]))
    c = blob_candidate(29, 21)   # the image centre: the ray at 45 degrees down
    d = localise([c], CAM, T_down, Transform.identity(), 0, None)[0]
    assert d.x == pytest.approx(0.5, abs=0.03) and d.confidence < 0.8


def test_rgb_only_range_sigma_follows_the_rows_floor_span():
    """Without depth the range is as good as one work-image row of floor: (r^2 + h^2) / (h f),
    so it grows with the square of the range and shrinks with the camera's height."""
    cam = CameraInfo.from_fov(424, 318, np.deg2rad(62.2))
    f = float(cam.K[1, 1])

    def range_sigma(height: float, r: float) -> float:
        mount = Transform(R_LINK_OPTICAL, np.array([0.0, 0.0, height]))
        c = Candidate(blob_candidate(29, 20).blob, (200.0, 200.0, 200.0), "bright",
                      floor_xy=(r, 0.0))
        d = localise([c], cam, mount, Transform.identity(), 1)[0]
        return float(np.sqrt(d.cov[0, 0]))          # along the line of sight (+x)

    for h, r in ((0.1, 1.0), (0.1, 2.0), (0.45, 2.0)):
        assert range_sigma(h, r) == pytest.approx(0.01 + (r * r + h * h) / (h * f), rel=1e-6)
    assert range_sigma(0.1, 2.0) > 3 * range_sigma(0.1, 1.0)
    assert range_sigma(0.45, 2.0) < range_sigma(0.1, 2.0) / 3
    # A 640 px camera is measured at the 424 px work width: its rows are 1.5x coarser.
    wide = CameraInfo.from_fov(640, 480, np.deg2rad(62.2))
    mount = Transform(R_LINK_OPTICAL, np.array([0.0, 0.0, 0.1]))
    c = Candidate(blob_candidate(29, 20).blob, (200.0, 200.0, 200.0), "bright",
                  floor_xy=(1.5, 0.0))
    d = localise([c], wide, mount, Transform.identity(), 1)[0]
    f_work = float(wide.K[1, 1]) * 424 / 640
    assert float(np.sqrt(d.cov[0, 0])) == pytest.approx(0.01 + (2.25 + 0.01) / (0.1 * f_work),
                                                        rel=1e-6)


def test_a_centroid_on_the_floor_plane_keeps_the_wide_sigma():
    """A candidate with no floor position of its own (the thesis pipeline without depth) is
    placed by its centroid's ray: its sigma is not a contact row's."""
    cam = CameraInfo.from_fov(64, 48, np.deg2rad(90))
    mount = Transform(R_LINK_OPTICAL, np.array([0.0, 0.0, 0.3]))
    d = localise([blob_candidate(29, 40)], cam, mount, Transform.identity(), 1)[0]
    r = float(np.hypot(d.x, d.y))
    assert float(np.sqrt(d.cov[0, 0])) == pytest.approx(0.01 + 0.002 * r * r + 0.03 * r,
                                                        rel=1e-3)
