"""Camera frames as drivers name them: the optical convention of REP 103 (z forward, x right,
y down), which every projection here uses, and the body convention (x forward, y left, z up)
that some drivers stamp their images with (ROS 2 Jazzy's Gazebo camera: ``camera_rgb_frame``;
many URDFs' ``camera_link``).

A floor-looking camera's optical z axis points forward and a little down; a body frame's z
points up. :func:`optical_mount` tells the two apart from the mount itself and turns a body
frame into its optical frame, so a detector never looks along the wrong axis.

Example:
    >>> import numpy as np
    >>> body = Transform.from_xyz_rpy((0.064, 0.0, 0.12), (0.0, 0.0, 0.0))
    >>> T, converted = optical_mount(body)
    >>> converted, np.round(T.R[:, 2], 3).tolist()     # the optical z axis: forward
    (True, [1.0, 0.0, 0.0])
    >>> optical_mount(T)[1]
    False
"""

from __future__ import annotations

import numpy as np

from floorsight.geometry.transform import R_LINK_OPTICAL, Transform

#: The rotation from the optical frame into the body frame of the same camera
#: (optical z = body x, optical x = body -y, optical y = body -z).
R_BODY_OPTICAL = R_LINK_OPTICAL

def is_body_frame(T_base_cam: Transform) -> bool:
    """Whether the mount ``T_base_cam`` is a body-convention frame, not optical.

    A robot's camera has no roll: its image's x axis is level. Read as optical, that axis
    is the frame's x; read as a body frame, it is the frame's y. The reading whose image x
    axis is the level one wins (any pitch, up or down). When both are level (the frame's
    z axis is vertical), the one whose image "down" points at the floor wins.

    Args:
        T_base_cam: the camera frame in the robot's base frame (z up, REP 103).

    Returns:
        True for a body frame (x forward, y left, z up).
    """
    R = T_base_cam.R
    x_tilt, y_tilt = abs(R[2, 0]), abs(R[2, 1])
    if abs(x_tilt - y_tilt) > 0.1:
        return bool(x_tilt > y_tilt)
    return bool(R[2, 1] + R[2, 2] > 0)


def optical_mount(T_base_cam: Transform) -> tuple[Transform, bool]:
    """The optical frame of a camera mount given in either convention.

    Args:
        T_base_cam: the image's frame in the base frame, optical or body convention.

    Returns:
        The optical frame in the base frame, and whether it was converted from a body frame.
    """
    if not is_body_frame(T_base_cam):
        return T_base_cam, False
    return T_base_cam @ Transform(R_BODY_OPTICAL, np.zeros(3)), True
