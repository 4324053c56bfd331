import os
import tempfile

import pytest

from tiltrotor_advisor.launch import DOMAIN_IDS_VARIABLE

from tiltrotor_advisor.model.dynamics import model
from tiltrotor_advisor.model.parameters import Parameters


def pytest_configure(config):
    """No test reads or writes decision plans in the home directory: the session gets a folder of its own
    (each test then one of its own, below).  The compiled model libraries stay shared: they are keyed by the
    source they were generated from."""
    os.environ["TILTROTOR_PLAN_CACHE_DIR"] = tempfile.mkdtemp(prefix="tiltrotor_test_plans_")
    _own_domains()


def _own_domains() -> None:
    """Under pytest-xdist (`make test` runs two workers) each worker draws its private DDS domains from its
    own slice of 100-199 (launch.private_domain_ids) and joins the slice's first itself, so that two tests running at
    once never share a domain."""
    worker, count = os.environ.get("PYTEST_XDIST_WORKER"), os.environ.get("PYTEST_XDIST_WORKER_COUNT")
    if not worker or not count:
        return
    index, count = int(worker.removeprefix("gw")), int(count)
    size = 100 // count
    low = 100 + index * size
    os.environ[DOMAIN_IDS_VARIABLE] = f"{low + 1}-{low + size - 1}"
    os.environ["ROS_DOMAIN_ID"] = str(low)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"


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
