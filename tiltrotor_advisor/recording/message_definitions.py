"""The message definitions a bag stores, read as rosbag2 records them, without ROS: from the installed
``share/<pkg>/msg/<Type>.msg`` and ``<Type>.json`` files (found through the ament index or this Python's prefix)."""

import json
import sys
from dataclasses import dataclass
from pathlib import Path

from .errors import BagError

# .msg field types that are not messages (rosbag2 lists the same, with wstring added here)
PRIMITIVE_TYPES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
})


@dataclass(frozen=True)
class MessageDefinition:
    type_name: str  # pkg/msg/Type
    text: str  # the ros2msg "complete message definition": the type's .msg, then every nested type's
    type_hash: str  # RIHS01_..., "" when the installed package has no type description
    encoding: str = "ros2msg"


def _split_type_name(type_name):
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise BagError(f"not a message type name: {type_name!r} (expected pkg/msg/Type)")


def _share_directories(package):
    """Where `package` may be installed: the ament index first, then this interpreter's prefix."""
    try:
        from ament_index_python.packages import get_package_share_directory

        yield Path(get_package_share_directory(package))
    except (ImportError, LookupError, OSError):  # not indexed, or AMENT_PREFIX_PATH unset (a plain venv)
        pass
    yield Path(sys.prefix) / "share" / package


def _interface_file(package, type_, suffix):
    for share in _share_directories(package):
        path = share / "msg" / f"{type_}{suffix}"
        if path.is_file():
            return path
    raise BagError(f"no definition of {package}/msg/{type_} installed (looked for share/{package}/msg/{type_}{suffix} "
                   f"in the ament index and in this Python's prefix)")


def _field_types(msg_text, package):
    """The message types of a .msg text's fields, named as written (a bare name is in `package`)."""
    types = set()
    for line in msg_text.splitlines():
        words = line.split("#", 1)[0].split()
        if len(words) < 2:
            continue
        base = words[0].split("[", 1)[0].split("<=", 1)[0]
        if base in PRIMITIVE_TYPES:
            continue
        types.add(base if "/" in base else f"{package}/{base}")
    return types


def find_message_definition(type_name):
    """The schema text and type hash of an installed message type, as rosbag2 records them."""
    package, type_ = _split_type_name(type_name)
    seen = set()

    def with_nested_types(package, type_):
        text = _interface_file(package, type_, ".msg").read_bytes().decode()
        for nested in sorted(_field_types(text, package)):  # rosbag2: sorted, depth-first, each once
            if nested not in seen:
                seen.add(nested)
                text += "\n" + "=" * 80 + "\n" + f"MSG: {nested}\n" + with_nested_types(*_split_type_name(nested))
        return text

    full_text = with_nested_types(package, type_)
    description = json.loads(_interface_file(package, type_, ".json").read_text())
    hashes = {entry["type_name"]: entry["hash_string"] for entry in description.get("type_hashes", [])}
    return MessageDefinition(f"{package}/msg/{type_}", full_text, hashes.get(f"{package}/msg/{type_}", ""))
