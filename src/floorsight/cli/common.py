"""Helpers shared by the CLI commands: output folders, option checks (from
:mod:`floorsight.checks`), JSON printing.

Example:
    >>> from floorsight.errors import InvalidParameterError
    >>> finite("--min-area", 5.0, lo=0)
    5.0
    >>> try:
    ...     finite("--linear", float("nan"))
    ... except InvalidParameterError as err:
    ...     print(err)
    --linear nan: must be a finite number
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import typer

from floorsight.atomic import ensure_folder, is_folder, json_default
from floorsight.checks import (
    MAX_RATE_HZ,
    MAX_SEED,
    MAX_SIM_SECONDS,
    check_seed,
    finite,
    whole,
)
from floorsight.errors import OutputError
from floorsight.io.images import DEFAULT_MAX_PIXELS, check_max_pixels, write_image

if TYPE_CHECKING:
    from rich.console import Console

__all__ = ["MAX_PIXELS_OPTION", "MAX_RATE_HZ", "MAX_SEED", "MAX_SIM_SECONDS", "check_seed",
           "console", "finite", "out_dir", "out_file", "print_json", "rich_console",
           "save_steps", "whole"]

_CONSOLE: list[Console] = []


def rich_console() -> Console:
    """The commands' rich console, made on first use (importing rich costs start-up time
    that a command like ``info`` does not need)."""
    if not _CONSOLE:
        from rich.console import Console

        _CONSOLE.append(Console(stderr=False, highlight=False))
    return _CONSOLE[0]


class _LazyConsole:
    """Stands for :func:`rich_console` until it is first used."""

    def __getattr__(self, name: str) -> Any:
        return getattr(rich_console(), name)


console: Any = _LazyConsole()

#: The ``--max-pixels`` option of every command that reads an image file.
MAX_PIXELS_OPTION: Any = typer.Option(
    DEFAULT_MAX_PIXELS, "--max-pixels", callback=check_max_pixels,
    help="Refuse images with more pixels than this (read from the header, before "
         "decoding; the default, 50 million, is six 4K frames).")




def out_dir(path: Path) -> Path:
    """Create ``path`` (and parents), check that files can be written in it, return it.

    Raises:
        OutputError: one line naming ``--out`` and why it cannot be used (a file, an
            unwritable or special folder, an empty path).
    """
    return ensure_folder(path, "--out")


def out_file(path: Path, what: str = "--out") -> Path:
    """Check that the file ``path`` can be written (its folder is created), before any long
    work; return it.

    Raises:
        OutputError: one line naming ``--out`` and why (empty, a folder, an unwritable or
            special parent).

    Example:
        >>> import tempfile
        >>> out_file(Path(tempfile.mkdtemp()) / "sub" / "map.yaml").name
        'map.yaml'
    """
    if not str(path).strip() or path.name in ("", ".", ".."):
        raise OutputError(f"{what} {str(path)!r}: not a file name")
    ensure_folder(path.parent, what)
    if is_folder(path):
        raise OutputError(f"{what} {path}: is a folder; give a file name")
    return path


IMAGE_FORMATS = ("png", "jpg")


def save_steps(folder: Path, steps: dict[str, np.ndarray], fmt: str = "png") -> list[Path]:
    """Write each named step image as ``folder/NAME.png`` (or ``.jpg``, as the course saves
    them); returns the paths.

    Raises:
        InvalidParameterError: a format other than png or jpg.
    """
    if fmt not in IMAGE_FORMATS:
        from floorsight.errors import InvalidParameterError

        raise InvalidParameterError(f"--format {fmt!r}: allowed {', '.join(IMAGE_FORMATS)}")
    paths = []
    for name, image in steps.items():
        p = folder / f"{name}.{fmt}"
        write_image(p, image)
        paths.append(p)
    return paths


def resize_option(image: np.ndarray, text: str | None) -> np.ndarray:
    """The image resized to ``--resize WxH`` (area interpolation when shrinking, as the
    OpenCV unit's ``cv2.resize(img, (450, 350))``), or as it is when ``text`` is None.

    Raises:
        InvalidParameterError: not WxH, or smaller than 2x2.
    """
    if text is None:
        return image
    import cv2

    from floorsight.errors import InvalidParameterError
    from floorsight.vision.crop import parse_size

    w, h = parse_size(text)
    if w < 2 or h < 2:
        raise InvalidParameterError(f"--resize {text}: at least 2x2")
    shrink = w * h < image.shape[0] * image.shape[1]
    return cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA if shrink
                      else cv2.INTER_LINEAR)


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON on stdout (nothing else is printed with --json)."""
    print(json.dumps(data, indent=2, default=json_default))
