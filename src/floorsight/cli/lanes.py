"""``floorsight patrol-lanes (--robot R [--size WxH] | --camera-info C | --hfov DEG [--size WxH])
[--mount M] --strip Y0,Y1 [--close-range M] [--from X0 --to X1] [--json]``: the lanes a robot
must drive down a strip of floor for its camera to see every point of it from close by
(:mod:`floorsight.mapping.coverage`).

Example:
    floorsight patrol-lanes --robot waffle_pi --strip -0.75,0.75 --from -4.3 --to 4.9
"""

from __future__ import annotations

import math
from pathlib import Path

import typer

from floorsight.checks import finite
from floorsight.cli.common import console, print_json
from floorsight.cli.detect import ROBOTS, parse_hfov, parse_mount
from floorsight.cli.edges import parse_pair
from floorsight.errors import InvalidParameterError


def parse_strip(text: str) -> tuple[float, float]:
    """``--strip Y0,Y1`` as two finite numbers (:func:`~floorsight.cli.edges.parse_pair`).

    Example:
        >>> parse_strip("-0.75,0.75")
        (-0.75, 0.75)
    """
    a, b = parse_pair(text, "--strip")
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InvalidParameterError(f"--strip {text!r}: not finite numbers")
    return a, b


def patrol_lanes(
    strip: str = typer.Option(..., help="The band of floor to cover across the robot's "
                              "forward axis: Y0,Y1 in metres (the aisle's litter strip)."),
    robot: str | None = typer.Option(
        None, help=f"Robot profile for camera and mount: {', '.join(ROBOTS)}."),
    camera_info: Path | None = typer.Option(
        None, help="camera_info YAML (its size and distortion bound the view; an "
        "rtabmap/OpenCV calibration with local_transform gives the mount too)."),
    hfov: float | None = typer.Option(None, help="Horizontal field of view (degrees) of "
                                      "an ideal camera of --size."),
    size: str | None = typer.Option(None, help="Image size WxH: of the --hfov camera "
                                    "(default 640x480), or the --robot's at another size."),
    mount: str | None = typer.Option(
        None, help="Camera mount: HEIGHT,PITCH[,ROLL] or x,y,z,roll,pitch,yaw (m, degrees; "
        "positive pitch looks down)."),
    close_range: float = typer.Option(1.0, help="Every point must stay in view until this "
                                      "far ahead of the camera (m)."),
    x_from: float | None = typer.Option(None, "--from", help="Where the lanes start (m)."),
    x_to: float | None = typer.Option(None, "--to", help="Where the lanes end (m)."),
    as_json: bool = typer.Option(False, "--json", help="Print the plan as JSON."),
) -> None:
    """How many lanes, where, and the back-and-forth waypoints, for a camera and mount.

    The camera's floor reach is half the width of the floor it sees --close-range ahead;
    the lanes put every point of --strip within reach of one.
    """
    from floorsight.io.camera_info import load_camera_info, load_local_transform
    from floorsight.mapping.coverage import coverage_lanes, floor_reach, lane_waypoints
    from floorsight.robots import robot_profile
    from floorsight.types import CameraInfo
    from floorsight.vision.crop import parse_size

    given = [n for n, v in (("--robot", robot), ("--camera-info", camera_info),
                            ("--hfov", hfov)) if v is not None]
    if len(given) != 1:
        raise InvalidParameterError(
            "give one camera: --robot, --camera-info or --hfov" +
            (f" (got {', '.join(given)})" if given else ""))
    y0, y1 = parse_strip(strip)
    close_range = finite("--close-range", close_range, lo=0, lo_open=True, hi=100.0)
    if (x_from is None) != (x_to is None):
        raise InvalidParameterError("--from and --to go together")
    if x_from is not None and x_to is not None:
        x_from, x_to = finite("--from", x_from, -1e4, 1e4), finite("--to", x_to, -1e4, 1e4)
        if x_from == x_to:
            raise InvalidParameterError(f"--from and --to are both {x_from:g}: the lanes "
                                        "need a length")
    if size is not None and camera_info is not None:
        raise InvalidParameterError("--size goes with --robot or --hfov (--camera-info "
                                    "gives its own size)")
    try:
        wh = parse_size(size) if size is not None else None
    except InvalidParameterError as err:
        raise InvalidParameterError(f"--size: {err}") from None
    T = parse_mount(mount) if mount is not None else None
    if robot is not None:
        if robot not in ROBOTS:
            raise InvalidParameterError(f"--robot {robot!r}: allowed {', '.join(ROBOTS)}")
        prof = robot_profile(robot, wh).camera
        cam = prof.info()
        T = T if T is not None else prof.T_base_optical()
    elif camera_info is not None:
        cam = load_camera_info(camera_info)
        T = T if T is not None else load_local_transform(camera_info)
    else:
        w, h = wh if wh is not None else (640, 480)
        cam = CameraInfo.from_fov(w, h, parse_hfov(hfov or 0.0))
    if T is None:
        raise InvalidParameterError("--mount is needed (the camera's height and pitch decide "
                                    "what floor it sees)")
    try:
        reach = floor_reach(cam, T, close_range)
    except InvalidParameterError as err:
        raise InvalidParameterError(f"--close-range {close_range:g}: {err}") from None
    lanes = coverage_lanes(min(y0, y1), max(y0, y1), reach)
    route = lane_waypoints(x_from, x_to, lanes) if x_from is not None and x_to is not None \
        else []
    plan: dict[str, object] = {"reach_m": reach, "close_range_m": close_range,
                               "strip": [min(y0, y1), max(y0, y1)], "lanes": lanes}
    if route:
        plan["waypoints"] = [list(p) for p in route]
    if as_json:
        print_json(plan)
        return
    console.print(f"floor reach {reach:.3f} m each side, {close_range:g} m ahead of the camera")
    console.print(f"{len(lanes)} lane(s) across [{min(y0, y1):g}, {max(y0, y1):g}] m: "
                  + ", ".join(f"y = {y:+.3f}" for y in lanes))
    for x, y in route:
        console.print(f"  ({x:.3f}, {y:.3f})")
