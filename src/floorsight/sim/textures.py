"""Procedural floor and print textures in numpy: wood planks, tiles, terrazzo, vinyl, carpet,
concrete, paving, asphalt, grass, soil, gravel, with wet patches, painted lines, arrows,
signs, drain grates, stains and scuffs drawn on top; and small print textures (stripes,
labels, noise, crinkled paper) for litter and mats.

Every floor texture is seamless (it tiles the floor plane), square, RGB uint8, and covers
``span_m`` metres of floor; everything comes from the ``numpy`` generator it is given, so
the same generator state gives the same pixels.

Example:
    >>> rng = np.random.default_rng(0)
    >>> tex = floor_texture("tiles", rng, size=128)
    >>> tex.rgb.shape, tex.rgb.dtype, tex.kind, 1.0 <= tex.span_m <= 8.0
    ((128, 128, 3), dtype('uint8'), 'tiles', True)
    >>> floor_texture("tiles", np.random.default_rng(0), size=128).rgb.tobytes() == \\
    ...     tex.rgb.tobytes()
    True
"""

from __future__ import annotations

import colorsys
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

from floorsight.errors import InvalidParameterError

#: The floor materials, indoor then outdoor.
FLOOR_KINDS = ("wood", "tiles", "terrazzo", "vinyl_speckled", "carpet", "concrete",
               "vinyl_plain", "epoxy", "paving", "asphalt", "grass", "soil", "gravel")
OUTDOOR_KINDS = ("paving", "asphalt", "grass", "soil", "gravel")
#: How often each kind is drawn (indoor floors are what the robots mostly see).
FLOOR_WEIGHTS = {"wood": 1.2, "tiles": 1.4, "terrazzo": 0.9, "vinyl_speckled": 1.0,
                 "carpet": 0.8, "concrete": 1.0, "vinyl_plain": 1.1, "epoxy": 0.7,
                 "paving": 0.6, "asphalt": 0.5, "grass": 0.3, "soil": 0.3, "gravel": 0.3}
#: Probability that a floor of each kind is glossy (mirrors lamps and objects).
GLOSSY = {"wood": 0.6, "tiles": 0.6, "terrazzo": 0.7, "vinyl_speckled": 0.6, "carpet": 0.0,
          "concrete": 0.3, "vinyl_plain": 0.6, "epoxy": 0.9, "paving": 0.08, "asphalt": 0.1,
          "grass": 0.0, "soil": 0.0, "gravel": 0.0}
PRINT_KINDS = ("stripes", "label", "noise", "crinkle", "ribbed")


@dataclass
class FloorTexture:
    """A generated floor texture.

    Attributes:
        rgb: size x size x 3 RGB uint8, seamless.
        kind: one of :data:`FLOOR_KINDS`.
        span_m: metres of floor one copy of the texture covers.
        glossy: whether the floor is to be glossy.
        extras: what was drawn on top (``wet``, ``painted_line``, ``arrow`` …).
        params: the kind's own random choices (tile size, colours …), JSON-friendly.
    """

    rgb: np.ndarray
    kind: str
    span_m: float
    glossy: bool
    extras: list[str] = field(default_factory=list)
    params: dict[str, object] = field(default_factory=dict)

    @property
    def mean_rgb(self) -> tuple[float, float, float]:
        """The mean colour (RGB, 0-1), for litter that looks like the floor."""
        m = self.rgb.reshape(-1, 3)[::97].mean(axis=0) / 255.0
        return float(m[0]), float(m[1]), float(m[2])


# -- noise ---------------------------------------------------------------------------------


def noise(rng: np.random.Generator, size: int, cells_y: int, cells_x: int | None = None
          ) -> np.ndarray:
    """Seamless value noise, about 0..1, ``size`` x ``size`` float32, with ``cells_y`` by
    ``cells_x`` random values across it (fewer cells: smoother).

    Args:
        rng: the generator.
        size: side in pixels.
        cells_y: random values down the image.
        cells_x: across (default: ``cells_y``).

    Returns:
        The noise image.

    Example:
        >>> n = noise(np.random.default_rng(1), 64, 4)
        >>> n.shape, bool(abs(float(n[0, 0]) - float(n[-1, 0])) < 0.2)   # wraps round
        ((64, 64), True)
    """
    cx = cells_y if cells_x is None else cells_x
    cy = max(1, min(cells_y, size))
    cx = max(1, min(cx, size))
    g = rng.random((cy, cx), dtype=np.float32)
    pad = 3
    gp = np.pad(g, pad, mode="wrap")
    ky = max(1, min(8, size // cy))
    kx = max(1, min(8, size // cx))
    big = cv2.resize(gp, ((cx + 2 * pad) * kx, (cy + 2 * pad) * ky),
                     interpolation=cv2.INTER_CUBIC)
    tile = big[pad * ky:(pad + cy) * ky, pad * kx:(pad + cx) * kx]
    if tile.shape != (size, size):
        tile = cv2.resize(tile, (size, size), interpolation=cv2.INTER_LINEAR)
    return tile


def fbm(rng: np.random.Generator, size: int, cells: int, octaves: int = 4,
        gain: float = 0.5) -> np.ndarray:
    """Fractal (several octave) seamless noise, normalised to 0..1.

    The octaves are summed at the resolution the finest one needs (four pixels a cell) and
    the sum scaled up once.

    Args:
        rng: the generator.
        size: side in pixels.
        cells: cells of the coarsest octave.
        octaves: how many octaves, each with twice the cells.
        gain: amplitude of each octave relative to the previous one.

    Returns:
        The noise, float32 ``size`` x ``size``.

    Example:
        >>> f = fbm(np.random.default_rng(2), 64, 2)
        >>> round(float(f.min()), 4), round(float(f.max()), 4)
        (0.0, 1.0)
    """
    res = min(size, cells * 2 ** (octaves - 1) * 4)
    out = np.zeros((res, res), np.float32)
    amp = 1.0
    for k in range(octaves):
        out += np.float32(amp) * noise(rng, res, cells * 2**k)
        amp *= gain
    if res != size:
        out = cv2.resize(out, (size, size), interpolation=cv2.INTER_LINEAR)
    lo, hi = float(out.min()), float(out.max())
    return (out - np.float32(lo)) * np.float32(1.0 / max(hi - lo, 1e-6))


@functools.lru_cache(maxsize=8)
def _bank(size: int, blur: float) -> tuple[np.ndarray, ...]:
    """Fixed fields of unit Gaussian noise (blurred by ``blur`` pixels, renormalised) that
    :func:`_white` shifts at random: drawing a million normal numbers per texture costs
    more than the rest of the texture."""
    rng = np.random.default_rng(20240 + size)
    out = []
    for _ in range(3):
        n = rng.standard_normal((size, size), dtype=np.float32)
        if blur > 0:
            n = _blur_wrap(n, blur)
            n /= np.float32(max(float(n.std()), 1e-6))
        n.setflags(write=False)
        out.append(n)
    return tuple(out)


def _white(rng: np.random.Generator, size: int, sigma: float, blur: float = 0.0
           ) -> np.ndarray:
    """Per-pixel Gaussian noise of ``sigma`` (seamless), optionally softened by ``blur``
    pixels: a random shift and turn of a fixed noise field."""
    bank = _bank(size, round(blur, 1))
    n = bank[int(rng.integers(len(bank)))]
    dy, dx = (int(v) for v in rng.integers(0, size, 2))
    n = np.roll(n, (dy, dx), axis=(0, 1))
    if rng.random() < 0.5:
        n = n.T
    return n * np.float32(sigma)


def _blur_wrap(img: np.ndarray, sigma: float) -> np.ndarray:
    """A Gaussian blur that wraps round the edges (so a seamless image stays seamless)."""
    pad = max(1, math.ceil(3 * sigma))
    widths = ((pad, pad), (pad, pad)) + (((0, 0),) if img.ndim == 3 else ())
    p = np.pad(img, widths, mode="wrap")
    b = cv2.GaussianBlur(p, (0, 0), sigma)
    return b[pad:-pad, pad:-pad]


def _colour(rng: np.random.Generator, hue: tuple[float, float], sat: tuple[float, float],
            val: tuple[float, float]) -> np.ndarray:
    """A random RGB colour (float32, 0-1) from hue, saturation and value ranges."""
    h = rng.uniform(*hue) % 1.0
    r, g, b = colorsys.hsv_to_rgb(h, rng.uniform(*sat), rng.uniform(*val))
    return np.array([r, g, b], np.float32)


def _any_floor_colour(rng: np.random.Generator, dark: bool | None = None) -> np.ndarray:
    """A floor colour from a wide range: mostly greys and muted tints, dark or light."""
    if dark is None:
        dark = bool(rng.random() < 0.35)
    val = (0.08, 0.35) if dark else (0.4, 0.92)
    sat = (0.0, 0.15) if rng.random() < 0.6 else (0.15, 0.6)
    return _colour(rng, (0.0, 1.0), sat, val)


def _tint(base: np.ndarray, factor: np.ndarray) -> np.ndarray:
    """An H x W x 3 image: colour ``base`` (3,) times a per-pixel factor (H x W).

    Channel by channel (numpy is slow broadcasting over a last axis of 3)."""
    f = np.ascontiguousarray(factor, np.float32)
    return cv2.merge([f * np.float32(c) for c in base])


def _mix(img: np.ndarray, colour: np.ndarray, alpha: np.ndarray | float) -> np.ndarray:
    """``img`` blended towards ``colour`` (3,) or an image by ``alpha`` (H x W, 0..1).

    With OpenCV's per-channel scalars (numpy is slow broadcasting over a last axis of 3)."""
    other: Any = colour if np.ndim(colour) == 3 else (*(float(c) for c in colour), 0.0)
    diff: np.ndarray = np.asarray(cv2.subtract(img, other), np.float32)
    if np.ndim(alpha) == 0:
        diff *= np.float32(alpha)
    else:
        a = np.ascontiguousarray(alpha, np.float32)
        diff = cv2.multiply(diff, cv2.merge([a, a, a]))
    return cv2.subtract(img, diff)


def _to_uint8(img: np.ndarray) -> np.ndarray:
    return cv2.convertScaleAbs(np.maximum(img, np.float32(0)), alpha=255.0)


def _span(rng: np.random.Generator, unit: float, lo: float, hi: float) -> tuple[int, float]:
    """A whole number of ``unit``-metre repeats covering about ``lo``..``hi`` metres."""
    n = max(1, round(rng.uniform(lo, hi) / unit))
    return n, n * unit


def _rgb(c: np.ndarray) -> list[float]:
    return [round(float(v), 3) for v in c]


# -- floors ----------------------------------------------------------------------------------

Params = dict[str, object]


def _wood(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    pw = float(rng.uniform(0.07, 0.25))
    n, span = _span(rng, pw, 2.5, 5.0)
    nseg = max(1, round(span / rng.uniform(0.5, 2.2)))
    if rng.random() < 0.15:
        base = _colour(rng, (0.05, 0.12), (0.03, 0.2), (0.35, 0.85))   # grey-washed
    else:
        base = _colour(rng, (0.04, 0.11), (0.3, 0.8), (0.18, 0.85))
    # One column per plank (tone, seams at the plank ends, redder planks), widened to the
    # planks' pixels with nearest-neighbour scaling (the plank of column x is x * n // s).
    y = np.arange(s)
    offset = rng.integers(0, s, n)
    yy = (y[:, None] + offset[None, :]) % s                  # s x n
    seg = (yy * nseg) // s
    tone = rng.uniform(0.72, 1.28, (n, nseg)).astype(np.float32)
    seam_w = max(1, round(s * rng.uniform(0.0015, 0.004) / span))
    cols = tone[np.arange(n)[None, :], seg]
    cols[(yy % (s / nseg)) < seam_w] *= np.float32(rng.uniform(0.35, 0.7))
    redder = (rng.random((n, nseg)) < 0.3)[np.arange(n)[None, :], seg].astype(np.float32)
    f = cv2.resize(cols, (s, s), interpolation=cv2.INTER_NEAREST)
    red = cv2.resize(redder, (s, s), interpolation=cv2.INTER_NEAREST)
    # grain: streaks along the planks (down the image)
    grain = noise(rng, s, int(rng.choice([4, 8])), min(s, n * int(rng.choice([8, 16]))))
    fine = noise(rng, s, 16, min(s, 512))
    f *= 1 + np.float32(rng.uniform(0.15, 0.4)) * (grain - 0.5) + 0.12 * (fine - 0.5)
    f[:, (np.arange(s) * n) % s < seam_w * n] *= np.float32(rng.uniform(0.35, 0.7))
    img = _tint(base, f)
    hue = _colour(rng, (0.0, 0.12), (0.2, 0.8), (0.5, 1.0))    # some planks redder/paler
    img = _mix(img, _tint(hue / max(float(hue.max()), 1e-3), f * base.max()), 0.5 * red)
    if rng.random() < 0.5:
        img = np.ascontiguousarray(img.transpose(1, 0, 2))
    return img, span, {"plank_width_m": round(pw, 3), "planks": int(n), "tone": _rgb(base)}


def _tiles(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    tx = float(rng.uniform(0.15, 0.8))
    ty = tx * float(rng.choice([1.0, 1.0, 1.0, 2.0, 0.5]))
    nx, span = _span(rng, tx, 2.0, 5.0)
    ny = max(1, round(span / ty))
    ty = span / ny
    dark = bool(rng.random() < 0.3)
    c1 = _any_floor_colour(rng, dark)
    pattern = str(rng.choice(["plain", "plain", "checker", "mixed", "marble"]))
    c2 = _any_floor_colour(rng, not dark if pattern == "checker" else dark)
    x = np.arange(s)
    iy = (x * ny) // s
    brick = ty != tx and rng.random() < 0.5
    shift = (iy % 2) * (s // (2 * nx)) if brick else iy * 0
    xs = (x[None, :] + shift[:, None]) % s
    ixx = (xs * nx) // s
    per_tile = rng.uniform(0.9, 1.1, (ny, nx)).astype(np.float32)
    f = per_tile[iy[:, None], ixx]
    mottle = fbm(rng, s, 4, 4)
    if pattern == "marble":
        veins = np.abs(np.sin(fbm(rng, s, 2, 5) * np.float32(rng.uniform(10, 25))))
        mottle = 0.5 * mottle + 0.5 * np.sqrt(veins)
    amp = np.float32(0.25 if pattern == "marble" else 0.06)
    f *= 1 + amp * (mottle - 0.5) + _white(rng, s, 0.02)
    img = _tint(c1, f)
    if pattern in ("checker", "mixed"):
        which = ((ixx + iy[:, None]) % 2 if pattern == "checker"
                 else (rng.random((ny, nx)) < 0.3)[iy[:, None], ixx]).astype(np.float32)
        img = _mix(img, _tint(c2, f), which)
    grout_m = rng.uniform(0.002, 0.01)
    gw = max(1, round(s * grout_m / span))
    grout = _colour(rng, (0, 1), (0.0, 0.15), (0.15, 0.85)) if rng.random() < 0.7 \
        else c1 * 0.7
    mask = ((xs * nx) % s < gw * nx) | ((x * ny) % s < gw * ny)[:, None]
    img[mask] = grout
    return img, span, {"tile_m": [round(tx, 3), round(ty, 3)], "pattern": pattern,
                       "grout_mm": round(grout_m * 1000, 1)}


def _chips(rng: np.random.Generator, img: np.ndarray, cells: int, threshold: float,
           palette: np.ndarray, shade: float = 0.0) -> np.ndarray:
    """``img`` with blobs (chips, stones) where seamless noise passes ``threshold``, each
    blob-cell coloured from ``palette`` (and shaded by up to ``shade``)."""
    s = img.shape[0]
    n = noise(rng, s, cells)
    mask = (n > threshold).astype(np.float32)
    grid = palette[rng.integers(0, len(palette), (cells, cells))].astype(np.float32)
    if shade > 0:
        grid *= rng.uniform(1 - shade, 1 + shade, (cells, cells, 1)).astype(np.float32)
    colour = cv2.resize(grid, (s, s), interpolation=cv2.INTER_NEAREST)
    return _mix(img, colour, mask)


def _terrazzo(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(1.5, 3.0))
    base = _any_floor_colour(rng)
    img = _tint(base, 1 + 0.06 * (fbm(rng, s, 4, 3) - 0.5) + _white(rng, s, 0.02))
    k = int(rng.integers(3, 6))
    palette = np.stack([_colour(rng, (0, 1), (0.0, 0.6), (0.1, 0.95)) for _ in range(k)])
    for cells, thr in ((int(rng.choice([64, 128])), rng.uniform(0.6, 0.72)),
                       (256, rng.uniform(0.62, 0.75))):
        img = _chips(rng, img, min(cells, s), float(thr), palette, 0.1)
    return img, span, {"base": _rgb(base), "chip_colours": k}


def _vinyl_speckled(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(1.5, 3.0))
    base = _any_floor_colour(rng)
    img = _tint(base, 1 + 0.05 * (fbm(rng, s, 4, 3) - 0.5))
    density = float(rng.uniform(0.01, 0.08))
    for _ in range(int(rng.integers(1, 4))):
        c = _colour(rng, (0, 1), (0, 0.5), (0.05, 1.0))
        dots = _white(rng, s, 1.0, 0.6) > np.float32(2.3 - 8 * density)
        img = _mix(img, c, dots.astype(np.float32))
    return img, span, {"base": _rgb(base), "density": round(density, 3)}


def _carpet(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(1.0, 2.5))
    base = _colour(rng, (0, 1), (0.05, 0.6), (0.08, 0.6))
    f = 1 + _white(rng, s, float(rng.uniform(0.08, 0.18)), 0.6) + \
        0.15 * (fbm(rng, s, 4, 4) - 0.5)
    tiles = bool(rng.random() < 0.4)
    if tiles:                               # carpet tiles, pile laid crosswise
        n = max(1, round(span / 0.5))
        x = np.arange(s)
        check = (((x[:, None] * n) // s + (x[None, :] * n) // s) % 2).astype(np.float32)
        f *= 1 + 0.06 * (check - 0.5)
    img = _tint(base, f)
    if rng.random() < 0.3:                  # a second colour in flecks
        c2 = _colour(rng, (0, 1), (0.1, 0.8), (0.1, 0.8))
        img = _mix(img, c2, 0.6 * (noise(rng, s, min(s, 256)) > 0.75).astype(np.float32))
    return img, span, {"base": _rgb(base), "carpet_tiles": tiles}


def _concrete(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(3.0, 7.0))
    base = _colour(rng, (0.05, 0.6), (0.0, 0.12), (0.3, 0.75))
    f = 1 + np.float32(rng.uniform(0.15, 0.35)) * (fbm(rng, s, 2, 5) - 0.5) + \
        _white(rng, s, 0.05, 0.6)
    f[_white(rng, s, 1.0) > 2.65] *= np.float32(0.55)            # pores
    joints = bool(rng.random() < 0.4)
    if joints:
        gw = max(1, round(s * 0.008 / span))
        m = np.arange(s) % (s // 2) < gw
        f[m, :] *= np.float32(0.5)
        f[:, m] *= np.float32(0.5)
    img = _tint(base, f)
    n_cracks = int(rng.integers(0, 4))
    _cracks(img, rng, n_cracks)
    return img, span, {"base": _rgb(base), "cracks": n_cracks, "joints": joints}


def _cracks(img: np.ndarray, rng: np.random.Generator, n: int) -> None:
    s = img.shape[0]
    for _ in range(n):
        p = rng.uniform(0.1 * s, 0.9 * s, 2)
        a = rng.uniform(0, 2 * math.pi)
        pts = [p.copy()]
        for _ in range(int(rng.integers(6, 20))):
            a += rng.normal(0, 0.5)
            p = p + 12 * np.array([math.cos(a), math.sin(a)])
            pts.append(p.copy())
        poly = np.clip(np.array(pts), 0, s - 1).astype(np.int32)
        dark = tuple(float(c) * 0.45 for c in img[int(poly[0, 1]), int(poly[0, 0])])
        cv2.polylines(img, [poly], False, dark, 1, cv2.LINE_AA)


def _vinyl_plain(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(2.0, 5.0))
    base = _colour(rng, (0.05, 0.2), (0.0, 0.15), (0.5, 0.9)) if rng.random() < 0.75 \
        else _any_floor_colour(rng)
    f = 1 + 0.05 * (fbm(rng, s, 2, 4) - 0.5) + _white(rng, s, 0.012)
    if rng.random() < 0.5:                  # welded sheet seams
        f[:, (np.arange(s) * 2) % s == 0] *= np.float32(0.85)
    return _tint(base, f), span, {"base": _rgb(base)}


def _epoxy(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(3.0, 7.0))
    base = _colour(rng, (0.0, 1.0), (0.05, 0.5), (0.15, 0.75))
    f = 1 + 0.08 * (fbm(rng, s, 2, 5) - 0.5) + _white(rng, s, 0.01)
    return _tint(base, f), span, {"base": _rgb(base)}


def _paving(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    sx = float(rng.uniform(0.1, 0.5))
    sy = sx * float(rng.choice([1.0, 0.5, 2.0]))
    nx, span = _span(rng, sx, 2.5, 5.0)
    ny = max(1, round(span / sy))
    base = _colour(rng, (0.0, 0.12), (0.0, 0.45), (0.25, 0.7))
    x = np.arange(s)
    iy = (x * ny) // s
    shift = (iy % 2) * (s // (2 * nx)) if rng.random() < 0.6 else iy * 0
    xs = (x[None, :] + shift[:, None]) % s
    ix = (xs * nx) // s
    f = rng.uniform(0.75, 1.25, (ny, nx)).astype(np.float32)[iy[:, None], ix]
    f *= 1 + 0.15 * (fbm(rng, s, 8, 4) - 0.5) + _white(rng, s, 0.05, 0.6)
    gw = max(1, round(s * rng.uniform(0.004, 0.015) / span))
    gap = ((xs * nx) % s < gw * nx) | (((x * ny) % s) < gw * ny)[:, None]
    img = _tint(base, f)
    fill = base * 0.35 if rng.random() < 0.6 else _colour(rng, (0.08, 0.3), (0.2, 0.5),
                                                         (0.25, 0.5))
    img[gap] = fill
    return img, span, {"stone_m": [round(sx, 3), round(sy, 3)], "base": _rgb(base)}


def _asphalt(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(2.0, 4.0))
    base = _colour(rng, (0.0, 1.0), (0.0, 0.08), (0.08, 0.35))
    grit = _white(rng, s, 1.0, 0.6)
    f = 1 + 0.25 * grit + 0.2 * (fbm(rng, s, 2, 4) - 0.5)
    f[grit > 2.0] = np.float32(2.2)                       # light stones in the mix
    img = _tint(base, f)
    _cracks(img, rng, int(rng.integers(0, 4)))
    return img, span, {"base": _rgb(base)}


def _grass(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(2.0, 4.0))
    base = _colour(rng, (0.17, 0.33), (0.35, 0.8), (0.2, 0.55))
    blades = noise(rng, s, min(s, 512), min(s, 128)) * 0.5 + \
        noise(rng, s, min(s, 128), min(s, 512)) * 0.5
    f = 1 + 0.6 * (blades - 0.5) + 0.3 * (fbm(rng, s, 4, 3) - 0.5)
    img = _tint(base, f)
    soil = (fbm(rng, s, 4, 4) > rng.uniform(0.65, 0.9)).astype(np.float32)
    brown = _colour(rng, (0.05, 0.1), (0.3, 0.6), (0.15, 0.4))
    img = _mix(img, _tint(brown, 1 + _white(rng, s, 0.15)), soil)
    return img, span, {"base": _rgb(base)}


def _soil(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(2.0, 4.0))
    base = _colour(rng, (0.03, 0.11), (0.25, 0.65), (0.12, 0.5))
    img = _tint(base, 1 + 0.35 * (fbm(rng, s, 4, 5) - 0.5) + _white(rng, s, 0.12, 0.6))
    palette = np.stack([_colour(rng, (0.0, 0.15), (0.0, 0.3), (0.3, 0.7)) for _ in range(3)])
    img = _chips(rng, img, min(s, 128), float(rng.uniform(0.75, 0.85)), palette, 0.2)
    return img, span, {"base": _rgb(base)}


def _gravel(rng: np.random.Generator, s: int) -> tuple[np.ndarray, float, Params]:
    span = float(rng.uniform(1.5, 3.0))
    base = _colour(rng, (0.0, 0.15), (0.0, 0.3), (0.15, 0.4))
    img = _tint(base, 1 + _white(rng, s, 0.06))
    palette = np.stack([_colour(rng, (0.0, 0.15), (0.0, 0.35), (0.3, 0.85)) for _ in range(5)])
    for cells in (min(s, 128), min(s, 256)):
        img = _chips(rng, img, cells, float(rng.uniform(0.45, 0.55)), palette, 0.2)
    return img, span, {"base": _rgb(base)}


_MAKERS: dict[str, Callable[[np.random.Generator, int],
                            tuple[np.ndarray, float, Params]]] = {
    "wood": _wood, "tiles": _tiles, "terrazzo": _terrazzo, "vinyl_speckled": _vinyl_speckled,
    "carpet": _carpet, "concrete": _concrete, "vinyl_plain": _vinyl_plain, "epoxy": _epoxy,
    "paving": _paving, "asphalt": _asphalt, "grass": _grass, "soil": _soil, "gravel": _gravel,
}


# -- extras -------------------------------------------------------------------------------------


def _px(metres: float, span: float, s: int) -> int:
    return max(1, round(metres / span * s))


def _wet(img: np.ndarray, rng: np.random.Generator, span: float) -> None:
    """Darker, soft-edged patches (a wet floor or a mopped trail)."""
    s = img.shape[0]
    m = fbm(rng, s, 2, 4)
    thr = np.float32(rng.uniform(0.65, 0.85))
    soft = np.clip((m - thr) * np.float32(rng.uniform(4.0, 12.0)), 0, 1)
    dark = np.float32(rng.uniform(0.7, 0.9))
    img *= (1 - (1 - dark) * soft)[..., None]


def _painted_line(img: np.ndarray, rng: np.random.Generator, span: float) -> None:
    s = img.shape[0]
    colour = [(0.95, 0.95, 0.92), (0.95, 0.8, 0.1), (0.85, 0.15, 0.1), (0.15, 0.35, 0.8),
              (0.1, 0.6, 0.25)][int(rng.integers(5))]
    c = np.array(colour, np.float32) * np.float32(rng.uniform(0.75, 1.0))
    w = _px(rng.uniform(0.04, 0.12), span, s)
    pos = int(rng.integers(w, s - w))
    dashed = rng.random() < 0.3
    along = np.ones(s, bool)
    if dashed:
        period = s // max(1, round(span / rng.uniform(0.5, 1.5)))
        along = (np.arange(s) % period) < period // 2
    wear = (noise(rng, s, 64) > rng.uniform(0.0, 0.25))
    if rng.random() < 0.5:
        sel = np.zeros((s, s), bool)
        sel[pos:pos + w, :] = along[None, :]
    else:
        sel = np.zeros((s, s), bool)
        sel[:, pos:pos + w] = along[:, None]
    sel &= wear
    img[sel] = img[sel] * 0.15 + c * 0.85


def _arrow(img: np.ndarray, rng: np.random.Generator, span: float) -> None:
    s = img.shape[0]
    L = _px(rng.uniform(0.4, 1.0), span, s)
    cx, cy = (int(v) for v in rng.integers(L, max(L + 1, s - L), 2))
    a = rng.uniform(0, 2 * math.pi)
    shape = np.array([[-0.5, -0.12], [0.1, -0.12], [0.1, -0.3], [0.5, 0.0], [0.1, 0.3],
                      [0.1, 0.12], [-0.5, 0.12]]) * L
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    pts = (shape @ R.T + [cx, cy]).astype(np.int32)
    colour = (0.95, 0.95, 0.92) if rng.random() < 0.6 else (0.95, 0.8, 0.1)
    cv2.fillPoly(img, [pts], colour, cv2.LINE_AA)


def _sign(img: np.ndarray, rng: np.random.Generator, span: float) -> None:
    """A floor sign: a round or square sticker with a border and a symbol, or hazard
    stripes (large and flat, never litter)."""
    s = img.shape[0]
    d = _px(rng.uniform(0.2, 0.45), span, s)
    cx, cy = (int(v) for v in rng.integers(d, max(d + 1, s - d), 2))
    c1 = tuple(float(v) for v in _colour(rng, (0, 1), (0.5, 1.0), (0.5, 1.0)))
    c2 = (0.95, 0.95, 0.95) if rng.random() < 0.5 else (0.05, 0.05, 0.05)
    if rng.random() < 0.5:
        cv2.circle(img, (cx, cy), d // 2, c1, -1, cv2.LINE_AA)
        cv2.circle(img, (cx, cy), d // 3, c2, -1, cv2.LINE_AA)
        cv2.circle(img, (cx, cy), d // 6, c1, -1, cv2.LINE_AA)
    else:
        w = d
        h = _px(rng.uniform(0.1, 0.3), span, s)
        x0, y0 = cx - w // 2, cy - h // 2
        cv2.rectangle(img, (x0, y0), (x0 + w, y0 + h), (0.95, 0.8, 0.05), -1)
        step = max(2, h // 2)
        for k in range(-h, w, 2 * step):
            pts = np.array([[x0 + k, y0 + h], [x0 + k + step, y0 + h],
                            [x0 + k + step + h, y0], [x0 + k + h, y0]], np.int32)
            clip = img[y0:y0 + h + 1, x0:x0 + w + 1]
            if clip.size:
                cv2.fillPoly(clip, [pts - [x0, y0]], (0.05, 0.05, 0.05))


def _drain(img: np.ndarray, rng: np.random.Generator, span: float) -> None:
    s = img.shape[0]
    d = _px(rng.uniform(0.15, 0.4), span, s)
    x0, y0 = (int(v) for v in rng.integers(0, max(1, s - d), 2))
    metal = float(rng.uniform(0.3, 0.6))
    img[y0:y0 + d, x0:x0 + d] = metal
    n = int(rng.integers(4, 10))
    slot = max(1, d // (2 * n + 1))
    for k in range(n):
        a = y0 + (2 * k + 1) * slot
        img[a:a + slot, x0 + slot:x0 + d - slot] = 0.04
    cv2.rectangle(img, (x0, y0), (x0 + d, y0 + d), (metal * 0.6,) * 3, max(1, slot // 2))


def _stain(img: np.ndarray, rng: np.random.Generator, span: float) -> None:
    s = img.shape[0]
    d = _px(rng.uniform(0.1, 0.5), span, s)
    r = 2 * d
    cx, cy = (int(v) for v in rng.integers(r, max(r + 1, s - r), 2))
    x0, y0 = max(0, cx - r), max(0, cy - r)
    roi = img[y0:cy + r, x0:cx + r]
    mask = np.zeros(roi.shape[:2], np.float32)
    for _ in range(int(rng.integers(1, 5))):
        off = rng.normal(0, d / 4, 2)
        axes = (max(1, int(rng.uniform(0.2, 0.5) * d)), max(1, int(rng.uniform(0.1, 0.4) * d)))
        cv2.ellipse(mask, (int(cx - x0 + off[0]), int(cy - y0 + off[1])), axes,
                    float(rng.uniform(0, 180)), 0, 360, 1.0, -1)
    soft = np.asarray(cv2.GaussianBlur(mask, (0, 0), max(1.0, d / 12)), np.float32)
    colour = _colour(rng, (0.02, 0.15), (0.3, 0.9), (0.05, 0.5))
    roi[:] = _mix(roi, colour, np.float32(rng.uniform(0.2, 0.6)) * soft)


def _scuffs(img: np.ndarray, rng: np.random.Generator, span: float) -> None:
    s = img.shape[0]
    mask = np.zeros((s, s), np.float32)
    for _ in range(int(rng.integers(2, 12))):
        c = rng.uniform(0, s, 2)
        r = rng.uniform(0.05, 0.25) * s / span
        axes = (max(1, int(r)), max(1, int(r * rng.uniform(0.3, 1.0))))
        cv2.ellipse(mask, (int(c[0]), int(c[1])), axes, float(rng.uniform(0, 360)), 0,
                    float(rng.uniform(30, 120)), float(rng.uniform(0.2, 0.5)),
                    max(1, _px(0.008, span, s)), cv2.LINE_AA)
    img *= 1 - 0.85 * mask[..., None]


_EXTRAS: dict[str, tuple[float, Callable[[np.ndarray, np.random.Generator, float], None]]] = {
    "wet": (0.2, _wet),
    "painted_line": (0.25, _painted_line),
    "arrow": (0.1, _arrow),
    "sign": (0.12, _sign),
    "drain": (0.08, _drain),
    "stain": (0.3, _stain),
    "scuffs": (0.25, _scuffs),
}


def floor_texture(kind: str, rng: np.random.Generator, size: int = 1024,
                  extras: bool = True) -> FloorTexture:
    """A random floor texture of ``kind``.

    Args:
        kind: one of :data:`FLOOR_KINDS`.
        rng: the generator every choice comes from.
        size: side in pixels (a power of two keeps it exactly seamless).
        extras: also draw random wet patches, painted lines, arrows, signs, drains,
            stains and scuffs on it.

    Returns:
        The texture with its span in metres and what was drawn.

    Raises:
        InvalidParameterError: an unknown kind.
    """
    if kind not in _MAKERS:
        raise InvalidParameterError(f"floor kind {kind!r}: allowed {', '.join(FLOOR_KINDS)}")
    img, span, params = _MAKERS[kind](rng, size)
    img = np.ascontiguousarray(img, np.float32)
    drawn: list[str] = []
    if extras:
        for name, (p, draw) in _EXTRAS.items():
            if kind in OUTDOOR_KINDS and name in ("sign", "arrow"):
                p *= 0.5
            if rng.random() < p:
                draw(img, rng, span)
                drawn.append(name)
    glossy = bool(rng.random() < GLOSSY[kind])
    return FloorTexture(_to_uint8(img), kind, round(float(span), 4), glossy, drawn, params)


def random_floor_kind(rng: np.random.Generator) -> str:
    """A floor kind drawn with :data:`FLOOR_WEIGHTS`.

    Example:
        >>> random_floor_kind(np.random.default_rng(0)) in FLOOR_KINDS
        True
    """
    w = np.array([FLOOR_WEIGHTS[k] for k in FLOOR_KINDS])
    return FLOOR_KINDS[int(rng.choice(len(FLOOR_KINDS), p=w / w.sum()))]


def print_texture(rng: np.random.Generator, size: int = 256, kind: str | None = None
                  ) -> tuple[np.ndarray, str]:
    """A small print for litter or mats: stripes, a label with text-like marks, coloured
    noise, crinkled paper or ribbed rubber.

    Args:
        rng: the generator.
        size: side in pixels.
        kind: one of :data:`PRINT_KINDS`, or None for a random one.

    Returns:
        ``(rgb uint8 size x size x 3, kind)``.

    Example:
        >>> img, kind = print_texture(np.random.default_rng(3), 32, "stripes")
        >>> img.shape, kind
        ((32, 32, 3), 'stripes')
    """
    s = size
    k = kind if kind is not None else str(rng.choice(PRINT_KINDS[:4]))
    if k == "stripes":
        n = int(rng.integers(2, 6))
        cols = np.stack([_colour(rng, (0, 1), (0, 1), (0.1, 1)) for _ in range(n)])
        bands = (np.arange(s) * n * int(rng.integers(1, 4)) // s) % n
        img = np.broadcast_to(cols[bands][:, None, :], (s, s, 3)).astype(np.float32)
        if rng.random() < 0.5:
            img = np.ascontiguousarray(img.transpose(1, 0, 2))
    elif k == "label":
        base = _colour(rng, (0, 1), (0.2, 1), (0.2, 1))
        img = np.full((s, s, 3), base, np.float32)
        band = _colour(rng, (0, 1), (0, 1), (0.3, 1))
        y0 = int(rng.integers(0, s // 2))
        img[y0:y0 + s // 3] = band
        ink = _colour(rng, (0, 1), (0, 1), (0.0, 0.4))
        for _ in range(int(rng.integers(4, 14))):
            x, y = (int(v) for v in rng.integers(0, s, 2))
            w, h = int(rng.integers(s // 20, s // 4)), int(rng.integers(2, max(3, s // 16)))
            img[y:y + h, x:x + w] = ink
    elif k == "noise":
        img = np.stack([fbm(rng, s, 2, 3) for _ in range(3)], axis=-1)
        img = img * rng.uniform(0.5, 1.0) + rng.uniform(0, 0.3)
    elif k == "crinkle":
        paper = float(rng.uniform(0.75, 1.0))
        c = np.abs(noise(rng, s, 8) - 0.5) + np.abs(noise(rng, s, 16) - 0.5)
        img = np.repeat((paper * (0.75 + 0.5 * c))[..., None], 3, axis=2)
    else:  # ribbed
        base = _colour(rng, (0, 1), (0, 0.5), (0.05, 0.5))
        rib = 0.8 + 0.4 * ((np.arange(s) // max(1, s // 32)) % 2)
        img = base * rib[:, None, None] * np.ones((1, s, 1), np.float32)
        img = img * (1 + _white(rng, s, 0.05)[..., None])
    return _to_uint8(np.asarray(img, np.float32)), k
