"""``floorsight calibrate intrinsics IMAGES... --board 9x6 --square 0.025 --out camera.yaml``."""

from __future__ import annotations

from pathlib import Path

import typer

from floorsight.calibration.camera_info_yaml import save_camera_info
from floorsight.calibration.intrinsics import (
    calibrate,
    coverage_image,
    parse_board,
    undistort_preview,
)
from floorsight.cli.common import console, print_json
from floorsight.io.images import read_image, write_image

app = typer.Typer(help="Camera calibration.", no_args_is_help=True)


@app.command("intrinsics")
def intrinsics(
    images: list[Path] = typer.Argument(..., help="Checkerboard photos from one camera."),
    board: str = typer.Option("9x6", help="Inner corners COLSxROWS (squares minus one)."),
    square: float = typer.Option(0.025, help="Square size in metres."),
    out: Path = typer.Option(Path("camera.yaml"), help="camera_info YAML to write."),
    camera_name: str = typer.Option("camera", help="camera_name in the YAML."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
) -> None:
    """Calibrate pinhole + plumb-bob intrinsics; write ROS camera_info YAML, a coverage
    picture and an undistorted preview beside it."""
    loaded = [(str(p), read_image(p)) for p in images]
    result = calibrate(loaded, parse_board(board), square)
    save_camera_info(out, result.camera, camera_name)
    stem = out.with_suffix("")
    coverage = stem.parent / f"{stem.name}_coverage.png"
    preview = stem.parent / f"{stem.name}_undistorted.png"
    write_image(coverage, coverage_image(result))
    write_image(preview, undistort_preview(dict(loaded)[result.used[0]], result.camera))
    cam = result.camera
    if as_json:
        print_json({
            "camera_info": str(out), "rms_px": result.rms_px, "per_image_px": result.per_image_px,
            "used": result.used, "rejected": result.rejected,
            "fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy, "D": cam.D.tolist(),
            "coverage": str(coverage), "undistorted": str(preview),
        })
        return
    console.print(f"board found in {len(result.used)} of {len(loaded)} images")
    for name in result.rejected:
        console.print(f"  [yellow]not found[/yellow] {name}")
    for name, err in result.per_image_px.items():
        console.print(f"  {err:6.3f} px  {name}")
    console.print(f"RMS reprojection error {result.rms_px:.3f} px")
    console.print(f"fx {cam.fx:.2f}  fy {cam.fy:.2f}  cx {cam.cx:.2f}  cy {cam.cy:.2f}  "
                  f"D {[round(float(d), 5) for d in cam.D]}")
    console.print(f"wrote {out}, {coverage}, {preview}")
