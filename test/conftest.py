import pytest

from tiltrotor_advisor.dynamics import model
from tiltrotor_advisor.parameters import Parameters


@pytest.fixture(scope="session")
def xv15():
    return model()


@pytest.fixture
def params():
    return Parameters()
