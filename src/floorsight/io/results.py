"""Writing result files safely: to a temporary file in the same folder, then renamed, so a
crash never leaves half a file.

Example:
    >>> import tempfile, os, json
    >>> p = os.path.join(tempfile.mkdtemp(), "m.json")
    >>> write_json(p, {"recall": 1.0})
    >>> json.load(open(p))
    {'recall': 1.0}
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


def json_default(x: Any) -> Any:
    """JSON for numpy scalars and arrays and paths (``json.dumps(default=...)``)."""
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (temporary file + rename)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically."""
    write_text_atomic(path, json.dumps(data, indent=2, default=json_default) + "\n")
