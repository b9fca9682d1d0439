"""Training the litter network from scratch on CPU, validating it on held-out images, and
exporting it to ONNX with its model card.

Each step takes a batch of augmented crops (:class:`~floorsight.train.data.Augmenter`), the
folders sampled by their weights, and minimises CenterNet's loss: the penalty-reduced focal
loss on the heat map plus L1 on the box at item centres. Every ``eval_every`` steps the
network is scored on each folder's validation split exactly as the shipped model runs
(:func:`floorsight.vision.learned.detect_boxes`), a checkpoint is written atomically, and
one JSON line is appended to ``train_log.jsonl``. The operating point (the score threshold)
is, of each real folder's lowest threshold whose false detections per image on its
validation images stay at or under ``max_false_per_image``, the strictest.

Example:
    >>> import torch
    >>> heat = torch.full((1, 1, 4, 4), 0.01); gt = torch.zeros(1, 1, 4, 4); gt[0, 0, 1, 1] = 1
    >>> float(focal_loss(heat, gt)) > float(focal_loss(gt.clamp(0.01, 0.99), gt))
    True
"""

from __future__ import annotations

import io
import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from floorsight.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic
from floorsight.eval.curves import PRCurve, operating_point, pr_curve
from floorsight.eval.labelled import LabelBox
from floorsight.train.data import Augmenter, LabelledSet, targets
from floorsight.train.net import LitterNet, parameter_count
from floorsight.vision.learned import STRIDE, detect_boxes


@dataclass(frozen=True)
class TrainConfig:
    """How to train (every value lands in the model card)."""

    steps: int = 4000
    batch: int = 16
    lr: float = 2e-3
    weight_decay: float = 1e-4
    crop: tuple[int, int] = (320, 256)
    width: float = 1.5
    seed: int = 0
    eval_every: int = 500
    threads: int = 2
    long_side: int = 416
    max_false_per_image: float = 0.3
    real_sets: tuple[str, ...] = ()


@dataclass
class TrainResult:
    """What a run gave: the log lines, the last validation and the files written."""

    log: list[dict[str, object]] = field(default_factory=list)
    validation: dict[str, dict[str, object]] = field(default_factory=dict)
    threshold: float = 0.3
    onnx: Path | None = None


def focal_loss(pred: torch.Tensor, gt: torch.Tensor) -> torch.Tensor:
    """CornerNet/CenterNet focal loss (alpha 2, beta 4), over the number of centres."""
    pred = pred.clamp(1e-4, 1 - 1e-4)
    pos = gt.eq(1).float()
    neg = 1 - pos
    pos_loss = torch.log(pred) * (1 - pred) ** 2 * pos
    neg_loss = torch.log(1 - pred) * pred ** 2 * (1 - gt) ** 4 * neg
    n = pos.sum()
    return -(pos_loss.sum() + neg_loss.sum()) / torch.clamp(n, min=1.0)


def batch_loss(net: torch.nn.Module, images: np.ndarray, boxes: list[np.ndarray]
               ) -> tuple[torch.Tensor, dict[str, float]]:
    """The loss of one batch (N x H x W x 3 BGR uint8 and per image its boxes).

    Args:
        net: the network.
        images: the batch, N x H x W x 3 BGR uint8.
        boxes: per image, its boxes ``(cx, cy, w, h)`` in pixels.

    Returns:
        The loss (a tensor to back-propagate) and its parts as numbers.
    """
    h, w = images.shape[1:3]
    ts = [targets(b, (h, w), STRIDE) for b in boxes]
    heat_t = torch.from_numpy(np.stack([t[0] for t in ts]))[:, None]
    box_t = torch.from_numpy(np.stack([t[1] for t in ts]))
    mask = torch.from_numpy(np.stack([t[2] for t in ts]))[:, None]
    x = torch.from_numpy(np.ascontiguousarray(images[..., ::-1].transpose(0, 3, 1, 2))).float()
    heat, box = net(x)
    lh = focal_loss(heat, heat_t)
    nm = torch.clamp(mask.sum(), min=1.0)
    lb = (torch.abs(box - box_t) * mask).sum() / nm
    return lh + lb, {"heat": float(lh.detach()), "box": float(lb.detach())}


def validate(net: torch.nn.Module, sets: list[LabelledSet], long_side: int
             ) -> dict[str, tuple[PRCurve, PRCurve]]:
    """PR curves (IoU and centroid rules) on each folder's validation images.

    Args:
        net: the network (put in eval mode here, back to train mode after).
        sets: the folders; those without validation images are left out.
        long_side: the input's long side, as the runtime uses it.

    Returns:
        Per folder name, its (IoU 0.5, centroid rule) curves.
    """
    net.eval()

    def run(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with torch.no_grad():
            heat, box = net(torch.from_numpy(x))
        return heat.numpy(), box.numpy()

    out = {}
    for s in sets:
        if not s.val:
            continue
        truth, dets = [], []
        for smp in s.val:
            truth.append([LabelBox(*b) for b in smp.boxes.tolist()])
            found = detect_boxes(run, smp.bgr, STRIDE, 0.02, long_side)
            dets.append([(*d.xywh, d.score) for d in found])
        out[s.name] = (pr_curve(truth, dets, "iou"), pr_curve(truth, dets, "centroid"))
    net.train()
    return out


def train(sets: list[LabelledSet], out: Path, cfg: TrainConfig,
          progress: Callable[[int, dict[str, float]], None] | None = None,
          resume: bool = False) -> TrainResult:
    """Train, validate and export (see the module doc); files land in ``out``.

    Args:
        sets: the labelled folders.
        out: the run's folder (checkpoint, log, curves, model).
        cfg: the settings.
        progress: called after each step with the step and the running losses.
        resume: go on from ``out/checkpoint.pt``.

    Returns:
        The log, the last validation, the operating point and the ONNX path.
    """
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.threads)
    rng = np.random.default_rng(cfg.seed)
    aug = Augmenter(cfg.crop, cfg.seed)
    net = LitterNet(cfg.width)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    start = 0
    ckpt = out / "checkpoint.pt"
    if resume and ckpt.exists():
        state = torch.load(ckpt, weights_only=True)
        net.load_state_dict(state["net"])
        opt.load_state_dict(state["opt"])
        start = int(state["step"])
    usable = [s for s in sets if s.train]
    weights = np.array([s.weight for s in usable], np.float64)
    weights /= weights.sum()
    result = TrainResult()
    log_path = out / "train_log.jsonl"
    log_lines = log_path.read_text().splitlines() if resume and log_path.exists() else []
    log_lines = [x for x in log_lines if json.loads(x)["step"] <= start]
    t0 = time.time()
    run_loss: dict[str, float] = {}
    for step in range(start, cfg.steps):
        lr = _lr(step, cfg)
        for g in opt.param_groups:
            g["lr"] = lr
        picks = rng.choice(len(usable), cfg.batch, p=weights)
        crops = [aug(usable[i].train[int(rng.integers(len(usable[i].train)))]) for i in picks]
        loss, parts = batch_loss(net, np.stack([c[0] for c in crops]), [c[1] for c in crops])
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 10.0)
        opt.step()
        for k, v in {"loss": float(loss.detach()), **parts}.items():
            run_loss[k] = v if k not in run_loss else 0.98 * run_loss[k] + 0.02 * v
        if progress is not None:
            progress(step + 1, run_loss)
        if (step + 1) % cfg.eval_every == 0 or step + 1 == cfg.steps:
            _checkpoint(net, opt, sets, cfg, step + 1, lr, time.time() - t0, run_loss, out,
                        log_lines, result, last=step + 1 == cfg.steps)
    if not result.log:
        # a checkpoint at or past --steps: validate and export it as it is
        _checkpoint(net, opt, sets, cfg, start, cfg.lr, 0.0, run_loss, out, log_lines,
                    result, last=True)
    result.onnx = export_onnx(net, out / "litter_centernet.onnx", {
        "stride": STRIDE, "score_threshold": round(result.threshold, 4),
        "input_long_side": cfg.long_side, "parameters": parameter_count(net),
        "config": asdict(cfg), "validation": result.validation,
        "trained_on": {s.name: {"train": len(s.train), "val": len(s.val), "weight": s.weight}
                       for s in sets},
        # the real photos it was trained on, so that evaluate can say when it scores them
        "train_images": {s.name: sorted(smp.name for smp in s.train) for s in sets
                         if s.name in cfg.real_sets}})
    return result


def _checkpoint(net: torch.nn.Module, opt: torch.optim.Optimizer, sets: list[LabelledSet],
                cfg: TrainConfig, step: int, lr: float, seconds: float,
                run_loss: dict[str, float], out: Path, log_lines: list[str],
                result: TrainResult, last: bool) -> None:
    """Validate, log one line, write the checkpoint (and on the last step the curves)."""
    line: dict[str, object] = {"step": step, "lr": lr, "seconds": round(seconds, 1),
                               **{k: round(v, 4) for k, v in run_loss.items()}}
    curves = validate(net, sets, cfg.long_side)
    thr = _threshold(curves, cfg)
    line["threshold"] = thr
    line["val"] = {name: _summary(c, thr) for name, c in curves.items()}
    log_lines.append(json.dumps(line))
    write_text_atomic(out / "train_log.jsonl", "\n".join(log_lines) + "\n")
    buf = io.BytesIO()
    torch.save({"net": net.state_dict(), "opt": opt.state_dict(), "step": step,
                "config": asdict(cfg)}, buf)
    write_bytes_atomic(out / "checkpoint.pt", buf.getvalue())
    result.log.append(line)
    result.validation = line["val"]  # type: ignore[assignment]
    result.threshold = thr
    if last:
        write_json_atomic(out / "curves.json", {
            name: {"iou": c[0].to_dict(), "centroid": c[1].to_dict()}
            for name, c in curves.items()})


def _lr(step: int, cfg: TrainConfig) -> float:
    warm = min(200, cfg.steps // 10)
    if step < warm:
        return cfg.lr * (step + 1) / warm
    t = (step - warm) / max(1, cfg.steps - warm)
    return cfg.lr * (0.02 + 0.98 * 0.5 * (1 + math.cos(math.pi * t)))


def _threshold(curves: dict[str, tuple[PRCurve, PRCurve]], cfg: TrainConfig) -> float:
    """The operating point: the strictest of the real folders' (centroid rule) lowest
    thresholds at ``max_false_per_image`` (all folders' when none is named real)."""
    names = [n for n in curves if n in cfg.real_sets] or list(curves)
    if not names:
        return 0.3
    return max(operating_point(curves[n][1], cfg.max_false_per_image) for n in names)


def _summary(c: tuple[PRCurve, PRCurve], thr: float) -> dict[str, object]:
    iou, cen = c
    at = cen.at(thr)
    return {"ap50": None if iou.ap is None else round(iou.ap, 4),
            "recall": at["recall"], "precision": at["precision"],
            "false_per_image": at["false_per_image"],
            "recall_iou50": iou.at(thr)["recall"], "images": cen.images, "labels": cen.labels}


def export_onnx(net: torch.nn.Module, path: Path, meta: dict[str, object]) -> Path:
    """The network as ONNX (opset 17, any input size that is a multiple of 32), with
    ``meta`` as JSON metadata, written atomically.

    Args:
        net: the network.
        path: the ``.onnx`` to write.
        meta: metadata (each value stored as JSON).

    Returns:
        ``path``.
    """
    import onnx

    net.eval()
    buf = io.BytesIO()
    torch.onnx.export(net, (torch.zeros(1, 3, 256, 416),), buf,  # type: ignore[arg-type]
                      dynamo=False,
                      input_names=["image"], output_names=["heat", "box"],
                      dynamic_axes={"image": {2: "height", 3: "width"}}, opset_version=17)
    model = onnx.load_from_string(buf.getvalue())
    for k, v in meta.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = k, json.dumps(v)
    model.producer_name = "floorsight train"
    write_bytes_atomic(path, model.SerializeToString())
    return path
