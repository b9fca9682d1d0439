"""The model card of a training run: what data, what network, what settings, the
validation numbers at the operating point, and the command that made it.

Example:
    >>> table_row({"ap50": 0.5, "recall": 0.9, "precision": 0.8, "false_per_image": 0.2,
    ...            "images": 10, "labels": 12}, "x")
    '| x | 10 | 12 | 0.500 | 0.900 | 0.800 | 0.20 |'
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from floorsight.atomic import write_text_atomic
from floorsight.train.data import LabelledSet
from floorsight.train.fit import TrainConfig, TrainResult


def _f(v: object, digits: int = 3) -> str:
    return "n/a" if v is None else f"{float(v):.{digits}f}"  # type: ignore[arg-type]


def table_row(v: dict[str, object], name: str) -> str:
    """One validation row in Markdown."""
    return (f"| {name} | {v['images']} | {v['labels']} | {_f(v['ap50'])} | "
            f"{_f(v['recall'])} | {_f(v['precision'])} | {_f(v['false_per_image'], 2)} |")


def _made_by(root: Path) -> str:
    """The command that made a simulated set (its ``dataset.json``), or ''."""
    try:
        return str(json.loads((root / "dataset.json").read_text())["command"])
    except (OSError, ValueError, KeyError, TypeError):
        return ""


def write_model_card(folder: Path, result: TrainResult, cfg: TrainConfig,
                     sets: list[LabelledSet], command: str, seconds: float) -> Path:
    """``folder/model_card.md`` for a finished run.

    Args:
        folder: where the card is written.
        result: the run's log, validation and operating point.
        cfg: the run's settings.
        sets: the folders trained on.
        command: the command line that made the run.
        seconds: how long it took.

    Returns:
        The card's path.
    """
    rows = "\n".join(table_row(v, n) for n, v in result.validation.items())
    data = "\n".join(f"| {s.name} | {len(s.train)} | {len(s.val)} | {s.weight:g} |"
                     for s in sets)
    made = [f"- {s.name}: `{_made_by(s.root)}`" for s in sets if _made_by(s.root)]
    made_text = ("\nSimulated sets were made by:\n\n" + "\n".join(made) + "\n") if made else ""
    last = result.log[-1] if result.log else {}
    text = f"""# litter_centernet: the learned litter detector

A CenterNet-style fully convolutional network (depthwise-separable backbone to 1/32, a
feature pyramid back to 1/4, a heat map of item centres and a box per centre), trained
from scratch on CPU. Input: RGB, long side {cfg.long_side} px, padded to a multiple of 32.
Output: boxes with a score in 0-1; the operating point is score >= {result.threshold:.2f}
(the lowest whose false detections per image on the real validation images stay at or under
{cfg.max_false_per_image}).

## Data

| set | training images | validation images | sampling weight |
|---|---|---|---|
{data}

Validation images are chosen by a hash of the file name (never by order or seed); the
names of the real photos trained on are in the model's metadata (`train_images`), and
`floorsight evaluate` warns when it scores any of them.
{made_text}
## Validation (held-out images, at the operating point)

Recall and precision by the centroid rule (a label is found when a detection's centroid
lies in its box grown 1.4x); AP50 by box overlap (PASCAL VOC, IoU >= 0.5).

| set | images | labels | AP50 | recall | precision | false/image |
|---|---|---|---|---|---|---|
{rows}

## Training

- command: `{command}`
- steps {cfg.steps}, batch {cfg.batch}, crops {cfg.crop[0]}x{cfg.crop[1]}, AdamW lr {cfg.lr}
  (cosine), weight decay {cfg.weight_decay}, seed {cfg.seed}, width {cfg.width}
- final loss {last.get('loss')}, heat {last.get('heat')}, box {last.get('box')}
- {seconds / 60:.1f} minutes on {cfg.threads} CPU threads

Settings: `{json.dumps(asdict(cfg))}`

## Limits

Trained on few real photos (a corridor, outdoor ground) and on simulated floors; a floor,
light or litter unlike all of them may be missed or flagged. With a camera model and mount,
the `learned` pipeline drops boxes that are not on the floor or not litter-sized.
"""
    path = folder / "model_card.md"
    write_text_atomic(path, text)
    return path
