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

#: A camera's z axis more than this far up (its cosine with the base's up axis) is a body
#: frame: an optical camera that looks at the floor has its z axis level or down.
BODY_Z_UP = 0.5


def is_body_frame(T_base_cam: Transform) -> bool:
    """Whether the mount ``T_base_cam`` is a body-convention frame (z up), not optical.

    Args:
        T_base_cam: the camera frame in the robot's base frame (z up, REP 103).

    Returns:
        True when the frame's z axis points up (cosine with the base's z over 0.5).
    """
    return bool(T_base_cam.R[2, 2] > BODY_Z_UP)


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
