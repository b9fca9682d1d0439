"""Pose lookup at the image stamp: interpolation, not 'latest'; gaps and ends raise."""

from __future__ import annotations

import math

import pytest

from floorsight.errors import TransformLookupError
from floorsight.geometry.frames import PoseBuffer, TransformTree
from floorsight.geometry.transform import Transform
from floorsight.types import Pose2D


def test_interpolates_between_samples_including_yaw_across_pi():
    b = PoseBuffer()
    b.add(0, Pose2D(0.0, 0.0, math.pi - 0.1))
    b.add(2_000_000, Pose2D(2.0, 4.0, -math.pi + 0.1))
    p = b.at(1_000_000)
    assert (p.x, p.y) == pytest.approx((1.0, 2.0))
    assert abs(abs(p.yaw) - math.pi) < 1e-9           # through pi, not through 0


def test_out_of_order_samples_and_ends():
    b = PoseBuffer(tolerance_ns=5)
    b.add(100, Pose2D(1.0, 0.0, 0.0))
    b.add(0, Pose2D(0.0, 0.0, 0.0))
    assert b.at(50).x == pytest.approx(0.5)
    assert b.at(103).x == 1.0
    with pytest.raises(TransformLookupError, match="after the last pose"):
        b.at(200)
    with pytest.raises(TransformLookupError, match="before the first pose"):
        b.at(-100)
    with pytest.raises(TransformLookupError, match="no pose samples"):
        PoseBuffer().at(0)


def test_gap_between_samples_is_not_bridged():
    b = PoseBuffer(max_gap_ns=10)
    b.add(0, Pose2D(0, 0, 0))
    b.add(100, Pose2D(1, 0, 0))
    with pytest.raises(TransformLookupError, match="gap"):
        b.at(50)


def test_tree_chains_static_and_stamped_links():
    tree = TransformTree()
    tree.set_static("base_footprint", "camera", Transform.from_xyz_rpy((0.1, 0, 0.4), (0, 0, 0)))
    tree.add_pose("map", "base_footprint", 0, Pose2D(0.0, 0.0, 0.0))
    tree.add_pose("map", "base_footprint", 10, Pose2D(1.0, 0.0, math.pi / 2))
    T = tree.lookup("map", "camera", 10)
    assert T.t.tolist() == pytest.approx([1.0, 0.1, 0.4])
    back = tree.lookup("camera", "map", 10)
    assert (back @ T).t.tolist() == pytest.approx([0, 0, 0], abs=1e-12)
    tree.set_static("world", "other", Transform.identity())
    with pytest.raises(TransformLookupError, match="not connected"):
        tree.lookup("map", "other", 0)
