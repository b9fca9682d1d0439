"""Patrol lanes from the camera's floor footprint: how many lanes a robot must drive down a
strip of floor for its camera to see every point of it from close by.

A camera sees a floor point to its side only until the point leaves the image's edge: a
low, level camera (a Waffle Pi's, 10 cm up, 62° wide) loses an item 0.7 m to the side
1.1 m before it reaches it, and from that far on the floor plane one image row spans several
centimetres of floor (there is no depth to help). :func:`floor_reach` is half the width of
the floor the camera sees at ``close_range_m`` ahead of it; :func:`coverage_lanes` spaces
lanes so that every point of the strip lies within that reach of one lane, and
:func:`lane_waypoints` joins them into a back-and-forth patrol.

Example:
    >>> import math
    >>> from floorsight.pipeline.garbage import mount_from_height_pitch
    >>> from floorsight.types import CameraInfo
    >>> cam = CameraInfo.from_fov(640, 480, math.radians(62.2))
    >>> reach = floor_reach(cam, mount_from_height_pitch(0.1, 0.0))
    >>> round(reach, 2)
    0.6
    >>> coverage_lanes(-0.75, 0.75, reach)
    [-0.375, 0.375]
    >>> lane_waypoints(-4.0, 4.0, [-0.375, 0.375])
    [(-4.0, -0.375), (4.0, -0.375), (4.0, 0.375), (-4.0, 0.375)]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from floorsight.errors import InvalidParameterError
from floorsight.geometry.camera import normalised, project
from floorsight.geometry.transform import Transform
from floorsight.types import CameraInfo

# The default close range: one row of a 424-px-wide work image spans about 3 cm of floor
# there for a camera 10 cm up (the Waffle Pi's), the floor-plane range sigma the garbage
# map's RGB-only rules confirm items with comfortably.
CLOSE_RANGE_M = 1.0
# The reach is searched to this far to each side (1 mm steps).
MAX_REACH_M = 20.0


def floor_reach(cam: CameraInfo, T_base_cam: Transform,
                close_range_m: float = CLOSE_RANGE_M) -> float:
    """Half the width of the floor the camera sees ``close_range_m`` ahead of it.

    Measured across the base's forward axis from the base's centre line, on both sides:
    the smaller of the two (a camera mounted off centre reaches less far on one side, and
    on the way back that side is the other; planning with the smaller side never leaves a
    gap, though it may ask for a lane more than an offset lane would need). At most
    ``MAX_REACH_M``.

    Args:
        cam: the camera model (its image size and distortion bound the view).
        T_base_cam: the optical frame -> base transform (the camera mount).
        close_range_m: how far ahead of the camera, along the floor, in metres (> 0).

    Returns:
        The reach in metres (0 when only the floor straight ahead is in view), to 1 mm.

    Raises:
        InvalidParameterError: a range that is not positive, or a camera that does not see
            the floor straight ahead at that range.
    """
    if not (math.isfinite(close_range_m) and close_range_m > 0):
        raise InvalidParameterError(f"close_range_m = {close_range_m}: must be > 0")
    x = float(T_base_cam.t[0]) + close_range_m
    side = np.linspace(0.0, MAX_REACH_M, round(MAX_REACH_M * 1000) + 1)
    reach = math.inf
    for sign in (1.0, -1.0):
        inside = _in_view(cam, T_base_cam, np.full_like(side, x), sign * side)
        if not inside[0]:
            ahead = np.linspace(0.0, 20.0, 2001)
            seen = np.flatnonzero(_in_view(cam, T_base_cam, T_base_cam.t[0] + ahead,
                                           np.zeros_like(ahead)))
            where = (f"it sees the floor straight ahead from {ahead[seen[0]]:.2f} m to "
                     f"{ahead[seen[-1]]:.2f} m" if len(seen) else
                     "it sees no floor straight ahead within 20 m")
            raise InvalidParameterError(
                f"the camera does not see the floor {close_range_m:g} m ahead of it: {where} "
                "(choose a close range there, or check the mount)")
        out = np.flatnonzero(~inside)
        reach = min(reach, float(side[out[0] - 1]) if len(out) else float(side[-1]))
    return round(reach, 3)


def _in_view(cam: CameraInfo, T_base_cam: Transform, x: np.ndarray, y: np.ndarray
             ) -> np.ndarray:
    """Whether the floor points (x, y, 0) of the base frame fall inside the image (and, for
    a distorted camera, are where its model maps them: a lens polynomial folds points far
    outside the view back into the image, and undistorting such a pixel finds another ray)."""
    p = T_base_cam.inverse().apply(np.stack([x, y, np.zeros_like(x)], axis=1))
    uv = project(cam, p)
    inside = np.isfinite(uv).all(axis=1) & (uv[:, 0] >= 0) & (uv[:, 0] <= cam.width - 1) \
        & (uv[:, 1] >= 0) & (uv[:, 1] <= cam.height - 1)
    if cam.distorted and inside.any():
        xn, yn = normalised(cam, uv[inside, 0], uv[inside, 1])
        q = p[inside]
        ex, ey = q[:, 0] / q[:, 2], q[:, 1] / q[:, 2]
        back = np.hypot(xn - ex, yn - ey) <= 1e-3 * (1.0 + np.hypot(ex, ey))
        inside[np.flatnonzero(inside)[~back]] = False
    return inside


def coverage_lanes(y_min: float, y_max: float, reach: float) -> list[float]:
    """Lane offsets across the strip ``[y_min, y_max]``: as few lanes as put every point of
    it within ``reach`` of one, centred in equal bands.

    Args:
        y_min, y_max: the strip's sides, in metres across the patrol's direction.
        reach: the camera's floor reach (:func:`floor_reach`), in metres.

    Returns:
        The lanes' offsets in increasing order (one lane in the middle when it suffices).

    Raises:
        InvalidParameterError: an empty strip or a reach that is not positive.
    """
    if not (math.isfinite(y_min) and math.isfinite(y_max) and y_max >= y_min):
        raise InvalidParameterError(f"strip [{y_min}, {y_max}]: need y_min <= y_max")
    if not (math.isfinite(reach) and reach > 0):
        raise InvalidParameterError(f"reach = {reach}: must be > 0 (the camera sees no floor "
                                    "to its sides at the close range)")
    n = max(1, math.ceil((y_max - y_min) / (2.0 * reach) - 1e-9))
    band = (y_max - y_min) / n
    return [y_min + band * (i + 0.5) for i in range(n)]


def lane_waypoints(x_start: float, x_end: float, lanes: Sequence[float]
                   ) -> list[tuple[float, float]]:
    """A back-and-forth patrol: down the first lane from ``x_start`` to ``x_end``, back
    along the next, and so on.

    Args:
        x_start, x_end: where the lanes start and end, along the patrol's direction (m).
        lanes: the lanes' offsets across it (:func:`coverage_lanes`), in driving order.

    Returns:
        Two waypoints (x, y) a lane.
    """
    route: list[tuple[float, float]] = []
    for i, y in enumerate(lanes):
        a, b = (x_start, x_end) if i % 2 == 0 else (x_end, x_start)
        route += [(a, float(y)), (b, float(y))]
    return route
