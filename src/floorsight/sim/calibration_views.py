"""Checkerboard views rendered by the simulator through a known camera, for calibration.

Example:
    >>> views = board_views(2, robot_profile("waffle", (424, 240)), seed=0)
    >>> views[0].image.shape, views[0].T_cam_board.t[2] > 0.3
    ((240, 424, 3), True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from floorsight.geometry.transform import (
    R_LINK_OPTICAL,
    Transform,
    matrix_to_rpy,
    rpy_to_matrix,
)
from floorsight.sim.robot import RobotProfile, robot_profile
from floorsight.sim.simulator import Simulator
from floorsight.sim.world import Board, Floor, World
from floorsight.types import CameraInfo


@dataclass(frozen=True)
class BoardView:
    """One rendered view and the board's true pose (its centre, OpenCV-style board axes:
    x along columns, y along rows, z into the board) in the camera's optical frame."""

    name: str
    image: np.ndarray
    T_cam_board: Transform
    camera: CameraInfo


def world_with_board(board: Board, name: str = "calibration") -> World:
    """An empty world (no floor to speak of) holding one board."""
    return World(name=name, floor=Floor(size=(0.02, 0.02)), boards=[board],
                 sky=(0.55, 0.55, 0.55), ambient=0.5)


def board_for_camera_pose(T_world_cam: Transform, T_cam_board: Transform,
                          cols: int, rows: int, square: float) -> Board:
    """The :class:`Board` spec that puts the board at ``T_cam_board`` (optical frame)."""
    T_world_board = T_world_cam @ T_cam_board
    R_link = T_world_board.R @ R_LINK_OPTICAL.T
    roll, pitch, yaw = matrix_to_rpy(R_link)
    x, y, z = (float(v) for v in T_world_board.t)
    return Board(position=(x, y, z), rpy=(roll, pitch, yaw), cols=cols, rows=rows,
                 square=square)


def board_views(count: int = 15, robot: RobotProfile | None = None, seed: int = 0,
                cols: int = 9, rows: int = 6, square: float = 0.025) -> list[BoardView]:
    """``count`` views of a board at random poses filling the image, through ``robot``'s
    camera (an ideal pinhole: what calibration must recover)."""
    prof = robot if robot is not None else robot_profile("waffle", (848, 480))
    cam = prof.camera.info()
    rng = np.random.default_rng(seed)
    T_world_cam = prof.camera.T_base_optical()   # the robot stands at the origin
    views = []
    for i in range(count):
        d = rng.uniform(0.45, 0.8) * (square / 0.025)
        # Spread the board over the image: aim at a random point inside 70 % of the view.
        u = rng.uniform(-0.35, 0.35) * cam.width
        v = rng.uniform(-0.35, 0.35) * cam.height
        t = np.array([u / cam.fx * d, v / cam.fy * d, d])
        R = rpy_to_matrix(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                          rng.uniform(-0.3, 0.3))
        T_cb = Transform(R, t)
        board = board_for_camera_pose(T_world_cam, T_cb, cols, rows, square)
        with Simulator(world_with_board(board), prof, seed=seed + i, depth_noise=False) as sim:
            step = sim.sense(scan=False)
            assert step.frame is not None
            views.append(BoardView(f"board_{i:02d}", step.frame.bgr, T_cb, cam))
    return views
