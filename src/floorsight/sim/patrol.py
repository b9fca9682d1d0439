"""A garbage patrol in the simulator: the robot drives the aisle along waypoints; the
simulator is a source of posed frames (pose and mount looked up in a transform tree, as
for a bag or a live robot) for the one garbage pipeline.

The default patrol is planned for the robot's camera (:mod:`floorsight.mapping.coverage`):
as many lanes down the aisle as put every point of the litter strip within the camera's
floor reach 1 m ahead: one down the middle for the D435 mount, two for the Waffle Pi.

Example:
    >>> wp = aisle_waypoints(load_world("supermarket_aisle"))
    >>> wp[0][0] < wp[-1][0]
    True
    >>> [y for _, y in aisle_waypoints(load_world("supermarket_aisle"), reach=0.6)]
    [-0.375, -0.375, 0.375, 0.375]
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from floorsight.control.waypoints import WaypointFollower
from floorsight.geometry.frames import TransformTree
from floorsight.mapping.coverage import coverage_lanes, floor_reach, lane_waypoints
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.pipeline.garbage import FrameResult, PosedFrame
from floorsight.pipeline.params import GarbageParams
from floorsight.robots import RobotProfile, robot_profile
from floorsight.runs.garbage import GarbageRun, run_garbage
from floorsight.sim.scene import ObjectTruth
from floorsight.sim.simulator import BASE_FRAME, SimStep, Simulator
from floorsight.sim.viewer import RunWatcher
from floorsight.sim.world import World, load_world
from floorsight.sim.world_map import occupancy_from_world


@dataclass
class PatrolResult:
    """Everything a patrol produced: the garbage run and the world's ground truth."""

    world: World
    run: GarbageRun
    truth: list[ObjectTruth]
    grid: OccupancyGrid
    sim_seconds: float = 0.0

    def garbage_truth(self) -> np.ndarray:
        """True garbage positions (N x 2)."""
        return np.array([o.position[:2] for o in self.truth
                         if o.category == "garbage"]).reshape(-1, 2)


def litter_strip(world: World) -> tuple[float, float]:
    """The band of the aisle's width (y_min, y_max) that litter lies in: the scatter region's
    and the listed items' together, the centre line when there are neither."""
    ys = [float(g.position[1]) for g in world.garbage]
    if world.scatter_garbage is not None:
        ys += [float(c[1]) for c in world.scatter_garbage.region]
    return (min(ys), max(ys)) if ys else (0.0, 0.0)


def aisle_waypoints(world: World, margin: float = 0.6, reach: float | None = None
                    ) -> list[tuple[float, float]]:
    """Waypoints down the aisle, from the spawn to the far end.

    Args:
        world: the aisle world (its floor, spawn and litter strip).
        margin: how far short of the far end the patrol stops (m).
        reach: the camera's :func:`~floorsight.mapping.coverage.floor_reach`; None drives
            down the middle.

    Returns:
        The waypoints: down the middle, or back and forth in as many lanes as put every
        point of the litter strip within ``reach`` of one.
    """
    half = world.floor.size[0] / 2
    x0, x1 = world.spawn.x + 0.5, half - margin
    if reach is None:
        return [(x0, 0.0), (x1, 0.0)]
    return lane_waypoints(x0, x1, coverage_lanes(*litter_strip(world), reach))


def camera_waypoints(sim: Simulator, margin: float = 0.6) -> list[tuple[float, float]]:
    """The aisle patrol planned for the simulated robot's camera (its floor reach 1 m
    ahead, :func:`aisle_waypoints`)."""
    return aisle_waypoints(sim.world, margin, floor_reach(sim.camera_info, sim.T_base_camera))


def patrol_frames(sim: Simulator, route: Sequence[tuple[float, float]], speed: float = 0.25,
                  rate: float = 15.0, max_seconds: float = 120.0, use_true_pose: bool = True,
                  on_step: Callable[[float, float], None] | None = None,
                  on_sim_step: Callable[[SimStep], None] | None = None,
                  scan: bool = False) -> Iterator[PosedFrame]:
    """Drive ``route`` and yield one posed frame per camera frame.

    Args:
        sim: the simulator (its robot must have a camera).
        route: waypoints (x, y) in the world (map) frame.
        speed: driving speed (m/s); rate: steps per second.
        max_seconds: simulated time limit.
        use_true_pose: the map pose is the true pose (a localised robot); False uses the
            drifting odometry.
        on_step: called with (simulated seconds done, expected total), for progress.
        on_sim_step: called with every simulator step (to record it as a bag, say).
        scan: simulate the laser too (for recordings).

    Returns:
        An iterator of posed frames: the frame, the base's map pose and the camera mount
        at its stamp (from a tree).
    """
    follower = WaypointFollower(route, speed=speed)
    length = sum(float(np.hypot(b[0] - a[0], b[1] - a[1]))
                 for a, b in zip([(sim.pose.x, sim.pose.y), *route[:-1]], route, strict=True))
    expected = min(max_seconds, length / speed + 2.0)
    tree = TransformTree(tolerance_ns=1_000_000)
    cam_frame = sim.camera_info.frame_id
    tree.set_static(BASE_FRAME, cam_frame, sim.T_base_camera)
    dt = 1.0 / rate
    while not follower.done and sim.time_s < max_seconds:
        step = sim.step(follower.command(sim.pose), dt, scan=scan)
        if on_sim_step is not None:
            on_sim_step(step)
        pose = step.truth.pose if use_true_pose else sim.odom_in_world(step.odom.pose)
        tree.add_pose("map", BASE_FRAME, step.stamp_ns, pose)
        if step.frame is not None:
            s = step.stamp_ns
            yield PosedFrame(step.frame, tree.lookup("map", BASE_FRAME, s),
                             tree.lookup(BASE_FRAME, cam_frame, s))
        if on_step is not None:
            on_step(sim.time_s, expected)


def run_patrol(
    world: World | str = "supermarket_aisle",
    seed: int = 0,
    pipelines: Sequence[str] = ("floor", "thesis"),
    robot: RobotProfile | None = None,
    rate: float = 15.0,
    max_seconds: float = 120.0,
    waypoints: Sequence[tuple[float, float]] | None = None,
    speed: float = 0.25,
    sample_every: int = 60,
    on_step: Callable[[float, float], None] | None = None,
    use_true_pose: bool = True,
    params: GarbageParams | None = None,
    on_result: Callable[[PosedFrame, dict[str, FrameResult | None]], None] | None = None,
    on_sim_step: Callable[[SimStep], None] | None = None,
    scan: bool = False,
    view: bool = False,
) -> PatrolResult:
    """Drive the patrol and run every pipeline on each frame (:func:`run_garbage`).

    Args:
        world: the world (or its name); seed: litter placement and noise.
        pipelines: the pipelines to run on the same frames (the first is the main one).
        robot: the robot profile (default: the low D435 of a cleaning robot, 848x480).
        waypoints: the route (default: :func:`camera_waypoints`, planned for the camera).
        rate, max_seconds, speed, use_true_pose, on_step: see :func:`patrol_frames`.
        sample_every: keep every n-th frame's results for pictures.
        params: the pipelines' thresholds.
        on_result: called with each frame and its results (see :func:`run_garbage`).
        on_sim_step, scan: see :func:`patrol_frames` (the live views log the scans).
        view: watch the patrol in the simulator window (:mod:`floorsight.sim.viewer`).

    Returns:
        The run, the ground truth and the world's occupancy grid.
    """
    w = world if isinstance(world, World) else load_world(world)
    prof = robot if robot is not None else robot_profile("d435_floor", (848, 480))
    with Simulator(w, prof, seed=seed, garbage_seed=seed) as sim:
        grid = occupancy_from_world(sim.world)
        route = list(waypoints) if waypoints is not None else camera_waypoints(sim)
        watcher = RunWatcher(sim, view)

        def each_step(step: SimStep) -> None:
            if on_sim_step is not None:
                on_sim_step(step)
            watcher.on_step(step)

        frames = patrol_frames(sim, route, speed, rate, max_seconds, use_true_pose, on_step,
                               on_sim_step=each_step, scan=scan)
        try:
            run = run_garbage(frames, pipelines, params, grid, sample_every,
                              on_result=on_result)
        finally:
            watcher.close()
        return PatrolResult(sim.world, run, sim.scene.objects, grid, sim.time_s)
