"""``floorsight evaluate IMAGES_OR_DIR... --labels DIR [--format yolo|coco] [--pipeline ...]``.

Runs garbage detection on every image (a photo alone: no depth, no camera model), scores the
detections against labelled boxes with the centroid rule of
:mod:`floorsight.eval.labelled` (a label is found when a detection's centroid lies in its box
grown 1.4x), prints recall, precision and false detections per image for the chosen pipeline
and, beside it, the other ones, with recall and precision by box overlap (one to one,
intersection over union at least 0.5) and AP50 over the detections' scores, and writes
``evaluation.json``, ``pr_curve.png`` and contact sheets (with each detection's score).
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


def _num(v: object, digits: int = 2) -> str:
    return "n/a" if v is None else f"{float(v):.{digits}f}"  # type: ignore[arg-type]


def evaluate(
    inputs: list[Path] = typer.Argument(..., help="Images, or folders of images."),
    labels: Path = typer.Option(..., help="YOLO: folder of NAME.txt; COCO: the JSON file."),
    fmt: str = typer.Option("yolo", "--format", help="Label format: yolo or coco."),
    pipeline: str = typer.Option("learned", help="Pipeline to evaluate: learned (the "
                                 "best on real photos, docs/garbage.md), floor or thesis."),
    params: Path | None = typer.Option(None, "--params", help="YAML file of pipeline "
                                       "thresholds (learned.model: another ONNX model)."),
    model: Path | None = typer.Option(None, "--model", help="ONNX model for the learned "
                                      "pipeline (default: the shipped one)."),
    out: Path = typer.Option(Path("out/evaluate"), help="Folder for evaluation.json, "
                             "pr_curve.png and the contact sheets."),
    as_json: bool = typer.Option(False, "--json", help="Print evaluation.json's metrics."),
) -> None:
    """Score garbage detection on labelled photos: recall, precision, false detections per
    image, AP at IoU 0.5 and the precision-recall curve, for the chosen pipeline and the
    others beside it; contact sheets of every image with scores."""
    from dataclasses import replace

    from floorsight.atomic import write_json_atomic
    from floorsight.cli.common import console, out_dir, print_json
    from floorsight.errors import InvalidParameterError, LabelError
    from floorsight.eval.curves import pr_curve
    from floorsight.eval.labelled import LabelBox, score_boxes, score_image, summarise
    from floorsight.io.images import read_image, write_image
    from floorsight.io.labels import read_coco, read_yolo
    from floorsight.io.params import pipeline_params
    from floorsight.pipeline import GarbageParams
    from floorsight.vision.garbage import PIPELINES, segment
    from floorsight.vision.learned import load_model
    from floorsight.viz.contact_sheet import SheetImage, contact_sheet
    from floorsight.viz.pr_plot import pr_figure

    if pipeline not in PIPELINES:
        raise InvalidParameterError(f"--pipeline {pipeline!r}: allowed {', '.join(PIPELINES)}")
    if fmt not in ("yolo", "coco"):
        raise InvalidParameterError(f"--format {fmt!r}: allowed yolo, coco")
    gp = pipeline_params(params, model) or GarbageParams()
    images = find_images(inputs)
    coco: dict[str, list[LabelBox]] | None = None
    if fmt == "coco":
        if labels.is_dir():
            raise LabelError(f"--labels {labels}: COCO labels are one JSON file, not a folder")
        coco = read_coco(labels)
    elif not labels.is_dir():
        raise LabelError(f"--labels {labels}: YOLO labels are a folder of NAME.txt files")
    order = [pipeline] + [p for p in PIPELINES if p != pipeline]
    # The learned pipeline runs at a low threshold for its curve; its operating point
    # (the model's, or learned.score_threshold) decides what counts as detected.
    learned_model = load_model(gp.learned.model, gp.learned.threads)
    learned_op = gp.learned.score_threshold or learned_model.operating_point
    seen_in_training = {n for names in (learned_model.meta.get("train_images") or {}).values()
                        for n in names}
    curve_params = replace(gp.learned, score_threshold=min(0.05, learned_op))
    operating = {p: (learned_op if p == "learned" else 0.0) for p in order}
    scores: dict[str, list[Any]] = {p: [] for p in order}
    box_scores: dict[str, list[Any]] = {p: [] for p in order}
    scored: dict[str, list[list[tuple[float, float, float, float, float]]]] = \
        {p: [] for p in order}
    centres: dict[str, list[list[tuple[float, float]]]] = {p: [] for p in order}
    sheets: dict[str, list[SheetImage]] = {p: [] for p in order}
    truths: list[list[LabelBox]] = []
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
        truths.append(truth)
        rec: dict[str, Any] = {"image": str(path),
                               "labels": [list(b.xywh) for b in truth]}
        for p in order:
            seg = segment(p, bgr, floor_params=gp.floor, thesis_params=gp.thesis,
                          learned_params=curve_params)
            every = [(*(float(v) for v in c.blob.bbox), float(c.score or 0.0))
                     for c in seg.candidates]
            scored[p].append(every)           # type: ignore[arg-type]
            centres[p].append([(c.blob.cx, c.blob.cy) for c in seg.candidates])
            kept = [c for c in seg.candidates if (c.score or 0.0) >= operating[p]]
            cents = [(c.blob.cx, c.blob.cy) for c in kept]
            s = score_image(truth, cents)
            scores[p].append(s)
            boxes = [tuple(float(v) for v in c.blob.bbox) for c in kept]
            sb = score_boxes(truth, boxes)
            box_scores[p].append(sb)
            rec[p] = {"detections": [{"bbox": list(b), "centroid": list(c), "cue": d.cue,
                                      "score": None if d.score is None else round(d.score, 4),
                                      "found_label": hit, "found_label_iou50": hit_box}
                                     for b, c, d, hit, hit_box in zip(
                                         boxes, cents, kept, s.hits, sb.hits, strict=True)],
                      "labels_found": s.found, "labels_found_iou50": sb.found,
                      "false_detections": s.false_detections}
            sheets[p].append(SheetImage(path.name, bgr, [b.xywh for b in truth], s.found,
                                        boxes, s.hits,  # type: ignore[arg-type]
                                        [d.score for d in kept]))
        records.append(rec)
    if len(unlabelled) == len(images):
        hint = ("a COCO file whose images[].file_name are these images' names" if coco
                is not None else "a NAME.txt per image NAME")
        raise LabelError(f"--labels {labels}: labels none of the {len(images)} image(s) "
                         f"(expected {hint})")
    metrics: dict[str, dict[str, Any]] = {p: summarise(scores[p]).to_dict() for p in order}
    curves = {p: (pr_curve(truths, scored[p], "iou"),
                  pr_curve(truths, scored[p], "centroid", centroids=centres[p]))
              for p in order}
    for p in order:
        by_box = summarise(box_scores[p])
        metrics[p].update(recall_iou50=by_box.recall, precision_iou50=by_box.precision,
                          ap50=curves[p][0].ap, operating_point=operating[p])
    trained = [p.name for p in images if p.name in seen_in_training]
    if trained:
        metrics["learned"]["training_images"] = len(trained)
    folder = out_dir(out)
    sheet_paths = {}
    for p in order:
        m = metrics[p]
        title = (f"{p}: recall {_num(m['recall'])}, precision {m['precision']:.2f}, "
                 f"{m['false_per_image']:.2f} false/image")
        name = "contact_sheet.png" if p == pipeline else f"contact_sheet_{p}.png"
        write_image(folder / name, contact_sheet(sheets[p], title=title))
        sheet_paths[p] = str(folder / name)
    pr_figure(curves, operating, folder / "pr_curve.png",
              f"{len(images)} image(s), {metrics[pipeline]['labels']} label(s)")
    result = {"pipeline": pipeline, "label_format": fmt, "labels": str(labels),
              "rule": "a label is found when a detection's centroid lies in its box grown "
                      "1.4x about its centre; a detection finding no label is false; "
                      "*_iou50: one to one, box intersection over union at least 0.5, "
                      "paired greedily by overlap; ap50: average precision over the "
                      "detections' scores, paired greedily by score (COCO-style) at IoU "
                      "0.5",
              "metrics": metrics, "contact_sheets": sheet_paths,
              "pr_curve": str(folder / "pr_curve.png"),
              "curves": {p: {"iou": c[0].to_dict(), "centroid": c[1].to_dict()}
                         for p, c in curves.items()},
              "unlabelled_images": unlabelled, "learned_training_images": trained,
              "images": records}
    write_json_atomic(folder / "evaluation.json", result)
    from floorsight.viz.report import write_report

    write_report(folder, f"floorsight evaluate: {len(images)} image(s)", metrics,
                 pictures=[("precision-recall: each pipeline's curve and operating point",
                            "pr_curve.png")]
                 + [(f"{p} pipeline: hits (green), misses, false detections, scores",
                     Path(sheet_paths[p]).name) for p in order],
                 facts=[("labels", f"{labels} ({fmt})"), ("rule", str(result["rule"])),
                        ("main pipeline", pipeline)])
    if as_json:
        print_json({k: result[k] for k in ("pipeline", "metrics", "contact_sheets",
                                            "pr_curve", "unlabelled_images")})
        return
    console.print(f"{len(images)} image(s), {metrics[pipeline]['labels']} label(s)"
                  + (f"; {len(unlabelled)} without a label file (no litter)"
                     if unlabelled and coco is None else "")
                  + (f"; warning: {len(unlabelled)} not in the COCO file's images, "
                     "scored as having no litter" if unlabelled and coco is not None
                     else ""))
    if trained:
        console.print(f"warning: {len(trained)} of these images were in the learned model's "
                      "training set: its numbers here are optimistic", soft_wrap=True)
    console.print(f"{'pipeline':<10} {'recall':>7} {'precision':>9} {'false/image':>11} "
                  f"{'detections':>10} {'R@IoU.5':>8} {'P@IoU.5':>8} {'AP50':>6} "
                  f"{'score>=':>7}", soft_wrap=True)
    for p in order:
        m = metrics[p]
        mark = "" if p == pipeline else "  (for comparison)"
        console.print(f"{p:<10} {_num(m['recall']):>7} {m['precision']:>9.2f} "
                      f"{m['false_per_image']:>11.2f} {m['detections']:>10} "
                      f"{_num(m['recall_iou50']):>8} {m['precision_iou50']:>8.2f} "
                      f"{_num(m['ap50']):>6} {m['operating_point']:>7.2f}{mark}",
                      soft_wrap=True)
    console.print(f"evaluation.json, pr_curve.png, report.html and contact sheets in "
                  f"{folder}/")
