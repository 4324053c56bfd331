"""The message authentication's rules without ROS (security/authentication.py, security/keys.py): the mac is the
HMAC-SHA256 of the bytes with their last 32 zeroed (computed here with hashlib by the recipe of
docs/security.md, not by the package), any altered byte fails, a sequence at or below the last accepted is
refused, and a key file is private, 64 hex characters, never overwritten."""

import hashlib
import hmac
import os
import time

import pytest

from tiltrotor_advisor.security.authentication import (ACCEPTED, BAD_MAC, MAC_BYTES, OUT_OF_SEQUENCE, REPLAYED,
                                                       SequenceCheck, SequenceCounter, Verifier, authentic,
                                                       first_sequence, mac_of, verifies)
from tiltrotor_advisor.security.keys import KEY_HEX_CHARACTERS, KeyFileError, load_key, write_key

KEY = bytes(range(32))


def signed(body: bytes, key: bytes = KEY) -> bytes:
    """The recipe: the body, then the HMAC-SHA256 of the body followed by 32 zero bytes."""
    return body + hmac.new(key, body + bytes(32), hashlib.sha256).digest()


def test_the_mac_is_hmac_sha256_of_the_bytes_with_the_mac_zeroed():
    body = b"\x00\x01\x00\x00" + bytes(range(200))
    data = signed(body)
    assert MAC_BYTES == 32 and mac_of(KEY, b"abc") == hmac.new(KEY, b"abc", hashlib.sha256).digest()
    assert authentic(KEY, data)
    assert not authentic(bytes(32), data)  # another key
    for position in (0, 3, 100, len(body) - 1, len(body), len(data) - 1):  # any byte, the mac's too
        altered = bytearray(data)
        altered[position] ^= 0x01
        assert not authentic(KEY, bytes(altered)), position
    assert not authentic(KEY, data[:MAC_BYTES]) and not authentic(KEY, b"")  # no body, nothing
    assert authentic(KEY, signed(b"x"))  # one byte of body is enough
    assert not authentic(KEY, mac_of(KEY, bytes(32)))  # a bare mac of nothing is no message
    assert verifies(KEY, b"abc", mac_of(KEY, b"abc")) and not verifies(KEY, b"abc", mac_of(KEY, b"abc")[:31])


def test_the_sequence_refuses_a_replay_and_an_older_number_and_counts_the_missed():
    check = SequenceCheck()
    assert check.check(10) == ACCEPTED
    check.accept(10)
    assert check.check(10) == REPLAYED and check.check(9) == OUT_OF_SEQUENCE and check.check(11) == ACCEPTED
    check.accept(14)
    assert check.missed == 3 and check.last == 14
    check.accept(15)
    assert check.missed == 3
    check.accept(15)  # accept records what it is given: the same number again misses nothing
    assert check.missed == 3


def test_a_verifier_takes_a_genuine_new_message_once():
    verifier = Verifier(KEY)
    data = signed(b"state")
    assert verifier.check_and_accept(data, 5) == ACCEPTED
    assert verifier.check_and_accept(data, 5) == REPLAYED
    assert verifier.check_and_accept(data, 4) == OUT_OF_SEQUENCE
    assert verifier.check_and_accept(signed(b"state", bytes(32)), 6) == BAD_MAC
    assert verifier.sequence.last == 5  # a forged message takes no number
    assert verifier.check(data, 7) == ACCEPTED and verifier.sequence.last == 5  # check alone takes none either
    verifier.accept(7)
    assert verifier.sequence.last == 7 and verifier.sequence.missed == 1


def test_a_publisher_counts_up_from_its_start_time_in_microseconds():
    before = time.time_ns() // 1000
    counter = SequenceCounter()
    first = counter.next()
    assert before <= first <= time.time_ns() // 1000 and counter.next() == first + 1 and counter.next() == first + 2
    assert before <= first_sequence() <= time.time_ns() // 1000


def test_a_key_file_is_private_64_hex_characters_and_never_overwritten(tmp_path):
    path = write_key(tmp_path / "auth.key")
    assert os.stat(path).st_mode & 0o777 == 0o600
    key = load_key(path)
    assert len(key) == 32 and path.read_text().strip() == key.hex()
    assert len(path.read_text().strip()) == KEY_HEX_CHARACTERS == 64
    with pytest.raises(FileExistsError):
        write_key(path)
    assert load_key(path) == key  # untouched
    other = write_key(tmp_path / "other.key")
    assert load_key(other) != key  # random
    spaced = tmp_path / "spaced.key"
    spaced.write_text(f"\n  {key.hex()}  \n")
    spaced.chmod(0o600)
    assert load_key(spaced) == key

    def refused(text=None, mode=0o600, name="bad.key"):
        bad = tmp_path / name
        if text is not None:
            bad.write_text(text)
            bad.chmod(mode)
        with pytest.raises(KeyFileError) as error:
            load_key(bad)
        assert str(bad) in str(error.value)
        return str(error.value)

    assert "readable by group or others" in refused(key.hex(), 0o640, "group.key")
    assert "readable by group or others" in refused(key.hex(), 0o604, "others.key")
    assert "readable by group or others" in refused(key.hex(), 0o601, "others_x.key")  # any of the bits 0o077
    assert "readable by group or others" in refused(key.hex(), 0o610, "group_x.key")
    latin = tmp_path / "latin.key"
    latin.write_bytes(key.hex()[:-1].encode() + b"\xe9")
    latin.chmod(0o600)
    with pytest.raises(KeyFileError, match="cannot be read as text"):
        load_key(latin)
    assert "holds 63 characters" in refused(key.hex()[:-1], name="short.key")
    assert "not hexadecimal" in refused("g" * 64, name="nothex.key")
    assert "cannot be read" in refused(name="missing.key")
    assert "not a regular file" in str(pytest.raises(KeyFileError, load_key, tmp_path).value)
