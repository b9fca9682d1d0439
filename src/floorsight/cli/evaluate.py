"""``floorsight evaluate IMAGES_OR_DIR... --labels DIR [--format yolo|coco] [--pipeline ...]``.

Runs garbage detection on every image (a photo alone: no depth, no camera model), scores the
detections against labelled boxes with the centroid rule of
:mod:`floorsight.eval.labelled` (a label is found when a detection's centroid lies in its box
grown 1.4x), prints recall, precision and false detections per image for the chosen pipeline
and, beside it, the other one, with recall and precision by box overlap (one to one,
intersection over union at least 0.5), and writes ``evaluation.json`` and contact sheets.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import typer

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def _natural(p: Path) -> list[object]:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", p.name)]


def find_images(inputs: list[Path]) -> list[Path]:
    """Image files named on the command line, folders expanded (sorted by natural name).

    Raises:
        ImageReadError: a path that does not exist, or no images at all.
    """
    from floorsight.errors import ImageReadError

    found: list[Path] = []
    for p in inputs:
        if p.is_dir():
            found += sorted((q for q in p.iterdir() if q.suffix.lower() in IMAGE_SUFFIXES),
                            key=_natural)
        elif p.exists():
            found.append(p)
        else:
            raise ImageReadError(f"{p}: no such file or folder")
    if not found:
        raise ImageReadError(f"no images ({', '.join(IMAGE_SUFFIXES)}) in "
                             f"{', '.join(map(str, inputs))}")
    return found


def evaluate(
    inputs: list[Path] = typer.Argument(..., help="Images, or folders of images."),
    labels: Path = typer.Option(..., help="YOLO: folder of NAME.txt; COCO: the JSON file."),
    fmt: str = typer.Option("yolo", "--format", help="Label format: yolo or coco."),
    pipeline: str = typer.Option("floor", help="Pipeline to evaluate: floor or thesis."),
    out: Path = typer.Option(Path("out/evaluate"), help="Folder for evaluation.json and "
                             "the contact sheets."),
    as_json: bool = typer.Option(False, "--json", help="Print evaluation.json's metrics."),
) -> None:
    """Score garbage detection on labelled photos: recall, precision, false detections per
    image, for the chosen pipeline and the other beside it; contact sheets of every image."""
    from floorsight.cli.common import console, out_dir, print_json
    from floorsight.errors import InvalidParameterError, LabelError
    from floorsight.eval.labelled import LabelBox, score_boxes, score_image, summarise
    from floorsight.io.images import read_image, write_image
    from floorsight.io.labels import read_coco, read_yolo
    from floorsight.io.results import write_json
    from floorsight.vision.garbage import PIPELINES, segment
    from floorsight.viz.contact_sheet import SheetImage, contact_sheet

    if pipeline not in PIPELINES:
        raise InvalidParameterError(f"--pipeline {pipeline!r}: allowed {', '.join(PIPELINES)}")
    if fmt not in ("yolo", "coco"):
        raise InvalidParameterError(f"--format {fmt!r}: allowed yolo, coco")
    images = find_images(inputs)
    coco: dict[str, list[LabelBox]] | None = None
    if fmt == "coco":
        if labels.is_dir():
            raise LabelError(f"--labels {labels}: COCO labels are one JSON file, not a folder")
        coco = read_coco(labels)
    elif not labels.is_dir():
        raise LabelError(f"--labels {labels}: YOLO labels are a folder of NAME.txt files")
    order = [pipeline] + [p for p in PIPELINES if p != pipeline]
    scores: dict[str, list[Any]] = {p: [] for p in order}
    box_scores: dict[str, list[Any]] = {p: [] for p in order}
    sheets: dict[str, list[SheetImage]] = {p: [] for p in order}
    records = []
    unlabelled = []
    for path in images:
        bgr = read_image(path)
        h, w = bgr.shape[:2]
        if coco is not None:
            truth = coco.get(path.name)
        else:
            lp = labels / f"{path.stem}.txt"
            truth = read_yolo(lp, w, h) if lp.exists() else None
        if truth is None:
            unlabelled.append(path.name)     # no label file: no litter in this image
            truth = []
        rec: dict[str, Any] = {"image": str(path),
                               "labels": [list(b.xywh) for b in truth]}
        for p in order:
            seg = segment(p, bgr)
            cents = [(c.blob.cx, c.blob.cy) for c in seg.candidates]
            s = score_image(truth, cents)
            scores[p].append(s)
            boxes = [tuple(float(v) for v in c.blob.bbox) for c in seg.candidates]
            sb = score_boxes(truth, boxes)
            box_scores[p].append(sb)
            rec[p] = {"detections": [{"bbox": list(b), "centroid": list(c), "cue": d.cue,
                                      "found_label": hit, "found_label_iou50": hit_box}
                                     for b, c, d, hit, hit_box in zip(
                                         boxes, cents, seg.candidates, s.hits, sb.hits,
                                         strict=True)],
                      "labels_found": s.found, "labels_found_iou50": sb.found,
                      "false_detections": s.false_detections}
            sheets[p].append(SheetImage(path.name, bgr, [b.xywh for b in truth], s.found,
                                        boxes, s.hits))  # type: ignore[arg-type]
        records.append(rec)
    if len(unlabelled) == len(images):
        hint = ("a COCO file whose images[].file_name are these images' names" if coco
                is not None else "a NAME.txt per image NAME")
        raise LabelError(f"--labels {labels}: labels none of the {len(images)} image(s) "
                         f"(expected {hint})")
    metrics = {p: summarise(scores[p]).to_dict() for p in order}
    for p in order:
        by_box = summarise(box_scores[p])
        metrics[p].update(recall_iou50=by_box.recall, precision_iou50=by_box.precision)
    folder = out_dir(out)
    sheet_paths = {}
    for p in order:
        m = metrics[p]
        title = (f"{p}: recall {m['recall']:.2f}, precision {m['precision']:.2f}, "
                 f"{m['false_per_image']:.2f} false/image")
        name = "contact_sheet.png" if p == pipeline else f"contact_sheet_{p}.png"
        write_image(folder / name, contact_sheet(sheets[p], title=title))
        sheet_paths[p] = str(folder / name)
    result = {"pipeline": pipeline, "label_format": fmt, "labels": str(labels),
              "rule": "a label is found when a detection's centroid lies in its box grown "
                      "1.4x about its centre; a detection finding no label is false; "
                      "*_iou50: one to one, box intersection over union at least 0.5",
              "metrics": metrics, "contact_sheets": sheet_paths,
              "unlabelled_images": unlabelled, "images": records}
    write_json(folder / "evaluation.json", result)
    from floorsight.viz.report import write_report

    write_report(folder, f"floorsight evaluate: {len(images)} image(s)", metrics,
                 pictures=[(f"{p} pipeline: hits (green), misses, false detections",
                            Path(sheet_paths[p]).name) for p in order],
                 facts=[("labels", f"{labels} ({fmt})"), ("rule", str(result["rule"])),
                        ("main pipeline", pipeline)])
    if as_json:
        print_json({k: result[k] for k in ("pipeline", "metrics", "contact_sheets",
                                            "unlabelled_images")})
        return
    console.print(f"{len(images)} image(s), {metrics[pipeline]['labels']} label(s)"
                  + (f"; {len(unlabelled)} without a label file (no litter)"
                     if unlabelled and coco is None else "")
                  + (f"; warning: {len(unlabelled)} not in the COCO file's images, "
                     "scored as having no litter" if unlabelled and coco is not None
                     else ""))
    console.print(f"{'pipeline':<10} {'recall':>7} {'precision':>9} {'false/image':>11} "
                  f"{'detections':>10} {'R@IoU.5':>8} {'P@IoU.5':>8}", soft_wrap=True)
    for p in order:
        m = metrics[p]
        mark = "" if p == pipeline else "  (for comparison)"
        console.print(f"{p:<10} {m['recall']:>7.2f} {m['precision']:>9.2f} "
                      f"{m['false_per_image']:>11.2f} {m['detections']:>10} "
                      f"{m['recall_iou50']:>8.2f} {m['precision_iou50']:>8.2f}{mark}",
                      soft_wrap=True)
    console.print(f"evaluation.json, report.html and contact sheets in {folder}/")
