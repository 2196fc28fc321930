"""Turn plain YAML data into typed, validated dataclasses.

Every field of a config dataclass may carry ``metadata`` with ``min``/``max`` (inclusive bounds,
applied to numbers and to every element of a list of numbers), ``length`` (exact list length) and
``choices``. Errors name the dotted key that is wrong, so a user can find it in the YAML file.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from typing import TYPE_CHECKING, Any, TypeVar, get_args, get_origin, get_type_hints

from policies.config_fields import bounded  # noqa: F401 - re-exported for the service's configs

if TYPE_CHECKING:  # typeshed's protocol for "any dataclass"; it does not exist at run time
    from _typeshed import DataclassInstance

T = TypeVar("T", bound="DataclassInstance")


class ConfigError(ValueError):
    """A config file or value is invalid; the message names the offending key."""


def build(cls: type[T], data: Any, key: str = "") -> T:
    """Build dataclass ``cls`` from a mapping, rejecting unknown keys, wrong types and bad ranges."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"config key '{key or '<root>'}' must be a mapping, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        where = f"{key}." if key else ""
        raise ConfigError(f"config key '{where}{unknown[0]}' is unknown (known keys: {', '.join(sorted(fields))})")
    hints = get_type_hints(cls)
    values = {}
    for name, field in fields.items():
        dotted = f"{key}.{name}" if key else name
        if name in data:
            values[name] = _convert(hints[name], data[name], dotted, field.metadata)
    try:
        return cls(**values)
    except TypeError as error:  # a required field was left out
        raise ConfigError(f"config section '{key or '<root>'}': {error}") from None


def _convert(hint: Any, value: Any, key: str, meta: typing.Mapping[str, Any]) -> Any:
    origin = get_origin(hint)
    if dataclasses.is_dataclass(hint):
        # A type hint is a class, never a dataclass instance, so the narrowing to the class is safe.
        return build(typing.cast("type[DataclassInstance]", hint), value, key)
    if origin in (typing.Union, types.UnionType):
        options = get_args(hint)
        if value is None and type(None) in options:
            return None
        inner = [o for o in options if o is not type(None)]
        return _convert(inner[0], value, key, meta)
    if origin is typing.Literal:
        if value not in get_args(hint):
            raise ConfigError(f"config key '{key}' must be one of {list(get_args(hint))}, got {value!r}")
        return value
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"config key '{key}' must be a list, got {type(value).__name__}")
        if meta.get("length") is not None and len(value) != meta["length"]:
            raise ConfigError(f"config key '{key}' must have {meta['length']} elements, got {len(value)}")
        element = get_args(hint)[0] if get_args(hint) else Any
        items = [_convert(element, v, f"{key}[{i}]", meta) for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"config key '{key}' must be a mapping, got {type(value).__name__}")
        _, value_type = get_args(hint)
        return {str(k): _convert(value_type, v, f"{key}.{k}", {}) for k, v in value.items()}
    if hint is Any:
        return value
    return _scalar(hint, value, key, meta)


def _scalar(hint: type, value: Any, key: str, meta: typing.Mapping[str, Any]) -> Any:
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"config key '{key}' must be true or false, got {value!r}")
        return value
    if hint in (int, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"config key '{key}' must be a number, got {value!r}")
        if hint is int and not float(value).is_integer():
            raise ConfigError(f"config key '{key}' must be an integer, got {value!r}")
        value = hint(value)
        if not math.isfinite(value):
            raise ConfigError(f"config key '{key}' must be finite, got {value!r}")
        low, high = meta.get("min"), meta.get("max")
        if (low is not None and value < low) or (high is not None and value > high):
            raise ConfigError(f"config key '{key}' = {value} is out of range [{low}, {high}]")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"config key '{key}' must be a string, got {value!r}")
        if meta.get("choices") and value not in meta["choices"]:
            raise ConfigError(f"config key '{key}' must be one of {list(meta['choices'])}, got {value!r}")
        return value
    raise ConfigError(f"config key '{key}' has an unsupported type {hint}")
