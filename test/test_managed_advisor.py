"""The advisor as a managed node and its runtime parameters, over real DDS (issue 16): the lifecycle through
its standard services with transition events, a weight change on the ground that re-plans and one during
the roll that is refused, and the installed parameter files."""

import subprocess
import time
from pathlib import Path

import pytest
import yaml

import rclpy
from lifecycle_msgs.msg import Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState, GetState
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory

from tiltrotor_advisor.nodes.harness import Collector, private_environment, repeats_the_last, start_node, stop_process
from tiltrotor_advisor.nodes.qos import LATCHED, STREAM
from test_advisor_node import ground_state

ROOT = Path(__file__).resolve().parents[1]
ADVISORY, STATE = "/tiltrotor/advisory", "/tiltrotor/state"
NODE = "/tiltrotor_advisor"


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    environment = private_environment()
    rclpy.init()
    folder = tmp_path_factory.mktemp("managed")
    yield {**environment, "TILTROTOR_PLAN_CACHE_DIR": str(folder / "plans")}, folder
    rclpy.shutdown()


RESEND_S = 5.0  # an idempotent request unanswered this long is sent again (see ``call``)


def service_client(collector, service_type, name):
    """The collector's client of the service ``name``, made (and the service waited for) on first use."""
    clients = collector.__dict__.setdefault("service_clients", {})
    if name not in clients:
        clients[name] = collector.node.create_client(service_type, name)
        assert clients[name].wait_for_service(timeout_sec=30.0), f"no {name} service"
    return clients[name]


def call(collector, service_type, name, request, timeout_s=120.0, idempotent=True):
    """The service's response.  The client is made once per collector and name.  Fast DDS drops a response
    when the server has not yet discovered the client's response reader ("failed to send response (timeout):
    client will not receive response", rmw_fastrtps#706): likely for a new client on a busy machine.  So an
    idempotent request (a get, a parameter set) is sent again every RESEND_S; a lifecycle transition is not
    (a test makes that client early, so that it is discovered by the time of its first request)."""
    client = service_client(collector, service_type, name)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        future = client.call_async(request)
        resend_at = time.monotonic() + RESEND_S if idempotent else deadline
        while not future.done() and time.monotonic() < min(deadline, resend_at):
            time.sleep(0.01)
        if future.done():
            return future.result()
    raise AssertionError(f"{name} did not answer within {timeout_s:g} s")


def lifecycle_state(collector) -> str:
    return call(collector, GetState, f"{NODE}/get_state", GetState.Request()).current_state.label


def transition(collector, transition_id) -> bool:
    return call(collector, ChangeState, f"{NODE}/change_state",
                ChangeState.Request(transition=Transition(id=transition_id)), timeout_s=300.0,
                idempotent=False).success


def set_parameter(collector, name, value: float):
    request = SetParameters.Request(parameters=[Parameter(name=name, value=ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
    return call(collector, SetParameters, f"{NODE}/set_parameters", request).results[0]


def children(pid: int) -> list[str]:
    """The worker processes (multiprocessing spawn) of ``pid``: not its resource tracker, which stays."""
    done = subprocess.run(["ps", "-ww", "-o", "args=", "--ppid", str(pid)], capture_output=True, text=True)
    return [line for line in done.stdout.splitlines() if "spawn_main" in line]


def answer(collector, message) -> Advisory | None:
    """Publish a state; the advisory answering it, or None if none comes within 1 s."""
    n = len(collector.received(ADVISORY))
    collector.publish(STATE, message)
    try:
        return collector.wait_for(ADVISORY, lambda m: m.state_time_s == message.time_s
                                  and not repeats_the_last(m), after=n, timeout_s=1.0)
    except AssertionError:
        return None


def test_the_lifecycle_through_its_services(ros):
    environment, folder = ros
    log = folder / "managed.log"
    process = start_node("advisor", {"autostart": False, "stale_timeout_s": 5.0}, log, environment)
    collector = Collector("test_managed", {ADVISORY: (Advisory, STREAM),
                                           "/tiltrotor/reference/cto": (ReferenceTrajectory, LATCHED),
                                           f"{NODE}/transition_event": (TransitionEvent, 10)},
                          {STATE: (AircraftState, STREAM)})
    clock = [0.0]

    def state():
        clock[0] += 0.02
        return ground_state(0.0, 0.0, clock[0])

    try:
        service_client(collector, ChangeState, f"{NODE}/change_state")  # discovered while get_state is asked
        assert lifecycle_state(collector) == "unconfigured"
        assert answer(collector, state()) is None  # not configured: no advice
        assert transition(collector, Transition.TRANSITION_CONFIGURE)  # the plan: computed (or read) now
        assert lifecycle_state(collector) == "inactive"
        assert len(children(process.pid)) >= 3  # the planner and the two what-if processes
        assert answer(collector, state()) is None and not collector.received("/tiltrotor/reference/cto")
        assert transition(collector, Transition.TRANSITION_ACTIVATE)
        advised = collector.publish_until(STATE, state(), ADVISORY, lambda m: m.status == Advisory.STATUS_OK)
        assert advised.plan_status == Advisory.PLAN_PRECOMPUTED
        collector.wait_for("/tiltrotor/reference/cto", timeout_s=10.0)  # announced on activation

        n = len(collector.received(ADVISORY))
        assert transition(collector, Transition.TRANSITION_DEACTIVATE)
        last = collector.wait_for(ADVISORY, lambda m: m.status == Advisory.STATUS_INACTIVE, after=n, timeout_s=5.0)
        assert "deactivated" in last.status_detail
        assert answer(collector, state()) is None  # and then silence
        assert transition(collector, Transition.TRANSITION_ACTIVATE)
        assert answer(collector, state()).status == Advisory.STATUS_OK
        assert transition(collector, Transition.TRANSITION_DEACTIVATE)
        assert transition(collector, Transition.TRANSITION_CLEANUP)
        assert lifecycle_state(collector) == "unconfigured"
        deadline = time.monotonic() + 10.0
        while children(process.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not children(process.pid)  # the planner processes are gone
        assert transition(collector, Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
        assert process.wait(timeout=30) == 0  # finalized: the node exits
        events = [(e.start_state.label, e.goal_state.label)
                  for e in collector.received(f"{NODE}/transition_event")]
        for step in (("unconfigured", "configuring"), ("configuring", "inactive"), ("inactive", "activating"),
                     ("activating", "active"), ("active", "deactivating"), ("deactivating", "inactive"),
                     ("inactive", "cleaningup"), ("cleaningup", "unconfigured"), ("unconfigured", "shuttingdown"),
                     ("shuttingdown", "finalized")):
            assert step in events, (step, events)
    finally:
        collector.close()
        code = stop_process(process)
    assert code == 0, log.read_text()


def test_a_weight_change_re_plans_on_the_ground_and_is_refused_during_the_roll(ros):
    environment, folder = ros
    log = folder / "reconfigured.log"
    process = start_node("advisor", {"stale_timeout_s": 5.0}, log, environment)  # not about staleness
    collector = Collector("test_reconfigured", {ADVISORY: (Advisory, STREAM)}, {STATE: (AircraftState, STREAM)})
    clock = [0.0]

    def state(distance_ft=0.0, speed_kn=0.0):
        clock[0] += 0.02
        return ground_state(distance_ft, speed_kn, clock[0])

    try:
        before = collector.publish_until(STATE, state(), ADVISORY, lambda m: m.status == Advisory.STATUS_OK,
                                         timeout_s=300.0)
        assert before.weight_lb == 14000.0
        fixed = call(collector, SetParameters, f"{NODE}/set_parameters", SetParameters.Request(parameters=[
            Parameter(name="state_topic", value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                               string_value="/elsewhere"))])).results[0]
        assert not fixed.successful
        assert not set_parameter(collector, "weight_lb", 25000.0).successful  # outside its range

        result = set_parameter(collector, "weight_lb", 15000.0)
        assert result.successful, result.reason
        replanning = collector.publish_until(STATE, state(), ADVISORY,
                                             lambda m: m.plan_status == Advisory.PLAN_RECONFIGURING, timeout_s=5.0)
        assert replanning.status == Advisory.STATUS_INITIALISING and "weight_lb" in replanning.plan_detail
        after = collector.publish_until(STATE, state(), ADVISORY, lambda m: m.status == Advisory.STATUS_OK,
                                        timeout_s=300.0)
        assert after.weight_lb == 15000.0 and after.plan_status == Advisory.PLAN_PRECOMPUTED
        assert "15000 lb" in after.plan_detail
        assert after.field_length_required_ft > before.field_length_required_ft  # heavier: longer

        runway = set_parameter(collector, "runway_available_ft", 1200.0)  # the runway alone: no new plan
        assert runway.successful
        moved = collector.publish_until(STATE, state(), ADVISORY, lambda m: m.runway_available_ft == 1200.0)
        assert moved.status == Advisory.STATUS_OK and moved.plan_status == Advisory.PLAN_PRECOMPUTED

        rolling = answer(collector, state(40.0, 15.0))  # the takeoff roll has begun
        assert rolling.status == Advisory.STATUS_OK
        refused = set_parameter(collector, "weight_lb", 14000.0)
        assert not refused.successful and "takeoff roll has begun" in refused.reason
        still = answer(collector, state(45.0, 16.0))
        assert still.weight_lb == 15000.0 and still.status == Advisory.STATUS_OK
        got = call(collector, GetParameters, f"{NODE}/get_parameters", GetParameters.Request(names=["weight_lb"]))
        assert got.values[0].double_value == 15000.0
    finally:
        collector.close()
        code = stop_process(process)
    assert code == 0, log.read_text()


@pytest.mark.parametrize("node, name", [("advisor", "tiltrotor_advisor"), ("simulator", "tiltrotor_simulator")])
def test_the_parameter_files_are_every_parameter_at_its_default_and_load(ros, tmp_path, node, name):
    environment, _ = ros
    path = ROOT / "config" / f"{node}.yaml"
    document = yaml.safe_load(path.read_text())
    values = document[name]["ros__parameters"]
    # the file holds the defaults: the node built here without it declares the same values
    module = __import__(f"tiltrotor_advisor.nodes.{node}", fromlist=["_"])
    built = getattr(module, "AdvisorNode" if node == "advisor" else "SimulatorNode")()
    try:
        defaults = {key: built.get_parameter(key).value for key in values}
    finally:
        built.destroy_node()
    assert defaults == values
    # a copy with two values changed, given to the node with --params-file
    changed = {"weight_lb": 15000.0, "wind_kn": 5.0}
    copy = tmp_path / f"{node}.yaml"
    copy.write_text(yaml.safe_dump({name: {"ros__parameters": {**values, **changed}}}))
    parameters = {"autostart": False} if node == "advisor" else {"wait_for_plan_s": 3600.0, "exit_when_done": False}
    log = tmp_path / f"{node}.log"
    process = start_node(node, parameters, log, environment, params_file=copy)
    collector = Collector(f"test_params_{node}", {})
    try:
        listed = call(collector, ListParameters, f"/{name}/list_parameters", ListParameters.Request())
        declared = set(listed.result.names) - {"use_sim_time", "start_type_description_service"}
        assert declared == set(values), (declared ^ set(values))  # every parameter, nothing else
        names = sorted(values)
        got = call(collector, GetParameters, f"/{name}/get_parameters", GetParameters.Request(names=names))
        for key, value in zip(names, got.values):
            read = {ParameterType.PARAMETER_DOUBLE: value.double_value, ParameterType.PARAMETER_INTEGER:
                    value.integer_value, ParameterType.PARAMETER_BOOL: value.bool_value,
                    ParameterType.PARAMETER_STRING: value.string_value,
                    ParameterType.PARAMETER_STRING_ARRAY: list(value.string_array_value)}[value.type]
            expected = {**values, **changed, **parameters}[key]
            assert read == expected, key
    finally:
        collector.close()
        code = stop_process(process)
    assert code == 0, log.read_text()


def test_the_parameter_files_are_installed_with_the_package(tmp_path):
    """setup.py's data files (what `pip install .` and colcon install) put them in share/tiltrotor_advisor/config/."""
    import sys
    done = subprocess.run([sys.executable, "setup.py", "-q", "install_data", f"--install-dir={tmp_path}"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    for config in ("advisor.yaml", "simulator.yaml"):
        installed = tmp_path / "share" / "tiltrotor_advisor" / "config" / config
        assert installed.read_text() == (ROOT / "config" / config).read_text()
