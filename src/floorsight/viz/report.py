"""The HTML report of a run: one ``report.html`` that ties the results folder together.

The page holds the metrics table (every number of ``metrics.json``, flattened to dotted keys),
the pictures of the folder (garbage map, trajectory, error plots, annotated frames) linked
relatively, and one thumbnail per mapped item (id, kind, position, sightings, score) embedded
as a PNG data URI. It needs nothing from the network: no fonts, scripts or style sheets from
elsewhere, so it opens offline and, with its responsive CSS, on a phone.

Each number of the table carries ``data-key`` (the dotted key in ``metrics.json``) and
``data-value`` (the exact JSON value); its text is :func:`format_value` of it.

Example:
    >>> import tempfile
    >>> from pathlib import Path
    >>> out = Path(tempfile.mkdtemp())
    >>> page = write_report(out, "demo", {"floor": {"recall": 0.75}, "run": {"frames": 12}})
    >>> page.name, 'data-key="floor.recall"' in page.read_text()
    ('report.html', True)
"""

from __future__ import annotations

import base64
import html
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from floorsight.atomic import write_text_atomic
from floorsight.mapping.occupancy import OccupancyGrid


@dataclass(frozen=True)
class ReportItem:
    """One mapped item of the report: its facts and a BGR thumbnail (or None)."""

    id: int
    kind: str
    x: float
    y: float
    sightings: int
    thumbnail: np.ndarray | None = None
    score: float | None = None


def flatten_metrics(metrics: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """The leaves of a nested metrics object as (dotted key, value), in document order.

    Lists are indexed (``stops.0.colour``); an empty dict or list is one leaf.

    Example:
        >>> flatten_metrics({"a": {"b": 1, "c": [2, {"d": None}]}})
        [('a.b', 1), ('a.c.0', 2), ('a.c.1.d', None)]
    """
    rows: list[tuple[str, Any]] = []
    for k, v in metrics.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping) and v:
            rows += flatten_metrics(v, key + ".")
        elif isinstance(v, list | tuple) and v:
            rows += flatten_metrics({str(i): e for i, e in enumerate(v)}, key + ".")
        else:
            rows.append((key, v))
    return rows


def format_value(value: Any) -> str:
    """How a metrics value is shown: ints as they are, floats to 4 significant digits.

    Example:
        >>> format_value(0.833333), format_value(12), format_value(None), format_value(True)
        ('0.8333', '12', '-', 'true')
    """
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.4g}"
    if isinstance(value, list | tuple | Mapping):
        return json.dumps(value)
    return str(value)


def crop_around(bgr: np.ndarray, bbox: tuple[int, int, int, int], pad: float = 0.6,
                min_px: int = 48) -> np.ndarray:
    """A square crop of ``bgr`` around a bounding box (x, y, w, h), padded by ``pad`` of
    its size on each side, at least ``min_px`` wide, clipped to the image.

    Args:
        bgr: the image.
        bbox: (x, y, width, height) in pixels.
        pad: extra space on each side, as a fraction of the box's larger side.
        min_px: smallest side of the crop, in pixels.

    Returns:
        A copy of the crop.

    Example:
        >>> crop_around(np.zeros((100, 200, 3), np.uint8), (90, 40, 10, 10)).shape
        (48, 48, 3)
    """
    x, y, w, h = bbox
    side = max(min_px, round(max(w, h) * (1 + 2 * pad)))
    cx, cy = x + w / 2, y + h / 2
    H, W = bgr.shape[:2]
    x0 = int(np.clip(round(cx - side / 2), 0, max(0, W - side)))
    y0 = int(np.clip(round(cy - side / 2), 0, max(0, H - side)))
    return bgr[y0:y0 + side, x0:x0 + side].copy()


def map_crop(grid: OccupancyGrid, x: float, y: float, half_m: float = 0.6) -> np.ndarray:
    """A picture of the map around (x, y): free white, occupied dark, unknown grey, the
    point as a red dot (north up), for an item no sampled frame showed.

    Args:
        grid: the occupancy grid.
        x: the point's x in the grid's frame, in metres.
        y: the point's y, in metres.
        half_m: half the crop's side, in metres.

    Returns:
        A BGR image (about 2 * half_m / resolution pixels square).

    Example:
        >>> g = OccupancyGrid(np.zeros((40, 40), np.int8), 0.05)
        >>> map_crop(g, 1.0, 1.0, 0.5).shape
        (20, 20, 3)
    """
    n = max(2, round(2 * half_m / grid.resolution))
    r0, c0 = grid.world_to_cell(x - half_m, y - half_m)
    rows = np.clip(np.arange(r0, r0 + n), 0, grid.height - 1)
    cols = np.clip(np.arange(c0, c0 + n), 0, grid.width - 1)
    d = grid.data[np.ix_(rows, cols)]
    grey = np.where(d < 0, 160, np.where(d >= 50, 40, 255)).astype(np.uint8)
    img = cv2.cvtColor(np.ascontiguousarray(grey[::-1]), cv2.COLOR_GRAY2BGR)
    cv2.circle(img, (n // 2, n // 2), max(1, n // 12), (0, 0, 255), -1)
    return img


def png_data_uri(bgr: np.ndarray, max_side: int = 160) -> str:
    """A ``data:image/png;base64,…`` URI of a BGR (or grey) image, shrunk to ``max_side``.

    Example:
        >>> png_data_uri(np.zeros((4, 4, 3), np.uint8)).startswith("data:image/png;base64,")
        True
    """
    img = bgr
    s = max(img.shape[:2])
    if s > max_side:
        f = max_side / s
        img = cv2.resize(img, (max(1, round(img.shape[1] * f)), max(1, round(img.shape[0] * f))),
                         interpolation=cv2.INTER_AREA)
    elif s < max_side // 2:
        f = (max_side // 2) / s
        img = cv2.resize(img, (round(img.shape[1] * f), round(img.shape[0] * f)),
                         interpolation=cv2.INTER_NEAREST)
    ok, buf = cv2.imencode(".png", img)
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 image
        raise ValueError("could not encode the thumbnail")
    return "data:image/png;base64," + base64.b64encode(buf.tobytes()).decode("ascii")


CSS = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;padding:1rem;
color:#1d2330;background:#f6f7f9;line-height:1.4}
main{max-width:1100px;margin:auto}
h1{font-size:1.4rem;margin:.2rem 0 1rem}h2{font-size:1.15rem;margin:1.6rem 0 .6rem}
.scroll{overflow-x:auto}
table{border-collapse:collapse;background:#fff;width:100%;font-size:.92rem}
th,td{padding:.3rem .6rem;border-bottom:1px solid #e2e5ea;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
th.sec{background:#e9edf3}
img{max-width:100%;height:auto;display:block;background:#fff}
p,td{overflow-wrap:anywhere}
figure{margin:0 0 1rem}figcaption{font-size:.85rem;color:#566}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(150px,1fr));gap:.7rem}
.frames{display:grid;grid-template-columns:repeat(auto-fill,minmax(300px,1fr));gap:.7rem}
.item{background:#fff;border:1px solid #e2e5ea;border-radius:6px;padding:.4rem;font-size:.85rem}
.item img{width:100%;image-rendering:pixelated}
.item b{font-size:1rem}
@media (max-width:600px){body{padding:.5rem}th,td{padding:.25rem .35rem}
.frames{grid-template-columns:1fr}}
"""


def _metrics_table(metrics: Mapping[str, Any]) -> str:
    rows = []
    section: str | None = None
    for key, value in flatten_metrics(metrics):
        # Nested keys are grouped under their first part; top-level values under "summary".
        top, _, rest = key.partition(".") if "." in key else ("summary", "", key)
        if top != section:
            section = top
            rows.append(f'<tr><th class="sec" colspan="2">{html.escape(top)}</th></tr>')
        num = isinstance(value, int | float) and not isinstance(value, bool)
        attrs = (f' class="num" data-key="{html.escape(key)}" '
                 f'data-value="{html.escape(json.dumps(value))}"') if num else ""
        rows.append(f"<tr><td>{html.escape(rest)}</td>"
                    f"<td{attrs}>{html.escape(format_value(value))}</td></tr>")
    return ('<div class="scroll"><table id="metrics"><tbody>' + "".join(rows)
            + "</tbody></table></div>")


def write_report(out: Path, title: str, metrics: Mapping[str, Any],
                 pictures: Sequence[tuple[str, str]] = (),
                 items: Sequence[ReportItem] = (),
                 frames: Sequence[tuple[str, str]] = (),
                 facts: Sequence[tuple[str, str]] = ()) -> Path:
    """Write ``out/report.html``.

    Args:
        out: the results folder (the pictures' links are relative to it).
        title: the page's heading.
        metrics: the run's metrics (what ``metrics.json`` holds).
        pictures: (caption, relative path) of the main pictures (map, trajectory, plots);
            missing files are left out.
        items: the mapped items with their thumbnails.
        frames: (caption, relative path) of annotated frames; missing files are left out.
        facts: (label, text) lines shown under the title.

    Returns:
        The page's path.
    """
    out.mkdir(parents=True, exist_ok=True)
    esc = html.escape
    parts = [f"<h1>{esc(title)}</h1>"]
    if facts:
        parts.append("<p>" + "<br>".join(f"<b>{esc(k)}</b>: {esc(v)}" for k, v in facts)
                     + "</p>")
    parts.append("<h2>Metrics</h2>" + _metrics_table(metrics))
    for caption, rel in pictures:
        if (out / rel).is_file():
            parts.append(f'<h2>{esc(caption)}</h2><figure><img src="{esc(rel)}" '
                         f'alt="{esc(caption)}"></figure>')
    if items:
        cards = []
        for it in items:
            img = (f'<img src="{png_data_uri(it.thumbnail)}" alt="item {it.id}">'
                   if it.thumbnail is not None and it.thumbnail.size else "")
            cards.append(f'<div class="item" data-item="{it.id}">{img}<b>#{it.id}</b> '
                         f"{esc(it.kind)}<br>x {it.x:.2f} m, y {it.y:.2f} m<br>"
                         f"{it.sightings} sightings"
                         + ("" if it.score is None else f", score {it.score:.2f}")
                         + "</div>")
        parts.append(f"<h2>Mapped items ({len(items)})</h2><div class=\"grid\">"
                     + "".join(cards) + "</div>")
    shown = [(c, r) for c, r in frames if (out / r).is_file()]
    if shown:
        parts.append("<h2>Annotated frames</h2><div class=\"frames\">" + "".join(
            f'<figure><img src="{esc(r)}" alt="{esc(c)}"><figcaption>{esc(c)}'
            "</figcaption></figure>" for c, r in shown) + "</div>")
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{esc(title)}</title><link rel=\"icon\" href=\"data:,\">"
            f"<style>{CSS}</style></head>"
            "<body><main>" + "\n".join(parts) + "</main></body></html>\n")
    path = out / "report.html"
    write_text_atomic(path, page)        # a full disk or a symlink never spoils the last one
    return path
