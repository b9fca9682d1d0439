"""``floorsight process BAG... --out DIR``: the garbage pipeline offline on recordings."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

from floorsight.cli.common import console, out_dir, rich_console
from floorsight.errors import ConfigError


def process(
    bags: list[Path] = typer.Argument(..., help="ROS 1 .bag files, ROS 2 folders/.db3/.mcap."),
    out: Path = typer.Option(Path("out/process"), help="Output folder."),
    pipeline: str = typer.Option("floor", help="floor, thesis or learned."),
    rgb: str | None = typer.Option(None, help="Colour topic (default: found by type)."),
    depth: str | None = typer.Option(None, help="Depth topic (default: found by encoding)."),
    info: str | None = typer.Option(None, help="CameraInfo topic."),
    map_yaml: Path | None = typer.Option(None, "--map", help="map_server map to draw on and "
                                         "reject detections in shelves (default: the bag's "
                                         "own map topic, if it recorded one)."),
    no_map: bool = typer.Option(False, "--no-map", help="Use no map, not even the bag's."),
    truth: Path | None = typer.Option(None, help="Ground truth JSON (from sim record)."),
    params: Path | None = typer.Option(None, "--params", help="YAML file of pipeline "
                                       "thresholds (floor:, thesis:, learned:, map:)."),
    model: Path | None = typer.Option(None, "--model", help="ONNX model for the learned "
                                      "pipeline (default: the shipped one)."),
    map_frame: str = typer.Option("map", help="Fixed frame (odom is used when absent)."),
    camera_frame: str = typer.Option("", "--camera-frame", help="The camera's frame in TF, "
                                     "overriding the images' frame_id (e.g. "
                                     "camera_rgb_optical_frame for cv_camera's 'camera')."),
    base_frame: str = typer.Option("base_footprint", help="Robot base frame (base_link is "
                                                          "used when absent)."),
    mcap: Path | None = typer.Option(None, "--mcap", help="Also write the run's Foxglove "
                                                          "channels to this .mcap file."),
    foxglove: str | None = typer.Option(None, "--foxglove", metavar="[HOST:]PORT",
                                        help="Serve the run live to Foxglove (WebSocket, "
                                             "host 127.0.0.1 unless given)."),
    workers: int = typer.Option(1, help="With several bags: map each bag on its own, N "
                                        "processes at once, into OUT/BAG/ and a summary.json "
                                        "(1: all bags are one recording, one map)."),
) -> None:
    """Detect and map garbage in recorded bags; write the same files as the demo."""
    import numpy as np
    from rich.progress import Progress

    from floorsight.atomic import check_not_an_input
    from floorsight.geometry.frames import FrameNames
    from floorsight.io.bag_source import BagSource, bag_info
    from floorsight.io.maps import load_map_server
    from floorsight.io.params import pipeline_params
    from floorsight.runs.garbage import build_pipelines, run_garbage
    from floorsight.runs.results import FILES, write_results
    from floorsight.runs.views import GarbageViews, open_sink, server_url

    if model is not None and pipeline != "learned":
        print(f"floorsight: warning: --model is for the learned pipeline; the {pipeline} "
              "pipeline does not use it", file=sys.stderr)
    gparams = pipeline_params(params, model)
    if no_map and map_yaml is not None:
        raise ConfigError("--map and --no-map: give one of them")
    if workers != 1:
        names = FrameNames(map=map_frame, base=base_frame, camera=camera_frame)
        _in_parallel(bags, out, workers, pipeline, gparams, names, use_map=not no_map)
        return
    grid = load_map_server(map_yaml) if map_yaml is not None else None
    map_info: dict[str, object] = {"map": str(map_yaml) if map_yaml is not None else None}
    gps = build_pipelines([pipeline], gparams, grid)
    true_xy = None
    if truth is not None:
        try:
            objs = json.loads(truth.read_text())["objects"]
            true_xy = np.array([o["position"][:2] for o in objs
                                if o["category"] == "garbage"], float).reshape(-1, 2)
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise ConfigError(f"{truth}: not a ground-truth file ({err})") from err
    inputs = [*bags, *(p for p in (truth, map_yaml, params, model) if p is not None)]
    if mcap is not None:
        check_not_an_input(mcap, inputs, "--mcap")
    for name in FILES:
        check_not_an_input(out / name, inputs, "--out")
    folder = out_dir(out)
    names = FrameNames(map=map_frame, base=base_frame, camera=camera_frame)
    sink = open_sink(mcap, foxglove, base_frame, map_frame=map_frame)
    views = GarbageViews(sink, grid)
    if sink is not None and sink.port is not None:
        console.print(f"Foxglove: {server_url(foxglove or '', sink.port)}")
    try:
        with BagSource([str(b) for b in bags], rgb, depth, info, names) as source, \
                Progress(console=rich_console()) as progress:
            if grid is None and not no_map:
                # the bag recorded its map (map_server, gmapping, cartographer): use it
                grid, map_info = source.occupancy_map()
                if grid is not None:
                    for each in gps.values():
                        each.map.grid = grid
                    views.grid = grid
                    console.print(f"map: {map_info['map']} from the bag ({grid.width}x"
                                  f"{grid.height} cells at {grid.resolution:g} m)")
                elif "map_problem" in map_info:
                    console.print(f"map: not used ({map_info['map_problem']})")
            task = progress.add_task("frames", total=None)
            run = run_garbage(source, gps, sample_every=100,
                              on_frame=lambda n, _f: progress.update(task, completed=n),
                              on_result=views.on_result)
            facts = bag_info(source)
            # the pipeline's skips and the bag's (frames without a pose) side by side
            facts["skipped_frames"] = {**{n: dict(g.skipped) for n, g in gps.items()},
                                       "bag": facts["skipped_frames"]}
        views.finish(run.main.map.items())
    finally:
        if sink is not None:
            sink.close()
    gp = run.main
    metrics = write_results(
        folder, run, true_xy, grid,
        title=f"{len(gp.map.items())} items ({pipeline} pipeline) from {len(bags)} bag(s)",
        run_info={"source": "bag", "bags": [str(b) for b in bags], **map_info,
                  "rejected_in_map": gp.map.rejected_occupied, **facts})
    topics = facts["topics"]
    console.print(f"topics: colour {topics['rgb']}, depth {topics['depth']}, "
                  f"info {topics['info']}")
    skipped = sum(gp.skipped.values()) + sum(facts["skipped_frames"]["bag"].values())
    console.print(f"{facts['frames_read']} frames, {skipped} skipped; "
                  f"{len(gp.map.items())} items confirmed")
    m = metrics[pipeline]
    if m is not None:
        console.print(f"recall {m.recall:.2f}, precision {m.precision:.2f}, "
                      f"mean error {100 * (m.mean_error_m or 0):.1f} cm")
    if mcap is not None and sink is not None:
        console.print(f"wrote {mcap} ({sum(sink.counts.values())} messages)")
    console.print(f"wrote {folder}/ (report.html, garbage.json, .geojson, .csv, route.json, "
                  "garbage_map.png, metrics.json)")


def _in_parallel(bags: list[Path], out: Path, workers: int, pipeline: str,
                 gparams: object, names: object, use_map: bool = True) -> None:
    from floorsight.errors import InvalidParameterError
    from floorsight.runs.batch import process_bags_in_parallel

    if not 1 <= workers <= 64:
        raise InvalidParameterError(f"--workers {workers}: allowed 1 to 64")
    from floorsight.pipeline import GarbagePipeline

    GarbagePipeline(pipeline)               # an unknown pipeline is refused before any work
    folder = out_dir(out)

    def done(line: dict) -> None:
        what = line.get("error") or f"{line['items']} items from {line['frames']} frames"
        console.print(f"  {line['bag']}: {what}")

    summary = process_bags_in_parallel([str(b) for b in bags], folder, workers, pipeline,
                                       gparams, names, on_done=done,  # type: ignore[arg-type]
                                       use_map=use_map)
    failed = [s for s in summary if "error" in s]
    console.print(f"{len(summary) - len(failed)} of {len(summary)} bags mapped with {workers} "
                  f"workers; wrote {folder}/summary.json and one folder per bag")
