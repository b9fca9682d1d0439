"""Reading a garbage-pipeline parameter file (YAML with ``floor:``, ``thesis:`` and ``map:``
sections), validated key by key.

Example:
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "params.yaml")
    >>> _ = open(p, "w").write("floor:\\n  bright_contrast: 35\\n")
    >>> load_garbage_params(p).floor.bright_contrast
    35
"""

from __future__ import annotations

from pathlib import Path

from floorsight.pipeline.params import GarbageParams, garbage_params_from_dict
from floorsight.safe_yaml import read_yaml_mapping


def pipeline_params(path: str | Path | None, model: str | Path | None = None
                    ) -> GarbageParams | None:
    """The parameters of ``--params`` (None: the defaults) with ``--model`` as the learned
    pipeline's model when given; None when neither is given.

    Raises:
        ConfigError: see :func:`load_garbage_params`.
    """
    from dataclasses import replace

    p = load_garbage_params(path) if path is not None else None
    if model is None:
        return p
    base = p if p is not None else GarbageParams()
    return replace(base, learned=replace(base.learned, model=str(model)))


def load_garbage_params(path: str | Path) -> GarbageParams:
    """The parameters in a YAML file; keys not given keep their defaults.

    Raises:
        ConfigError: an unreadable file, an unknown section or key, or a bad value (the
            message names the file, the key and what is allowed).
    """
    doc = read_yaml_mapping(path, "parameter file",
                            "a mapping with sections floor, thesis, learned and/or map")
    return garbage_params_from_dict(doc, str(path))


def parse_flag(value: object, name: str) -> bool:
    """A yes/no parameter as ROS gives it: a bool, or the strings true/false (any case),
    1/0, yes/no, on/off.

    Raises:
        ConfigError: anything else, naming the parameter.

    Example:
        >>> parse_flag("False", "check_mount"), parse_flag(True, "use_map")
        (False, True)
    """
    from floorsight.errors import ConfigError

    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("true", "1", "yes", "on"):
        return True
    if text in ("false", "0", "no", "off"):
        return False
    raise ConfigError(f"{name} = {value!r}: allowed true or false")
