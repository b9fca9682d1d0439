"""Training the litter network: the split, the targets, a few steps that lower the loss,
and the command end to end (ONNX that the runtime loads, the model card, the log)."""

import json
import subprocess
import sys

import cv2
import numpy as np
import pytest

from floorsight.vision.learned import LitterModel

# Training needs PyTorch (the train extra, part of dev): the slow lane (make test), so that
# make unit does not pay for importing it.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def tr():
    """The training modules, imported only when a test here runs."""
    pytest.importorskip("torch")
    import torch

    from floorsight.train import data, fit, net
    return type("T", (), {"torch": torch, "data": data, "fit": fit, "net": net})


def _tiny_set(root, n=8, seed=0):
    """Light squares (litter) on a noisy dark floor, YOLO-labelled."""
    rng = np.random.default_rng(seed)
    (root / "images").mkdir(parents=True)
    (root / "labels").mkdir()
    for i in range(n):
        img = rng.normal(60, 12, (96, 128, 3)).clip(0, 255).astype(np.uint8)
        lines = []
        for _ in range(int(rng.integers(1, 3))):
            w, h = int(rng.integers(10, 24)), int(rng.integers(10, 24))
            x, y = int(rng.integers(0, 128 - w)), int(rng.integers(0, 96 - h))
            cv2.rectangle(img, (x, y), (x + w - 1, y + h - 1), (230, 230, 220), -1)
            lines.append(f"0 {(x + w / 2) / 128:.5f} {(y + h / 2) / 96:.5f} {w / 128:.5f} "
                         f"{h / 96:.5f}")
        cv2.imwrite(str(root / "images" / f"im{i}.png"), img)
        (root / "labels" / f"im{i}.txt").write_text("\n".join(lines) + "\n")
    return root


def test_the_split_is_by_name_and_the_weight_is_parsed(tmp_path, tr):
    load_set, parse_set = tr.data.load_set, tr.data.parse_set
    root = _tiny_set(tmp_path / "set", n=20)
    a = load_set(root, 0.3)
    assert 0 < len(a.val) < 20 and len(a.train) + len(a.val) == 20
    # another folder holding some of the same names (other pixels, other companions):
    # each name lands in the same split, whatever else the folder holds
    other = _tiny_set(tmp_path / "other", n=20, seed=5)
    for p in list((other / "images").iterdir())[::2]:
        p.unlink()
    b = load_set(other, 0.3)
    split_a = {s.name: False for s in a.train} | {s.name: True for s in a.val}
    for s in b.train + b.val:
        assert split_a[s.name] == (s in b.val)
    assert {s.name for s in load_set(root, 0.6).val} >= {s.name for s in a.val}
    assert parse_set(f"{root}:2.5") == (root, 2.5)
    assert parse_set(str(root)) == (root, 1.0)


def test_targets_put_a_peak_at_each_centre_with_the_box(tr):
    targets = tr.data.targets
    heat, reg, mask = targets([(21.0, 13.0, 8.0, 4.0)], (32, 48), stride=4)
    assert heat[3, 5] == 1.0 and mask.sum() == 1
    assert np.exp(reg[2, 3, 5]) * 4 == pytest.approx(8.0)
    assert np.exp(reg[3, 3, 5]) * 4 == pytest.approx(4.0)
    assert (5 + 0.5 + reg[0, 3, 5]) * 4 == pytest.approx(21.0)


def test_augmented_boxes_stay_on_their_items(tmp_path, tr):
    load_set, Augmenter = tr.data.load_set, tr.data.Augmenter
    s = load_set(_tiny_set(tmp_path / "set", n=3), 0.0).train[0]
    aug = Augmenter((96, 64), seed=1)
    for _ in range(10):
        img, boxes = aug(s)
        assert img.shape == (64, 96, 3)
        for cx, cy, w, h in boxes:   # the item is light, the floor dark
            patch = img[int(cy - h / 4):int(cy + h / 4) + 1, int(cx - w / 4):int(cx + w / 4) + 1]
            assert patch.mean() > 90


def test_a_few_training_steps_lower_the_loss(tmp_path, tr):
    torch, load_set, Augmenter = tr.torch, tr.data.load_set, tr.data.Augmenter
    batch_loss, LitterNet = tr.fit.batch_loss, tr.net.LitterNet
    torch.manual_seed(0)
    s = load_set(_tiny_set(tmp_path / "set"), 0.0)
    aug = Augmenter((96, 64), seed=0)
    crops = [aug(smp) for smp in s.train[:4]]
    images, boxes = np.stack([c[0] for c in crops]), [c[1] for c in crops]
    net = LitterNet(0.5)
    opt = torch.optim.AdamW(net.parameters(), lr=3e-3)
    first, _ = batch_loss(net, images, boxes)
    for _ in range(30):
        loss, _ = batch_loss(net, images, boxes)
        opt.zero_grad()
        loss.backward()
        opt.step()
    last, _ = batch_loss(net, images, boxes)
    assert float(last.detach()) < 0.7 * float(first.detach())


@pytest.mark.integration
def test_the_train_command_writes_a_model_the_runtime_loads(tmp_path, tr):
    load_set = tr.data.load_set
    root = _tiny_set(tmp_path / "set", n=10)
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "floorsight.cli.main", "train", str(root), "--steps", "4",
           "--batch", "2", "--eval-every", "2", "--val-fraction", "0.3", "--width", "0.5",
           "--real", "set", "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    log = [json.loads(x) for x in (out / "train_log.jsonl").read_text().splitlines()]
    assert [x["step"] for x in log] == [2, 4]
    card = (out / "model_card.md").read_text()
    assert "floorsight train" in card and "| set |" in card
    model = LitterModel(out / "litter_centernet.onnx")
    assert model.meta["stride"] == 4 and 0 < model.operating_point < 1
    assert model.meta["trained_on"]["set"]["val"] == len(load_set(root, 0.3).val)
    dets = model.detect(np.zeros((96, 128, 3), np.uint8), score_threshold=0.01)
    assert all(0 <= d.cx < 128 and 0 <= d.cy < 96 for d in dets)


@pytest.mark.integration
def test_the_train_command_refuses_bad_options(tmp_path, tr):
    root = _tiny_set(tmp_path / "set", n=2)
    for args, words in ((["--steps", "0"], "--steps"), (["--real", "nope"], "--real nope"),
                        (["--val-fraction", "1.5"], "--val-fraction")):
        done = subprocess.run([sys.executable, "-m", "floorsight.cli.main", "train", str(root),
                               "--out", str(tmp_path / "o"), *args], capture_output=True,
                              text=True, timeout=120)
        assert done.returncode == 2 and words in done.stderr, done.stderr
    done = subprocess.run([sys.executable, "-m", "floorsight.cli.main", "train",
                           str(tmp_path / "nothing"), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "not a labelled set" in done.stderr
