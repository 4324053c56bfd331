"""The decision plan's disk cache (advisory/plan_store.py): a file of arrays and JSON that cannot execute,
checked by its sha256, and anything else at its name ignored with one warning and computed over.

One plan is computed for the module, over a planted pickle (the end-to-end case); the other tests replay
that computation's decision curve instead of solving again, so compute_plan still runs its whole path:
the verdict on the file, the plan built from the curve, the file written."""

import json
import logging
import pickle
import random
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from tiltrotor_advisor.advisory import plan as plan_module
from tiltrotor_advisor.advisory.plan import PLAN_FORMAT, compute_plan, load_plan, plan_key, plan_path, save_plan
from tiltrotor_advisor.advisory.plan_store import PLAN_KIND, content_digest, write_plan_file
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure

LOGGER = "tiltrotor_advisor.plan"


class Planted:
    """Unpickled, it creates ``marker``: what a planted pickle could do, harmlessly."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return open, (self.marker, "w")


class Records(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.records = []

    def emit(self, record):
        self.records.append(record)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """The plan computed in a folder where a pickle that would create a marker file lies at the plan's file
    name and at the old one; the decision curve recorded for the other tests to replay."""
    folder = tmp_path_factory.mktemp("plan_cache")
    key = plan_key(Parameters(), TakeoffProcedure(), "off")
    path, marker = plan_path(folder, key), folder / "planted_pickle_ran"
    for planted in (path, folder / f"plan_{key}.pkl"):
        planted.write_bytes(pickle.dumps(Planted(marker)))
    curves, records, logger = [], Records(), logging.getLogger(LOGGER)

    def recorded(*args, **kwargs):
        curves.append(original(*args, **kwargs))
        return curves[-1]

    original = plan_module.decision_curve
    logger.addHandler(records)
    try:
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(plan_module, "decision_curve", recorded)
            plan = compute_plan(Parameters(), cache_folder=folder)
    finally:
        logger.removeHandler(records)
    return SimpleNamespace(plan=plan, folder=folder, key=key, path=path, marker=marker, curve=curves[0],
                           records=records.records)


def assert_same_plan(loaded, computed, same_time=True):
    """Equal as the advisor uses it: decision, every failure point, trajectories and warm starts to the bit."""
    assert loaded.decision == computed.decision
    assert (loaded.key, loaded.governor, loaded.params, loaded.procedure) == \
        (computed.key, computed.governor, computed.params, computed.procedure)
    assert not same_time or loaded.compute_time_s == computed.compute_time_s
    assert len(loaded.failures) == len(computed.failures) > 10
    for mine, theirs in zip(loaded.failures, computed.failures):
        assert (mine.phase, mine.distance_ft, mine.height_ft, mine.speed_kn, mine.time_s) == \
            (theirs.phase, theirs.distance_ft, theirs.height_ft, theirs.speed_kn, theirs.time_s)
        for problem in ("cto", "rto"):
            a, b = mine.solution(problem), theirs.solution(problem)
            assert (a.problem, a.status, a.runway_ft, a.solver_status) == \
                (b.problem, b.status, b.runway_ft, b.solver_status)
            assert (a.trajectory is None) == (b.trajectory is None)
            if b.trajectory is not None:
                assert a.trajectory == b.trajectory and a.trajectory.names == b.trajectory.names
                assert a.trajectory.time_s.tobytes() == b.trajectory.time_s.tobytes()
                assert all(a.trajectory[n].tobytes() == b.trajectory[n].tobytes() for n in b.trajectory.names)
            assert (a.warm is None) == (b.warm is None)
            if b.warm is not None:
                assert a.warm.keys() == b.warm.keys()
                for name, value in b.warm.items():
                    assert type(a.warm[name]) is type(value)
                    assert (a.warm[name].dtype, a.warm[name].shape) == (value.dtype, value.shape)
                    assert a.warm[name].tobytes() == value.tobytes()


def warnings_of(caplog):
    return [r for r in caplog.records if r.name == LOGGER]


def assert_ignored(path, key, caplog, verdict):
    """load_plan refuses the file with one WARNING naming it and the verdict."""
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        assert load_plan(path, key) is None
    records = warnings_of(caplog)
    assert len(records) == 1, [r.getMessage() for r in records]
    assert records[0].levelno == logging.WARNING
    assert str(path) in records[0].getMessage() and verdict in records[0].getMessage(), records[0].getMessage()
    return records[0].getMessage()


def assert_recomputed_over(cache, folder, caplog, monkeypatch, verdict):
    """compute_plan ignores the file (one warning), computes the plan (the recorded curve replayed) and
    leaves a valid file of it."""
    path = plan_path(folder, cache.key)
    monkeypatch.setattr(plan_module, "decision_curve", lambda *args, **kwargs: cache.curve)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        again = compute_plan(Parameters(), cache_folder=folder)
    messages = [r.getMessage() for r in warnings_of(caplog)]
    assert len(messages) == 1 and str(path) in messages[0] and verdict in messages[0], messages
    assert not again.from_cache
    assert_same_plan(again, cache.plan, same_time=False)
    monkeypatch.setattr(plan_module, "decision_curve", refuse_to_solve)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        reread = compute_plan(Parameters(), cache_folder=folder)
    assert reread.from_cache and not warnings_of(caplog)
    assert_same_plan(reread, again)


def refuse_to_solve(*args, **kwargs):
    raise AssertionError("the plan was computed although a valid file was there")


def members_of(path):
    with np.load(path, allow_pickle=False) as stored:
        return {name: stored[name] for name in stored.files}


def write_members(path, members):
    with path.open("wb") as stream:
        np.savez(stream, **members)


@pytest.fixture
def valid(cache, tmp_path):
    """A folder of its own with the plan's valid file: (folder, path)."""
    path = plan_path(tmp_path, cache.key)
    save_plan(cache.plan, path)
    return tmp_path, path


def test_a_planted_pickle_is_never_run_and_the_plan_is_computed_over_it(cache, tmp_path):
    # the payload is real: unpickled, it creates its marker
    pickle.loads(pickle.dumps(Planted(tmp_path / "ran")))
    assert (tmp_path / "ran").exists()
    assert not cache.marker.exists()
    assert not cache.plan.from_cache
    messages = [r.getMessage() for r in cache.records if r.levelno == logging.WARNING]
    assert len(messages) == 1 and str(cache.path) in messages[0] and "damaged" in messages[0], messages
    assert cache.path.read_bytes()[:2] == b"PK"  # overwritten with a plan file
    assert load_plan(cache.path, cache.key) is not None
    assert (cache.folder / f"plan_{cache.key}.pkl").exists()  # the old name is never opened, nor removed


def test_a_pickle_at_the_plan_name_is_refused_unread(cache, tmp_path, caplog):
    path, marker = plan_path(tmp_path, cache.key), tmp_path / "planted_pickle_ran"
    path.write_bytes(pickle.dumps(Planted(marker)))
    assert "damaged" in assert_ignored(path, cache.key, caplog, "pickled")
    assert not marker.exists()


def test_the_loaded_plan_is_the_computed_one(cache, monkeypatch, caplog):
    monkeypatch.setattr(plan_module, "decision_curve", refuse_to_solve)
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        again = compute_plan(Parameters(), cache_folder=cache.folder)
    assert again.from_cache and not warnings_of(caplog)
    assert_same_plan(again, cache.plan)
    assert again.tdp == cache.plan.tdp and again.summary()["failures"] == cache.plan.summary()["failures"]
    index, warm = again.nearest_warm_start("cto", 300.0)
    assert index == cache.plan.nearest_warm_start("cto", 300.0)[0] and warm["x"].flags.writeable
    assert [p.name for p in cache.folder.iterdir() if p.suffix == ".tmp"] == []  # the write left no temporary


def test_the_file_holds_arrays_and_json_with_its_digest(cache, valid):
    _, path = valid
    members = members_of(path)
    assert set(members) >= {"document", "sha256", "p0"}
    assert all(not m.dtype.hasobject for m in members.values())
    document = json.loads(members["document"].tobytes())
    assert (document["kind"], document["format"], document["key"]) == (PLAN_KIND, PLAN_FORMAT, cache.key)
    packed = {name: value for name, value in members.items() if name.startswith("p")}
    assert str(members["sha256"]) == content_digest(members["document"].tobytes(), packed)


@pytest.mark.parametrize("where", ["json", "array"])
def test_a_tampered_file_is_refused_and_computed_over(cache, valid, where, caplog, monkeypatch):
    folder, path = valid
    members = members_of(path)
    if where == "json":  # one runway 1 ft longer
        document = json.loads(members["document"].tobytes())
        solved = next(f["cto"] for f in document["content"]["failures"] if f["cto"]["runway_ft"] is not None)
        solved["runway_ft"] += 1.0
        members["document"] = np.frombuffer(json.dumps(document).encode(), dtype=np.uint8)
    else:  # one float of the packed arrays, the last bit
        numbers = members["p0"].copy()
        numbers[len(numbers) // 2] = np.nextafter(numbers[len(numbers) // 2], np.inf)
        members["p0"] = numbers
    write_members(path, members)
    assert_ignored(path, cache.key, caplog, "tampered")
    assert_recomputed_over(cache, folder, caplog, monkeypatch, "tampered")


@pytest.mark.parametrize("damage", ["truncated", "random", "empty"])
def test_a_damaged_file_is_ignored_and_computed_over(cache, valid, damage, caplog, monkeypatch):
    folder, path = valid
    whole = path.read_bytes()
    path.write_bytes({"truncated": whole[:len(whole) // 2], "random": random.Random(16).randbytes(4096),
                      "empty": b""}[damage])
    assert_ignored(path, cache.key, caplog, "damaged")
    assert_recomputed_over(cache, folder, caplog, monkeypatch, "damaged")


def test_a_plan_of_another_key_is_foreign(cache, valid, caplog, monkeypatch):
    folder, path = valid
    other = replace(cache.plan, key="0123456789abcdef0123")
    save_plan(other, plan_path(folder, other.key))
    plan_path(folder, other.key).replace(path)  # a valid file of another key under this key's name
    assert "0123456789abcdef0123" in assert_ignored(path, cache.key, caplog, "foreign")
    assert_recomputed_over(cache, folder, caplog, monkeypatch, "foreign")


@pytest.mark.parametrize("content", ["other npz", "npy", "other kind"])
def test_a_file_not_ours_is_foreign(cache, tmp_path, content, caplog):
    path = plan_path(tmp_path, cache.key)
    if content == "other npz":
        write_members(path, {"x": np.arange(3.0)})
    elif content == "npy":
        with path.open("wb") as stream:
            np.save(stream, np.arange(3.0))
    else:
        document = json.dumps({"kind": "something else", "format": PLAN_FORMAT, "key": cache.key}).encode()
        write_members(path, {"document": np.frombuffer(document, dtype=np.uint8), "sha256": np.array("0" * 64)})
    assert_ignored(path, cache.key, caplog, "foreign")


def test_a_file_of_an_older_format_is_stale(cache, valid, caplog, monkeypatch):
    folder, path = valid
    write_plan_file(path, cache.plan, PLAN_FORMAT - 1)
    assert f"format {PLAN_FORMAT - 1}" in assert_ignored(path, cache.key, caplog, "stale")
    assert_recomputed_over(cache, folder, caplog, monkeypatch, "stale")


def test_a_file_whose_digest_matches_but_holds_no_plan_is_damaged(cache, tmp_path, caplog):
    """Only someone who wrote the digest themselves gets this far: still no plan from it, and nothing run."""
    path = plan_path(tmp_path, cache.key)
    document = json.dumps({"kind": PLAN_KIND, "format": PLAN_FORMAT, "key": cache.key,
                           "content": {"failures": "none"}}).encode()
    write_members(path, {"document": np.frombuffer(document, dtype=np.uint8),
                         "sha256": np.array(content_digest(document, {}))})
    assert_ignored(path, cache.key, caplog, "do not make a plan")


def test_the_file_refuses_what_it_could_not_give_back(cache, tmp_path):
    for wrong in ({"tuple": (1.0, 2.0)}, {"$array": 1}, {"objects": np.array([None, 1])}, {1: "one"}):
        plan = replace(cache.plan, decision=wrong)
        with pytest.raises(TypeError):
            save_plan(plan, plan_path(tmp_path, cache.key))
    assert list(tmp_path.iterdir()) == []  # no half file, no temporary


def test_the_key_names_the_format(monkeypatch):
    before = plan_key(Parameters(), TakeoffProcedure(), "off")
    monkeypatch.setattr(plan_module, "PLAN_FORMAT", PLAN_FORMAT + 1)
    assert plan_key(Parameters(), TakeoffProcedure(), "off") != before
