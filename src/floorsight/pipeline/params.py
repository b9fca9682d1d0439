"""Every threshold of the garbage pipeline in one validated value: the ``floor``,
``thesis`` and ``learned`` segmentation parameters and the garbage map's fusion parameters.

A mapping (from a YAML file, ROS private parameters or a test) becomes :class:`GarbageParams`
with one clear message per bad key: the source, the key, the value and what is allowed.

Example:
    >>> p = garbage_params_from_dict({"floor": {"bright_contrast": 30}, "map": {"gate_m": 0.2}})
    >>> p.floor.bright_contrast, p.map.gate_m, p.floor.dark_contrast
    (30, 0.2, 22)
    >>> garbage_params_from_dict({"floor": {"bright_contarst": 3}}, "a.yaml")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    floorsight.errors.ConfigError: a.yaml: unknown key 'floor.bright_contarst'; allowed: ...
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, TypeVar

from floorsight.errors import ConfigError
from floorsight.mapping.garbage_map import MapParams
from floorsight.vision.garbage import FloorParams, ThesisParams
from floorsight.vision.learned import LearnedParams

P = TypeVar("P")

SECTIONS = ("floor", "thesis", "learned", "map")


@dataclass(frozen=True)
class GarbageParams:
    """The parameters of one garbage pipeline run: segmentation and fusion."""

    floor: FloorParams = field(default_factory=FloorParams)
    thesis: ThesisParams = field(default_factory=ThesisParams)
    map: MapParams = field(default_factory=MapParams)
    learned: LearnedParams = field(default_factory=LearnedParams)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The parameters as a plain mapping (what a params YAML file holds)."""
        return {s: dataclasses.asdict(getattr(self, s)) for s in SECTIONS}


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _coerce(source: str, key: str, value: Any, default: Any) -> Any:
    """``value`` as the type of ``default``, finite, or a ConfigError naming the key."""
    def bad(allowed: str) -> ConfigError:
        return ConfigError(f"{source}: {key} = {_short(value)}: {allowed}")

    if dataclasses.is_dataclass(default) and not isinstance(default, type):
        return params_from_dict(type(default), value, source, key + ".", default)
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise bad("must be true or false")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise bad("must be a whole number")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad("must be a number")
        if not math.isfinite(value):
            raise bad("must be a finite number")
        return float(value)
    if isinstance(default, str):
        if value is None:
            return ""
        if not isinstance(value, str):
            raise bad("must be a string (a path)")
        return value
    if isinstance(default, tuple):
        if not isinstance(value, list | tuple) or len(value) != len(default):
            raise bad(f"must be a list of {len(default)} numbers")
        return tuple(_coerce(source, f"{key}[{i}]", v, d)
                     for i, (v, d) in enumerate(zip(value, default, strict=True)))
    return value


def params_from_dict(cls: type[P], values: Mapping[str, Any], source: str = "parameters",
                     prefix: str = "", base: P | None = None) -> P:
    """A parameter dataclass from a mapping: unknown keys, wrong types, NaN/inf and values
    the dataclass's own checks refuse each give one :class:`ConfigError`.

    Args:
        cls: the dataclass (e.g. :class:`~floorsight.vision.garbage.FloorParams`).
        values: key -> value; keys not given keep their defaults (or ``base``'s values).
        source: where the values came from (a file name), for the message.
        prefix: the section's name, for the message (``floor.``).
        base: values to start from instead of the defaults.

    Returns:
        The validated dataclass.

    Raises:
        ConfigError: naming ``source``, the key, the value and what is allowed.
    """
    if not isinstance(values, Mapping):
        raise ConfigError(f"{source}: '{prefix.rstrip('.') or 'parameters'}' must be a mapping")
    start = base if base is not None else cls()
    known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
    changes: dict[str, Any] = {}
    for key, value in values.items():
        if key not in known:
            raise ConfigError(f"{source}: unknown key '{prefix}{key}'; allowed: "
                              f"{', '.join(sorted(known))}")
        changes[key] = _coerce(source, prefix + key, value, getattr(start, key))
    try:
        return replace(start, **changes)  # type: ignore[type-var]
    except ValueError as err:
        raise ConfigError(f"{source}: {prefix}{err}") from err


def garbage_params_from_dict(values: Mapping[str, Any], source: str = "parameters",
                             base: GarbageParams | None = None) -> GarbageParams:
    """:class:`GarbageParams` from ``{"floor": {...}, "thesis": {...}, "learned": {...},
    "map": {...}}``.

    Missing sections and keys keep the values of ``base``.

    Args:
        values: mapping of section name to a mapping of parameter values (or None).
        source: name of the data (a file path) for error messages.
        base: parameters to start from; None uses the defaults.

    Returns:
        The parameters, ``base`` overridden by ``values``.

    Raises:
        ConfigError: not a mapping, an unknown section or key, or a bad value (one message
            each).
    """
    if not isinstance(values, Mapping):
        raise ConfigError(f"{source}: expected a mapping with sections {', '.join(SECTIONS)}")
    for key in values:
        if key not in SECTIONS:
            raise ConfigError(f"{source}: unknown section '{key}'; allowed: "
                              f"{', '.join(SECTIONS)}")
    b = base if base is not None else GarbageParams()
    return GarbageParams(
        params_from_dict(FloorParams, values.get("floor", {}) or {}, source, "floor.",
                         b.floor),
        params_from_dict(ThesisParams, values.get("thesis", {}) or {}, source, "thesis.",
                         b.thesis),
        params_from_dict(MapParams, values.get("map", {}) or {}, source, "map.", b.map),
        params_from_dict(LearnedParams, values.get("learned", {}) or {}, source, "learned.",
                         b.learned),
    )
