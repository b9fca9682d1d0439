"""``floorsight demo``: the main job, end to end, on data the project makes itself."""

from __future__ import annotations

from pathlib import Path

import typer

from floorsight.cli.common import console, out_dir, save_steps
from floorsight.samples import pillars_scene
from floorsight.vision import edges as ed
from floorsight.vision import morphology as mo
from floorsight.vision.color import preset, to_grey
from floorsight.vision.colour_filter import colour_filter
from floorsight.vision.tune import suggest_hsv_range
from floorsight.viz.plots import hs_scatter


def demo(
    out: Path = typer.Option(Path("out"), help="Folder for everything the demo writes."),
    seed: int = typer.Option(0, help="Seed of the generated scene."),
) -> None:
    """Run the vision steps on a generated scene and write the step images into OUT."""
    folder = out_dir(out)
    img = pillars_scene(640, 480, seed)
    result = colour_filter(img, preset("blue"), (240, 400))
    save_steps(folder, result.step_images())
    grey = to_grey(img)
    save_steps(
        folder,
        {
            "sobel_x": ed.to_u8(ed.sobel(img, "x")),
            "canny": ed.canny(img, 50, 150, blur=3),
            "tophat": mo.top_hat(grey, mo.kernel("ellipse", 15)),
        },
    )
    red = colour_filter(img, preset("red"))
    blob = red.blob_full
    if blob is not None:
        x, y, w, h = blob.bbox
        region = img[y : y + h, x : x + w]
        hs_scatter(region.copy(), folder / "hs_scatter_red.png",
                   suggested=suggest_hsv_range(region.copy()))
    b = result.blob_full
    if b is None:
        console.print("blue pillar: not found")
    else:
        console.print(f"blue pillar: area {b.area:.0f} px, centroid ({b.cx:.1f}, {b.cy:.1f})")
    console.print(f"step images written to {folder}/")
