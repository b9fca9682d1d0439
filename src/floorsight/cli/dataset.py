"""``floorsight dataset …``: labelled training sets made in the simulator."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from floorsight.cli.common import check_seed, console, finite, out_dir, rich_console, whole
from floorsight.errors import InvalidParameterError
from floorsight.vision.crop import parse_size

app = typer.Typer(rich_markup_mode=None, no_args_is_help=True,
                  help="Labelled training sets made in the simulator.")


def _size(text: str) -> tuple[int, int]:
    from floorsight.sim.dataset import check_size

    try:
        return check_size(parse_size(text))
    except InvalidParameterError as err:
        msg = str(err)
        raise InvalidParameterError(msg if msg.startswith("--") else f"--{msg}") from err


@app.command("make")
def make(
    worlds: list[str] = typer.Argument(..., help="Shipped world names (floorsight sim worlds) "
                                                 "or world YAML files; image i uses world "
                                                 "i mod the number of worlds."),
    n: int = typer.Option(..., "--n", help="How many images (1 to 100000)."),
    out: Path = typer.Option(..., "--out", readable=False, help="Output folder."),
    seed: int = typer.Option(0, help="Seed: the same seed gives the same dataset."),
    size: str = typer.Option("416x312", help="Image size WxH."),
    clean_fraction: float = typer.Option(0.15, "--clean-fraction",
                                         help="Fraction of images with no litter at all "
                                              "(negatives for false detections)."),
) -> None:
    """A domain-randomised litter training set: images/*.jpg, labels/*.txt (YOLO, class 0 =
    litter), masks/*.png (uint16 instances), coco.json and dataset.json (every image's
    randomised floor, camera, lights, post-processing and items)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from floorsight.sim.dataset import make_dataset
    from floorsight.sim.world import load_world

    n = whole("--n", n, 1, 100_000)
    wh = _size(size)
    fraction = finite("--clean-fraction", clean_fraction, 0.0, 1.0)
    seed = check_seed(seed)
    loaded = [load_world(w) for w in worlds]       # an unknown world: one line, before work
    folder = out_dir(out)
    command = (f"floorsight dataset make {' '.join(worlds)} --n {n} --out {out} --seed {seed} "
               f"--size {wh[0]}x{wh[1]} --clean-fraction {fraction:g}")
    t0 = time.perf_counter()
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeRemainingColumn(), console=rich_console(),
                  disable=not rich_console().is_terminal) as progress:
        task = progress.add_task("rendering", total=n)
        step = max(1, n // 10)

        def advance(done: int, total: int) -> None:
            progress.update(task, completed=done)
            if not rich_console().is_terminal and (done % step == 0 or done == total):
                rate = (time.perf_counter() - t0) / done
                console.print(f"{done}/{total} images ({rate:.3f} s an image)")

        summary = make_dataset(loaded, n, folder, seed=seed, size=wh, clean_fraction=fraction,
                               command=command, progress=advance)
    console.print(
        f"wrote {summary.images} images, {summary.items} labelled litter items "
        f"({summary.clean} clean images) to {folder} in {summary.seconds:.1f} s "
        f"({summary.seconds_per_image:.3f} s an image)", soft_wrap=True)
