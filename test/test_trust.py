"""Trust, over real DDS on loopback (issue 16): with a key the advisor believes only signed, new states and
signs what it publishes; hostile and broken input (forged, replayed, malformed, disordered, too frequent,
two publishers, 10,000 fuzzed states) gets a defined answer and never an OK; the key file is checked.

The MAC recipe is written here from docs/security.md (the bytes as received, their last 32 the mac, HMAC-SHA256
of the bytes with those zeroed), not imported.
"""

import hashlib
import hmac
import math
import os
import random
import stat
import time

import numpy as np
import pytest

import rclpy
from rclpy.serialization import serialize_message
from diagnostic_msgs.msg import DiagnosticArray
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory

import spec
from tiltrotor_advisor.nodes.harness import (Collector, advised, private_environment, repeats_the_last, start_node,
                                             stop_process)
from tiltrotor_advisor.nodes.qos import LATCHED, STREAM
from test_advisor_node import ground_state

TOPICS = {"/tiltrotor/advisory": (Advisory, STREAM), "/tiltrotor/reference/cto": (ReferenceTrajectory, LATCHED),
          "/tiltrotor/reference/rto": (ReferenceTrajectory, LATCHED),
          "/tiltrotor/reference/active": (ReferenceTrajectory, LATCHED), "/diagnostics": (DiagnosticArray, 10)}
RAW = ("/tiltrotor/advisory", "/tiltrotor/reference/cto", "/tiltrotor/reference/rto")  # also kept as received
STATE = "/tiltrotor/state"
ADVISORY = "/tiltrotor/advisory"


def verifies_by_the_recipe(key: bytes, data: bytes) -> bool:
    """docs/security.md: the last 32 bytes are HMAC-SHA256(key, the bytes with those 32 set to zero)."""
    return hmac.compare_digest(hmac.new(key, data[:-32] + bytes(32), hashlib.sha256).digest(), data[-32:])


def signed_by_the_recipe(key: bytes, message) -> bytes:
    """docs/security.md: serialize with mac zeroed, HMAC of those bytes into their last 32."""
    message.mac = np.zeros(32, dtype=np.uint8)
    data = serialize_message(message)
    return data[:-32] + hmac.new(key, data, hashlib.sha256).digest()


def write_key_file(path, key: bytes, mode: int = 0o600):
    path.write_text(key.hex() + "\n")
    os.chmod(path, mode)
    return path


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    environment = private_environment()
    rclpy.init()
    folder = tmp_path_factory.mktemp("trust")
    # one plan folder for the module's advisors (isolated from every other test's)
    environment = {**environment, "TILTROTOR_PLAN_CACHE_DIR": str(folder / "plans")}
    yield environment, folder
    rclpy.shutdown()


class Advisor:
    """An advisor process, a collector that publishes states (numbered; signed with ``key``) and a clock of
    state time that only goes forward."""

    def __init__(self, ros, name, key=None, **parameters):
        environment, folder = ros
        self.log = folder / f"{name}.log"
        self.key = key
        if key is not None:
            parameters["auth_key_file"] = str(write_key_file(folder / f"{name}.key", key))
        # staleness is test_advisor_node's and test_advisor_faults' subject: here a loaded machine must not turn
        # an answer STALE (the advisor more than stale_timeout_s behind its input)
        self.process = start_node("advisor", {"runway_available_ft": 1000.0, "stale_timeout_s": 5.0, **parameters},
                                  self.log, environment)
        self.collector = Collector(f"test_{name}", TOPICS, {STATE: (AircraftState, STREAM)}, key=key)
        self.raw = {topic: [] for topic in RAW}
        for topic in RAW:
            message_type, qos = TOPICS[topic]
            self.collector.node.create_subscription(message_type, topic, self.raw[topic].append, qos, raw=True)
        self.time_s = 10.0
        self.stamp = 0

    def state(self, distance_ft=100.0, speed_kn=25.0, dt=0.02):
        self.time_s += dt
        message = ground_state(distance_ft, speed_kn, self.time_s)
        return message

    def stamped(self, message):
        """A header stamp no other state of this test has: the advisory answering it is found by it."""
        self.stamp += 1
        message.header.stamp.sec, message.header.stamp.nanosec = 1_000_000 + self.stamp, 0
        return message

    def send(self, message, sign=True, data=None, timeout_s=10.0) -> Advisory:
        """Publish one state (or ``data``, its bytes, as given), return the advisory that answers it."""
        if data is None:
            self.stamped(message)
        n = len(self.collector.received(ADVISORY))
        stamp = message.header.stamp.sec
        self.sent = self.collector.publish(STATE, data if data is not None else message, sign=sign and data is None)
        return self.collector.wait_for(ADVISORY, lambda m: m.state_stamp.sec == stamp and not
                                       repeats_the_last(m), after=n, timeout_s=timeout_s)

    def wait_ready(self):
        deadline = time.monotonic() + 300.0
        while time.monotonic() < deadline:
            assert self.process.poll() is None, self.log.read_text()
            self.collector.publish(STATE, self.state(10.0, 5.0, dt=0.0))
            if any(m.status == Advisory.STATUS_OK for m in self.collector.received(ADVISORY)):
                return
            time.sleep(0.05)
        raise AssertionError("the advisor never became ready:\n" + self.log.read_text())

    def close(self) -> int:
        self.collector.close()
        return stop_process(self.process)


def wait_for_line(log, text: str, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while text not in log.read_text() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert text in log.read_text(), log.read_text()


def test_a_keyed_simulator_flies_and_follows_only_what_verifies(ros):
    """The simulator holds the brakes until it has the advisor's CTO and RTO and an OK advisory: forged ones
    (unsigned) do not count, genuine ones (signed) release it; a forged active reference is not flown."""
    environment, folder = ros
    key = bytes(range(100, 132))
    log = folder / "simulator.log"
    process = start_node("simulator", {"auth_key_file": str(write_key_file(folder / "simulator.key", key)),
                                       "wait_for_plan_s": 120.0, "exit_when_done": False}, log, environment)
    prefix = "/tiltrotor/reference"
    collector = Collector("test_sim", {STATE: (AircraftState, STREAM)},
                          {ADVISORY: (Advisory, STREAM), **{f"{prefix}/{name}": (ReferenceTrajectory, LATCHED)
                                                            for name in ("cto", "rto", "active")}}, key=key)
    raw = []
    collector.node.create_subscription(AircraftState, STATE, raw.append, STREAM, raw=True)
    try:
        deadline = time.monotonic() + 60.0
        while "simulator:" not in log.read_text() and time.monotonic() < deadline:
            time.sleep(0.1)
        deadline = time.monotonic() + 30.0  # every publisher here matched by the simulator's subscriptions
        while (time.monotonic() < deadline
               and not all(p.get_subscription_count() >= 1 for p in collector.publishers.values())):
            time.sleep(0.05)
        assert all(p.get_subscription_count() >= 1 for p in collector.publishers.values())
        for name in ("cto", "rto"):
            collector.publish(f"{prefix}/{name}", ReferenceTrajectory(kind=0 if name == "cto" else 1), sign=False)
        wait_for_line(log, "cto message ignored: bad_mac")
        wait_for_line(log, "rto message ignored: bad_mac")
        assert not collector.received(STATE)  # forged references: still waiting for the plan
        for name in ("cto", "rto"):
            collector.publish(f"{prefix}/{name}", ReferenceTrajectory(kind=0 if name == "cto" else 1))
        standing = collector.wait_for(STATE, timeout_s=10.0)  # genuine: at brake release, waiting for an answer
        assert standing.time_s == 0.0
        assert all(verifies_by_the_recipe(key, data) for data in raw)  # the states it publishes are signed
        forged = Advisory(status=Advisory.STATUS_OK, state_time_s=0.0)
        collector.publish(ADVISORY, forged, sign=False)
        wait_for_line(log, "advisory message ignored: bad_mac")
        time.sleep(0.5)  # states published meanwhile are still at brake release
        assert all(m.time_s == 0.0 for m in collector.received(STATE))  # a forged answer does not release it
        collector.publish(ADVISORY, Advisory(status=Advisory.STATUS_OK, state_time_s=0.0))
        rolling = collector.wait_for(STATE, lambda m: m.time_s > 0.5, timeout_s=10.0)
        assert rolling.distance_ft > 0.0
        collector.publish(f"{prefix}/active", ReferenceTrajectory(kind=0, active=True), sign=False)
        wait_for_line(log, "active message ignored: bad_mac")
        assert "active reference not flown" not in log.read_text()  # it never got as far as trying
    finally:
        collector.close()
        code = stop_process(process)
    assert code == 0, log.read_text()


# first: the keyed advisor of the tests below (one for the module) must not be a second advisor beside it
def test_broken_input_without_a_key_gets_its_defined_answer(ros):
    advisor = Advisor(ros, "plain")
    try:
        advisor.wait_ready()
        ok = advisor.send(advisor.state(100.0, 25.0))
        assert ok.status == Advisory.STATUS_OK and not ok.authenticated and bytes(ok.mac) == bytes(32)
        assert ok.state_publishers == 1

        def answer(message, sign=True):
            return advisor.send(message, sign=sign)

        back = advisor.state(101.0, 25.0, dt=-0.5)
        assert answer(back).input_issue == Advisory.INPUT_TIME_BACKWARDS
        advisor.time_s += 0.5
        jump = advisor.state(102.0, 25.0, dt=5.0)
        refused = answer(jump)
        assert refused.input_issue == Advisory.INPUT_TIME_JUMP and refused.status == Advisory.STATUS_INPUT_INVALID
        assert refused.action == ok.action and refused.rto_runway_required_ft == ok.rto_runway_required_ft
        assert answer(advisor.state(103.0, 25.0)).status == Advisory.STATUS_OK  # the stream goes on from the jump
        again = advisor.state(104.0, 25.0)
        assert answer(again).status == Advisory.STATUS_OK
        duplicate = advisor.send(again, data=advisor.sent)  # the same message (time and sequence) once more
        assert duplicate.input_issue == Advisory.INPUT_DUPLICATE and duplicate.status == Advisory.STATUS_INPUT_INVALID
        for field, value in (("phase", 9), ("engine_status", [0, 7])):
            message = advisor.state(105.0, 25.0)
            setattr(message, field, value)
            bad = answer(message)
            assert bad.input_issue == Advisory.INPUT_BAD_ENUM and field in bad.status_detail

        # ten times the rate (2 ms of state time apart): used at most every min_state_step_s (5 ms), each state
        # answered.  Published in windows of 25, each answered before the next, so that no state is lost in the
        # middleware's queues (depth 50) however slow a busy machine makes the advisor: that is not this test's
        # subject (bench/ros_latency.py measures the rate the advisor keeps up with).
        first, flooded = len(advisor.collector.received(ADVISORY)), set()
        for _ in range(20):
            for _ in range(25):
                message = advisor.stamped(advisor.state(106.0, 25.0, dt=0.002))
                flooded.add(message.header.stamp.sec)
                advisor.collector.publish(STATE, message)
                time.sleep(0.002)
            advisor.collector.wait_for(ADVISORY, lambda m: m.state_stamp.sec == 1_000_000 + advisor.stamp,
                                       after=first)
        flood = [m for m in advisor.collector.received(ADVISORY)[first:]
                 if m.state_stamp.sec in flooded and not repeats_the_last(m)]
        used = [m for m in flood if m.status == Advisory.STATUS_OK]
        assert len(flood) == 500
        assert all(m.input_issue in (Advisory.INPUT_NONE, Advisory.INPUT_TOO_FREQUENT) for m in flood)
        assert all(b.state_time_s - a.state_time_s >= 0.005 - 1e-9 for a, b in zip(used, used[1:]))
        assert 150 <= len(used) <= 180  # every third state of a 2 ms stream

        # a second publisher on the state topic: the advice is given, but never OK, and the endpoints are named
        intruder = Collector("test_intruder", {}, {STATE: (AircraftState, STREAM)})
        try:
            suspect = None
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline:
                suspect = answer(advisor.state(110.0, 26.0))
                if suspect.status != Advisory.STATUS_OK:
                    break
                time.sleep(0.05)
            assert suspect.status == Advisory.STATUS_INPUT_SUSPECT
            assert suspect.input_issue == Advisory.INPUT_MULTIPLE_PUBLISHERS and suspect.state_publishers == 2
            assert suspect.action in (Advisory.ACTION_REJECT, Advisory.ACTION_CONTINUE) and \
                math.isfinite(suspect.rto_runway_required_ft)
            named = advisor.collector.wait_for("/diagnostics", lambda m: any(
                kv.key == "state_publishers" and "test_intruder" in kv.value and "test_plain" in kv.value
                for kv in m.status[0].values), timeout_s=5.0)
            assert named.status[0].level != 0  # not OK while two publish
        finally:
            intruder.close()
        assert process_alive(advisor)
    finally:
        code = advisor.close()
    assert code == 0, advisor.log.read_text()


@pytest.fixture(scope="module")
def keyed(ros):
    key = bytes(range(32))
    advisor = Advisor(ros, "keyed", key=key)
    try:
        advisor.wait_ready()
    except BaseException:
        advisor.close()  # no advisor left behind
        raise
    yield advisor
    code = advisor.close()
    assert code == 0, advisor.log.read_text()


def failed_engine_state(advisor) -> AircraftState:
    message = advisor.state(300.0, 38.0)
    message.engine_status = [AircraftState.ENGINE_RUNNING, AircraftState.ENGINE_FAILED]
    message.phase = AircraftState.PHASE_PILOT_DELAY
    return message


def test_with_a_key_only_signed_new_states_are_believed_and_what_it_publishes_verifies(keyed):
    genuine = keyed.send(keyed.state(100.0, 25.0))
    assert genuine.status == Advisory.STATUS_OK and genuine.authenticated and genuine.input_issue == Advisory.INPUT_NONE
    assert genuine.action == Advisory.ACTION_REJECT and genuine.weight_lb == spec.NOMINAL_WEIGHT_LB
    time.sleep(0.2)
    advisories = list(keyed.raw[ADVISORY])
    assert advisories and all(verifies_by_the_recipe(keyed.key, data) for data in advisories)
    assert not any(verifies_by_the_recipe(bytes(32), data) for data in advisories)  # not by another key
    for topic in ("/tiltrotor/reference/cto", "/tiltrotor/reference/rto"):
        assert keyed.raw[topic] and all(verifies_by_the_recipe(keyed.key, data) for data in keyed.raw[topic])

    # a forged failure, unsigned: ignored (no re-plan, the action as it was), and said so
    forged = failed_engine_state(keyed)
    answer = keyed.send(forged, sign=False)
    assert answer.status == Advisory.STATUS_INPUT_REJECTED and answer.input_issue == Advisory.INPUT_BAD_MAC
    assert not answer.engine_failed and answer.action == genuine.action and answer.plan_status == \
        Advisory.PLAN_PRECOMPUTED
    assert "mac" in answer.status_detail and answer.states_rejected >= 1
    # signed by the recipe with another key: the same
    other = keyed.stamped(failed_engine_state(keyed))
    other.sequence = 10 ** 18
    answer = keyed.send(other, data=signed_by_the_recipe(bytes(32), other))
    assert answer.status == Advisory.STATUS_INPUT_REJECTED and answer.input_issue == Advisory.INPUT_BAD_MAC

    # a genuine signed state, then the same bytes again (a replay), then an older one: ignored
    first = keyed.state(120.0, 26.0)
    assert keyed.send(first).status == Advisory.STATUS_OK
    replay = keyed.send(first, data=keyed.sent)  # exactly the bytes that were signed and answered
    assert replay.status == Advisory.STATUS_INPUT_REJECTED and replay.input_issue == Advisory.INPUT_REPLAYED
    older = keyed.stamped(keyed.state(130.0, 26.5))
    older.sequence = first.sequence - 5
    answer = keyed.send(older, data=signed_by_the_recipe(keyed.key, older))  # genuine, but an old number
    assert answer.input_issue == Advisory.INPUT_OUT_OF_SEQUENCE and answer.status == Advisory.STATUS_INPUT_REJECTED
    # a state signed by the recipe, with a new number, is believed: the recipe is the advisor's
    recipe = keyed.stamped(keyed.state(135.0, 26.8))
    recipe.sequence = keyed.collector.signers[STATE].sequence.next()
    assert keyed.send(recipe, data=signed_by_the_recipe(keyed.key, recipe)).status == Advisory.STATUS_OK

    # nothing of that reached the re-planner: no active trajectory, and genuine states are answered OK
    time.sleep(1.0)
    assert not keyed.collector.received("/tiltrotor/reference/active")
    after = keyed.send(keyed.state(140.0, 27.0))
    assert after.status == Advisory.STATUS_OK and not after.engine_failed and after.authenticated


def _fuzzed(advisor, rng: random.Random):
    """(message, sign, bad): a state broken in one of many ways (bad True), or a genuine one (bad False)."""
    message = advisor.stamped(advisor.state(rng.uniform(0.0, 600.0), rng.uniform(0.0, 45.0), dt=0.02))
    kind = rng.randrange(9)
    if kind == 0:  # a genuine state
        return message, True, False
    if kind == 1:
        setattr(message, rng.choice(NUMBERS), rng.choice([math.nan, math.inf, -math.inf]))
    elif kind == 2:
        setattr(message, rng.choice(NUMBERS), rng.choice([1e300, -1e300, 1e12, -1e12]))
    elif kind == 3:  # negative where nothing real is
        name, value = rng.choice([("rotor_speed_rad_s", -61.0), ("height_ft", -500.0), ("thrust_lb", -5e4),
                                  ("airspeed_kn", -30.0), ("distance_ft", -1e5), ("time_s", -1.0)])
        setattr(message, name, value)
    elif kind == 4:
        message.phase = rng.randrange(8, 256)
    elif kind == 5:
        message.engine_status = [rng.randrange(2, 256), rng.randrange(0, 256)]
    elif kind == 6:  # random sequence and mac
        message.sequence = rng.randrange(2 ** 64)
        message.mac = np.frombuffer(rng.randbytes(32), dtype=np.uint8)
        return message, False, True
    elif kind == 7:  # unsigned, a failed engine claimed
        message.engine_status = [AircraftState.ENGINE_FAILED, AircraftState.ENGINE_RUNNING]
        return message, False, True
    else:  # signed, then one bit of a number, enum or the sequence altered in flight (time_s is at byte 24)
        data = bytearray(advisor.collector.signers[STATE].sign(message))
        data[rng.randrange(24, len(data) - 32)] ^= 1 << rng.randrange(8)
        return (message, bytes(data)), False, True
    return message, True, True


NUMBERS = ("w_ft_s", "u_ft_s", "pitch_deg", "pitch_rate_deg_s", "rotor_speed_rad_s", "height_ft", "distance_ft",
           "airspeed_kn", "thrust_lb", "stick_in", "nacelle_deg", "power_available_hp", "power_required_hp", "time_s")


def test_ten_thousand_fuzzed_states_each_answered_never_ok_when_bad(keyed):
    """10,000 states, most broken (NaN, inf, huge, negative, enums out of range, random sequences and MACs,
    altered after signing), in batches of 25: every one answered once, none broken answered OK, the
    advisor up, the genuine ones after a genuine one answered OK, and never a re-plan."""
    rng = random.Random(16)
    batch, sent, bad_stamps, genuine_stamps, previous_genuine = 25, 0, set(), set(), False
    answers = {}
    started = time.monotonic()
    while sent < 10_000:
        first = len(keyed.collector.received(ADVISORY))
        stamps = []
        for _ in range(batch):
            message, sign, bad = _fuzzed(keyed, rng)
            message, data = message if isinstance(message, tuple) else (message, message)
            keyed.collector.publish(STATE, data, sign=sign)
            stamps.append(message.header.stamp.sec)
            if bad:
                bad_stamps.add(message.header.stamp.sec)
            elif previous_genuine:
                genuine_stamps.add(message.header.stamp.sec)
            previous_genuine = not bad
            sent += 1
        wanted = set(stamps)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:
            got = {m.state_stamp.sec: m for m in keyed.collector.received(ADVISORY)[first:]
                   if m.state_stamp.sec in wanted and not repeats_the_last(m)}  # a stale one repeats
            if len(got) == len(wanted):
                break
            time.sleep(0.002)
        assert len(got) == len(wanted), f"{len(wanted) - len(got)} states of a batch not answered at {sent}"
        answers.update(got)
    elapsed = time.monotonic() - started
    assert keyed.process.poll() is None, keyed.log.read_text()
    counted = [m for m in keyed.collector.received(ADVISORY)
               if m.state_stamp.sec in answers and not repeats_the_last(m)]  # (a stale one repeats)
    assert len(counted) == len(answers) == 10_000  # each answered exactly once
    ok_for_bad = [s for s in bad_stamps if answers[s].status == Advisory.STATUS_OK]
    assert not ok_for_bad, f"{len(ok_for_bad)} broken states answered OK"
    assert all(answers[s].status in (Advisory.STATUS_INPUT_REJECTED, Advisory.STATUS_INPUT_INVALID)
               and answers[s].input_issue != Advisory.INPUT_NONE for s in bad_stamps)
    assert len(bad_stamps) > 8_000 and len(genuine_stamps) > 50
    assert all(advised(answers[s]) for s in genuine_stamps)
    assert not keyed.collector.received("/tiltrotor/reference/active")  # no forged failure was believed
    print(f"10,000 fuzzed states in {elapsed:.1f} s")

    # bytes that are no AircraftState at all: each answered, never OK, the advisor up (from 4 bytes, the CDR
    # header: an empty sample sent here was never delivered to the advisor's process, so nothing to answer)
    for size in [4, 5, 8, 23, 40, 100, 211, 212, 213, 500] + [rng.randrange(4, 400) for _ in range(40)]:
        data = rng.randbytes(size)
        if size >= 4 and rng.random() < 0.7:
            data = b"\x00\x01\x00\x00" + data[4:]  # a valid CDR little-endian header, garbage after it
        n = len([m for m in keyed.collector.received(ADVISORY) if not repeats_the_last(m)])
        keyed.collector.publish(STATE, data, sign=False)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:
            fresh = [m for m in keyed.collector.received(ADVISORY) if not repeats_the_last(m)][n:]
            if fresh:
                break
            time.sleep(0.002)
        assert len(fresh) == 1 and fresh[0].status != Advisory.STATUS_OK, size
        assert fresh[0].input_issue in (Advisory.INPUT_UNDECODABLE, Advisory.INPUT_BAD_MAC)
    assert keyed.process.poll() is None, keyed.log.read_text()


def process_alive(advisor) -> bool:
    return advisor.process.poll() is None


@pytest.mark.parametrize("node", ["advisor", "simulator", "recorder"])
def test_a_key_file_others_can_read_or_not_a_key_is_refused_with_exit_code_2(ros, tmp_path, node):
    environment, _ = ros
    for name, content, mode, fragment in (("open.key", bytes(range(32)).hex(), 0o644, "readable by group or others"),
                                          ("short.key", "abcd", 0o600, "64"),
                                          ("text.key", "z" * 64, 0o600, "hexadecimal")):
        path = tmp_path / name
        path.write_text(content)
        os.chmod(path, mode)
        log = tmp_path / f"{node}_{name}.log"
        process = start_node(node, {"auth_key_file": str(path)}, log, environment)
        assert process.wait(timeout=60) == 2
        text = log.read_text()
        assert fragment in text and str(path) in text and "Traceback" not in text
        assert stat.S_IMODE(path.stat().st_mode) == mode  # nothing changed the file


def test_keygen_writes_a_private_key_the_nodes_accept_and_never_overwrites(tmp_path):
    from tiltrotor_advisor.cli import main
    from tiltrotor_advisor.security.keys import load_key
    path = tmp_path / "auth.key"
    assert main(["keygen", str(path)]) == 0
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    text = path.read_text().strip()
    assert len(text) == 64 and int(text, 16) >= 0 and len(load_key(path)) == 32
    assert main(["keygen", str(path)]) == 2 and path.read_text().strip() == text  # kept
    other = tmp_path / "other.key"
    assert main(["keygen", str(other)]) == 0 and other.read_text() != path.read_text()
