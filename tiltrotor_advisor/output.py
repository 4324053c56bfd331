"""Results as files: JSON (NaN and infinity as null) and writes that never leave a half-written file."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path


def _json_default(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def to_json(data) -> str:
    return json.dumps(finite_or_null(data), indent=2, default=_json_default)


def finite_or_null(data):
    """NaN and infinity become null: JSON has no such numbers."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: finite_or_null(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [finite_or_null(v) for v in data]
    return data


def write_atomically(path: Path, text: str) -> Path:
    """Write beside the target and rename, so an interrupted write never spoils an older file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    with os.fdopen(handle, "w") as stream:
        stream.write(text)
    os.replace(temporary, path)
    return path
