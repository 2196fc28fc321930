"""Dataclass fields that carry validation metadata (bounds, length, choices).

Shared by the policies' configs and the daemon's; ``service.config_schema.build`` reads the metadata
when it turns YAML into these dataclasses. Kept here so the policies need nothing from the service.
"""

from __future__ import annotations

import dataclasses
from typing import Any


def bounded(default: Any = dataclasses.MISSING, *, min: float | None = None, max: float | None = None,
            length: int | None = None, choices: tuple | None = None, default_factory: Any = dataclasses.MISSING) -> Any:
    """A dataclass field with ``min``/``max`` (inclusive, also per list element), ``length`` and ``choices``."""
    metadata = {"min": min, "max": max, "length": length, "choices": choices}
    if default_factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)
