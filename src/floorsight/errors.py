"""The exceptions floorsight raises for user mistakes and bad data.

Every error a user can cause derives from :class:`FloorsightError`; the CLI turns these into
one readable line and exit status 2, never a traceback.

Example:
    >>> try:
    ...     raise InvalidParameterError("--crop 900x400: larger than the 640x480 image")
    ... except FloorsightError as err:
    ...     print(err)
    --crop 900x400: larger than the 640x480 image
"""


class FloorsightError(Exception):
    """Base class of every error floorsight raises on purpose."""


class InvalidImageError(FloorsightError, ValueError):
    """An image has the wrong shape, channel count, dtype or size for an operation."""


class InvalidParameterError(FloorsightError, ValueError):
    """A parameter is out of its allowed range or malformed."""


class ImageReadError(FloorsightError, OSError):
    """An image file is missing, unreadable, or not an image."""


class ConfigError(FloorsightError, ValueError):
    """A configuration file (YAML) is missing, malformed, or holds a bad value."""


class TransformLookupError(FloorsightError, LookupError):
    """A transform is not known at the asked time stamp (or the frames are not connected)."""


class BagError(FloorsightError, ValueError):
    """A recording is missing, unreadable, or lacks the topics a command needs."""


class CalibrationError(FloorsightError, ValueError):
    """Calibration data do not allow a calibration (too few views, board not found …)."""


class LabelError(FloorsightError, ValueError):
    """A label file (YOLO text, COCO JSON) is missing or malformed."""


class ModelError(FloorsightError, ValueError):
    """A learned model file is missing, unreadable, or not the kind of model asked for."""


class OutputError(FloorsightError, OSError):
    """An output file or folder cannot be created or written (``--out`` and the like)."""


def brief(value: object, limit: int = 80) -> str:
    """A short ``repr`` of ``value`` for an error message: bounded work and length, however
    large the value (a 2 GB string or a list of a million items prints a few dozen
    characters).

    Example:
        >>> brief("x" * 10**6)[:12], len(brief("x" * 10**6)) <= 80
        ("'xxxxxxxxxxx", True)
        >>> brief(list(range(100)))
        '[0, 1, 2, 3, 4, 5, ...]'
    """
    import reprlib

    r = reprlib.Repr()
    r.maxstring = r.maxother = limit
    r.maxlist = r.maxtuple = r.maxdict = r.maxset = 6
    r.maxlevel = 3
    text = r.repr(value)
    return text if len(text) <= limit else text[:limit - 1] + "…"
