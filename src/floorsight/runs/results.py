"""The one results writer: the same files, with the same schema, for the demo, ``process``
and the ROS node (documented in ``docs/garbage.md``).

Files written into the output folder:

- ``garbage.json`` / ``garbage.geojson`` / ``garbage.csv``: the main pipeline's map;
- ``PIPELINE/garbage.json``: every pipeline's map (when several ran);
- ``route.json``: the pick-up route from the last pose through every item;
- ``garbage_map.png``: the map picture (trajectory, items with ids, truth, route);
- ``frames/frameNN_PIPELINE.png``: annotated sample frames;
- ``metrics.json``: ``{PIPELINE: metrics or null, …, "run": {…}}``;
- ``report.html``: one page with the metrics table, the map, the route, a thumbnail per
  mapped item and the annotated frames (:func:`floorsight.viz.report.write_report`).

Example:
    >>> import tempfile
    >>> from pathlib import Path
    >>> from floorsight.runs.garbage import GarbageRun, build_pipelines
    >>> out = Path(tempfile.mkdtemp())
    >>> _ = write_results(out, GarbageRun(build_pipelines(["floor"])))
    >>> sorted(p.name for p in out.iterdir())[:3]
    ['garbage.csv', 'garbage.geojson', 'garbage.json']
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from floorsight.atomic import json_default, write_json_atomic
from floorsight.eval.detection import DetectionMetrics, evaluate
from floorsight.io.images import write_image
from floorsight.io.maps import save_garbage_csv, save_garbage_geojson, save_garbage_map
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.mapping.route import plan_route
from floorsight.runs.garbage import GarbageRun
from floorsight.viz.draw import draw_scored
from floorsight.viz.garbage_plot import plot_garbage_map
from floorsight.viz.report import ReportItem, map_crop, write_report

#: The route grid's longest side, in cells (a far outlier pose coarsens it, never a 7 GB
#: grid).
MAX_SIDE_CELLS = 2000

FILES = ("garbage.json", "garbage.geojson", "garbage.csv", "route.json", "garbage_map.png",
         "metrics.json", "report.html")


def free_grid_around(points: np.ndarray, margin: float = 2.0, resolution: float = 0.05
                     ) -> OccupancyGrid:
    """An all-free grid covering ``points`` (N x 2) plus ``margin``: where no map is given,
    the route is planned in straight lines.

    Args:
        points: (x, y) positions in metres (reshaped to N x 2); empty uses the origin.
        margin: extra space on every side, in metres.
        resolution: cell size, in metres.

    Returns:
        An int8 grid of zeros (free) whose origin is the lower-left corner of the area.

    Example:
        >>> free_grid_around(np.array([[0.0, 0.0], [1.0, 0.5]]), margin=0.5).data.shape
        (31, 41)
    """
    xy = points.reshape(-1, 2) if len(points) else np.zeros((1, 2))
    xy = xy[np.isfinite(xy).all(axis=1)]
    if not len(xy):
        xy = np.zeros((1, 2))
    lo, hi = xy.min(axis=0) - margin, xy.max(axis=0) + margin
    span = max(float(hi[0] - lo[0]), float(hi[1] - lo[1]))
    resolution = max(resolution, span / MAX_SIDE_CELLS)    # one far pose: a coarser grid
    shape = (int((hi[1] - lo[1]) / resolution) + 1, int((hi[0] - lo[0]) / resolution) + 1)
    return OccupancyGrid(np.zeros(shape, np.int8), resolution, (float(lo[0]), float(lo[1])))


def write_results(out: Path, run: GarbageRun, truth: np.ndarray | None = None,
                  grid: OccupancyGrid | None = None, title: str = "",
                  run_info: dict[str, Any] | None = None) -> dict[str, DetectionMetrics | None]:
    """Write a run's results into ``out`` (see the module docstring for the files).

    Args:
        out: the output folder (created).
        run: the run; its first pipeline is the main one.
        truth: true item positions (N x 2) to score against, or None.
        grid: the map to plan the route in and draw (default: free space around the run).
        title: the map picture's title (default: items and pipeline).
        run_info: more facts for ``metrics.json``'s ``run`` section (world, topics …).

    Returns:
        The metrics per pipeline (None without truth).
    """
    out.mkdir(parents=True, exist_ok=True)
    names = list(run.pipelines)
    main = run.main
    metrics: dict[str, DetectionMetrics | None] = {
        n: None if truth is None else evaluate(gp.positions(), truth)
        for n, gp in run.pipelines.items()}
    save_garbage_map(main.map, out / "garbage.json")
    save_garbage_geojson(main.map, out / "garbage.geojson")
    save_garbage_csv(main.map, out / "garbage.csv")
    if len(names) > 1:
        for n, gp in run.pipelines.items():
            save_garbage_map(gp.map, out / n / "garbage.json")
    items = main.map.items()
    traj = np.array([t[1:3] for t in run.trajectory]).reshape(-1, 2)
    item_xy = np.array([[t.x, t.y] for t in items]).reshape(-1, 2)
    plan_grid = grid if grid is not None else free_grid_around(np.vstack([traj, item_xy]))
    start = (float(traj[-1, 0]), float(traj[-1, 1])) if len(traj) else (0.0, 0.0)
    route = plan_route(plan_grid, start, [(t.x, t.y) for t in items])
    write_json_atomic(out / "route.json", {"frame_id": main.map.frame_id, "start": list(start),
                                    **route.to_dict([t.id for t in items])})
    others = names[1:]
    other_pos = [tuple(p) for n in others for p in run.pipelines[n].positions()]
    true_xy = [] if truth is None else [tuple(p) for p in truth]
    plot_garbage_map(
        out / "garbage_map.png", plan_grid, [(x, y, yaw) for _, x, y, yaw in run.trajectory],
        [(t.id, t.x, t.y, t.kind) for t in items], true_xy, route.waypoints,
        title=title or f"{len(items)} items ({names[0]} pipeline)"
                       + (f", {len(true_xy)} true" if truth is not None else ""),
        other=other_pos, other_label=" + ".join(others) + " pipeline" if others else "",
    )
    frame_files: list[tuple[str, str]] = []
    for k, (frame, results) in enumerate(run.samples):
        for n, fr in results.items():
            if fr is not None:
                img = draw_scored(frame.bgr, fr.detections)
                rel = f"frames/frame{k:02d}_{n}.png"
                write_image(out / rel, img)
                frame_files.append((f"frame {k} ({n} pipeline): {len(fr.detections)} "
                                    "detections", rel))
    metrics_json = {
        **{n: None if m is None else m.to_dict() for n, m in metrics.items()},
        "run": {
            "frames": run.frames,
            "items": len(items),
            "true_items": None if truth is None else len(truth),
            "skipped_frames": {n: dict(gp.skipped) for n, gp in run.pipelines.items()},
            "mount_check": {n: gp.mount_checker.to_dict() for n, gp in run.pipelines.items()
                            if gp.mount_checker is not None and gp.mount_checker.tried},
            "route_length_m": route.length_m,
            **(run_info or {}),
        },
    }
    write_json_atomic(out / "metrics.json", metrics_json)
    report_items = []
    for t in items:
        thumb = run.best_view(t.x, t.y)
        report_items.append(ReportItem(t.id, t.kind, t.x, t.y, t.sightings,
                                       thumb if thumb is not None
                                       else map_crop(plan_grid, t.x, t.y), t.score))
    order = " → ".join(f"#{i}" for i in route.to_dict([t.id for t in items])["order"])  # type: ignore[attr-defined]
    info = run_info or {}
    write_report(
        out, title or f"{len(items)} items ({names[0]} pipeline)",
        json.loads(json.dumps(metrics_json, default=json_default)),
        pictures=[("Garbage map: trajectory, items, truth and pick-up route",
                   "garbage_map.png")],
        items=report_items, frames=frame_files,
        facts=[("source", str(info.get("source", "-"))),
               *([("world", str(info["world"]))] if "world" in info else []),
               ("frames", str(run.frames)), ("pipelines", ", ".join(names)),
               ("pick-up route", f"{order or 'no items'} ({route.length_m:.2f} m from "
                                 f"({start[0]:.2f}, {start[1]:.2f}))")])
    return metrics
