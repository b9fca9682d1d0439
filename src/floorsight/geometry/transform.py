"""Rigid transforms in 3-D (rotation matrix + translation), with roll/pitch/yaw helpers.

Convention: ``T_a_b`` maps points from frame ``b`` into frame ``a`` (``p_a = T_a_b @ p_b``),
so ``T_a_c = T_a_b @ T_b_c``.

Example:
    >>> T = Transform.from_xyz_rpy((1, 0, 0), (0, 0, np.pi / 2))
    >>> np.round(T.apply([1, 0, 0]), 6).tolist()
    [1.0, 1.0, 0.0]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from floorsight.types import Pose2D


def wrap_angle(a: float) -> float:
    """``a`` wrapped into [-pi, pi) (the one angle wrap of floorsight).

    Example:
        >>> round(wrap_angle(3 * math.pi / 2), 6)
        -1.570796
    """
    return (a + math.pi) % (2 * math.pi) - math.pi


def contiguous_bearings(b: np.ndarray) -> np.ndarray:
    """The bearings (rad) of one object's points made contiguous around their circular
    mean, so that their min and max bound the object even when it straddles +-pi (a camera
    looking backwards): the result may leave [-pi, pi).

    Example:
        >>> [round(float(v), 2) for v in contiguous_bearings(np.array([3.1, -3.1]))]
        [3.1, 3.18]
    """
    b = np.asarray(b, np.float64)
    if len(b) == 0:
        return b
    ref = math.atan2(float(np.sin(b).mean()), float(np.cos(b).mean()))
    return ref + (b - ref + math.pi) % (2 * math.pi) - math.pi


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix of fixed-axis roll (x), pitch (y), yaw (z): R = Rz(yaw) Ry(pitch) Rx(roll).

    This is ROS's (tf's) convention.

    Args:
        roll: rotation about x, in radians.
        pitch: rotation about y, in radians.
        yaw: rotation about z, in radians.

    Returns:
        3 x 3 float64 rotation matrix.
    """
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_to_matrix` (pitch in [-pi/2, pi/2]).

    Example:
        >>> [round(a, 6) for a in matrix_to_rpy(rpy_to_matrix(0.1, -0.2, 0.3))]
        [0.1, -0.2, 0.3]
    """
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    roll = float(np.arctan2(R[2, 1], R[2, 2]))
    yaw = float(np.arctan2(R[1, 0], R[0, 0]))
    return roll, pitch, yaw


def matrix_to_quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion ``(x, y, z, w)`` of a rotation matrix (ROS order).

    Example:
        >>> [round(q, 6) for q in matrix_to_quaternion(np.eye(3))]
        [0.0, 0.0, 0.0, 1.0]
    """
    m = R
    t = m[0, 0] + m[1, 1] + m[2, 2]
    if t > 0:
        s = 0.5 / np.sqrt(t + 1.0)
        w, x, y, z = 0.25 / s, (m[2, 1] - m[1, 2]) * s, (m[0, 2] - m[2, 0]) * s, (
            m[1, 0] - m[0, 1]) * s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (
            m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (
            m[1, 2] + m[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (
            m[1, 2] + m[2, 1]) / s, 0.25 * s
    q = np.array([x, y, z, w])
    q /= np.linalg.norm(q)
    if q[3] < 0:
        q = -q
    return float(q[0]), float(q[1]), float(q[2]), float(q[3])


def quaternion_to_matrix(q: Sequence[float]) -> np.ndarray:
    """Rotation matrix of a quaternion ``(x, y, z, w)``."""
    x, y, z, w = (float(v) for v in q)
    n = x * x + y * y + z * z + w * w
    s = 2.0 / n if n > 0 else 0.0
    return np.array(
        [
            [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
            [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
            [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
        ]
    )


# Rotation from an optical frame (z forward, x right, y down) into its link frame
# (x forward, y left, z up): the columns are the optical axes in link coordinates.
R_LINK_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Transform:
    """A rigid transform: ``p' = R p + t``."""

    R: np.ndarray
    t: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "R", np.asarray(self.R, np.float64).reshape(3, 3))
        object.__setattr__(self, "t", np.asarray(self.t, np.float64).reshape(3))

    @classmethod
    def identity(cls) -> Transform:
        """The transform that changes nothing."""
        return cls(np.eye(3), np.zeros(3))

    @classmethod
    def from_xyz_rpy(cls, xyz: Sequence[float], rpy: Sequence[float]) -> Transform:
        """From a translation and fixed-axis roll, pitch, yaw (radians)."""
        return cls(rpy_to_matrix(*rpy), np.asarray(xyz, np.float64))

    @classmethod
    def from_pose2d(cls, pose: Pose2D) -> Transform:
        """The transform of a planar pose (z = 0, rotation about z by ``yaw``).

        Example:
            >>> Transform.from_pose2d(Pose2D(1.0, 2.0, 0.0)).t.tolist()
            [1.0, 2.0, 0.0]
        """
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return cls(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
                   np.array([pose.x, pose.y, 0.0]))

    def to_pose2d(self) -> Pose2D:
        """The planar part (x, y, yaw) of this transform.

        Example:
            >>> Transform.from_xyz_rpy((1.0, 2.0, 0.3), (0.0, 0.0, 0.5)).to_pose2d().yaw
            0.5
        """
        return Pose2D(float(self.t[0]), float(self.t[1]),
                      math.atan2(self.R[1, 0], self.R[0, 0]))

    @classmethod
    def from_quaternion(cls, xyz: Sequence[float], q: Sequence[float]) -> Transform:
        """From a translation and a quaternion ``(x, y, z, w)``, as ROS messages carry them."""
        return cls(quaternion_to_matrix(q), np.asarray(xyz, np.float64))

    def quaternion(self) -> tuple[float, float, float, float]:
        """The rotation as a unit quaternion ``(x, y, z, w)``."""
        return matrix_to_quaternion(self.R)

    def interpolate(self, other: Transform, f: float) -> Transform:
        """The transform a fraction ``f`` of the way to ``other``: linear in translation,
        spherical-linear (shortest arc) in rotation.

        Example:
            >>> a = Transform.identity()
            >>> b = Transform.from_xyz_rpy((2.0, 0.0, 0.0), (0.0, 0.0, 1.0))
            >>> m = a.interpolate(b, 0.25)
            >>> round(float(m.t[0]), 3), round(m.to_pose2d().yaw, 3)
            (0.5, 0.25)
        """
        q0 = np.array(self.quaternion())
        q1 = np.array(other.quaternion())
        dot = float(q0 @ q1)
        if dot < 0:
            q1, dot = -q1, -dot
        if dot > 0.9995:
            q = q0 + f * (q1 - q0)
        else:
            th = math.acos(min(1.0, dot))
            q = (math.sin((1 - f) * th) * q0 + math.sin(f * th) * q1) / math.sin(th)
        return Transform(quaternion_to_matrix(q / np.linalg.norm(q)),
                         self.t + f * (other.t - self.t))

    @classmethod
    def from_matrix(cls, T: np.ndarray) -> Transform:
        """From a 4x4 homogeneous matrix."""
        return cls(T[:3, :3], T[:3, 3])

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous matrix."""
        T = np.eye(4)
        T[:3, :3] = self.R
        T[:3, 3] = self.t
        return T

    def __matmul__(self, other: Transform) -> Transform:
        return Transform(self.R @ other.R, self.R @ other.t + self.t)

    def inverse(self) -> Transform:
        """The transform the other way round."""
        return Transform(self.R.T, -self.R.T @ self.t)

    def apply(self, points: np.ndarray | Sequence[float]) -> np.ndarray:
        """Transform one point (3,) or many (N x 3)."""
        p = np.asarray(points, np.float64)
        return p @ self.R.T + self.t

    def xyz_rpy(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Translation and roll, pitch, yaw."""
        x, y, z = (float(v) for v in self.t)
        return (x, y, z), matrix_to_rpy(self.R)
