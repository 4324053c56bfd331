"""`tiltrotor demo`: the whole scenario with the three nodes as separate processes.

There is no ros2 launch on PyPI, so this is the launch file: it starts the
recorder, the advisor and the simulator (in that order, each its own
process, on a private ROS domain with localhost-only discovery), waits for
the simulator to finish the takeoff, stops the other two with SIGINT, and
reads the bag back with bag_analysis.py for the advisory timeline.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

NODES = ("recorder", "advisor", "simulator")


DOMAIN_IDS_VARIABLE = "TILTROTOR_DOMAIN_IDS"  # "LOW-HIGH": where a private domain is drawn (default 100-199)


def private_domain_ids() -> range:
    """The domain IDs a private domain is drawn from: TILTROTOR_DOMAIN_IDS ("LOW-HIGH", inclusive), else
    100-199.  Runs side by side (the test workers) give each its own slice, so that they never share one."""
    text = os.environ.get(DOMAIN_IDS_VARIABLE, "100-199")
    try:
        low, high = (int(part) for part in text.split("-"))
    except ValueError:
        low = high = -1
    if not 0 <= low <= high <= 232:
        raise ValueError(f"{DOMAIN_IDS_VARIABLE} = {text!r} is not valid: LOW-HIGH, 0 <= LOW <= HIGH <= 232")
    return range(low, high + 1)


def ros_environment(domain_id: int | None = None) -> dict:
    """This process's environment with DDS kept on this machine, on a private domain (drawn from
    ``private_domain_ids`` unless given)."""
    environment = dict(os.environ)
    environment["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    environment["ROS_DOMAIN_ID"] = str(domain_id if domain_id is not None else random.choice(private_domain_ids()))
    environment.setdefault("PYTHONUNBUFFERED", "1")
    return environment


def node_command(node: str, parameters: dict, params_file=None) -> list[str]:
    """The node's console script if it is on PATH beside this Python, else ``python -m``; ``params_file`` (a
    YAML such as config/advisor.yaml) first, the ``parameters`` over it."""
    script = Path(sys.executable).parent / f"{node}_node"
    command = [str(script)] if script.exists() else [sys.executable, "-m", f"tiltrotor_advisor.nodes.{node}"]
    arguments = ["--ros-args"] + (["--params-file", str(params_file)] if params_file else [])
    for name, value in parameters.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, (list, tuple)):
            value = "[" + ",".join(str(v) for v in value) + "]"
        arguments += ["-p", f"{name}:={value}"]
    return command + arguments


def stop(process: subprocess.Popen, timeout_s: float = 15.0) -> int:
    """SIGINT, then SIGTERM, then SIGKILL: the exit code."""
    for sent in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if process.poll() is not None:
            break
        process.send_signal(sent)
        try:
            process.wait(timeout=timeout_s if sent != signal.SIGKILL else None)
        except subprocess.TimeoutExpired:
            continue
    return process.wait()


def _wait_for_bag(recorder: subprocess.Popen, path: Path, log: Path, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        if recorder.poll() is not None:
            raise RuntimeError(f"recorder_node exited with code {recorder.returncode} before recording; see {log}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"recorder_node opened no bag within {timeout_s:g} s; see {log}")
        time.sleep(0.05)


def run_demo(failure_height_ft: float | None = 10.0, weight_lb: float = 14000.0, runway_available_ft: float = 1000.0,
             bag_folder: Path = Path("bags"), bag_name: str | None = None, log_folder: Path = Path("out/demo/logs"),
             real_time_factor: float = 1.0, domain_id: int | None = None, timeout_s: float = 1200.0,
             model_parameters: list[str] = (), failure_distance_ft: float | None = None,
             failure_time_s: float | None = None, simulator_overrides: dict | None = None,
             auth_key_file: str | None = None, lockstep: bool = False, cadence=None, progress=print) -> dict:
    """Run the scenario; returns {bag, exit_codes, logs, domain_id}.  Raises RuntimeError if a node fails.

    ``simulator_overrides``: parameters of the simulator node alone (the actual aircraft: weight_lb,
    acceleration_g, model_parameters, ...), the advisor keeping what it was configured with.  ``auth_key_file``:
    every node signs and verifies with that key (docs/security.md).  ``lockstep``: the simulator and the advisor
    on simulated time (/clock), each state advised before the next is flown: the same answers whatever the
    load (nodes/simulator.py, advisory/lockstep.py); ``cadence`` (advisory.lockstep.Cadence): when it uses the
    answers, else the advisor's default."""
    bag_name = bag_name or "demo_" + datetime.now(timezone.utc).strftime("%Y%m%d_%H%M%S")
    bag_folder, log_folder = Path(bag_folder), Path(log_folder)
    log_folder.mkdir(parents=True, exist_ok=True)
    environment = ros_environment(domain_id)
    failure = {} if failure_height_ft is None else {"failure_height_ft": float(failure_height_ft)}
    if failure_distance_ft is not None:  # instead of the height: anywhere along the takeoff, the ground roll too
        failure = {"failure_distance_ft": float(failure_distance_ft)}
    if failure_time_s is not None:
        failure = {"failure_time_s": float(failure_time_s)}
    model = {"model_parameters": list(model_parameters)} if model_parameters else {}
    parameters = {
        "recorder": {"bag_folder": str(bag_folder), "bag_name": bag_name},
        "advisor": {"weight_lb": float(weight_lb), "runway_available_ft": float(runway_available_ft),
                    "wait_for_subscribers": 2,  # the simulator and the recorder (which subscribes to topics as it
                                                # discovers them) hear the advisories from the first state on
                    **model},
        "simulator": {"weight_lb": float(weight_lb), "real_time_factor": float(real_time_factor), **failure,
                      "wait_for_subscribers": 2,  # the advisor and the recorder
                      "wait_for_plan_s": 900.0,  # a first start on a machine compiles the model and plans: ~1 min
                      **model, **(simulator_overrides or {})},
    }
    if lockstep:
        parameters["simulator"].update(lockstep=True)
        parameters["advisor"].update(lockstep=True, use_sim_time=True)
        if cadence is not None:
            parameters["advisor"].update(lockstep_cto_latency_s=cadence.cto_latency_s,
                                         lockstep_rto_latency_s=cadence.rto_latency_s,
                                         lockstep_replan_latency_s=cadence.replan_latency_s)
    if auth_key_file:
        for node in NODES:
            parameters[node]["auth_key_file"] = str(auth_key_file)
    processes, logs = {}, {}
    started = time.monotonic()

    def terminated(number, frame):  # SIGTERM to the demo: stop the nodes as for SIGINT
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, terminated)
    try:
        for node in NODES:
            logs[node] = log_folder / f"{node}.log"
            stream = logs[node].open("w")
            processes[node] = subprocess.Popen(node_command(node, parameters[node]), stdout=stream,
                                               stderr=subprocess.STDOUT, env=environment)
            progress(f"started {node}_node (pid {processes[node].pid}, ROS_DOMAIN_ID "
                     f"{environment['ROS_DOMAIN_ID']}), log {logs[node]}")
            if node == "recorder":  # its bag open before anything is published
                _wait_for_bag(processes[node], bag_folder / bag_name / f"{bag_name}_0.mcap", logs[node])
        simulator = processes["simulator"]
        while simulator.poll() is None:
            for node in ("recorder", "advisor"):
                if processes[node].poll() is not None:
                    raise RuntimeError(f"{node}_node exited with code {processes[node].returncode} during the "
                                       f"takeoff; see {logs[node]}")
            if time.monotonic() - started > timeout_s:
                raise RuntimeError(f"the takeoff did not finish within {timeout_s:g} s; see {logs['simulator']}")
            time.sleep(0.1)
        if simulator.returncode != 0:
            raise RuntimeError(f"simulator_node exited with code {simulator.returncode}; see {logs['simulator']}")
        # the advisor is stopped before the recorder, which then writes everything it has received
    finally:
        codes = {node: stop(process) for node, process in reversed(list(processes.items()))}
        signal.signal(signal.SIGTERM, previous)
    if codes.get("recorder") not in (0, None):
        raise RuntimeError(f"recorder_node exited with code {codes['recorder']}; see {logs['recorder']}")
    return {"bag": str(bag_folder / bag_name), "exit_codes": codes, "logs": {k: str(v) for k, v in logs.items()},
            "domain_id": int(environment["ROS_DOMAIN_ID"]), "wall_time_s": time.monotonic() - started}
