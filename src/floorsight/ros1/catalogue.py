"""What each ROS 1 node takes: its private parameters with their defaults and meaning, and
its topics, for ``floorsight ros NODE --help`` (no rospy needed to read it).

Example:
    >>> NODES["line_follower"]["params"]["kp"][0]
    4.0
"""

from __future__ import annotations

from typing import Any

NODES: dict[str, dict[str, Any]] = {
    "sim_bridge": {
        "about": "the simulator as a Gazebo TurtleBot3 stand-in",
        "params": {
            "world": ("line_following", "shipped world name or world YAML file"),
            "profile": ("waffle", "robot: waffle | waffle_pi (RGB only) | d435_floor"),
            "size": ("424x240", "camera WxH; '' = the profile's own (waffle 1920x1080)"),
            "x": (None, "spawn x (m); default: the world's spawn"),
            "y": (None, "spawn y (m)"),
            "yaw": (None, "spawn heading (rad)"),
            "camera_rate": (30.0, "camera frames per second"),
            "clock_rate": (100.0, "physics steps and /clock messages per second"),
            "real_time_factor": (1.0, "simulated seconds per wall second (0: as fast as "
                                      "possible)"),
            "encoding": ("rgb8", "image encoding: rgb8 (as Gazebo) or bgr8"),
            "publish_map_odom": (True, "publish map -> odom (false when a localiser runs)"),
            "publish_clock": (True, "publish /clock and set /use_sim_time (false: wall "
                                    "clock stamps, e.g. several bridges)"),
            "tf_prefix": ("", "prefix of the robot's frame names (multi-robot)"),
            "seed": (0, "noise seed"),
            "garbage_seed": (None, "litter scatter seed (supermarket worlds)"),
        },
        "topics": "publishes camera/rgb/image_raw (+/compressed), camera/rgb/camera_info, "
                  "camera/depth/image_raw (+/compressedDepth), odom, scan, imu, "
                  "joint_states, /clock, /tf, /tf_static; subscribes cmd_vel; service "
                  "reset_simulation (std_srvs/Empty)",
    },
    "line_follower": {
        "about": "follow a coloured line with PID control, stop at the finish",
        "params": {
            "color": ("magenta", "the line's colour preset"),
            "finish_color": ("red", "the finish mark's colour preset ('' = none)"),
            "kp": (4.0, "proportional gain (rad/s per image width of offset)"),
            "ki": (0.0, "integral gain"),
            "kd": (0.3, "derivative gain"),
            "linear": (0.1, "forward speed (m/s)"),
            "band": (0.25, "height of the image band looked at (fraction, from the bottom)"),
            "setpoint": ("the base's centre line", "target column (fraction of the width "
                                                   "from the centre)"),
            "transport": ("raw", "raw or compressed (image/compressed)"),
        },
        "topics": "subscribes image (remap it), its camera_info, odom; publishes cmd_vel, "
                  "~state",
    },
    "colour_search": {
        "about": "face each coloured pillar in turn, stop, wait, go on",
        "params": {
            "colours": ("blue,turquoise,green,red", "the colours, in order"),
            "wait": (2.0, "seconds in front of each pillar"),
            "transport": ("raw", "raw or compressed (image/compressed)"),
        },
        "topics": "subscribes image (remap it), its camera_info; publishes cmd_vel, ~state",
    },
    "garbage_detector": {
        "about": "find and map garbage on the floor; markers, poses, files",
        "params": {},      # the live core's own list: see _garbage_params
        "topics": "subscribes camera/rgb/image_raw, camera/rgb/camera_info, "
                  "camera/depth/image_raw, /tf, /tf_static; publishes garbage/markers, "
                  "garbage/poses, garbage/image, ~diagnostics (JSON counts every 2 s)",
        "topics_ros2": "subscribes /camera/image_raw, /camera/camera_info, "
                       "/camera/depth/image_raw, /tf, /tf_static, /map; publishes "
                       "/garbage/markers, /garbage/poses, /garbage/image, ~/state (JSON "
                       "counts with each frame)",
    },
}


def _garbage_params(ros2: bool) -> dict[str, tuple[Any, str]]:
    """The garbage detector's parameters: the live core's, the same on ROS 1 and ROS 2."""
    from dataclasses import fields

    from floorsight.runs.live import PARAM_HELP, LiveParams

    sep = "." if ros2 else "/"
    out: dict[str, tuple[Any, str]] = {f.name: (f.default, PARAM_HELP[f.name])
                                       for f in fields(LiveParams)}
    for section, example in (("floor", "max_distance:=2.4"), ("thesis", "rgb_min:=150"),
                             ("learned", "score_threshold:=0.4"),
                             ("map", "confirm_sightings:=5")):
        flag = "-p " if ros2 else "_"
        out[f"{section}{sep}NAME"] = ("", f"one {section} threshold, e.g. "
                                          f"{flag}{section}{sep}{example}")
    return out


def node_help(name: str, ros2: bool = False) -> str:
    """The ``--help`` text of one node (``ros2``: as ``-p name:=value`` parameters).

    Example:
        >>> node_help("colour_search").splitlines()[0]
        'floorsight ros colour_search: face each coloured pillar in turn, stop, wait, go on'
        >>> "-p camera_frame:=" in node_help("garbage_detector", ros2=True)
        True
    """
    n = NODES[name]
    params = _garbage_params(ros2) if name == "garbage_detector" else n["params"]
    if ros2:
        lines = [f"floorsight ros2 {name}: {n['about']}", "",
                 f"usage: floorsight ros2 {name} [--ros-args -p name:=value ... "
                 "-r from:=to ...]", "", "parameters (an unknown one is an error):"]
    else:
        lines = [f"floorsight ros {name}: {n['about']}", "",
                 f"usage: floorsight ros {name} [_param:=value ...] [topic:=remapped ...]", "",
                 "parameters (private, ~name):"]
    for key, (default, text) in params.items():
        d = "unset" if default is None else repr(default)
        lines.append(f"  {'-p ' if ros2 else '_'}{key}:=  {text} (default {d})")
    lines += ["", f"topics: {n.get('topics_ros2', n['topics']) if ros2 else n['topics']}"]
    return "\n".join(lines)
