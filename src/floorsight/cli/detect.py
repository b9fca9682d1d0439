"""``floorsight detect-garbage IMAGE [--depth D --camera-info C] [--mount …] [--pipeline …]``:
one picture through the one garbage pipeline, as a posed frame with the base at the origin."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from floorsight.cli.common import MAX_PIXELS_OPTION, console, out_dir, print_json, save_steps
from floorsight.errors import InvalidImageError, InvalidParameterError

if TYPE_CHECKING:

    from floorsight.geometry.transform import Transform

ROBOTS = ("waffle", "waffle_pi", "d435_floor")
DEFAULT_MOUNT = "0.12,0,0.45,0,35,0"      # the d435_floor robot's camera (x,y,z,r,p,y)


def parse_mount(text: str) -> Transform:
    """The camera mount -> optical-to-base transform, REP-103 (x forward, z up; positive
    pitch looks down), metres and degrees:

    - ``HEIGHT,PITCH`` or ``HEIGHT,PITCH,ROLL``: the camera above the base origin;
    - ``x,y,z,roll,pitch,yaw``: the camera link's full pose on the base.

    Example:
        >>> T = parse_mount("0.45,35")
        >>> T.t.round(3).tolist()
        [0.0, 0.0, 0.45]
        >>> parse_mount("0.45,nan")
        Traceback (most recent call last):
        ...
        floorsight.errors.InvalidParameterError: --mount '0.45,nan': not a finite number: 'nan'

    Raises:
        InvalidParameterError: not 2, 3 or 6 numbers, a number that is not finite, a height
            that is not above the floor or an angle outside -90..90 (pitch) / -180..180.
    """
    from floorsight.pipeline import mount_from_height_pitch

    parts = [p.strip() for p in text.split(",")]
    usage = "expected HEIGHT,PITCH[,ROLL] or x,y,z,roll,pitch,yaw (m, degrees)"
    if len(parts) not in (2, 3, 6):
        raise InvalidParameterError(f"--mount {text!r}: {len(parts)} value(s), {usage}")
    values = []
    for p in parts:
        try:
            v = float(p)
        except ValueError as err:
            raise InvalidParameterError(f"--mount {text!r}: not a number: {p!r}; {usage}"
                                        ) from err
        if not math.isfinite(v):
            raise InvalidParameterError(f"--mount {text!r}: not a finite number: {p!r}")
        values.append(v)
    if len(values) == 6:
        x, y, z, roll, pitch, yaw = values
    else:
        x, y, yaw = 0.0, 0.0, 0.0
        z, pitch = values[0], values[1]
        roll = values[2] if len(values) == 3 else 0.0
    if not z > 0:
        raise InvalidParameterError(f"--mount {text!r}: the camera height must be > 0 m")
    if not -90 < pitch < 90 or not -180 <= roll <= 180 or not -180 <= yaw <= 180:
        raise InvalidParameterError(
            f"--mount {text!r}: pitch must lie in -90..90, roll and yaw in -180..180 degrees")
    return mount_from_height_pitch(z, math.radians(pitch), math.radians(roll), x, y,
                                   math.radians(yaw))


def parse_hfov(deg: float) -> float:
    """Horizontal field of view in degrees -> radians.

    Example:
        >>> round(parse_hfov(90.0), 4)
        1.5708

    Raises:
        InvalidParameterError: not a finite number in (1, 179) degrees.
    """
    if not (math.isfinite(deg) and 1.0 < deg < 179.0):
        raise InvalidParameterError(f"--hfov {deg!r}: degrees between 1 and 179")
    return math.radians(deg)


def _mount_check_line(check: dict[str, Any]) -> str:
    """One line saying what the mount check found (see ``check_mount_on_floor``)."""
    if check["verdict"] == "no_floor":
        return f"mount not checked: {check['why']}"
    rec, flo = check["recorded"], check["floor"]
    seen = (f"the floor in depth says {flo['height_m']:.3f} m up, pitch "
            f"{flo['pitch_deg']:.2f}, roll {flo['roll_deg']:.2f} degrees (RMS "
            f"{check['rms_mm']:.1f} mm); the recorded mount {rec['height_m']:.3f} m, "
            f"{rec['pitch_deg']:.2f}, {rec['roll_deg']:.2f} puts it up to "
            f"{100 * check['offset_m']:.1f} cm off")
    return {"agrees": f"mount checked: {seen}: kept",
            "corrected": f"mount corrected: {seen}: using the floor's (--no-fit-floor "
                         "keeps the recorded one)",
            "not_floor": f"mount kept: {seen}, but that plane is too far from the mount or "
                         "too small to be the floor"}[str(check["verdict"])]


def detect_garbage(
    image: Path = typer.Argument(..., help="Colour image of the floor."),
    depth: Path | None = typer.Option(None, help="Registered depth: 16-bit mm or float m."),
    camera_info: Path | None = typer.Option(
        None, help="camera_info YAML of the colour camera (an rtabmap/OpenCV calibration "
        "with local_transform gives the mount too)."),
    mount: str | None = typer.Option(
        None, help="Camera mount: HEIGHT,PITCH[,ROLL] or x,y,z,roll,pitch,yaw (m, degrees; "
        f"positive pitch looks down). Default with a camera model: {DEFAULT_MOUNT}."),
    hfov: float | None = typer.Option(
        None, help="Horizontal field of view (degrees): an ideal camera of the image's size."),
    robot: str | None = typer.Option(
        None, help=f"Robot profile for camera and mount: {', '.join(ROBOTS)}."),
    fit_floor: bool | None = typer.Option(
        None, "--fit-floor/--no-fit-floor", help="With --depth: take height, pitch and roll "
        "from the floor plane seen in depth (the recorded mount is rarely exact to 2 cm). "
        "Default: check the mount given against the floor and correct it when it puts the "
        "floor more than 1 cm off; with no mount given, take the floor's."),
    pipeline: str = typer.Option("auto", help="floor, thesis, learned, or auto: floor with "
                                 "a camera model, learned for a photo alone (the better of "
                                 "the two on real photos, docs/garbage.md)."),
    params: Path | None = typer.Option(None, "--params", help="YAML file of pipeline "
                                       "thresholds (floor:, thesis:, learned:, map:)."),
    model: Path | None = typer.Option(None, "--model", help="ONNX model for the learned "
                                      "pipeline (default: the shipped one)."),
    out: Path = typer.Option(Path("out/detect"), help="Folder for the step images."),
    as_json: bool = typer.Option(False, "--json", help="Print the detections as JSON."),
    max_pixels: int = MAX_PIXELS_OPTION,
) -> None:
    """Segment litter in one picture; save the step images; print the detections.

    With a camera model (--camera-info, --hfov or --robot) and a mount the floor comes from
    geometry and items have real sizes; with depth each detection has its 3-D position (base
    frame). With a photo alone the floor is found from the picture itself.
    """
    import numpy as np

    from floorsight.geometry.camera import depth_cloud
    from floorsight.geometry.plane import (
        OPTICAL_UP,
        check_mount_on_floor,
        fit_floor_plane,
        floor_problem,
        mount_dict,
        mount_from_plane,
        mount_on_plane,
    )
    from floorsight.geometry.transform import Transform
    from floorsight.io.camera_info import load_camera_info, load_local_transform
    from floorsight.io.images import read_depth, read_image
    from floorsight.io.params import pipeline_params
    from floorsight.pipeline import GarbagePipeline, PosedFrame
    from floorsight.robots import robot_profile
    from floorsight.types import CameraInfo, Frame
    from floorsight.viz.draw import draw_detections, scored_label

    if pipeline == "auto":
        pipeline = "floor" if (camera_info or hfov or robot or mount or depth) else "learned"
    if model is not None and pipeline != "learned":
        print(f"floorsight: warning: --model is for the learned pipeline; the {pipeline} "
              "pipeline does not use it", file=sys.stderr)
    gp = GarbagePipeline(pipeline, pipeline_params(params, model),
                         map_frame="base_footprint", check_mount=False)  # checked below
    profile = None
    if robot is not None:
        if robot not in ROBOTS:
            raise InvalidParameterError(f"--robot {robot!r}: allowed {', '.join(ROBOTS)}")
        profile = robot_profile(robot).camera
    T_mount = parse_mount(mount) if mount is not None else None
    fov = parse_hfov(hfov) if hfov is not None else None
    bgr = read_image(image, max_pixels=max_pixels)
    H, W = bgr.shape[:2]
    cam = load_camera_info(camera_info) if camera_info is not None else None
    if cam is None and fov is None and profile is not None:
        fov = profile.hfov
    if cam is None and fov is not None:
        cam = CameraInfo.from_fov(W, H, fov)
    d = read_depth(depth, max_pixels=max_pixels) if depth is not None else None
    if d is not None and cam is None:
        raise InvalidParameterError("--depth needs --camera-info too (to turn depth into 3-D)")
    if cam is not None and (cam.width, cam.height) != (W, H):
        raise InvalidImageError(
            f"{camera_info}: camera info is for {cam.width}x{cam.height}, {image} is {W}x{H}")
    if d is not None and d.shape != bgr.shape[:2]:
        raise InvalidImageError(
            f"{depth}: depth is {d.shape[1]}x{d.shape[0]}, {image} is {W}x{H}: depth must be "
            "registered to the colour image")
    if fit_floor and d is None:
        raise InvalidParameterError("--fit-floor needs --depth (the floor plane is fitted to it)")
    if T_mount is not None and cam is None:
        raise InvalidParameterError("--mount needs a camera model: --camera-info, --hfov or "
                                    "--robot")
    T_base_cam = None
    guessed = False
    if cam is not None:
        T_base_cam = T_mount
        if T_base_cam is None and camera_info is not None:
            T_base_cam = load_local_transform(camera_info)
        if T_base_cam is None and profile is not None:
            T_base_cam = profile.T_base_optical()
        if T_base_cam is None:
            T_base_cam = parse_mount(DEFAULT_MOUNT)
            if fit_floor is None and d is not None:
                fit_floor = guessed = True   # no mount given: the floor in depth beats a guess
    mount_check: dict[str, object] | None = None
    if fit_floor and d is not None and cam is not None and T_base_cam is not None:
        # Around the given mount's up; a guessed mount's is no better than a level camera's.
        up = OPTICAL_UP if guessed else T_base_cam.R.T @ np.array([0.0, 0.0, 1.0])
        try:
            plane = fit_floor_plane(depth_cloud(cam, d), up=up)
            problem = floor_problem(plane)
        except InvalidParameterError as e:
            problem = str(e)
        if problem is not None and not guessed:
            raise InvalidParameterError(f"--depth {depth}: no floor to take the mount from: "
                                        f"{problem}")
        if problem is not None:
            mount_check = {"verdict": "no_floor", "why": f"--depth {depth}: {problem}"}
            if not as_json:
                console.print(f"no mount given, and none from the floor in --depth {depth} "
                              f"({problem}): the nominal mount {DEFAULT_MOUNT}")
        else:
            T_base_cam = mount_on_plane(T_base_cam, plane)
            h_, p_, r_ = mount_from_plane(plane)
            mount_check = {"verdict": "from_floor", "floor": mount_dict((h_, p_, r_)),
                           "rms_mm": round(1000 * plane.rms, 2)}
            if not as_json:
                console.print(("no mount given: " if guessed else "")
                              + f"floor from depth: camera {h_:.3f} m up, pitch "
                              f"{math.degrees(p_):.2f}, roll {math.degrees(r_):.2f} degrees "
                              f"(RMS {1000 * plane.rms:.1f} mm)")
    elif fit_floor is None and d is not None and cam is not None and T_base_cam is not None:
        try:
            check = check_mount_on_floor(T_base_cam, depth_cloud(cam, d))
        except InvalidParameterError as e:     # no floor in the depth: nothing to check
            mount_check = {"verdict": "no_floor", "why": f"--depth {depth}: {e}"}
        else:
            T_base_cam = check.T_base_cam
            mount_check = check.to_dict()
        if not as_json:
            console.print(_mount_check_line(mount_check))
    # A photo alone has no camera model: the nominal one is never used without a mount.
    frame = Frame(0, "camera", bgr, cam or CameraInfo.from_fov(W, H, np.deg2rad(60)), d)
    result = gp.process(PosedFrame(frame, Transform.identity(), T_base_cam,
                                   map_frame="base_footprint"), keep_steps=True)
    if result is None:
        raise InvalidImageError(f"{image}: the {pipeline} pipeline cannot use this frame")
    seg = result.segmentation
    folder = out_dir(out)
    annotated = draw_detections(bgr, [c.blob.bbox for c in seg.candidates],
                                [scored_label(c.cue, c.score) for c in seg.candidates])
    save_steps(folder, {**seg.steps, "detections": annotated})
    records = result.records()
    if as_json:
        print_json({"image": str(image), "pipeline": pipeline, "detections": records,
                    "rejected": seg.rejected}
                   | ({"mount_check": mount_check} if mount_check is not None else {}))
        return
    console.print(f"{len(records)} item(s) with the {pipeline} pipeline"
                  + ("" if cam is not None else " (photo alone: floor from the picture, "
                                                "no real sizes)"))
    for i, r in enumerate(records):
        pos: Any = r["position"]
        centroid: Any = r["centroid"]
        pos_txt = "" if pos is None else f" at ({pos[0]:.2f}, {pos[1]:.2f}) m"
        console.print(f"  {i}: bbox {r['bbox']} centroid ({centroid[0]:.0f}, "
                      f"{centroid[1]:.0f}) {r['cue']}{pos_txt}")
    console.print(f"step images in {folder}/")
