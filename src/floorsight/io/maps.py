"""Map files: map_server occupancy grids (YAML + PGM) and the garbage map's exports
(``garbage.json``, ``garbage.geojson``, ``garbage.csv``), every file written atomically.

Example:
    >>> import tempfile, os
    >>> from floorsight.mapping.garbage_map import GarbageMap
    >>> folder = tempfile.mkdtemp()
    >>> save_garbage_map(GarbageMap(), os.path.join(folder, "garbage.json"))
    >>> load_garbage_map(os.path.join(folder, "garbage.json")).items()
    []
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import yaml

from floorsight.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic
from floorsight.errors import ConfigError, brief
from floorsight.image_header import HEADER_BYTES, read_header
from floorsight.mapping.garbage_map import GarbageMap, MapParams
from floorsight.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from floorsight.safe_yaml import read_yaml_mapping


def save_garbage_map(gm: GarbageMap, path: str | Path) -> None:
    """Write ``garbage.json`` (the confirmed items, :meth:`GarbageMap.to_dict`) atomically."""
    write_json_atomic(path, gm.to_dict())


def save_garbage_geojson(gm: GarbageMap, path: str | Path) -> None:
    """Write the GeoJSON export (map-frame metres) atomically."""
    write_json_atomic(path, gm.to_geojson())


def save_garbage_csv(gm: GarbageMap, path: str | Path) -> None:
    """Write the CSV export atomically."""
    write_text_atomic(path, gm.to_csv())


def load_garbage_map(path: str | Path, params: MapParams = MapParams()) -> GarbageMap:
    """Read a saved ``garbage.json`` (ids kept; new items continue after them).

    Raises:
        ConfigError: naming the file and what is wrong.
    """
    try:
        raw = json.loads(Path(path).read_text())
    except OSError as err:
        raise ConfigError(f"{path}: cannot read the garbage map ({err.strerror})") from err
    except ValueError as err:
        raise ConfigError(f"{path}: not a floorsight garbage map ({err})") from err
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: not a floorsight garbage map (expected a JSON object)")
    return GarbageMap.from_dict(raw, params, source=str(path))


def save_map_server(grid: OccupancyGrid, yaml_path: str | Path) -> tuple[Path, Path]:
    """Write ``NAME.yaml`` and ``NAME.pgm`` as ``map_server`` reads them.

    Returns the two paths.
    """
    y = Path(yaml_path)
    pgm = y.with_suffix(".pgm")
    img = np.full(grid.data.shape, 205, np.uint8)
    img[grid.data == FREE] = 254
    img[grid.data >= 50] = 0
    img = img[::-1]  # top row first
    header = f"P5\n# floorsight occupancy grid\n{grid.width} {grid.height}\n255\n".encode()
    write_bytes_atomic(pgm, header + img.tobytes())
    meta = {
        "image": pgm.name,
        "resolution": float(grid.resolution),
        "origin": [float(grid.origin[0]), float(grid.origin[1]), 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    write_text_atomic(y, yaml.safe_dump(meta, sort_keys=False))
    return y, pgm


def load_map_server(yaml_path: str | Path) -> OccupancyGrid:
    """Read a map_server map (YAML + PGM/PNG image).

    Raises:
        ConfigError: naming the file and the key when something is missing or malformed.
    """
    y = Path(yaml_path)
    meta = read_yaml_mapping(y, "map file", "a mapping with image, resolution, origin")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise ConfigError(f"{y}: key '{key}' is missing")
    resolution = _number(y, "resolution", meta["resolution"], 1e-4, 100.0)
    origin = meta["origin"]
    if isinstance(origin, (str, bytes)) or not isinstance(origin, (list, tuple)) or \
            len(origin) not in (2, 3):
        raise ConfigError(f"{y}: key 'origin' must be a list [x, y, yaw] (metres, radians)")
    ox, oy = (_number(y, "origin", v, -1e6, 1e6) for v in origin[:2])
    yaw = _number(y, "origin", origin[2], -1e6, 1e6) if len(origin) == 3 else 0.0
    if abs(yaw) > 1e-3:
        # ignoring it would put every shelf in the wrong place
        raise ConfigError(f"{y}: key 'origin': yaw {yaw:g} rad: rotated maps are not "
                          "supported (yaw must be 0)")
    occupied = _number(y, "occupied_thresh", meta.get("occupied_thresh", 0.65), 0.0, 1.0)
    free = _number(y, "free_thresh", meta.get("free_thresh", 0.196), 0.0, 1.0)
    img_path = y.parent / str(meta["image"])
    img = _read_map_image(y, img_path)
    p = img.astype(np.float64) / 255.0
    if not meta.get("negate", 0):
        p = 1.0 - p  # dark = occupied
    data = np.full(img.shape, UNKNOWN, np.int8)
    data[p > occupied] = OCCUPIED
    data[p < free] = FREE
    return OccupancyGrid(data[::-1].copy(), resolution, (ox, oy))


#: Largest map image: 50 million cells (7 x 7 km at 1 m, 350 x 350 m at 5 cm).
MAX_MAP_CELLS = 50_000_000


def _read_map_image(y: Path, img_path: Path) -> np.ndarray:
    """The map image as grey uint8, its size checked from the header before decoding."""
    try:
        with img_path.open("rb") as f:
            header = read_header(f.read(HEADER_BYTES))
        if header is not None and header.pixels > MAX_MAP_CELLS:
            raise ConfigError(f"{y}: key 'image': {img_path} is {header.width}x{header.height}"
                              f", more than {MAX_MAP_CELLS:,} cells")
        img = cv2.imread(str(img_path), cv2.IMREAD_GRAYSCALE)
    except (OSError, cv2.error) as err:
        raise ConfigError(f"{y}: key 'image': cannot read {img_path}") from err
    if img is None or img.size == 0:
        raise ConfigError(f"{y}: key 'image': cannot read {img_path}")
    return img


def _number(path: Path, key: str, value: object, lo: float, hi: float) -> float:
    """A finite number from ``lo`` to ``hi`` (a YAML ``true`` is not a number)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or not lo <= value <= hi:
        raise ConfigError(f"{path}: key '{key}' must be a number from {lo:g} to {hi:g} "
                          f"(got {brief(value, 40)})")
    return float(value)
