"""``floorsight edges IMAGE --sobel | --canny LOW,HIGH``."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import typer

from floorsight.atomic import write_bytes_atomic
from floorsight.cli.common import MAX_PIXELS_OPTION, console, out_dir, resize_option, save_steps
from floorsight.errors import InvalidParameterError
from floorsight.io.images import read_image
from floorsight.vision import edges as ed


def parse_pair(text: str, what: str) -> tuple[float, float]:
    """Parse ``"A,B"`` into two floats."""
    try:
        a, b = (float(p) for p in text.split(","))
    except ValueError as err:
        raise InvalidParameterError(f"{what} {text!r}: two numbers A,B expected") from err
    return a, b


def edges(
    image: Path = typer.Argument(..., help="Image to find edges in."),
    sobel: bool = typer.Option(False, "--sobel", help="Sobel x, y and gradient magnitude."),
    canny: str | None = typer.Option(None, help="Canny with thresholds LOW,HIGH."),
    blur: int = typer.Option(0, help="Gaussian blur size before Canny (odd, 0 = none)."),
    signed: bool = typer.Option(
        False, "--signed", help="Also the signed Sobel x/y as the OpenCV unit shows them "
        "(CV_64F): NAME_signed.png (0 is grey 128) and NAME.npy (float64)."),
    resize: str | None = typer.Option(
        None, help="Resize to WxH first, as the OpenCV unit does (e.g. 450x350)."),
    out: Path = typer.Option(Path("out/edges"), readable=False,
                             help="Folder for the result images."),
    max_pixels: int = MAX_PIXELS_OPTION,
) -> None:
    """Save Sobel derivative images and/or a Canny edge map."""
    if not sobel and canny is None and not signed:
        raise InvalidParameterError("give --sobel, --signed and/or --canny LOW,HIGH")
    img = resize_option(read_image(image, max_pixels=max_pixels), resize)
    folder = out_dir(out)
    steps: dict[str, np.ndarray] = {}
    if sobel:
        gx, gy = ed.sobel(img, "x"), ed.sobel(img, "y")
        mag, _ = ed.gradient(img)
        steps.update(
            sobel_x=ed.to_u8(gx), sobel_y=ed.to_u8(gy), sobel_magnitude=ed.to_u8(mag)
        )
    if canny is not None:
        low, high = parse_pair(canny, "--canny")
        steps["canny"] = ed.canny(img, low, high, blur)
    if signed:
        for axis in ("x", "y"):
            d = ed.sobel_signed(img, axis)
            steps[f"sobel_{axis}_signed"] = ed.signed_to_u8(d)
            buf = io.BytesIO()
            np.save(buf, d)
            write_bytes_atomic(folder / f"sobel_{axis}.npy", buf.getvalue())
            console.print(f"wrote {folder / f'sobel_{axis}.npy'} (float64, min "
                          f"{d.min():.0f}, max {d.max():.0f})")
    for p in save_steps(folder, steps):
        console.print(f"wrote {p}")
