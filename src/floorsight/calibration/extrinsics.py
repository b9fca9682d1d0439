"""The camera's pose relative to the laser (and so to the base), from a checkerboard.

Two methods:

- **third point** (the thesis's): one upright board in front of the robot with its first
  inner corner on the laser plane. camera -> board from the board's pose (PnP); board ->
  laser from the laser's line on the board (its direction, and its centre from the two
  ends); chained into camera -> laser.
- **point-to-plane** (more data): several board poses; each gives the board plane in the
  camera frame (PnP) and the laser points that fall on the board. The camera -> laser
  transform is the least-squares fit of every laser point onto its plane, with a
  covariance from the residuals.

Example:
    >>> T = Transform.from_xyz_rpy((0.13, -0.05, 0.0), (0.0, 0.0, 0.0))
    >>> static_transform_args(T, "base_scan", "camera_link")
    '0.13 -0.05 0 0 0 0 base_scan camera_link'
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import least_squares

from floorsight.calibration.intrinsics import board_points, find_corners
from floorsight.errors import CalibrationError
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform, matrix_to_rpy
from floorsight.types import CameraInfo, LaserScan


@dataclass(frozen=True)
class BoardSpec:
    """Inner corners, square size and the white margin beyond the outer squares (m)."""

    cols: int = 9
    rows: int = 6
    square: float = 0.025
    margin: float = 0.03

    @property
    def width(self) -> float:
        """Width of the white backing (what the laser sees)."""
        return (self.cols + 1) * self.square + 2 * self.margin


def board_pose(image: np.ndarray, camera: CameraInfo, board: BoardSpec) -> Transform:
    """Pose of an upright checkerboard in the camera's optical frame, by PnP on its corners.

    The board frame has its origin at the top-left inner corner as the camera sees it (the
    corner order is flipped when OpenCV reports them from the right), x to the right along
    the columns, y down the rows and z into the board.

    Args:
        image: BGR uint8 (or grey) image showing the whole board.
        camera: intrinsics of the camera that took ``image`` (``K`` and ``D`` are used).
        board: inner-corner count and square size (metres) of the board.

    Returns:
        ``T_cam_board``: maps points in the board frame into the camera optical frame
        (translation in metres).

    Raises:
        CalibrationError: the board is not found, or solvePnP fails on its corners.
    """
    corners = find_corners(image, (board.cols, board.rows))
    if corners is None:
        raise CalibrationError(f"no {board.cols}x{board.rows} board in the image")
    if corners[0, 0] > corners[-1, 0]:      # OpenCV may start at either end
        corners = corners[::-1]
    obj = board_points(board.cols, board.rows, board.square)
    ok, rvec, tvec = cv2.solvePnP(obj, corners, camera.K, camera.D,
                                  flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        raise CalibrationError("solvePnP failed on the board's corners")
    R, _ = cv2.Rodrigues(rvec)
    return Transform(R, tvec.reshape(3))


def board_scan_points(scan: LaserScan, max_range: float = 1.5,
                      sector: float = math.radians(60)) -> np.ndarray:
    """The laser points that fall on the board: the largest run of returns in front of the robot.

    Returns count as candidates when they are finite, closer than ``max_range`` and within
    ``sector`` of straight ahead (+x). Walking the candidates in angle order, a run continues
    while each range differs by less than 0.05 m from the previous candidate's (invalid
    returns in between do not break a run).

    Args:
        scan: the laser scan, in the laser frame (x forward, y left).
        max_range: farthest return considered, in metres.
        sector: half-width of the cone around +x that is searched, in radians.

    Returns:
        N x 2 float64 array of (x, y) points in the laser frame, in metres, ordered by angle.

    Raises:
        CalibrationError: no return in the sector closer than ``max_range``.
    """
    angles = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges))
    ang = (angles + math.pi) % (2 * math.pi) - math.pi
    ok = np.isfinite(scan.ranges) & (scan.ranges < max_range) & (np.abs(ang) < sector)
    order = np.argsort(ang)
    runs: list[list[int]] = []
    for i in order:
        if ok[i] and runs and runs[-1] and ok[runs[-1][-1]] and \
                abs(scan.ranges[i] - scan.ranges[runs[-1][-1]]) < 0.05:
            runs[-1].append(int(i))
        elif ok[i]:
            runs.append([int(i)])
    if not runs:
        raise CalibrationError("no laser returns in front of the robot: is the board there?")
    best = max(runs, key=len)
    r = scan.ranges[best].astype(np.float64)
    return np.stack([r * np.cos(angles[best]), r * np.sin(angles[best])], axis=1)


def _line(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroid and unit direction of the best line through 2-D points."""
    c = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - c)
    return c, vt[0]


def third_point(image: np.ndarray, scan: LaserScan, camera: CameraInfo,
                board: BoardSpec) -> Transform:
    """Camera -> laser transform from one upright board whose first inner corner is on the
    laser plane (the thesis's "third point" method).

    Chains ``T_cam_board`` from :func:`board_pose` with ``T_laser_board`` built from the line
    the laser draws on the board: its direction gives the board's x axis, its normal (pointed
    away from the laser) the z axis, and the middle of the segment, shifted by half the board
    width less the margin and one square, the first inner corner.

    Args:
        image: BGR uint8 image of the board, taken at the same time as ``scan``.
        scan: laser scan seeing the board (see :func:`board_scan_points`).
        camera: intrinsics of the camera.
        board: board geometry; ``width``, ``margin`` and ``square`` locate the first corner.

    Returns:
        ``T_laser_cam``: maps points in the camera optical frame into the laser frame
        (translation in metres).

    Raises:
        CalibrationError: the board is not found in the image, no laser returns are in front
            of the robot, or fewer than 5 laser points lie on the board.
    """
    T_cam_board = board_pose(image, camera, board)
    pts = board_scan_points(scan)
    if len(pts) < 5:
        raise CalibrationError(f"only {len(pts)} laser points on the board; move it nearer")
    centre, d = _line(pts)
    if d[1] > 0:            # x of the board points to the robot's right: -y in the laser
        d = -d
    normal = np.array([-d[1], d[0]])
    if np.dot(normal, centre) < 0:
        normal = -normal    # z into the board: away from the laser
    # The ends of the laser's segment are the backing's edges; its middle, the board's.
    along = (pts - centre) @ d
    mid = centre + d * (along.min() + along.max()) / 2
    offset = board.width / 2 - board.margin - board.square   # middle -> first corner
    origin = mid - d * offset
    x = np.array([d[0], d[1], 0.0])
    z = np.array([normal[0], normal[1], 0.0])
    y = np.cross(z, x)
    T_laser_board = Transform(np.stack([x, y, z], axis=1), np.array([*origin, 0.0]))
    return T_laser_board @ T_cam_board.inverse()


@dataclass(frozen=True)
class ExtrinsicsFit:
    """A least-squares camera -> laser fit with its 1-sigma uncertainty."""

    T_laser_cam: Transform
    sigma_xyz_m: tuple[float, float, float]
    sigma_rpy_rad: tuple[float, float, float]
    rms_m: float
    points: int


def point_to_plane(views: Sequence[tuple[np.ndarray, LaserScan]], camera: CameraInfo,
                   board: BoardSpec, initial: Transform | None = None) -> ExtrinsicsFit:
    """Camera -> laser transform from several board views by point-to-plane least squares.

    Each view gives the board plane in the camera frame (PnP) and the laser points on the
    board (z = 0 in the laser frame). Views where the board or its laser points are not found
    are skipped. The fit (Levenberg-Marquardt) puts every laser point onto its view's plane;
    the covariance comes from the residuals and is propagated to ``T_laser_cam``.

    Args:
        views: (BGR uint8 image, laser scan) pairs taken at the same time, one per board pose.
        camera: intrinsics of the camera.
        board: geometry of the board.
        initial: starting guess of ``T_laser_cam``; None starts from the optical frame
            aligned with the laser (``R_LINK_OPTICAL``, zero translation).

    Returns:
        The fit: ``T_laser_cam`` (optical frame -> laser frame), 1-sigma of x, y, z (metres)
        and roll, pitch, yaw (radians), RMS residual (metres) and the number of laser points.

    Raises:
        CalibrationError: fewer than 3 usable views (the fit needs planes of 3 directions),
            or views that do not constrain the transform (singular normal matrix).
    """
    planes, scans = [], []
    for image, scan in views:
        try:
            T_cb = board_pose(image, camera, board)
            pts = board_scan_points(scan)
        except CalibrationError:
            continue
        n = T_cb.R[:, 2]
        planes.append((n, float(n @ T_cb.t)))
        scans.append(np.hstack([pts, np.zeros((len(pts), 1))]))
    if len(planes) < 3:
        raise CalibrationError(f"{len(planes)} usable board views; at least 3 are needed, "
                               "with the board turned differently in each")
    T0 = initial if initial is not None else Transform(R_LINK_OPTICAL, np.zeros(3))
    # Unknown: T_cam_laser (laser points into the camera frame), as rotation vector + t.
    T0_cl = T0.inverse()
    r0, _ = cv2.Rodrigues(T0_cl.R)
    x0 = np.concatenate([r0.reshape(3), T0_cl.t])

    def residuals(x: np.ndarray) -> np.ndarray:
        R, _ = cv2.Rodrigues(x[:3])
        out = [(p @ R.T + x[3:]) @ n - d for (n, d), p in zip(planes, scans, strict=True)]
        return np.concatenate(out)

    sol = least_squares(residuals, x0, method="lm")
    R, _ = cv2.Rodrigues(sol.x[:3])
    T_cl = Transform(R, sol.x[3:])
    res = sol.fun
    dof = max(1, len(res) - 6)
    sigma2 = float(res @ res) / dof
    J = sol.jac
    try:
        cov = np.linalg.inv(J.T @ J) * sigma2
    except np.linalg.LinAlgError as err:
        raise CalibrationError("the board views do not constrain the transform; turn the "
                               "board more between views") from err
    # Propagate to T_laser_cam (inverse) numerically.
    T_lc = T_cl.inverse()
    base = _params(T_lc)
    eps = 1e-6
    Jinv = np.zeros((6, 6))
    for k in range(6):
        dx = np.zeros(6)
        dx[k] = eps
        Rk, _ = cv2.Rodrigues(sol.x[:3] + dx[:3])
        Jinv[:, k] = (_params(Transform(Rk, sol.x[3:] + dx[3:]).inverse()) - base) / eps
    cov_lc = Jinv @ cov @ Jinv.T
    s = np.sqrt(np.clip(np.diag(cov_lc), 0, None))
    return ExtrinsicsFit(T_lc, (float(s[0]), float(s[1]), float(s[2])),
                         (float(s[3]), float(s[4]), float(s[5])),
                         float(np.sqrt(np.mean(res ** 2))), len(res))


def _params(T: Transform) -> np.ndarray:
    return np.array([*T.t, *matrix_to_rpy(T.R)])


def static_transform_args(T_parent_child: Transform, parent: str, child: str) -> str:
    """Arguments of ``rosrun tf2_ros static_transform_publisher x y z yaw pitch roll parent
    child`` (note the yaw-pitch-roll order).

    Args:
        T_parent_child: transform mapping points in ``child`` into ``parent`` (metres).
        parent: parent frame id.
        child: child frame id.

    Returns:
        One line: x y z (metres) and yaw pitch roll (radians), each with 6 significant
        digits and values below 1e-12 written as ``0``, then the two frame ids.
    """
    (x, y, z), (roll, pitch, yaw) = T_parent_child.xyz_rpy()
    vals = [x, y, z, yaw, pitch, roll]
    return " ".join(f"{v:.6g}" if abs(v) > 1e-12 else "0" for v in vals) + f" {parent} {child}"


def urdf_joint(T_parent_child: Transform, parent: str, child: str,
               name: str | None = None) -> str:
    """A fixed URDF joint for the transform.

    Args:
        T_parent_child: transform mapping points in ``child`` into ``parent`` (metres).
        parent: parent link name.
        child: child link name.
        name: joint name; None uses ``<child>_joint``.

    Returns:
        The ``<joint type="fixed">`` XML element (four lines) with ``origin xyz`` in metres
        and ``rpy`` in radians, 6 significant digits.
    """
    (x, y, z), (roll, pitch, yaw) = T_parent_child.xyz_rpy()
    return (f'<joint name="{name or child + "_joint"}" type="fixed">\n'
            f'  <parent link="{parent}"/>\n  <child link="{child}"/>\n'
            f'  <origin xyz="{x:.6g} {y:.6g} {z:.6g}" rpy="{roll:.6g} {pitch:.6g} {yaw:.6g}"/>\n'
            f'</joint>')


def scan_to_dict(scan: LaserScan) -> dict[str, object]:
    """A laser scan as JSON-friendly data (``ranges`` with null for no return)."""
    return {
        "stamp_ns": scan.stamp_ns, "frame_id": scan.frame_id,
        "angle_min": scan.angle_min, "angle_increment": scan.angle_increment,
        "range_min": scan.range_min, "range_max": scan.range_max,
        "ranges": [float(r) if np.isfinite(r) else None for r in scan.ranges],
    }


def scan_from_dict(d: dict, source: str = "scan") -> LaserScan:
    """The inverse of :func:`scan_to_dict`.

    Raises:
        CalibrationError: naming the source and the missing key.
    """
    try:
        ranges = np.array([np.inf if r is None else float(r) for r in d["ranges"]],
                          np.float32)
        return LaserScan(int(d.get("stamp_ns", 0)), str(d.get("frame_id", "base_scan")),
                         float(d["angle_min"]), float(d["angle_increment"]),
                         float(d.get("range_min", 0.0)), float(d.get("range_max", np.inf)),
                         ranges)
    except KeyError as err:
        raise CalibrationError(f"{source}: key {err} is missing from the scan") from err
    except (TypeError, ValueError) as err:
        raise CalibrationError(f"{source}: not a laser scan ({err})") from err
