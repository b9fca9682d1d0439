"""Colour preset files (YAML): the shipped presets plus a user's own, as ``floorsight tune
--save-as`` writes them.

Example:
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "colors.yaml")
    >>> save_preset(p, "pink", {"lower": [150, 80, 80], "upper": [170, 255, 255]})
    >>> load_presets(p)["pink"][0].upper
    (170, 255, 255)
"""

from __future__ import annotations

from pathlib import Path

import yaml

from floorsight.atomic import write_text_atomic
from floorsight.safe_yaml import read_yaml_mapping
from floorsight.vision.color import PRESETS, HsvRange, presets_from_mapping


def load_presets(path: str | Path | None = None) -> dict[str, list[HsvRange]]:
    """The shipped presets, or those of a YAML preset file (names -> ranges).

    Raises:
        ConfigError: naming the file and the key when it is unreadable or malformed.
    """
    if path is None:
        return presets_from_mapping(PRESETS, "floorsight presets")
    raw = read_yaml_mapping(path, "preset file", "a mapping of colour names to HSV ranges")
    return presets_from_mapping(raw, str(path))


def save_preset(path: str | Path, name: str, data: dict[str, list[int]]) -> None:
    """Add (or replace) preset ``name`` in the YAML file ``path`` (created when missing),
    atomically.

    Raises:
        ConfigError: an existing file that is not a preset file.
    """
    p = Path(path)
    presets: dict = {}
    if p.exists() and p.stat().st_size > 0:
        presets = read_yaml_mapping(p, "preset file", "a mapping of colour names")
    presets_from_mapping(presets, str(p))      # refuse to extend a broken file
    presets[name] = data
    write_text_atomic(p, yaml.safe_dump(presets, sort_keys=True, default_flow_style=None))
