"""Repository-wide pytest set-up: the ROS 1 adapters are collected only where rospy is."""

from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")
collect_ignore_glob: list[str] = []
try:
    sys.path.append("/usr/lib/python3/dist-packages") if os.path.isdir(
        "/usr/lib/python3/dist-packages") else None
    import rospy  # noqa: F401
except ImportError:
    collect_ignore_glob.append("src/floorsight/ros1/*")
