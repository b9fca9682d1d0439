"""Many bags at once: one process per bag (``floorsight process --workers N``), each through
the one pipeline and the one results writer into ``OUT/BAG_NAME/``, and a ``summary.json``
over them all.

Example:
    >>> bag_folder_name("runs/aisle_01.bag"), bag_folder_name("runs/aisle_02")
    ('aisle_01', 'aisle_02')
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from floorsight.atomic import write_json_atomic
from floorsight.errors import BagError, FloorsightError
from floorsight.geometry.frames import FrameNames
from floorsight.pipeline.params import GarbageParams


def bag_folder_name(path: str | Path) -> str:
    """The output folder name of one bag: its file or folder name without the suffix."""
    p = Path(path)
    return p.stem if p.suffix in (".bag", ".db3", ".mcap") else p.name


def process_one_bag(bag: str, out: str, pipeline: str, params: GarbageParams | None,
                    names: FrameNames, use_map: bool = True) -> dict[str, Any]:
    """One bag through the one pipeline into ``out`` (run in a worker process).

    Args:
        bag: the bag's path.
        out: its output folder.
        pipeline: ``floor`` or ``thesis``.
        params: the thresholds (None: the defaults).
        names: the map / odom / base frame names.
        use_map: drop detections in the bag's own map (its ``map`` topic), if it has one.

    Returns:
        The bag's line of the summary: items, frames, skipped frames, topics, or the error.
    """
    from floorsight.io.bag_source import BagSource, bag_info
    from floorsight.runs.garbage import build_pipelines, run_garbage
    from floorsight.runs.results import write_results

    try:
        with BagSource([bag], names=names) as source:
            grid, map_info = source.occupancy_map() if use_map else (None, {"map": None})
            run = run_garbage(source, build_pipelines([pipeline], params, grid))
            facts = bag_info(source)
        write_results(Path(out), run, grid=grid, run_info={
            "source": "bag", "bags": [bag], **map_info,
            "rejected_in_map": run.main.map.rejected_occupied, **facts})
    except FloorsightError as err:
        return {"bag": bag, "out": out, "error": str(err)}
    return {"bag": bag, "out": out, "items": len(run.main.map.items()),
            "frames": facts["frames_read"], "skipped_frames": facts["skipped_frames"],
            "topics": facts["topics"]}


def process_bags_in_parallel(bags: Sequence[str | Path], out: Path, workers: int,
                             pipeline: str = "floor", params: GarbageParams | None = None,
                             names: FrameNames = FrameNames(),
                             on_done: Callable[[dict[str, Any]], None] | None = None,
                             use_map: bool = True) -> list[dict[str, Any]]:
    """Every bag in its own process, ``workers`` at a time; writes ``out/summary.json``.

    Args:
        bags: the bags (each its own map: they are not merged).
        out: the output folder; bag ``NAME`` goes to ``out/NAME/``.
        workers: processes at once (>= 1).
        pipeline: ``floor`` or ``thesis``.
        params: the thresholds.
        names: the frame names to look up.
        on_done: called with each bag's summary line as it finishes (progress).
        use_map: drop detections in each bag's own map, if it recorded one.

    Returns:
        The summary lines in the order of ``bags``.

    Raises:
        BagError: two bags that would write the same output folder.
    """
    folders = [bag_folder_name(b) for b in bags]
    if len(set(folders)) != len(folders):
        raise BagError("two bags have the same name, so their results would overwrite each "
                       f"other: {', '.join(sorted(f for f in folders if folders.count(f) > 1))}")
    out.mkdir(parents=True, exist_ok=True)
    lines: dict[int, dict[str, Any]] = {}
    ctx = multiprocessing.get_context("spawn")     # no forked OpenCV/OpenGL state
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(process_one_bag, str(b), str(out / f), pipeline, params,
                               names, use_map): i for i, (b, f) in enumerate(zip(bags, folders,
                                                                                 strict=True))}
        for fut in as_completed(futures):
            line = fut.result()
            lines[futures[fut]] = line
            if on_done is not None:
                on_done(line)
    summary = [lines[i] for i in range(len(bags))]
    write_json_atomic(out / "summary.json", {"pipeline": pipeline, "workers": workers,
                                      "bags": summary})
    return summary
