"""How real camera drivers stamp their images and how the TurtleBot3 URDF links the camera,
so a simulated recording can look like a real robot's (``floorsight sim record --driver``).

- ``sim``: the images are stamped with the optical frame, linked straight to the base.
- ``noetic_cv_camera``: a Noetic Waffle Pi: cv_camera stamps its JPEG images ``camera``
  (its default ``frame_id``), a frame the URDF does not have; the URDF's chain is
  ``base_footprint -> base_link -> camera_link -> camera_rgb_frame ->
  camera_rgb_optical_frame`` (turtlebot3_description, turtlebot3_waffle_pi.urdf.xacro:
  ``base_joint`` z 0.010, ``camera_rgb_joint`` xyz 0.003 0.011 0.009,
  ``camera_rgb_optical_joint`` rpy -pi/2 0 -pi/2). No depth.
- ``jazzy_gazebo``: ROS 2 Jazzy's Gazebo TurtleBot3 camera: raw images stamped
  ``camera_rgb_frame``, a body frame (x forward, z up), the same URDF chain without the
  optical frame. No depth.

Example:
    >>> from floorsight.pipeline import mount_from_height_pitch
    >>> style = driver_style("noetic_cv_camera")
    >>> style.image_frame, style.compressed, style.depth
    ('camera', True, False)
    >>> links = style.links(mount_from_height_pitch(0.12, 0.2))
    >>> [child for _, child, _ in links][-1]
    'camera_rgb_optical_frame'
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from floorsight.errors import InvalidParameterError
from floorsight.geometry.optical import R_BODY_OPTICAL
from floorsight.geometry.transform import Transform

#: The URDF's offsets (turtlebot3_waffle_pi.urdf.xacro, Noetic and Jazzy alike).
BASE_LINK_Z = 0.010
CAMERA_RGB_XYZ = (0.003, 0.011, 0.009)


@dataclass(frozen=True)
class DriverStyle:
    """How a driver stamps the camera and how TF links it (see the module docstring)."""

    name: str
    image_frame: str | None    # None: the optical frame's own name
    optical: bool              # the chain ends in an optical frame
    compressed: bool
    depth: bool

    def links(self, T_base_optical: Transform, optical_frame: str = "camera_rgb_optical_frame"
              ) -> list[tuple[str, str, Transform]]:
        """The static links ``(parent, child, T_parent_child)`` from ``base_footprint`` to
        the camera, composing exactly to the mount ``T_base_optical``.

        Args:
            T_base_optical: the camera's optical frame in ``base_footprint``.
            optical_frame: the optical frame's name (``sim``: the camera info's).

        Returns:
            The links, parent first.
        """
        if self.name == "sim":
            return [("base_footprint", optical_frame, T_base_optical)]
        T_body_optical = Transform(R_BODY_OPTICAL, np.zeros(3))
        T_base_body = T_base_optical @ T_body_optical.inverse()
        T_base_link = Transform(np.eye(3), np.array([0.0, 0.0, BASE_LINK_Z]))
        T_link_rgb = Transform(np.eye(3), np.array(CAMERA_RGB_XYZ))
        T_baselink_cameralink = T_base_link.inverse() @ T_base_body @ T_link_rgb.inverse()
        out = [("base_footprint", "base_link", T_base_link),
               ("base_link", "camera_link", T_baselink_cameralink),
               ("camera_link", "camera_rgb_frame", T_link_rgb)]
        if self.optical:
            out.append(("camera_rgb_frame", "camera_rgb_optical_frame", T_body_optical))
        return out

    def stamped_frame(self, optical_frame: str) -> str:
        """The ``frame_id`` the driver puts on its images and camera infos."""
        return self.image_frame or optical_frame


STYLES = {
    "sim": DriverStyle("sim", None, True, False, True),
    "noetic_cv_camera": DriverStyle("noetic_cv_camera", "camera", True, True, False),
    "jazzy_gazebo": DriverStyle("jazzy_gazebo", "camera_rgb_frame", False, False, False),
}


def driver_style(name: str) -> DriverStyle:
    """The style called ``name``.

    Raises:
        InvalidParameterError: an unknown name (listing the known ones).
    """
    if name not in STYLES:
        raise InvalidParameterError(f"--driver {name!r}: allowed {', '.join(STYLES)}")
    return STYLES[name]
