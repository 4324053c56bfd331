"""The decision plan's file on disk: numbers and text only, so that reading one cannot run anything.

The plan cache used to be a pickle, and loading a pickle runs whatever it contains: a file planted in the
cache folder would have run as the advisor.  A plan file is now a numpy ``.npz`` read with
``allow_pickle=False`` (a zip of ``.npy`` arrays: no object arrays, no code):

* ``document``: the UTF-8 bytes of one JSON object: ``kind``, ``format``, ``key`` and ``content``, the plan
  as JSON (dataclasses as objects of their fields) in which each array stands as a reference
  ``[member, offset, shape]`` into the packed arrays: ``{"$array": ref}`` (an ndarray), ``{"$scalar": ref}``
  (a numpy scalar) and ``{"$trajectory": {"array": ref, "columns": [...]}}`` (time_s and the columns as the
  rows of one 2-D array);
* ``p0``, ``p1``, ...: the arrays, flat and end to end, one member for each dtype, as they were (dtype, shape
  and every bit: a warm start must restart IPOPT where it stopped, and a loaded plan equal the computed one).
  A member for each of a plan's 170 arrays took 44 ms to read, most of it in the zip and .npy headers; packed,
  the whole plan reads in 9 ms;
* ``sha256``: the hex digest of the document and the packed arrays (``content_digest``).

The digest finds a file damaged or edited since it was written; it is no signature (whoever can write the
cache can write a digest too), which is why the format itself must not be able to execute.  ``read_plan_file``
says in a PlanFileError why a file is not the plan asked for, and its caller computes the plan again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from ..model.trajectory import Trajectory

PLAN_KIND = "tiltrotor_advisor decision plan"
_MARKERS = ("$array", "$scalar", "$trajectory")


class PlanFileError(ValueError):
    """A file that is not the plan asked for; the message says how (damaged, foreign, stale, tampered)."""


def content_digest(document: bytes, packed: dict) -> str:
    """sha256 over the document and the packed arrays p0, p1, ... in order, each with its dtype and shape, so
    that no change to a number, a name or a layout keeps the digest."""
    digest = hashlib.sha256(b"document %d\n" % len(document))
    digest.update(document)
    for index in range(len(packed)):
        array = np.ascontiguousarray(packed[f"p{index}"])
        digest.update(f"p{index} {array.dtype.str} {array.shape} {array.nbytes}\n".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


class _Packer:
    """The arrays of one file laid end to end, one flat array per dtype; ``add`` gives the reference."""

    def __init__(self):
        self.parts: dict = {}  # dtype.str -> [member name, size so far, flat arrays]

    def add(self, array: np.ndarray) -> list:
        name, size, parts = self.parts.setdefault(array.dtype.str, [f"p{len(self.parts)}", 0, []])
        parts.append(np.ravel(array))
        self.parts[array.dtype.str][1] = size + array.size
        return [name, size, list(array.shape)]

    def members(self) -> dict:
        return {name: np.concatenate(parts) for name, _, parts in self.parts.values()}


def _unpacked(reference, packed: dict) -> np.ndarray:
    """The array of a reference [member, offset, shape], a copy of its own as the array written was."""
    name, offset, shape = reference
    member, count = packed[name], math.prod(shape)
    if not (isinstance(offset, int) and member.ndim == 1 and 0 <= offset <= offset + count <= member.size):
        raise ValueError(f"reference {reference!r} lies outside member {name} of shape {member.shape}")
    return member[offset:offset + count].reshape(shape).copy()


def _encode(value, packer: _Packer):
    """JSON for ``value``, its arrays added to ``packer``.  Anything else is refused (TypeError): the file
    holds nothing it could not give back as it was."""
    if value is None or isinstance(value, (bool, int, float, str)) and not isinstance(value, np.generic):
        return value
    if isinstance(value, (np.ndarray, np.generic)):
        array = np.asarray(value)
        if array.dtype.hasobject or array.dtype.kind not in "biufcSU":
            raise TypeError(f"a plan file holds numeric or text arrays only, not dtype {array.dtype}")
        return {"$array" if isinstance(value, np.ndarray) else "$scalar": packer.add(array)}
    if isinstance(value, Trajectory):
        rows = np.array([value.time_s, *(value[name] for name in value.names)])
        return {"$trajectory": {"array": packer.add(rows), "columns": list(value.names)}}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _encode(getattr(value, f.name), packer) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        wrong = [key for key in value if not isinstance(key, str) or key.startswith("$")]
        if wrong:
            raise TypeError(f"a plan file's keys are text not starting with $: {wrong!r}")
        return {key: _encode(item, packer) for key, item in value.items()}
    if isinstance(value, list):  # not tuples: JSON would give them back as lists
        return [_encode(item, packer) for item in value]
    raise TypeError(f"a plan file cannot hold a {type(value).__name__}")


def _decode(value, packed: dict):
    """The inverse of ``_encode``: dataclasses come back as dicts of their fields (the caller rebuilds them)."""
    if isinstance(value, list):
        return [_decode(item, packed) for item in value]
    if not isinstance(value, dict):
        return value
    if len(value) == 1 and next(iter(value)) in _MARKERS:
        (marker, reference), = value.items()
        if marker == "$trajectory":
            rows, names = _unpacked(reference["array"], packed), reference["columns"]
            if rows.ndim != 2 or len(rows) != len(names) + 1:
                raise ValueError(f"a trajectory of shape {rows.shape} for {len(names)} columns")
            return Trajectory(rows[0], dict(zip(names, rows[1:])))
        array = _unpacked(reference, packed)
        return array if marker == "$array" else array[()]
    return {key: _decode(item, packed) for key, item in value.items()}


def write_plan_file(path: Path, plan, plan_format: int) -> None:
    """Write ``plan`` (a DecisionPlan) to ``path``: through a temporary file beside it and a rename, so that a
    reader, or a writer of the same plan in another process, never sees half a file."""
    packer = _Packer()
    content = _encode(plan, packer)
    document = json.dumps({"kind": PLAN_KIND, "format": plan_format, "key": plan.key, "content": content},
                          separators=(",", ":")).encode()
    members = packer.members()
    digest = content_digest(document, members)
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(descriptor, "wb") as stream:  # a file, not a name: savez adds no suffix
            np.savez(stream, document=np.frombuffer(document, dtype=np.uint8), sha256=np.array(digest), **members)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def read_plan_file(path: Path, key: str, plan_format: int) -> dict:
    """The content of the plan file at ``path`` (the DecisionPlan's fields, dataclasses as dicts), if it is
    the plan of ``key`` in ``plan_format``, whole and unchanged since written; else PlanFileError.

    Whatever fails in reading an untrusted file is a verdict on the file, not an error of the advisor: the
    file is ignored and the plan computed again."""
    try:
        loaded = np.load(path, allow_pickle=False)  # a pickle, or an object array in it: ValueError
    except Exception as error:
        raise PlanFileError(f"damaged: not a readable .npz ({type(error).__name__}: {error})") from None
    if not isinstance(loaded, np.lib.npyio.NpzFile):
        raise PlanFileError("foreign: a single .npy array, not a plan file")
    try:
        with loaded:
            members = {name: loaded[name] for name in loaded.files}
    except Exception as error:
        raise PlanFileError(f"damaged: a member does not read ({type(error).__name__}: {error})") from None
    document, digest = members.pop("document", None), members.pop("sha256", None)
    if document is None or digest is None:
        raise PlanFileError(f"foreign: no plan document in it (members: {', '.join(sorted(members)) or 'none'})")
    try:
        header = json.loads(document.tobytes())
        kind, found_format, found_key = header["kind"], header["format"], header["key"]
    except Exception as error:
        raise PlanFileError(f"damaged: its document is not a plan header ({type(error).__name__}: {error})") \
            from None
    if kind != PLAN_KIND:
        raise PlanFileError(f"foreign: of kind {kind!r}, not a plan file")
    if found_format != plan_format:
        raise PlanFileError(f"stale: plan format {found_format!r}, this version reads {plan_format}")
    if (set(members) != {f"p{index}" for index in range(len(members))} or digest.shape != ()
            or str(digest) != content_digest(document.tobytes(), members)):
        raise PlanFileError("tampered: its content does not match its sha256")
    if found_key != key:
        raise PlanFileError(f"foreign: the plan of key {found_key!r}")
    try:
        return _decode(header["content"], members)
    except Exception as error:
        raise PlanFileError(f"damaged: its content does not read ({type(error).__name__}: {error})") from None
