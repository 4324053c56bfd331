"""The shared key: a file of 64 hexadecimal characters (32 bytes), readable by its owner alone.

As ssh refuses a private key that group or others can read, a key file with any of the mode bits 0o077 set
is refused: a key that others can read authenticates nothing.  ``write_key`` creates a new one from
``secrets`` with mode 0600 and never overwrites a file.
"""

from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path

KEY_BYTES = 32
KEY_HEX_CHARACTERS = 2 * KEY_BYTES


class KeyFileError(ValueError):
    """A key file that cannot be used: the message names the file and what is wrong."""


def load_key(path) -> bytes:
    """The 32-byte key in ``path`` (surrounding whitespace allowed); KeyFileError if missing, readable by
    group or others, or not 64 hexadecimal characters."""
    path = Path(path)
    try:
        mode = path.stat().st_mode
    except OSError as error:
        raise KeyFileError(f"auth_key_file {path}: cannot be read ({error.strerror})") from None
    if not stat.S_ISREG(mode):
        raise KeyFileError(f"auth_key_file {path}: not a regular file")
    if mode & 0o077:
        raise KeyFileError(f"auth_key_file {path} is readable by group or others (mode {stat.S_IMODE(mode):04o}); "
                           f"a key must be private to its owner: chmod 600 {path}")
    try:
        text = path.read_text(encoding="ascii").strip()
    except (OSError, UnicodeDecodeError) as error:
        raise KeyFileError(f"auth_key_file {path}: cannot be read as text ({error})") from None
    if len(text) != KEY_HEX_CHARACTERS:
        raise KeyFileError(f"auth_key_file {path}: holds {len(text)} characters, a key is {KEY_HEX_CHARACTERS} "
                           "hexadecimal characters (tiltrotor keygen FILE writes one)")
    try:
        return bytes.fromhex(text)
    except ValueError:
        raise KeyFileError(f"auth_key_file {path}: not hexadecimal (0-9, a-f); tiltrotor keygen FILE writes "
                           "a key") from None


def write_key(path) -> Path:
    """A new random key in ``path``, created with mode 0600 (FileExistsError if the file exists)."""
    path = Path(path)
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w", encoding="ascii") as stream:
        os.fchmod(stream.fileno(), 0o600)  # whatever the umask
        stream.write(secrets.token_hex(KEY_BYTES) + "\n")
    return path
