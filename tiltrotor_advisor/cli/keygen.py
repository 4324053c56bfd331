"""`tiltrotor keygen`: a new key for message authentication (docs/security.md)."""

from __future__ import annotations

import json
import stat

from .common import BadInput

NAME = "keygen"
HELP = "write a new random key (64 hex characters, mode 0600) for the nodes' auth_key_file; never overwrites"


def add_arguments(parser) -> None:
    parser.add_argument("file", metavar="FILE", help="the key file to create")
    parser.add_argument("--json", action="store_true", help="print the result as JSON (the key itself never)")


def main(args) -> int:
    from ..security.keys import load_key, write_key
    try:
        path = write_key(args.file)
    except FileExistsError:
        raise BadInput(f"{args.file} exists: not overwritten (a key in use must be replaced on purpose: remove "
                       "it first)") from None
    except OSError as error:
        raise BadInput(f"{args.file}: cannot be created ({error.strerror})") from None
    load_key(path)  # what the nodes will read: checked once here
    mode = f"{stat.S_IMODE(path.stat().st_mode):04o}"
    if args.json:
        print(json.dumps({"path": str(path), "mode": mode, "bytes": 32}))
    else:
        print(f"wrote a new 32-byte key to {path} (mode {mode}); give it to every node: "
              f"--ros-args -p auth_key_file:={path}")
    return 0
