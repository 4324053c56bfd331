"""Mutation testing with cosmic-ray (the model and optimal-control core; the advisory's safety logic and the
message authentication): how many mutants the tests kill.

Run: make mutation                  (all groups, two at a time; hours: see docs/testing.md)
     .venv/bin/python bench/mutation.py [--groups model optimal rule] [--jobs 2] [--out bench/mutation_results.json]

Each group mutates some modules and runs a fast subset of the tests against every mutant, each in a fresh
interpreter (so no cache built by the unmutated code survives into a mutant's run) with TILTROTOR_COMPILE=0
(CasADi's interpreter: a compile per mutant would take longer than its tests), except the groups that mutate
no model source, which load the compiled model built once (``_environment``).  The mutants are made in a
clone of the committed tree (uncommitted changes are not tested), never in this checkout.  The operators
are cosmic-ray's, one replacement per arithmetic operator and comparison (OPERATORS_LEFT_OUT says which
and why); a line marked `# pragma: no mutate` is left alone (none is today).  Prints the score per module and writes every
survivor, with its diff, to --out; docs/testing.md explains each survivor or names the test that kills it.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
PYTEST = "python -m pytest -x -q -p no:cacheprovider"
GROUPS = {
    "model": {
        "modules": ["model/dynamics.py", "model/rotor.py", "model/aerodynamics.py", "model/trim.py"],
        "tests": ["test/test_reference_answers.py::test_the_answers_are_unchanged[equations_of_motion]",
                  "test/test_reference_answers.py::test_the_answers_are_unchanged[trim]",
                  "test/test_reference_answers.py::test_the_answers_are_unchanged[procedure]",
                  "test/test_dynamics.py", "test/test_rotor.py", "test/test_aerodynamics.py", "test/test_trim.py",
                  "test/test_power_breakdown.py", "test/test_takeoff.py",
                  "test/test_reference_answers.py::test_the_answers_are_unchanged[power_curve]",
                  "test/test_reference_answers.py::test_the_nominal_takeoffs_are_unchanged"],
        "timeout_s": 300.0,
    },
    "optimal": {
        "modules": ["optimal/transcription.py", "optimal/problems.py", "takeoff/rules.py"],
        "tests": ["test/test_problems.py", "test/test_decision_rule.py",
                  "test/test_reference_answers.py::test_the_nominal_takeoffs_are_unchanged",
                  "test/test_optimal_takeoff.py",
                  "test/test_reference_answers.py::test_the_decision_rule_gives_the_reference_decision_from_the_"
                  "reference_curve",
                  "test/test_reference_answers.py::test_the_answers_are_unchanged[optimal]"],
        "timeout_s": 600.0,
    },
    "rule": {
        "modules": ["optimal/decision_rule.py"],
        "tests": ["test/test_reference_answers.py::test_the_decision_rule_gives_the_reference_decision_from_the_"
                  "reference_curve",
                  "test/test_decision_point.py::test_tdp_balances_a_falling_cto_against_a_rising_rto",
                  "test/test_decision_point.py::test_a_continued_takeoff_that_is_not_possible_must_be_rejected",
                  "test/test_decision_point.py::test_failures_above_the_screen_height_do_not_count",
                  "test/test_decision_rule.py"],
        "timeout_s": 120.0,
    },
    # issue 23: the safety logic of the advisory and the message authentication
    "advice_rules": {  # the choice of the action and the input guard: seconds per mutant
        "modules": ["advisory/choice.py", "advisory/input_guard.py"],
        "tests": ["test/test_choice.py", "test/test_input_guard.py"],
        "timeout_s": 120.0,
    },
    "failure_response": {  # minutes per mutant: the tests plan and fly closed loops
        "modules": ["advisory/failure_response.py", "advisory/lockstep.py"],
        "tests": ["test/test_failure_response.py"],
        "timeout_s": 900.0,
        "compiled": True,
    },
    "advice": {
        "modules": ["advisory/advice.py", "advisory/wind.py"],
        "tests": ["test/test_wind.py", "test/test_advice_from_state.py", "test/test_closed_loop.py"],
        "timeout_s": 900.0,
        "compiled": True,
    },
    "performance": {
        "modules": ["advisory/performance.py"],
        "tests": ["test/test_performance.py"],
        "timeout_s": 600.0,
        "compiled": True,
    },
    "security": {
        "modules": ["security/authentication.py", "security/keys.py"],
        "tests": ["test/test_authentication.py"],
        "timeout_s": 60.0,
    },
}
# The operators: each arithmetic operator, comparison and unary minus gets the one replacement a slip of the
# pen makes (+ <-> -, * <-> /, ** -> *; < <-> <=, > <-> >=, == <-> !=; -x -> x), as mutmut makes them, and
# every number, boolean, `and`/`or`, `if`, loop and exception handler gets cosmic-ray's own mutants.  Left
# out: cosmic-ray's other binary replacements (the bitwise ones, floor division and modulo only ever raise on
# CasADi expressions and floats, and the rest say the same as the one kept, four times as slowly), `is`
# comparisons of numbers, bit inversion and `not` of numbers, and removing the lru_cache / dataclass
# decorators.
KEPT_REPLACEMENTS = ("Add_Sub", "Sub_Add", "Mul_Div", "Div_Mul", "Pow_Mul")
KEPT_COMPARISONS = ("Lt_LtE", "LtE_Lt", "Gt_GtE", "GtE_Gt", "Eq_NotEq", "NotEq_Eq")
OPERATORS_LEFT_OUT = [rf"core/ReplaceBinaryOperator_(?!({'|'.join(KEPT_REPLACEMENTS)})$)",
                      rf"core/ReplaceComparisonOperator_(?!({'|'.join(KEPT_COMPARISONS)})$)",
                      r"core/ReplaceUnaryOperator_(?!(Delete_USub|Delete_Not)$)",
                      r"core/RemoveDecorator"]


def _config(group: dict, worker_urls: list[str]) -> str:
    """cosmic-ray's configuration: one mutant at a time here (``local``), or one per worker (``http``)."""
    modules = ", ".join(f'"tiltrotor_advisor/{m}"' for m in group["modules"])
    tests = " ".join(group["tests"])
    excluded = ", ".join(json.dumps(pattern) for pattern in OPERATORS_LEFT_OUT)
    distributor = (f'name = "http"\n\n[cosmic-ray.distributor.http]\nworker-urls = {json.dumps(worker_urls)}\n'
                   if worker_urls else 'name = "local"\n')
    return (f'[cosmic-ray]\nmodule-path = [{modules}]\ntimeout = {group["timeout_s"]}\nexcluded-modules = []\n'
            f'test-command = "{PYTEST} {tests}"\n\n[cosmic-ray.distributor]\n{distributor}\n'
            f'[cosmic-ray.filters.operators-filter]\nexclude-operators = [{excluded}]\n')


def _clone(path: Path) -> Path:
    if path.exists():
        shutil.rmtree(path)
    subprocess.run(["git", "clone", "--quiet", "--local", str(ROOT), str(path)], check=True)
    return path


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _start_workers(name: str, work: Path, count: int, log) -> tuple[list, list[str]]:
    """``count`` cosmic-ray HTTP workers, each in a clone of its own (a worker mutates the files it runs)."""
    workers, urls = [], []
    for index in range(count):
        clone = _clone(work / f"{name}_worker{index}")
        port = _free_port()
        log(f"[{name}] worker {index} on port {port} in {clone}")
        workers.append(subprocess.Popen([str(BIN / "cosmic-ray"), "http-worker", "--port", str(port)], cwd=clone,
                                        env=_environment(clone, GROUPS[name].get("compiled", False)),
                                        stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL))
        urls.append(f"http://127.0.0.1:{port}")
    for url, worker in zip(urls, workers):  # listening before the first mutant is sent
        host, port = url.removeprefix("http://").split(":")
        deadline = time.monotonic() + 60.0
        while True:
            if worker.poll() is not None:
                raise RuntimeError(f"[{name}] the worker at {url} stopped at once")
            try:
                socket.create_connection((host, int(port)), timeout=1.0).close()
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError(f"[{name}] the worker at {url} never listened") from None
                time.sleep(0.2)
    return workers, urls


def _environment(clone: Path, compiled: bool = False) -> dict:
    """The mutants' environment.  A group that mutates no model source (``compiled``) runs on the compiled
    model: its libraries are keyed by the source they were generated from, which no mutant of the group
    changes, so they are built once (by the baseline run) in the shared cache next to the clones and loaded by
    every mutant; the decision plans stay per clone (their key covers the advisory's source, so a mutant plans
    afresh).  The other groups mutate the model, and a compile per mutant would take longer than its tests."""
    environment = dict(os.environ)
    environment.update(TILTROTOR_CACHE_DIR=str(clone.parent / "compiled_cache" if compiled else clone / ".cache"),
                       TILTROTOR_PLAN_CACHE_DIR=str(clone / ".cache" / "plans"), PYTHONPATH=str(clone),
                       PATH=f"{BIN}{os.pathsep}{environment.get('PATH', '')}", PYTHONDONTWRITEBYTECODE="1")
    if compiled:
        environment.pop("TILTROTOR_COMPILE", None)
    else:
        environment["TILTROTOR_COMPILE"] = "0"
    return environment


def run_group(name: str, work: Path, log, workers: int = 1) -> dict:
    group = GROUPS[name]
    clone = _clone(work / name)
    config, session = clone / "mutation.toml", clone / "mutation.sqlite"
    config.write_text(_config(group, []))
    environment = _environment(clone, group.get("compiled", False))

    def step(*command):
        log(f"[{name}] {' '.join(command)}")
        return subprocess.run(command, cwd=clone, env=environment, check=True, capture_output=True, text=True)

    started = time.perf_counter()
    step(str(BIN / "cosmic-ray"), "init", str(config), str(session))
    step(str(BIN / "cr-filter-operators"), str(session), str(config))
    step(str(BIN / "cr-filter-pragma"), str(session))
    baseline = subprocess.run(f"{PYTEST} {' '.join(group['tests'])}", shell=True, cwd=clone, env=environment,
                              capture_output=True, text=True)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=clone, capture_output=True,
                            text=True).stdout.strip()
    described = {"group": name, "commit": commit, "modules": group["modules"], "tests": group["tests"]}
    if baseline.returncode != 0:  # reported, and the other groups go on
        log(f"[{name}] the tests fail without any mutation:\n{baseline.stdout[-3000:]}")
        return {**described, "error": "the tests fail without any mutation", "output": baseline.stdout[-3000:]}
    processes = []
    try:
        if workers > 1:
            processes, urls = _start_workers(name, work, workers, log)
            config.write_text(_config(group, urls))
        step(str(BIN / "cosmic-ray"), "exec", str(config), str(session))
    finally:
        for process in processes:
            process.terminate()
            process.wait(timeout=30)
    dump = step(str(BIN / "cosmic-ray"), "dump", str(session)).stdout
    return {**described, "wall_time_s": time.perf_counter() - started, **_summarise(dump)}


def _summarise(dump: str) -> dict:
    per_module: dict = {}
    survivors = []
    for line in dump.splitlines():
        item, result = json.loads(line)
        if result is None:
            continue
        mutation = item["mutations"][0]
        module = mutation["module_path"].removeprefix("tiltrotor_advisor/")
        counts = per_module.setdefault(module, {"mutants": 0, "killed": 0, "survived": 0, "timeout": 0,
                                                "incompetent": 0, "skipped": 0})
        counts["mutants"] += 1
        worker, test = result["worker_outcome"], result["test_outcome"]
        if worker == "skipped":
            counts["skipped"] += 1
        elif worker == "timeout":
            counts["timeout"] += 1
        elif test == "incompetent" or worker not in ("normal",):
            counts["incompetent"] += 1
        elif test == "killed":
            counts["killed"] += 1
        else:
            counts["survived"] += 1
            survivors.append({"module": module, "line": mutation["start_pos"][0], "operator": mutation["operator_name"],
                              "occurrence": mutation["occurrence"], "diff": result.get("diff", "")})
    total = {key: sum(m[key] for m in per_module.values()) for key in
             ("mutants", "killed", "survived", "timeout", "incompetent", "skipped")}
    for counts in [*per_module.values(), total]:
        tested = counts["killed"] + counts["survived"] + counts["timeout"]
        counts["score"] = (counts["killed"] + counts["timeout"]) / tested if tested else None
    return {"per_module": per_module, "total": total, "survivors": survivors}


def recheck(results_path: Path, work: Path, log, groups=tuple(GROUPS)) -> dict:
    """Run the tests of today against each survivor of an earlier run (of the ``groups`` named; the others are
    kept as they are): each survivor is applied alone in a fresh clone (`cosmic-ray apply`), found by its
    recorded diff."""
    report = json.loads(results_path.read_text())
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()
    for group in report["groups"]:
        if "error" in group or group["group"] not in groups:
            continue
        spec = GROUPS[group["group"]]
        clone = work / f"recheck_{group['group']}"
        if clone.exists():
            shutil.rmtree(clone)
        subprocess.run(["git", "clone", "--quiet", "--local", str(ROOT), str(clone)], check=True)
        environment = _environment(clone, spec.get("compiled", False))
        still = []
        for survivor in group["survivors"]:
            module = clone / "tiltrotor_advisor" / survivor["module"]
            original = module.read_text()
            try:
                _apply_recorded(clone, module, survivor, environment)
            except RuntimeError as error:  # the mutated code is gone (dead code removed): no mutant any more
                survivor["removed_since"], survivor["killed_by_today"] = str(error), False
                log(f"[recheck {group['group']}] {error}")
                continue
            try:
                done = subprocess.run(f"{PYTEST} {' '.join(spec['tests'])}", shell=True, cwd=clone, env=environment,
                                      capture_output=True, text=True, timeout=spec["timeout_s"])
                survivor["killed_by_today"] = done.returncode != 0
            except subprocess.TimeoutExpired:
                survivor["killed_by_today"] = True
            finally:
                module.write_text(original)
            log(f"[recheck {group['group']}] {survivor['module']}:{survivor['line']} {survivor['operator']}: "
                f"{'killed' if survivor['killed_by_today'] else 'survives'}")
            if not survivor["killed_by_today"] and not survivor.get("removed_since"):
                still.append(survivor)
        for counts in [group["total"], *group["per_module"].values()]:
            counts.setdefault("killed_by_later_tests", 0)
        for survivor in group["survivors"]:
            if survivor.get("removed_since"):
                for counts in (group["total"], group["per_module"][survivor["module"]]):
                    counts["mutants"] -= 1
                    counts["survived"] -= 1
                    counts["removed_since"] = counts.get("removed_since", 0) + 1
            if survivor["killed_by_today"]:
                for counts in (group["total"], group["per_module"][survivor["module"]]):
                    counts["killed_by_later_tests"] += 1
                    counts["survived"] -= 1
                    counts["killed"] += 1
        for counts in [group["total"], *group["per_module"].values()]:
            tested = counts["killed"] + counts["survived"] + counts["timeout"]
            counts["score"] = (counts["killed"] + counts["timeout"]) / tested if tested else None
        group["survivors"] = still
        group["rechecked_at"] = head
    report["rechecked_at"] = head
    return report


def _apply_recorded(clone: Path, module: Path, survivor: dict, environment: dict) -> None:
    """Apply the survivor's mutation: its recorded occurrence, or, when edits elsewhere in the module have
    renumbered the operator's occurrences, the one whose diff is the recorded diff."""
    original, wanted = module.read_text(), _changes_of_diff(survivor["diff"])
    recorded = survivor["occurrence"]
    for occurrence in [recorded, *(k for k in range(10_000) if k != recorded)]:
        applied = subprocess.run([str(BIN / "cosmic-ray"), "apply", str(module.relative_to(clone)),
                                  survivor["operator"], str(occurrence)], cwd=clone, env=environment,
                                 capture_output=True)
        mutated = module.read_text()
        if applied.returncode == 0 and mutated != original and _changes(original, mutated) == wanted:
            survivor["occurrence_today"] = occurrence
            return
        module.write_text(original)
        if occurrence > recorded and (applied.returncode != 0 or mutated == original):  # past the last one
            break
    raise RuntimeError(f"{survivor['module']}:{survivor['line']} {survivor['operator']}: the mutated line is no "
                       "longer in the module; run the group again")


def _changes(before: str, after: str) -> list[str]:
    import difflib
    return [line.rstrip("\n") for line in difflib.unified_diff(before.splitlines(True), after.splitlines(True), n=0)
            if line[:1] in "+-" and not line.startswith(("+++", "---"))]


def _changes_of_diff(diff: str) -> list[str]:
    return [line.rstrip("\n") for line in diff.splitlines() if line[:1] in "+-" and not line.startswith(("+++", "---"))]


def _print(report: dict, out: str) -> None:
    commits = ", ".join(f"{g['group']} at {g.get('commit', report['commit'])}"
                        + (f" (survivors re-tested at {g['rechecked_at']})" if g.get("rechecked_at") else "")
                        for g in report["groups"])
    print(f"mutation testing ({commits}); the groups took {report['wall_time_s'] / 60:.0f} min together")
    print("| module | mutants | killed | timed out | survived | score |")
    print("|---|---|---|---|---|---|")
    for group in report["groups"]:
        if "error" in group:
            print(f"| {group['group']} | {group['error']} | | | | |")
            continue
        for module, c in {**group["per_module"], f"{group['group']} (all)": group["total"]}.items():
            score = f"{100 * c['score']:.1f} %" if c["score"] is not None else "-"
            print(f"| {module} | {c['mutants'] - c['skipped']} | {c['killed']} | {c['timeout']} | {c['survived']} "
                  f"| {score} |")
    print(f"wrote {out}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--groups", nargs="+", default=list(GROUPS), choices=list(GROUPS))
    parser.add_argument("--jobs", type=int, default=2, help="groups run at once")
    parser.add_argument("--workers", type=int, default=1,
                        help="mutants of a group tested at once, each by a cosmic-ray HTTP worker in its own clone")
    parser.add_argument("--work", default=None, help="folder for the clones (default: a temporary one)")
    parser.add_argument("--out", default=str(ROOT / "bench" / "mutation_results.json"))
    parser.add_argument("--recheck", metavar="RESULTS",
                        help="only re-test the survivors of this earlier run (of the --groups named)")
    parser.add_argument("--merge-into", metavar="RESULTS",
                        help="keep this earlier run's other groups, replacing those run now (each keeps its commit)")
    args = parser.parse_args()
    if shutil.which("git") is None or not (BIN / "cosmic-ray").exists():
        print("bench/mutation.py needs git and cosmic-ray in this venv (make mutation installs it)", file=sys.stderr)
        return 2
    work = Path(args.work or tempfile.mkdtemp(prefix="tiltrotor_mutation_"))
    work.mkdir(parents=True, exist_ok=True)

    def log(text):
        print(text, file=sys.stderr, flush=True)

    if args.recheck:
        report = recheck(Path(args.recheck), work, log, args.groups)
        Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
        _print(report, args.out)
        return 0

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda name: run_group(name, work, log, args.workers), args.groups))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()
    if args.merge_into:
        earlier = json.loads(Path(args.merge_into).read_text())
        results = [g for g in earlier["groups"] if g["group"] not in args.groups] + results
        results.sort(key=lambda g: list(GROUPS).index(g["group"]))
    report = {"commit": commit, "wall_time_s": sum(g.get("wall_time_s", 0.0) for g in results), "groups": results,
              "operators_left_out": OPERATORS_LEFT_OUT}
    Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
    _print(report, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
