"""Closed loop: the robot patrols the supermarket aisle in the simulator; the floor pipeline
must meet its targets, the thesis pipeline is measured beside it."""

from __future__ import annotations

import numpy as np
import pytest

from floorsight.eval.detection import evaluate
from floorsight.geometry.frames import PoseBuffer
from floorsight.mapping.garbage_pipeline import GarbagePipeline
from floorsight.sim.patrol import run_patrol
from floorsight.sim.robot import robot_profile
from floorsight.sim.simulator import Simulator
from floorsight.types import Frame, Pose2D

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def patrol():
    return run_patrol("supermarket_aisle", seed=0,
                      robot=robot_profile("d435_floor", (424, 240)))


def test_floor_pipeline_meets_its_targets(patrol):
    truth = patrol.garbage_truth()
    assert 10 <= len(truth) <= 20
    m = evaluate(patrol.pipelines["floor"].positions(), truth)
    assert m.recall >= 0.9, m
    assert m.precision >= 0.9, m
    assert m.mean_error_m is not None and m.mean_error_m <= 0.05, m
    assert m.duplicates == 0, m
    ids = [t.id for t in patrol.pipelines["floor"].map.items()]
    assert ids == sorted(set(ids))


def test_thesis_pipeline_is_measured_on_the_same_run(patrol):
    m = evaluate(patrol.pipelines["thesis"].positions(), patrol.garbage_truth())
    assert 0.0 <= m.recall <= 1.0 and m.true_positives + m.false_negatives == 15
    # The reference method, measured: it is the baseline the floor pipeline improves on.
    floor = evaluate(patrol.pipelines["floor"].positions(), patrol.garbage_truth())
    assert floor.f1 > m.f1


def test_frames_without_a_pose_or_with_bad_depth_are_skipped_and_counted():
    sim = Simulator("supermarket_aisle", robot_profile("d435_floor", (212, 120)), seed=0)
    gp = GarbagePipeline("floor", sim.T_base_camera, PoseBuffer(tolerance_ns=1000))
    step = sim.sense(scan=False)
    assert gp.process(step.frame) is None                      # no pose yet
    gp.poses.add(step.stamp_ns - 10**9, Pose2D(0, 0, 0))
    assert gp.process(step.frame) is None                      # pose stream ends earlier
    gp.poses.add(step.stamp_ns, sim.pose)
    f = step.frame
    bad = Frame(f.stamp_ns, f.frame_id, f.bgr, f.camera_info, np.ones((10, 10), np.float32))
    assert gp.process(bad) is None
    assert gp.process(f) is not None
    assert gp.skipped == {"no_pose": 2, "bad_frame": 1}
    assert gp.map.items(confirmed_only=False) == [] or all(
        np.isfinite([t.x, t.y]).all() for t in gp.map.items(confirmed_only=False))
    sim.close()
