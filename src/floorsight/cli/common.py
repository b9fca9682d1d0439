"""Helpers shared by the CLI commands: output folders, JSON and table printing."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console

from floorsight.io.images import write_image
from floorsight.io.results import json_default

console = Console(stderr=False, highlight=False)


def out_dir(path: Path) -> Path:
    """Create ``path`` (and parents) and return it."""
    path.mkdir(parents=True, exist_ok=True)
    return path


def save_steps(folder: Path, steps: dict[str, np.ndarray]) -> list[Path]:
    """Write each named step image as ``folder/NAME.png``; returns the paths."""
    paths = []
    for name, image in steps.items():
        p = folder / f"{name}.png"
        write_image(p, image)
        paths.append(p)
    return paths


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON on stdout (nothing else is printed with --json)."""
    print(json.dumps(data, indent=2, default=json_default))
