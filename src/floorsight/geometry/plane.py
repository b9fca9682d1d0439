"""The floor plane from depth, and the camera mount (height, pitch, roll) it implies.

A plane is ``n . X + offset = 0`` in the camera's optical frame with the unit normal ``n``
pointing up, towards the camera, so ``offset`` is the camera's height above the plane.
:func:`fit_floor_plane` finds it robustly (RANSAC over point triples whose normal is within
``max_tilt_deg`` of the expected up direction, so walls are never taken, then least squares
on the inliers); :func:`mount_from_plane` turns it into the camera link's height, pitch and
roll as REP-103 has them (positive pitch looks down), which :func:`mount_from_transform`
computes from a known camera mount for comparison.

Example:
    >>> rng = np.random.default_rng(0)
    >>> x, z = rng.uniform(-1, 1, 500), rng.uniform(1, 4, 500)
    >>> pts = np.stack([x, np.full(500, 0.42), z], axis=1)   # a level camera 0.42 m up
    >>> plane = fit_floor_plane(pts)
    >>> round(plane.offset, 3), [float(round(v, 3)) + 0.0 for v in plane.normal]
    (0.42, [0.0, -1.0, 0.0])
    >>> [round(v, 3) + 0.0 for v in mount_from_plane(plane)]   # height, pitch, roll
    [0.42, 0.0, 0.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from floorsight.errors import InvalidParameterError
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform, wrap_angle

#: The optical frame's up direction for a camera mounted level (its y axis points down).
OPTICAL_UP = np.array([0.0, -1.0, 0.0])


@dataclass(frozen=True)
class Plane:
    """``normal . X + offset = 0``; unit ``normal`` up (towards the camera).

    Attributes:
        inliers: points within the fit threshold; rms: their RMS distance (m).
    """

    normal: np.ndarray
    offset: float
    inliers: int = 0
    rms: float = 0.0

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed height of each point (N x 3) above the plane."""
        return np.asarray(points, np.float64) @ self.normal + self.offset


def _plane_from(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares plane through points (N >= 3), normal pointing to the origin's side."""
    c = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - c, full_matrices=False)
    n = vt[2]
    off = -float(n @ c)
    if off < 0:
        n, off = -n, -off
    return n, off


def fit_floor_plane(points: np.ndarray, threshold: float = 0.02, iterations: int = 300,
                    up: np.ndarray = OPTICAL_UP, max_tilt_deg: float = 45.0,
                    max_points: int = 20000, seed: int = 0) -> Plane:
    """The dominant plane of ``points`` (N x 3, optical frame; NaN rows ignored) whose
    normal is within ``max_tilt_deg`` of ``up``.

    Args:
        points: N x 3 points in the camera's optical frame (metres).
        threshold: inlier distance to the plane (metres).
        iterations: RANSAC draws.
        up: the expected floor normal direction in the optical frame.
        max_tilt_deg: largest angle between a candidate normal and ``up``.
        max_points: points are subsampled to this many.
        seed: the random draws' seed (the fit is repeatable).

    Returns:
        The plane (refined by least squares on its inliers) with its RMS residual.

    Raises:
        InvalidParameterError: fewer than 3 finite points, a non-positive threshold, no
            plane of that orientation holding at least 3 points, or a best plane above the
            camera.
    """
    p = np.asarray(points, np.float64).reshape(-1, 3)
    p = p[np.isfinite(p).all(axis=1)]
    if len(p) < 3:
        raise InvalidParameterError(f"a plane needs at least 3 valid points, got {len(p)}")
    if not threshold > 0:
        raise InvalidParameterError(f"threshold {threshold!r}: must be > 0 (metres)")
    rng = np.random.default_rng(seed)
    if len(p) > max_points:
        p = p[rng.choice(len(p), max_points, replace=False)]
    up_u = np.asarray(up, np.float64) / np.linalg.norm(up)
    cos_tilt = math.cos(math.radians(max_tilt_deg))
    best_n, best_off, best_count = None, 0.0, 0
    for _ in range(iterations):
        a, b, c = p[rng.choice(len(p), 3, replace=False)]
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        if norm < 1e-12:
            continue
        n /= norm
        if n @ up_u < 0:
            n = -n
        if n @ up_u < cos_tilt:
            continue
        off = -float(n @ a)
        if off <= 0:
            continue                        # above the camera: a ceiling, not a floor
        count = int(np.count_nonzero(np.abs(p @ n + off) < threshold))
        if count > best_count:
            best_n, best_off, best_count = n, off, count
    if best_n is None or best_count < 3:
        raise InvalidParameterError(
            f"no plane within {max_tilt_deg:g} degrees of the expected floor orientation")
    n, off = best_n, best_off
    for _ in range(2):                      # refine on the inliers, then again
        inl = p[np.abs(p @ n + off) < threshold]
        if len(inl) < 3:
            break
        n, off = _plane_from(inl)
    if n @ up_u < 0:
        raise InvalidParameterError("the best plane is above the camera (a ceiling, or a "
                                    "table seen from below), not a floor")
    d = p @ n + off
    inl_d = d[np.abs(d) < threshold]
    rms = float(np.sqrt(np.mean(inl_d ** 2))) if len(inl_d) else 0.0
    return Plane(n, off, len(inl_d), rms)


def _mount_from_up(u_link: np.ndarray, height: float) -> tuple[float, float, float]:
    u = u_link / np.linalg.norm(u_link)
    pitch = -math.asin(float(np.clip(u[0], -1.0, 1.0)))
    roll = math.atan2(float(u[1]), float(u[2]))
    return height, pitch, roll


def mount_from_plane(plane: Plane) -> tuple[float, float, float]:
    """(height m, pitch rad, roll rad) of the camera link above the plane, REP-103 angles
    (x forward, z up; positive pitch looks down), the yaw being unknown from a plane."""
    return _mount_from_up(R_LINK_OPTICAL @ plane.normal, plane.offset)


def mount_from_transform(T_base_cam: Transform) -> tuple[float, float, float]:
    """(height, pitch, roll) of a camera mount (optical frame -> base, floor z = 0), the
    same way :func:`mount_from_plane` has them.

    Example:
        >>> from floorsight.geometry.transform import rpy_to_matrix
        >>> T = Transform(rpy_to_matrix(0, math.radians(20), 0) @ R_LINK_OPTICAL, [0, 0, 0.5])
        >>> h, p, r = mount_from_transform(T)
        >>> round(h, 3), round(math.degrees(p), 3), round(math.degrees(r), 3) + 0.0
        (0.5, 20.0, 0.0)
    """
    n_opt = T_base_cam.R.T @ np.array([0.0, 0.0, 1.0])
    return _mount_from_up(R_LINK_OPTICAL @ n_opt, float(T_base_cam.t[2]))


def mount_on_plane(T_base_cam: Transform, plane: Plane) -> Transform:
    """``T_base_cam`` corrected so that ``plane`` (in the optical frame) is the floor z = 0:
    height, pitch and roll from the plane, the forward/left position and the yaw kept.

    A recorded mount is rarely exact to the 2 cm that tell litter from floor; the floor
    seen in depth is.

    Example:
        >>> from floorsight.geometry.transform import rpy_to_matrix
        >>> T = Transform(rpy_to_matrix(0, 0.3, 0.1) @ R_LINK_OPTICAL, [0.1, 0.0, 0.5])
        >>> level = Plane(np.array([0.0, -1.0, 0.0]), 0.45)      # level camera, 45 cm up
        >>> h, p, r = mount_from_transform(mount_on_plane(T, level))
        >>> round(h, 3), round(p, 6) + 0.0, round(r, 6) + 0.0
        (0.45, 0.0, 0.0)
    """
    from floorsight.geometry.transform import matrix_to_rpy, rpy_to_matrix

    height, pitch, roll = mount_from_plane(plane)
    _, _, yaw = matrix_to_rpy(T_base_cam.R @ R_LINK_OPTICAL.T)
    R = rpy_to_matrix(roll, pitch, yaw) @ R_LINK_OPTICAL
    return Transform(R, np.array([T_base_cam.t[0], T_base_cam.t[1], height]))


#: A floor seen in depth is believed when the camera is this high above it (metres) ...
FLOOR_HEIGHT_RANGE = (0.05, 3.0)
#: ... and it holds at least this many points.
MIN_FLOOR_POINTS = 500


def floor_problem(plane: Plane) -> str | None:
    """Why ``plane`` cannot be the floor under a robot's camera, or None: the camera must be
    ``FLOOR_HEIGHT_RANGE`` above it (a plane above the camera is a ceiling or a table seen
    from below; a height of 400 m is depth in the wrong unit) and it must hold
    ``MIN_FLOOR_POINTS`` points.

    Example:
        >>> floor_problem(Plane(np.array([0.0, -1.0, 0.0]), 0.42, inliers=9000)) is None
        True
        >>> floor_problem(Plane(np.array([0.0, -1.0, 0.0]), 411.5, inliers=9000))
        'the camera would be 411.500 m above it (allowed 0.05 to 3 m: is the depth in mm?)'
    """
    lo, hi = FLOOR_HEIGHT_RANGE
    if not lo <= plane.offset <= hi:
        return (f"the camera would be {plane.offset:.3f} m above it (allowed {lo:g} to "
                f"{hi:g} m: is the depth in mm?)")
    if plane.inliers < MIN_FLOOR_POINTS:
        return f"it holds {plane.inliers} points (at least {MIN_FLOOR_POINTS} needed)"
    return None


def mount_dict(hpr: tuple[float, float, float]) -> dict[str, float]:
    """(height m, pitch rad, roll rad) as JSON: ``height_m``, ``pitch_deg``, ``roll_deg``.

    Example:
        >>> mount_dict((0.4289, -0.06, -0.0))
        {'height_m': 0.4289, 'pitch_deg': -3.438, 'roll_deg': 0.0}
    """
    return {"height_m": round(hpr[0], 4) + 0.0,
            "pitch_deg": round(math.degrees(hpr[1]), 3) + 0.0,      # never -0.0
            "roll_deg": round(math.degrees(hpr[2]), 3) + 0.0}


@dataclass(frozen=True)
class MountCheck:
    """A recorded camera mount checked against the floor seen in depth.

    Attributes:
        verdict: ``agrees`` (the recorded mount puts the floor within ``tolerance``),
            ``corrected`` (it does not; the floor's height, pitch and roll are used), or
            ``not_floor`` (the plane found is too far from the recorded mount, holds too
            few points, or is no floor by :func:`floor_problem`: the recorded mount is
            kept).
        T_base_cam: the mount to use.
        recorded: (height m, pitch rad, roll rad) of the recorded mount.
        floor: the same, from the floor plane (:func:`mount_from_plane`).
        offset_m: the 90th percentile of the floor points' heights under the recorded
            mount (how far it puts the floor off z = 0).
        floor_share: the plane's inliers over the valid points.
        plane: the fitted plane.
    """

    verdict: str
    T_base_cam: Transform
    recorded: tuple[float, float, float]
    floor: tuple[float, float, float]
    offset_m: float
    floor_share: float
    plane: Plane

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly summary (heights in m, angles in degrees)."""
        return {"verdict": self.verdict, "recorded": mount_dict(self.recorded),
                "floor": mount_dict(self.floor), "offset_m": round(self.offset_m, 4),
                "floor_share": round(self.floor_share, 3),
                "rms_mm": round(1000 * self.plane.rms, 2)}


def check_mount_on_floor(T_base_cam: Transform, points: np.ndarray, tolerance: float = 0.01,
                max_height_change: float = 0.10, max_tilt_change_deg: float = 10.0,
                min_share: float = 0.05, threshold: float = 0.02) -> MountCheck:
    """Check a recorded mount against the floor plane in ``points`` and correct it when it
    puts the floor more than ``tolerance`` off z = 0.

    The floor is fitted (:func:`fit_floor_plane`, normal within 45° of the recorded
    mount's up); a plane whose height differs from the recorded one by more than
    ``max_height_change`` or whose pitch or roll by more than ``max_tilt_change_deg``, that
    holds less than ``min_share`` of the valid points, or that :func:`floor_problem`
    rejects, is not taken as the floor.

    Args:
        T_base_cam: the recorded mount (optical frame -> base, floor z = 0).
        points: N x 3 points in the optical frame (NaN rows ignored), e.g. from depth.
        tolerance: the recorded mount agrees when the floor's points lie within this of
            z = 0 (90th percentile, metres); the 2 cm height cue needs better than 2 cm.
        max_height_change: the largest correction of the height taken (metres).
        max_tilt_change_deg: the largest correction of pitch or roll taken (degrees).
        min_share: the least share of the valid points on the plane.
        threshold: inlier distance of the plane fit (metres).

    Returns:
        The verdict and the mount to use.

    Raises:
        InvalidParameterError: fewer than 3 valid points, or no plane near the floor's
            orientation.

    Example:
        >>> from floorsight.geometry.transform import rpy_to_matrix
        >>> rng = np.random.default_rng(1)
        >>> pts = np.stack([rng.uniform(-1, 1, 800), np.full(800, 0.40),
        ...                 rng.uniform(1, 4, 800)], axis=1)        # level, 0.40 m up
        >>> T = Transform(rpy_to_matrix(0, 0, 0) @ R_LINK_OPTICAL, [0, 0, 0.415])
        >>> c = check_mount_on_floor(T, pts)
        >>> c.verdict, round(c.offset_m, 3), round(float(c.T_base_cam.t[2]), 3)
        ('corrected', 0.015, 0.4)
        >>> check_mount_on_floor(Transform(T.R, [0, 0, 0.405]), pts).verdict
        'agrees'
    """
    p = np.asarray(points, np.float64).reshape(-1, 3)
    p = p[np.isfinite(p).all(axis=1)]
    up = T_base_cam.R.T @ np.array([0.0, 0.0, 1.0])
    plane = fit_floor_plane(p, threshold=threshold, up=up)
    recorded = mount_from_transform(T_base_cam)
    floor = mount_from_plane(plane)
    on = p[np.abs(plane.distance(p)) < threshold]
    z = (on @ T_base_cam.R.T + T_base_cam.t)[:, 2]
    offset = float(np.percentile(np.abs(z), 90)) if len(z) else float("inf")
    share = len(on) / max(len(p), 1)
    tilt = math.radians(max_tilt_change_deg)
    credible = (share >= min_share and floor_problem(plane) is None
                and abs(floor[0] - recorded[0]) <= max_height_change
                and abs(wrap_angle(floor[1] - recorded[1])) <= tilt
                and abs(wrap_angle(floor[2] - recorded[2])) <= tilt)
    if not credible and (share < min_share or floor_problem(plane) is not None):
        verdict, T = "not_floor", T_base_cam        # too little of a floor to say anything
    elif offset <= tolerance:
        verdict, T = "agrees", T_base_cam
    elif credible:
        verdict, T = "corrected", mount_on_plane(T_base_cam, plane)
    else:
        verdict, T = "not_floor", T_base_cam
    return MountCheck(verdict, T, recorded, floor, offset, share, plane)


def adjust_mount(T_base_cam: Transform, height: float = 0.0, pitch: float = 0.0,
                 roll: float = 0.0) -> Transform:
    """A camera mount raised and tilted, its forward/left position and yaw kept.

    Args:
        T_base_cam: the mount (optical frame -> base).
        height: metres to add to its height.
        pitch: radians to add to its pitch (REP-103: positive pitch looks down).
        roll: radians to add to its roll.

    Returns:
        The adjusted mount.

    Example:
        >>> from floorsight.geometry.transform import rpy_to_matrix
        >>> T = Transform(rpy_to_matrix(0, 0.3, 0) @ R_LINK_OPTICAL, [0.1, 0.0, 0.5])
        >>> h, p, r = mount_from_transform(adjust_mount(T, -0.02, 0.01, 0.0))
        >>> round(h, 3), round(p, 3), round(r, 3) + 0.0
        (0.48, 0.31, 0.0)
    """
    from floorsight.geometry.transform import matrix_to_rpy, rpy_to_matrix

    h0, p0, r0 = mount_from_transform(T_base_cam)
    _, _, yaw = matrix_to_rpy(T_base_cam.R @ R_LINK_OPTICAL.T)
    R = rpy_to_matrix(r0 + roll, p0 + pitch, yaw) @ R_LINK_OPTICAL
    return Transform(R, np.array([T_base_cam.t[0], T_base_cam.t[1], h0 + height]))
