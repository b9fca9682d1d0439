"""``floorsight process BAG... --out DIR``: the garbage pipeline offline on recordings."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import typer
from rich.progress import Progress

from floorsight.cli.common import console, out_dir
from floorsight.errors import ConfigError
from floorsight.eval.detection import evaluate
from floorsight.io.bag_pipeline import process_bags
from floorsight.io.results import write_json
from floorsight.mapping.occupancy import OccupancyGrid, load_map_server
from floorsight.vision.garbage import PIPELINES
from floorsight.viz.garbage_plot import plot_garbage_map


def _grid_around(traj: list[tuple[int, float, float, float]]) -> OccupancyGrid:
    xy = np.array([t[1:3] for t in traj]) if traj else np.zeros((1, 2))
    lo, hi = xy.min(axis=0) - 2.0, xy.max(axis=0) + 2.0
    res = 0.05
    shape = (int((hi[1] - lo[1]) / res) + 1, int((hi[0] - lo[0]) / res) + 1)
    return OccupancyGrid(np.full(shape, -1, np.int8), res, (float(lo[0]), float(lo[1])))


def process(
    bags: list[Path] = typer.Argument(..., help="ROS 1 .bag files, ROS 2 folders/.db3/.mcap."),
    out: Path = typer.Option(Path("out/process"), help="Output folder."),
    pipeline: str = typer.Option("floor", help=f"One of: {', '.join(PIPELINES)}."),
    rgb: str | None = typer.Option(None, help="Colour topic (default: found by type)."),
    depth: str | None = typer.Option(None, help="Depth topic (default: found by encoding)."),
    info: str | None = typer.Option(None, help="CameraInfo topic."),
    map_yaml: Path | None = typer.Option(None, "--map", help="map_server map to draw on and "
                                                               "reject detections in shelves."),
    truth: Path | None = typer.Option(None, help="Ground truth JSON (from sim record)."),
) -> None:
    """Detect and map garbage in recorded bags; write the same outputs as the live run."""
    folder = out_dir(out)
    grid = load_map_server(map_yaml) if map_yaml is not None else None
    with Progress(console=console) as progress:
        task = progress.add_task("frames", total=None)
        run = process_bags([str(b) for b in bags], pipeline, rgb, depth, info, grid,
                           on_frame=lambda n: progress.update(task, completed=n))
    gp = run.pipeline
    gp.map.save(folder / "garbage.json")
    gp.map.save_geojson(folder / "garbage.geojson")
    gp.map.save_csv(folder / "garbage.csv")
    true_xy: list[tuple[float, float]] = []
    metrics = None
    if truth is not None:
        try:
            objs = json.loads(truth.read_text())["objects"]
        except (OSError, ValueError, KeyError) as err:
            raise ConfigError(f"{truth}: not a ground-truth file ({err})") from None
        true_xy = [tuple(o["position"][:2]) for o in objs if o["category"] == "garbage"]
        metrics = evaluate(gp.positions(), np.array(true_xy))
    items = gp.map.items()
    plot_garbage_map(folder / "garbage_map.png", grid or _grid_around(run.trajectory),
                     [t[1:] for t in run.trajectory],
                     [(t.id, t.x, t.y, t.kind) for t in items], true_xy,
                     title=f"{len(items)} items ({pipeline} pipeline) from {len(bags)} bag(s)")
    write_json(folder / "metrics.json", {
        pipeline: None if metrics is None else metrics.to_dict(),
        "run": {"frames": gp.frames, "skipped_frames": dict(gp.skipped),
                "bad_messages": dict(run.bad_messages), "topics": run.topics},
    })
    console.print(f"topics: colour {run.topics['rgb']}, depth {run.topics['depth']}, "
                  f"info {run.topics['info']}")
    console.print(f"{gp.frames} frames, {sum(gp.skipped.values())} skipped; "
                  f"{len(items)} items confirmed")
    if metrics is not None:
        console.print(f"recall {metrics.recall:.2f}, precision {metrics.precision:.2f}, "
                      f"mean error {100 * (metrics.mean_error_m or 0):.1f} cm")
    console.print(f"wrote {folder}/ (garbage.json, .geojson, .csv, garbage_map.png, "
                  "metrics.json)")
