"""``floorsight demo``: the main job. The robot patrols the supermarket aisle in the
simulator, finds the litter on the floor and maps it; every pipeline runs on the same frames."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from floorsight.cli.common import (
    MAX_SIM_SECONDS,
    check_seed,
    console,
    finite,
    out_dir,
    rich_console,
)
from floorsight.errors import InvalidParameterError


def demo(
    out: Path = typer.Option(Path("out"), help="Folder for everything the demo writes."),
    seed: int = typer.Option(0, help="Seed of the world (litter placement) and the noise."),
    world: str = typer.Option("supermarket_aisle", help="World to patrol."),
    pipeline: str = typer.Option("floor", help="The pipeline whose map is the result: floor, "
                                 "thesis or learned (the others run beside it)."),
    size: str = typer.Option("848x480", help="Camera size WxH (D435-like camera)."),
    max_seconds: float = typer.Option(120.0, help="Simulated time limit."),
    params: Path | None = typer.Option(None, "--params",
                                       help="YAML file of pipeline thresholds (floor:, "
                                            "thesis:, learned:, map: sections)."),
    model: Path | None = typer.Option(None, "--model", help="ONNX model for the learned "
                                      "pipeline (default: the shipped one)."),
    mcap: Path | None = typer.Option(None, "--mcap", help="Also write the run's Foxglove "
                                                          "channels to this .mcap file."),
    foxglove: str | None = typer.Option(None, "--foxglove", metavar="[HOST:]PORT",
                                        help="Serve the run live to Foxglove (WebSocket, "
                                             "host 127.0.0.1 unless given)."),
    view: bool = typer.Option(False, "--view", help="Watch the run in the simulator "
                                                    "window (needs a display)."),
) -> None:
    """Patrol the aisle, detect and map garbage, compare the pipelines on the same frames."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
    from rich.table import Table

    from floorsight.io.params import pipeline_params
    from floorsight.robots import robot_profile
    from floorsight.runs.results import write_results
    from floorsight.runs.views import GarbageViews, laser_mount, open_sink, server_url
    from floorsight.sim.patrol import run_patrol
    from floorsight.sim.simulator import BASE_FRAME, LASER_FRAME
    from floorsight.sim.world import load_world
    from floorsight.sim.world_map import occupancy_from_world
    from floorsight.vision.crop import parse_size
    from floorsight.vision.garbage import PIPELINES

    if pipeline not in PIPELINES:
        raise InvalidParameterError(f"--pipeline {pipeline!r}: allowed {', '.join(PIPELINES)}")
    pipelines = [pipeline] + [p for p in PIPELINES if p != pipeline]
    max_seconds = finite("--max-seconds", max_seconds, lo=0, lo_open=True, hi=MAX_SIM_SECONDS)
    seed = check_seed(seed)
    if view:
        from floorsight.sim.viewer import require_display

        require_display()
    gparams = pipeline_params(params, model)
    robot = robot_profile("d435_floor", parse_size(size))
    folder = out_dir(out)
    w = load_world(world)
    sink = open_sink(mcap, foxglove, BASE_FRAME, [laser_mount(robot, BASE_FRAME, LASER_FRAME)])
    views = GarbageViews(sink, occupancy_from_world(w))
    if sink is not None and sink.port is not None:
        console.print(f"Foxglove: {server_url(foxglove or '', sink.port)} "
                      "(open it in Foxglove, layout docs/floorsight.foxglove-layout.json)")
    t0 = time.perf_counter()
    with Progress(TextColumn("[bold]patrol[/bold]"), BarColumn(),
                  TextColumn("{task.completed:.0f}/{task.total:.0f} sim s"),
                  TimeRemainingColumn(), console=rich_console()) as progress:
        task = progress.add_task("patrol", total=1.0)

        def on_step(done: float, total: float) -> None:
            progress.update(task, completed=done, total=total)

        try:
            result = run_patrol(w, seed=seed, robot=robot, max_seconds=max_seconds,
                                pipelines=pipelines, on_step=on_step, params=gparams,
                                on_result=views.on_result,
                                on_sim_step=views.on_sim_step, scan=sink is not None,
                                view=view)
            views.finish(result.run.main.map.items())
        finally:
            if sink is not None:
                sink.close()
    truth = result.garbage_truth()
    run = result.run
    metrics = write_results(
        folder, run, truth, result.grid,
        title=f"{result.world.name}: {len(run.main.map.items())} items ({pipeline} pipeline), "
              f"{len(truth)} true",
        run_info={"source": "simulator", "world": result.world.name, "seed": seed,
                  "sim_seconds": result.sim_seconds})
    table = Table(title=f"{result.world.name}, seed {seed}: {len(truth)} items on the floor, "
                        f"{run.frames} frames")
    for col in ("pipeline", "recall", "prec.", "F1", "err cm", "max cm", "dup.", "grid R",
                "grid P"):
        table.add_column(col, justify="right")
    for name, m in metrics.items():
        assert m is not None
        table.add_row(
            name, f"{m.recall:.2f}", f"{m.precision:.2f}", f"{m.f1:.2f}",
            "-" if m.mean_error_m is None else f"{100 * m.mean_error_m:.1f}",
            "-" if m.max_error_m is None else f"{100 * m.max_error_m:.1f}",
            str(m.duplicates), f"{m.grid_recall:.2f}", f"{m.grid_precision:.2f}",
        )
    console.print(table)
    if mcap is not None:
        console.print(f"wrote {mcap} ({sum(sink.counts.values()) if sink else 0} messages)")
    console.print(f"wrote {folder}/: report.html, garbage_map.png, garbage.json, "
                  "garbage.geojson, "
                  f"garbage.csv, route.json, metrics.json, frames/  "
                  f"({time.perf_counter() - t0:.0f} s)")
