import os
import tempfile

import pytest

from tiltrotor_advisor.model.dynamics import model
from tiltrotor_advisor.model.parameters import Parameters


def pytest_configure(config):
    """No test reads or writes decision plans in the home directory: the session gets a folder of its own
    (each test then one of its own, below).  The compiled model libraries stay shared: they are keyed by the
    source they were generated from."""
    os.environ["TILTROTOR_PLAN_CACHE_DIR"] = tempfile.mkdtemp(prefix="tiltrotor_test_plans_")


@pytest.fixture(autouse=True)
def own_plan_cache(tmp_path, monkeypatch):
    """Every test plans into its own folder (node processes it starts inherit the environment)."""
    monkeypatch.setenv("TILTROTOR_PLAN_CACHE_DIR", str(tmp_path / "plans"))


@pytest.fixture(scope="session")
def xv15():
    return model()


@pytest.fixture
def params():
    return Parameters()
