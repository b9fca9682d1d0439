"""Closed loop: the robot patrols the supermarket aisle in the simulator; the floor pipeline
must meet its targets, the thesis pipeline is measured beside it."""

from __future__ import annotations

import numpy as np
import pytest

from floorsight.errors import InvalidParameterError
from floorsight.eval.detection import evaluate
from floorsight.geometry.transform import Transform
from floorsight.pipeline import GarbagePipeline, PosedFrame
from floorsight.robots import robot_profile
from floorsight.runs.garbage import run_garbage
from floorsight.sim.patrol import PatrolResult, camera_waypoints, patrol_frames, run_patrol
from floorsight.sim.simulator import Simulator
from floorsight.sim.world_map import occupancy_from_world
from floorsight.types import Frame

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def patrol():
    return run_patrol("supermarket_aisle", seed=0,
                      robot=robot_profile("d435_floor", (424, 240)))


def test_floor_pipeline_meets_its_targets(patrol):
    truth = patrol.garbage_truth()
    assert 10 <= len(truth) <= 20
    m = evaluate(patrol.run.pipelines["floor"].positions(), truth)
    assert m.recall >= 0.9, m
    assert m.precision >= 0.9, m
    assert m.mean_error_m is not None and m.mean_error_m <= 0.05, m
    assert m.duplicates == 0, m
    ids = [t.id for t in patrol.run.pipelines["floor"].map.items()]
    assert ids == sorted(set(ids))


def test_thesis_pipeline_is_measured_on_the_same_run(patrol):
    m = evaluate(patrol.run.pipelines["thesis"].positions(), patrol.garbage_truth())
    assert 0.0 <= m.recall <= 1.0 and m.true_positives + m.false_negatives == 15
    # The reference method, measured: it is the baseline the floor pipeline improves on.
    floor = evaluate(patrol.run.pipelines["floor"].positions(), patrol.garbage_truth())
    assert floor.f1 > m.f1


def rgb_only_patrol(profile: str, size: tuple[int, int], seed: int):
    with Simulator("supermarket_aisle", robot_profile(profile, size), seed=seed,
                   garbage_seed=seed) as sim:
        grid = occupancy_from_world(sim.world)
        gp = GarbagePipeline("floor", grid=grid, use_depth=False)
        frames = patrol_frames(sim, camera_waypoints(sim), 0.25, 15.0, 120.0, True)
        run = run_garbage(frames, {"floor": gp})
        truth = PatrolResult(sim.world, run, sim.scene.objects, grid).garbage_truth()
    return evaluate(gp.positions(), truth), run.frames


def test_rgb_only_floor_pipeline_is_within_10_percent_of_the_rgbd_targets():
    """Issue 11: the same camera with its depth ignored (an RGB-only camera on the D435's
    mount) finds the litter with recall and precision >= 0.81 (10 % below the RGB-D 0.9),
    a mean error <= 5.5 cm and no duplicates. (The Waffle Pi's level camera 10 cm up does
    not reach this: docs/garbage.md.)"""
    m, frames = rgb_only_patrol("d435_floor", (424, 240), 0)
    assert frames > 500
    assert m.recall >= 0.81, m
    assert m.precision >= 0.81, m
    assert m.mean_error_m is not None and m.mean_error_m <= 0.055, m
    assert m.duplicates == 0, m


def test_the_waffle_pi_rgb_only_patrol_reaches_the_bar_on_its_cameras_route():
    """Issue 11's bar for the Waffle Pi (level camera 10 cm up, 640x480, no depth), seed 0:
    recall >= 0.81 and mean error <= 5.5 cm on the patrol planned for its camera (two
    lanes; measured 0.93, 2.5 cm; precision 0.48, guarded at 0.40). Down the middle it
    found 0.73 (docs/garbage.md)."""
    m, frames = rgb_only_patrol("waffle_pi", (640, 480), 0)
    assert frames > 1000                         # two lanes
    assert m.recall >= 0.81, m
    assert m.precision >= 0.40, m
    assert m.mean_error_m is not None and m.mean_error_m <= 0.055, m


def test_bad_frames_are_skipped_and_counted_and_bad_pipelines_refused_at_once():
    with pytest.raises(InvalidParameterError, match="pipeline 'Floor' is not known"):
        GarbagePipeline("Floor")
    sim = Simulator("supermarket_aisle", robot_profile("d435_floor", (212, 120)), seed=0)
    gp = GarbagePipeline("floor")
    step = sim.sense(scan=False)
    f = step.frame
    T_mb = Transform.from_pose2d(sim.pose)
    bad = Frame(f.stamp_ns, f.frame_id, f.bgr, f.camera_info, np.ones((10, 10), np.float32))
    assert gp.process(PosedFrame(bad, T_mb, sim.T_base_camera)) is None
    below = Transform(sim.T_base_camera.R, np.array([0.1, 0.0, -0.2]))   # under the floor
    assert gp.process(PosedFrame(f, T_mb, below)) is None
    assert gp.process(PosedFrame(f, T_mb, sim.T_base_camera)) is not None
    assert gp.skipped == {"bad_frame": 2} and gp.frames == 3
    sim.close()
