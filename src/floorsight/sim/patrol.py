"""A garbage patrol in the simulator: the robot drives the aisle along waypoints while each
pipeline builds its garbage map from the same frames.

Example:
    >>> wp = aisle_waypoints(load_world("supermarket_aisle"))
    >>> wp[0][0] < wp[-1][0]
    True
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from floorsight.control.waypoints import WaypointFollower
from floorsight.mapping.garbage_pipeline import FrameResult, GarbagePipeline
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.sim.robot import RobotProfile, robot_profile
from floorsight.sim.scene import ObjectTruth
from floorsight.sim.simulator import Simulator
from floorsight.sim.world import World, load_world
from floorsight.sim.world_map import occupancy_from_world
from floorsight.types import Frame


@dataclass
class PatrolResult:
    """Everything a patrol produced."""

    world: World
    pipelines: dict[str, GarbagePipeline]
    truth: list[ObjectTruth]
    trajectory: list[tuple[int, float, float, float]]
    grid: OccupancyGrid
    samples: list[tuple[Frame, dict[str, FrameResult | None]]] = field(default_factory=list)
    sim_seconds: float = 0.0

    def garbage_truth(self) -> np.ndarray:
        """True garbage positions (N x 2)."""
        return np.array([o.position[:2] for o in self.truth
                         if o.category == "garbage"]).reshape(-1, 2)


def aisle_waypoints(world: World, margin: float = 0.6) -> list[tuple[float, float]]:
    """Waypoints down the middle of the aisle, from the spawn to the far end."""
    half = world.floor.size[0] / 2
    x0 = world.spawn.x
    return [(x0 + 0.5, 0.0), (half - margin, 0.0)]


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
) -> PatrolResult:
    """Drive the patrol and run every pipeline on each frame.

    The map pose is the simulator's true pose (a localised robot); with
    ``use_true_pose=False`` it is the drifting odometry.

    Args:
        on_step: called with (simulated seconds done, expected total) for progress.
    """
    w = world if isinstance(world, World) else load_world(world)
    prof = robot if robot is not None else robot_profile("d435_floor", (848, 480))
    sim = Simulator(w, prof, seed=seed, garbage_seed=seed)
    grid = occupancy_from_world(sim.world)
    runs = {p: GarbagePipeline(p, sim.T_base_camera, grid=grid) for p in pipelines}
    route = list(waypoints) if waypoints is not None else aisle_waypoints(sim.world)
    follower = WaypointFollower(route, speed=speed)
    length = sum(float(np.hypot(b[0] - a[0], b[1] - a[1]))
                 for a, b in zip([(sim.pose.x, sim.pose.y), *route[:-1]], route, strict=True))
    expected = min(max_seconds, length / speed + 2.0)
    trajectory = []
    samples = []
    dt = 1.0 / rate
    n = 0
    with sim:
        while not follower.done and sim.time_s < max_seconds:
            cmd = follower.command(sim.pose)
            step = sim.step(cmd, dt, scan=False)
            pose = step.truth.pose if use_true_pose else sim.odom_in_world(step.odom.pose)
            trajectory.append((step.stamp_ns, pose.x, pose.y, pose.yaw))
            results = {}
            for name, gp in runs.items():
                gp.poses.add(step.stamp_ns, pose)
                assert step.frame is not None
                results[name] = gp.process(step.frame, keep_steps=n % sample_every == 0)
            if n % sample_every == 0 and step.frame is not None:
                samples.append((step.frame, results))
            n += 1
            if on_step is not None:
                on_step(sim.time_s, expected)
        objects = sim.scene.objects
        sim_seconds = sim.time_s
    return PatrolResult(sim.world, runs, objects, trajectory, grid, samples, sim_seconds)
