"""Readers of labelled boxes: YOLO text files and COCO JSON, into pixel boxes.

YOLO: one ``NAME.txt`` per image, one line per box, ``class cx cy w h`` normalised to the
image size (0..1). COCO: one JSON file with ``images`` (``id``, ``file_name``, ``width``,
``height``) and ``annotations`` (``image_id``, ``bbox`` = ``[x, y, w, h]`` in pixels,
``category_id``). A malformed file raises :class:`floorsight.errors.LabelError` naming the
file and the line (YOLO) or the entry (COCO).

Example:
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "a.txt").write_text("0 0.5 0.5 0.1 0.2\\n")
    >>> read_yolo(d / "a.txt", 200, 100)
    [LabelBox(cx=100.0, cy=50.0, w=20.0, h=20.0, cls=0)]
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from floorsight.errors import LabelError
from floorsight.eval.labelled import LabelBox


def read_yolo(path: str | Path, width: int, height: int) -> list[LabelBox]:
    """The boxes of one YOLO label file, in pixels of a ``width`` x ``height`` image.

    Blank lines are skipped. Raises :class:`LabelError` (file and line) for a line that is not
    ``class cx cy w h`` with a whole class id, finite numbers, centres in 0..1 and sizes in
    (0, 1]; a missing file is an error too.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")       # a byte-order mark is allowed
    except OSError as err:
        raise LabelError(f"{path}: cannot read the label file ({err.strerror})") from None
    except UnicodeDecodeError:
        raise LabelError(f"{path}: not a UTF-8 text file") from None
    boxes = []
    for n, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        where = f"{path}:{n}"
        if len(parts) != 5:
            raise LabelError(f"{where}: expected 'class cx cy w h', got {line.strip()!r}")
        try:
            cls = int(parts[0])
            cx, cy, w, h = (float(v) for v in parts[1:])
        except ValueError:
            raise LabelError(f"{where}: not numbers: {line.strip()!r}") from None
        if not all(math.isfinite(v) for v in (cx, cy, w, h)):
            raise LabelError(f"{where}: not finite numbers: {line.strip()!r}")
        if not (0 <= cx <= 1 and 0 <= cy <= 1 and 0 < w <= 1 and 0 < h <= 1):
            raise LabelError(f"{where}: YOLO values are normalised to 0..1 (sizes > 0): "
                             f"{line.strip()!r}")
        boxes.append(LabelBox(cx * width, cy * height, w * width, h * height, cls))
    return boxes


def read_coco(path: str | Path) -> dict[str, list[LabelBox]]:
    """The boxes of a COCO JSON file by image file name (``file_name``'s base name).

    Images without annotations have an empty list. Raises :class:`LabelError` naming the
    file and the entry for a missing key, a bbox that is not four finite numbers with
    positive size, or an annotation for an unknown image id.
    """
    path = Path(path)
    try:
        data: Any = json.loads(path.read_text(encoding="utf-8-sig"))
    except OSError as err:
        raise LabelError(f"{path}: cannot read the COCO file ({err.strerror})") from None
    except UnicodeDecodeError:
        raise LabelError(f"{path}: not a UTF-8 text file") from None
    except json.JSONDecodeError as err:
        raise LabelError(f"{path}:{err.lineno}: not JSON ({err.msg})") from None
    except RecursionError:
        raise LabelError(f"{path}: JSON nested too deeply") from None
    if not isinstance(data, dict) or not isinstance(data.get("images"), list) \
            or not isinstance(data.get("annotations"), list):
        raise LabelError(f"{path}: a COCO file needs 'images' and 'annotations' lists")
    names: dict[Any, str] = {}
    out: dict[str, list[LabelBox]] = {}
    for i, im in enumerate(data["images"]):
        if not isinstance(im, dict) or "id" not in im or "file_name" not in im:
            raise LabelError(f"{path}: images[{i}] needs 'id' and 'file_name'")
        if not isinstance(im["id"], int | str) or isinstance(im["id"], bool):
            raise LabelError(f"{path}: images[{i}]: id must be a number or a string, got "
                             f"{im['id']!r}")
        if not isinstance(im["file_name"], str) or not Path(im["file_name"]).name:
            raise LabelError(f"{path}: images[{i}]: file_name must be a file name, got "
                             f"{im['file_name']!r}")
        if im["id"] in names:
            raise LabelError(f"{path}: images[{i}]: id {im['id']!r} is used twice")
        name = Path(im["file_name"]).name
        names[im["id"]] = name
        out.setdefault(name, [])
    for i, ann in enumerate(data["annotations"]):
        where = f"{path}: annotations[{i}]"
        if not isinstance(ann, dict) or "image_id" not in ann or "bbox" not in ann:
            raise LabelError(f"{where} needs 'image_id' and 'bbox'")
        if not isinstance(ann["image_id"], int | str) or ann["image_id"] not in names:
            raise LabelError(f"{where}: image_id {ann['image_id']!r} is not in 'images'")
        bbox = ann["bbox"]
        ok = isinstance(bbox, list) and len(bbox) == 4 and all(
            isinstance(v, int | float) and not isinstance(v, bool) and abs(v) < 1e9
            and math.isfinite(v) for v in bbox)
        if not ok or bbox[2] <= 0 or bbox[3] <= 0:
            raise LabelError(f"{where}: bbox must be [x, y, w, h] with w, h > 0 (pixels, "
                             f"under 1e9), got {str(bbox)[:80]}")
        x, y, w, h = (float(v) for v in bbox)
        cls = ann.get("category_id", 0)
        out[names[ann["image_id"]]].append(
            LabelBox(x + w / 2, y + h / 2, w, h, int(cls) if isinstance(cls, int) else 0))
    return out
