"""Robot profiles: the TurtleBot3 Waffle's camera, a cleaning robot's low D435, and their
mounts, sizes, fields of view, limits and sensor noise (REP-103 mounts; positive pitch looks
down). Real robots and the simulator share these.

Example:
    >>> p = robot_profile("waffle")
    >>> p.name, p.camera.width > 0
    ('waffle', True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from floorsight.errors import InvalidParameterError
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform, rpy_to_matrix
from floorsight.types import CameraInfo


@dataclass(frozen=True)
class CameraProfile:
    """A camera: image size, field of view, mount on the base, depth range and noise.

    ``mount_xyz`` is the optical frame's origin in ``base_footprint`` and ``mount_rpy`` the
    camera link's roll, pitch, yaw (positive pitch looks down); ``rgb_offset`` is the
    ``camera_link -> camera_rgb_frame`` offset of the URDF. ``depth_noise`` is the
    RealSense-like coefficient k of sigma_z = k * z^2 (metres); ``has_depth`` is False for
    an RGB-only camera (the Waffle Pi's Raspberry Pi camera).
    """

    width: int
    height: int
    hfov: float
    mount_xyz: tuple[float, float, float]
    mount_rpy: tuple[float, float, float]
    depth_min: float = 0.1
    depth_max: float = 8.0
    depth_noise: float = 0.001
    rgb_noise: float = 0.0
    has_depth: bool = True
    rgb_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def info(self, frame_id: str = "camera_rgb_optical_frame") -> CameraInfo:
        """The ideal pinhole model of this camera."""
        return CameraInfo.from_fov(self.width, self.height, self.hfov, frame_id)

    def T_base_optical(self) -> Transform:
        """Transform from the camera's optical frame into ``base_footprint``."""
        return Transform(rpy_to_matrix(*self.mount_rpy) @ R_LINK_OPTICAL, np.array(self.mount_xyz))

    def resized(self, width: int, height: int) -> CameraProfile:
        """The same camera at another resolution (same horizontal field of view)."""
        if width < 16 or height < 16:
            raise InvalidParameterError(f"camera size {width}x{height}: at least 16x16")
        return replace(self, width=width, height=height)


@dataclass(frozen=True)
class RobotProfile:
    """Sizes, limits and sensors of a robot (TurtleBot3 Waffle values by default)."""

    name: str
    camera: CameraProfile
    max_linear: float = 0.26
    max_angular: float = 1.82
    max_linear_acc: float = 1.0
    max_angular_acc: float = 3.0
    body_size: tuple[float, float, float] = (0.281, 0.306, 0.141)
    radius: float = 0.2
    laser_xyz: tuple[float, float, float] = (-0.064, 0.0, 0.132)
    laser_range: tuple[float, float] = (0.12, 3.5)
    laser_beams: int = 360
    laser_noise: float = 0.005
    odom_noise: tuple[float, float] = (0.01, 0.02)
    colour: tuple[float, float, float] = field(default=(0.2, 0.2, 0.22))
    wheel_radius: float = 0.033
    wheel_separation: float = 0.287
    # turtlebot3_description's imu_joint on base_link (Waffle and Waffle Pi, Noetic and Jazzy)
    imu_xyz: tuple[float, float, float] = (0.0, 0.0, 0.068)
    #: the frame the camera driver stamps its images with: the optical frame (Noetic's
    #: Gazebo plugin), or the body-convention camera_rgb_frame (Jazzy's Gazebo camera)
    image_frame: str = "camera_rgb_optical_frame"
    #: the ROS distribution whose TurtleBot3 model the profile follows
    distro: str = "noetic"
    camera_rate: float = 30.0

    def urdf_links(self) -> list[tuple[str, str, Transform]]:
        """The static TF links of the robot's URDF, as robot_state_publisher gives them:
        ``base_footprint -> base_link -> {base_scan, imu_link, camera_link -> camera_rgb_frame
        -> camera_rgb_optical_frame}`` (the wheels move: they are in ``/joint_states``).

        Example:
            >>> links = robot_profile("waffle").urdf_links()
            >>> [(p, c) for p, c, _ in links][:2]
            [('base_footprint', 'base_link'), ('base_link', 'base_scan')]
        """
        cam = self.camera
        z = BASE_LINK_HEIGHT
        R_link = rpy_to_matrix(*cam.mount_rpy)
        link_xyz = np.array(cam.mount_xyz) - np.array([0.0, 0.0, z]) - R_link @ np.array(
            cam.rgb_offset)
        lx, ly, lz = self.laser_xyz
        return [
            ("base_footprint", "base_link", Transform(np.eye(3), np.array([0.0, 0.0, z]))),
            ("base_link", "base_scan", Transform(np.eye(3), np.array([lx, ly, lz - z]))),
            ("base_link", "imu_link", Transform(np.eye(3), np.array(self.imu_xyz))),
            ("base_link", "camera_link", Transform(R_link, link_xyz)),
            ("camera_link", "camera_rgb_frame", Transform(np.eye(3), np.array(cam.rgb_offset))),
            ("camera_rgb_frame", "camera_rgb_optical_frame",
             Transform(R_LINK_OPTICAL, np.zeros(3))),
        ]


# base_footprint -> base_link in the TurtleBot3 URDFs.
BASE_LINK_HEIGHT = 0.010

# turtlebot3_waffle.urdf.xacro: camera_link at (0.064, -0.065, 0.094) on base_link, the RGB
# frame 0.005, 0.018, 0.013 further (a RealSense R200); 1920x1080 at 80 degrees in Gazebo.
WAFFLE_CAMERA = CameraProfile(
    width=1920, height=1080, hfov=1.3439,
    mount_xyz=(0.069, -0.047, 0.117), mount_rpy=(0.0, 0.0, 0.0),
    depth_min=0.2, depth_max=8.0, rgb_offset=(0.005, 0.018, 0.013),
)
# turtlebot3_waffle_pi.urdf.xacro: camera_link at (0.073, -0.011, 0.084), the RGB frame
# (0.003, 0.011, 0.009) further; a Raspberry Pi camera v2 (62.2 degrees), RGB only, 640x480.
WAFFLE_PI_CAMERA = CameraProfile(
    width=640, height=480, hfov=math.radians(62.2),
    mount_xyz=(0.076, 0.0, 0.103), mount_rpy=(0.0, 0.0, 0.0),
    has_depth=False, rgb_offset=(0.003, 0.011, 0.009),
)
# ROS 2 Jazzy's Gazebo TurtleBot3 (turtlebot3_simulations, turtlebot3_gazebo/models/
# turtlebot3_waffle/model.sdf): a plain camera (no depth) on camera_rgb_frame, 1920x1080 at
# horizontal_fov 1.02974, 30 Hz, its images stamped with the link's name.
WAFFLE_JAZZY_CAMERA = replace(WAFFLE_CAMERA, hfov=1.02974, has_depth=False)
# .../turtlebot3_waffle_pi/model.sdf: the "picam", 640x480 at horizontal_fov 1.085595, 30 Hz.
WAFFLE_PI_JAZZY_CAMERA = replace(WAFFLE_PI_CAMERA, hfov=1.085595)
D435_FLOOR_CAMERA = CameraProfile(
    width=848, height=480, hfov=math.radians(85.2),
    mount_xyz=(0.12, 0.0, 0.45), mount_rpy=(0.0, math.radians(35.0), 0.0),
    depth_min=0.105, depth_max=6.0,
)

PROFILES: dict[str, RobotProfile] = {
    "waffle": RobotProfile("waffle", WAFFLE_CAMERA),
    "waffle_pi": RobotProfile("waffle_pi", WAFFLE_PI_CAMERA),
    "d435_floor": RobotProfile("d435_floor", D435_FLOOR_CAMERA),
    "waffle_jazzy": RobotProfile("waffle_jazzy", WAFFLE_JAZZY_CAMERA,
                                 image_frame="camera_rgb_frame", distro="jazzy"),
    # the Waffle Pi's model names its camera link camera_rgb_optical_frame (its images say so)
    "waffle_pi_jazzy": RobotProfile("waffle_pi_jazzy", WAFFLE_PI_JAZZY_CAMERA, distro="jazzy"),
}


def robot_profile(name: str, camera_size: tuple[int, int] | None = None,
                  **changes: object) -> RobotProfile:
    """A shipped profile by name, optionally with another camera size or other values.

    Args:
        name: profile name (a key of ``PROFILES``).
        camera_size: (width, height) of the camera image in pixels; None keeps the profile's.
        **changes: fields of :class:`RobotProfile` to replace.

    Returns:
        The profile (a new one when anything is changed).

    Raises:
        InvalidParameterError: an unknown profile name.

    Example:
        >>> robot_profile("d435_floor", (424, 240)).camera.width
        424
    """
    if name not in PROFILES:
        raise InvalidParameterError(
            f"robot profile {name!r} is not known; allowed: {', '.join(PROFILES)}"
        )
    p = PROFILES[name]
    if camera_size is not None:
        p = replace(p, camera=p.camera.resized(*camera_size))
    return replace(p, **changes) if changes else p  # type: ignore[arg-type]
