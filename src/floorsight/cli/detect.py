"""``floorsight detect-garbage IMAGE [--depth D --camera-info C] [--pipeline floor|thesis]``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import typer

from floorsight.calibration.camera_info_yaml import load_camera_info
from floorsight.cli.common import console, out_dir, print_json, save_steps
from floorsight.errors import InvalidImageError, InvalidParameterError
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform, rpy_to_matrix
from floorsight.io.images import read_depth, read_image
from floorsight.mapping.localise import localise
from floorsight.sim.robot import D435_FLOOR_CAMERA
from floorsight.vision.garbage import PIPELINES, segment
from floorsight.viz.draw import draw_detections

_DEFAULT_MOUNT = ",".join(
    f"{v:g}" for v in (*D435_FLOOR_CAMERA.mount_xyz,
                       *(math.degrees(a) for a in D435_FLOOR_CAMERA.mount_rpy))
)


def parse_mount(text: str) -> Transform:
    """``x,y,z,roll,pitch,yaw`` (metres, degrees) of the camera link on the base, as
    REP-103 has it (x forward, z up; positive pitch looks down) -> optical-to-base."""
    try:
        x, y, z, roll, pitch, yaw = (float(p) for p in text.split(","))
    except ValueError:
        raise InvalidParameterError(
            f"--mount {text!r}: expected six numbers x,y,z,roll,pitch,yaw (m, degrees)"
        ) from None
    R = rpy_to_matrix(math.radians(roll), math.radians(pitch), math.radians(yaw))
    return Transform(R @ R_LINK_OPTICAL, np.array([x, y, z]))


def detect_garbage(
    image: Path = typer.Argument(..., help="Colour image of the floor."),
    depth: Path | None = typer.Option(None, help="Registered depth: 16-bit mm or float m."),
    camera_info: Path | None = typer.Option(None, help="camera_info YAML of the colour camera."),
    mount: str = typer.Option(_DEFAULT_MOUNT, help="Camera mount x,y,z,roll,pitch,yaw (m, deg)."),
    pipeline: str = typer.Option("floor", help=f"One of: {', '.join(PIPELINES)}."),
    out: Path = typer.Option(Path("out/detect"), help="Folder for the step images."),
    as_json: bool = typer.Option(False, "--json", help="Print the detections as JSON."),
) -> None:
    """Segment litter in one picture; save the step images; print the detections.

    With depth and camera info each detection has its 3-D position (base frame). With a
    photo alone, every stage that needs neither still runs.
    """
    if pipeline not in PIPELINES:
        raise InvalidParameterError(
            f"--pipeline {pipeline!r}: allowed {', '.join(PIPELINES)}"
        )
    bgr = read_image(image)
    cam = load_camera_info(camera_info) if camera_info is not None else None
    d = read_depth(depth) if depth is not None else None
    if d is not None and cam is None:
        raise InvalidParameterError("--depth needs --camera-info too (to turn depth into 3-D)")
    if cam is not None and (cam.width, cam.height) != (bgr.shape[1], bgr.shape[0]):
        raise InvalidImageError(
            f"{camera_info}: camera info is for {cam.width}x{cam.height}, {image} is "
            f"{bgr.shape[1]}x{bgr.shape[0]}"
        )
    if d is not None and d.shape != bgr.shape[:2]:
        raise InvalidImageError(
            f"{depth}: depth is {d.shape[1]}x{d.shape[0]}, {image} is "
            f"{bgr.shape[1]}x{bgr.shape[0]}: depth must be registered to the colour image"
        )
    T_base_cam = parse_mount(mount) if cam is not None else None
    seg = segment(pipeline, bgr, cam, T_base_cam, d, keep_steps=True)
    positions: list[list[float] | None] = [None] * len(seg.candidates)
    if cam is not None and T_base_cam is not None:
        dets = localise(seg.candidates, cam, T_base_cam, Transform.identity(), 0, d,
                        frame_id="base_footprint")
        by_centroid = {d_.centroid: [d_.x, d_.y, 0.0] for d_ in dets}
        positions = [by_centroid.get((c.blob.cx, c.blob.cy)) for c in seg.candidates]
    folder = out_dir(out)
    annotated = draw_detections(bgr, [c.blob.bbox for c in seg.candidates],
                                [c.cue for c in seg.candidates])
    save_steps(folder, {**seg.steps, "detections": annotated})
    items = []
    for c, pos in zip(seg.candidates, positions, strict=True):
        items.append({
            "bbox": list(c.blob.bbox), "centroid": [c.blob.cx, c.blob.cy],
            "area": c.blob.area, "cue": c.cue,
            "size_m": None if c.length_m is None else [c.length_m, c.width_m],
            "height_m": c.height_m,
            "position": pos, "frame_id": "base_footprint" if pos is not None else None,
        })
    if as_json:
        print_json({"image": str(image), "pipeline": pipeline, "detections": items,
                    "rejected": seg.rejected})
        return
    console.print(f"{len(items)} item(s) with the {pipeline} pipeline"
                  + ("" if cam is not None else " (photo alone: no floor region, no sizes)"))
    for i, it in enumerate(items):
        pos_txt = "" if it["position"] is None else \
            " at ({:.2f}, {:.2f}) m".format(*it["position"][:2])  # type: ignore[index]
        console.print(f"  {i}: bbox {it['bbox']} centroid ({it['centroid'][0]:.0f}, "  # type: ignore[index]
                      f"{it['centroid'][1]:.0f}) {it['cue']}{pos_txt}")  # type: ignore[index]
    console.print(f"step images in {folder}/")
