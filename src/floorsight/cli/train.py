"""``floorsight train SET[:WEIGHT]... --out DIR [--steps N] [--seed S]``: train the litter
network from scratch (the ``train`` extra: PyTorch, CPU), validate it on each set's held-out
images and export ``litter_centernet.onnx`` with its model card."""

from __future__ import annotations

import shlex
import sys
import time
from pathlib import Path

import typer


def train(
    sets: list[str] = typer.Argument(..., help="Labelled folders (images/ + YOLO labels/), "
                                     "each optionally :WEIGHT (how often it is sampled)."),
    out: Path = typer.Option(Path("out/train"), help="Folder for the model, checkpoint, "
                             "log and model card."),
    steps: int = typer.Option(4000, help="Training steps (batches)."),
    batch: int = typer.Option(16, help="Crops per step."),
    lr: float = typer.Option(2e-3, help="Peak learning rate (AdamW, cosine decay)."),
    seed: int = typer.Option(0, help="Seed of sampling, augmentation and initial weights."),
    val_fraction: float = typer.Option(0.2, help="Share of each set held out (by a hash "
                                       "of the file name)."),
    real: list[str] = typer.Option([], "--real", help="Names of the sets that are real "
                                   "photos: the operating point is set on them."),
    eval_every: int = typer.Option(500, help="Validate and checkpoint every N steps."),
    limit: int | None = typer.Option(None, help="Use at most N images of each set "
                                     "(a quick run)."),
    width: float = typer.Option(1.5, help="Channel width multiplier of the network."),
    resume: bool = typer.Option(False, help="Go on from DIR/checkpoint.pt."),
) -> None:
    """Train the learned litter detector (needs the `train` extra: pip install
    'floorsight[train]')."""
    from floorsight.cli.common import console, out_dir
    from floorsight.errors import InvalidParameterError

    if not 1 <= steps <= 10**6:
        raise InvalidParameterError(f"--steps {steps}: allowed 1-1000000")
    if not 1 <= batch <= 512:
        raise InvalidParameterError(f"--batch {batch}: allowed 1-512")
    if not 0.0 <= val_fraction < 1.0:
        raise InvalidParameterError(f"--val-fraction {val_fraction}: allowed 0 <= f < 1")
    if not (0 < lr < 1):
        raise InvalidParameterError(f"--lr {lr}: allowed 0 < lr < 1")
    if not 1 <= eval_every <= 10**6:
        raise InvalidParameterError(f"--eval-every {eval_every}: allowed >= 1")
    if not 0.25 <= width <= 4:
        raise InvalidParameterError(f"--width {width}: allowed 0.25-4")
    if limit is not None and limit < 1:
        raise InvalidParameterError(f"--limit {limit}: allowed >= 1")
    try:
        import torch  # noqa: F401
    except ImportError as err:
        raise InvalidParameterError(
            "floorsight train needs PyTorch: pip install 'floorsight[train]'") from err
    from floorsight.train.card import write_model_card
    from floorsight.train.data import load_set, parse_set
    from floorsight.train.fit import TrainConfig
    from floorsight.train.fit import train as fit

    folder = out_dir(out)
    loaded = []
    for spec in sets:
        root, weight = parse_set(spec)
        s = load_set(root, val_fraction, weight, limit)
        console.print(f"{s.name}: {len(s.train)} training, {len(s.val)} validation image(s), "
                      f"weight {weight:g}")
        loaded.append(s)
    names = [s.name for s in loaded]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InvalidParameterError(f"two sets are named {twice[0]!r} (a set is known by its "
                                    "folder's name): rename one folder")
    unknown = [r for r in real if r not in names]
    if unknown:
        raise InvalidParameterError(f"--real {unknown[0]}: not one of the sets "
                                    f"({', '.join(names)})")
    if not any(s.train for s in loaded):
        raise InvalidParameterError("no set has training images (all were held out: lower "
                                    "--val-fraction or add images)")
    for r in real:
        if not next(s for s in loaded if s.name == r).val:
            raise InvalidParameterError(f"--real {r}: no validation images to set the "
                                        "operating point on (raise --val-fraction)")
    if not any(s.val for s in loaded):
        console.print("warning: no validation images (--val-fraction 0): the model ships "
                      "with the default operating point 0.3, measured on nothing")
    cfg = TrainConfig(steps=steps, batch=batch, lr=lr, seed=seed, eval_every=eval_every,
                      width=width, real_sets=tuple(real))
    t0 = time.time()
    shown = [0.0]

    def progress(step: int, loss: dict[str, float]) -> None:
        now = time.time()
        if now - shown[0] >= 10 or step == steps:
            shown[0] = now
            rate = (step - first) / max(now - t0, 1e-6)
            eta = (steps - step) / max(rate, 1e-6)
            console.print(f"step {step}/{steps}  loss {loss['loss']:.3f} (heat "
                          f"{loss['heat']:.3f}, box {loss['box']:.3f})  {rate:.2f} steps/s, "
                          f"{eta / 60:.0f} min left", soft_wrap=True)

    first = 0
    if resume and (folder / "checkpoint.pt").exists():
        import torch as _t

        try:
            state = _t.load(folder / "checkpoint.pt", weights_only=True)
            first = int(state["step"])
            was = float(state["config"]["width"])
        except Exception as err:  # torch raises its own types for a damaged file
            raise InvalidParameterError(f"--resume: {folder / 'checkpoint.pt'} is not a "
                                        f"floorsight checkpoint ({str(err)[:120]})") from err
        if was != width:
            raise InvalidParameterError(f"--resume: the checkpoint is of a network of width "
                                        f"{was:g}, not --width {width:g}")
    result = fit(loaded, folder, cfg, progress, resume)
    command = "floorsight train " + " ".join(shlex.quote(a) for a in sys.argv[2:])
    write_model_card(folder, result, cfg, loaded, command, time.time() - t0)
    for name, v in result.validation.items():
        console.print(f"validation {name}: AP50 {v['ap50']}, recall {v['recall']}, "
                      f"false/image {v['false_per_image']} at score {result.threshold:.2f}")
    console.print(f"{result.onnx}, model_card.md, train_log.jsonl in {folder}/")
