"""Atomic file writes: the one helper every floorsight writer uses.

A write goes to a temporary file ``.NAME.PID.RANDOM.tmp`` in the destination's folder, is
flushed and fsynced, renamed over ``NAME`` with :func:`os.replace`, and the folder is fsynced.
A reader therefore sees either the previous complete file or the new complete one, even when
the writer is killed (``kill -9``) or the machine loses power mid-write. The new file gets
mode 0644 (or the mode of the file it replaces; ``mode=0o600`` for secrets). The temporary
file is removed when the write fails; temporaries left by killed runs (their process is
gone) are removed by the next write of the same file.

This module imports nothing of floorsight but its errors, so every layer may use it.

Example:
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "a.txt")
    >>> write_text_atomic(p, "hello\\n")
    >>> open(p).read(), oct(os.stat(p).st_mode & 0o777)
    ('hello\\n', '0o644')
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from floorsight.errors import OutputError

DEFAULT_MODE = 0o644


def _reason(err: OSError) -> str:
    return err.strerror or type(err).__name__


def is_folder(path: str | Path) -> bool:
    """Whether ``path`` is a folder; False where it cannot even be looked at (Python 3.11's
    ``Path.is_dir`` raises on a permission error).

    Example:
        >>> is_folder("/"), is_folder("/no/such/place")
        (True, False)
    """
    try:
        return Path(path).is_dir()
    except OSError:
        return False


def ensure_folder(path: str | Path, what: str = "output folder") -> Path:
    """Create the folder ``path`` (and parents) and check that files can be written in it.

    Raises:
        OutputError: one line naming the path and the reason (a file is in the way, no
            permission, a read-only or special file system, an empty path …).

    Example:
        >>> import tempfile, os
        >>> ensure_folder(os.path.join(tempfile.mkdtemp(), "a", "b")).is_dir()
        True
    """
    text = str(path)
    if not text.strip():
        raise OutputError(f"{what} {text!r}: is empty; give a folder path")
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except FileExistsError as err:
        raise OutputError(f"{what} {p}: is a file (or a file is in the way), not a folder"
                          ) from err
    except OSError as err:
        raise OutputError(f"{what} {p}: cannot create it ({_reason(err)})") from err
    if not is_folder(p):
        raise OutputError(f"{what} {p}: is not a folder")
    if not os.access(p, os.W_OK | os.X_OK):
        raise OutputError(f"{what} {p}: cannot write in it (permission denied)")
    return p


def _clean_stale(folder: Path, name: str) -> None:
    """Remove ``.NAME.PID.*.tmp`` files of processes that no longer run."""
    try:
        candidates = list(folder.glob(f".{name}.*.tmp"))
    except OSError:
        return
    for tmp in candidates:
        parts = tmp.name[len(name) + 2:].split(".")
        try:
            pid = int(parts[0])
        except (ValueError, IndexError):
            pid = -1
        if pid == os.getpid():
            continue
        if pid > 0:
            try:
                os.kill(pid, 0)
                continue            # still running: maybe writing right now
            except ProcessLookupError:
                pass
            except OSError:
                continue            # exists but is not ours
        tmp.unlink(missing_ok=True)


def _fsync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def check_not_an_input(output: str | Path, inputs: Sequence[str | Path], what: str) -> None:
    """Refuse an output that would overwrite an input (the same file, or a symlink to
    one) or that is a symlink at all (writing through it would change another file).

    Args:
        output: the output file.
        inputs: the files (or bag folders) the command reads.
        what: the option, for the message (``--mcap``).

    Raises:
        OutputError: the output is an input, lies inside an input folder, or is a symlink.

    Example:
        >>> import tempfile, os
        >>> d = tempfile.mkdtemp(); bag = os.path.join(d, "a.mcap"); open(bag, "w").close()
        >>> check_not_an_input(bag, [bag], "--mcap")
        Traceback (most recent call last):
        ...
        floorsight.errors.OutputError: --mcap ...a.mcap: that is an input of this command; ...
    """
    out = Path(output)
    if out.is_symlink():
        raise OutputError(f"{what} {out}: a symbolic link; give the file itself (writing "
                          "through a link would change another file)")
    target = out.resolve()
    for given in inputs:
        src = Path(given).resolve()
        if target == src or src in target.parents:
            raise OutputError(f"{what} {out}: that is an input of this command; nothing is "
                              "overwritten")


def write_bytes_atomic(path: str | Path, data: bytes, mode: int | None = None) -> None:
    """Write ``data`` to ``path`` atomically (temporary file, fsync, rename, fsync folder).

    Args:
        path: the file to write.
        data: its new content.
        mode: file mode; by default the mode of the file replaced, else 0644.

    Raises:
        OutputError: the folder cannot be created or the file cannot be written; the
            previous file, if any, is left as it was.

    Example:
        >>> import tempfile, os
        >>> p = os.path.join(tempfile.mkdtemp(), "b.bin")
        >>> write_bytes_atomic(p, b"\\x00\\x01")
        >>> open(p, "rb").read()
        b'\\x00\\x01'
    """
    p = Path(path)
    if not str(path).strip() or p.name in ("", ".", ".."):
        raise OutputError(f"output file {str(path)!r}: not a file name")
    folder = ensure_folder(p.parent)
    if is_folder(p):
        raise OutputError(f"output file {p}: is a folder")
    if mode is None:
        try:
            mode = p.stat().st_mode & 0o777
        except OSError:
            mode = DEFAULT_MODE
    _clean_stale(folder, p.name)
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{p.name}.{os.getpid()}.",
                                   suffix=".tmp")
    except OSError as err:
        raise OutputError(f"output file {p}: cannot write ({_reason(err)})") from err
    try:
        try:
            with os.fdopen(fd, "wb") as f:
                os.fchmod(f.fileno(), mode)
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, p)
        except OSError as err:
            raise OutputError(f"output file {p}: cannot write ({_reason(err)})") from err
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    _fsync_folder(folder)


def write_text_atomic(path: str | Path, text: str, mode: int | None = None) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`write_bytes_atomic`.

    Args:
        path: the file to write.
        text: its new content.
        mode: file mode; by default the mode of the file replaced, else 0644.

    Example:
        >>> import tempfile, os
        >>> p = os.path.join(tempfile.mkdtemp(), "c.txt")
        >>> write_text_atomic(p, "é")
        >>> open(p, encoding="utf-8").read()
        'é'
    """
    write_bytes_atomic(path, text.encode("utf-8"), mode)


def json_default(x: Any) -> Any:
    """JSON for numpy scalars and arrays and paths (``json.dumps(default=...)``).

    Example:
        >>> json.dumps({"p": Path("a")}, default=json_default)
        '{"p": "a"}'
    """
    if isinstance(x, Path):
        return str(x)
    if hasattr(x, "tolist") and hasattr(x, "dtype"):   # numpy scalar or array
        return x.tolist()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def write_json_atomic(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented JSON (numpy values allowed), atomically.

    Example:
        >>> import tempfile, os
        >>> p = os.path.join(tempfile.mkdtemp(), "d.json")
        >>> write_json_atomic(p, {"a": [1, 2]})
        >>> json.load(open(p))
        {'a': [1, 2]}
    """
    write_text_atomic(path, json.dumps(data, indent=2, default=json_default) + "\n")
