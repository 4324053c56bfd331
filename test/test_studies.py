"""`tiltrotor study`: the STUDIES.md cases, physics trends, the report, resuming, Dask, bad input."""

import json
import os
import subprocess
import sys

import pytest

from tiltrotor_advisor.cli import main
from tiltrotor_advisor.analysis.studies import STUDIES, cases, run_case
from tiltrotor_advisor.analysis.sweep import run_sweep

ENV = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def test_every_study_of_studies_md_is_defined_with_its_values():
    assert set(STUDIES) == {"governor", "weight", "liftoff_speed", "failure_height", "climb_angle", "acceleration",
                            "pilot_delay", "uncertainty", "rate_limits", "mesh", "sensitivity", "braking", "wind"}
    assert [c.parameters.get("braking_g", 0.2) for c in STUDIES["braking"]] == [0.1, 0.15, 0.2, 0.3]  # issue 15
    assert [c.parameters.get("wind_kn", 0.0) for c in STUDIES["wind"]] == [-10.0, -5.0, 0.0, 5.0, 10.0, 20.0]
    assert [c.parameters.get("weight_lb", 14000.0) for c in STUDIES["weight"]] == [13000.0, 14000.0, 15000.0]
    assert [c.nodes for c in STUDIES["mesh"]][:5] == [11, 21, 41, 81, 161]
    assert all(c.procedure["failure_height_ft"] == 0.0 for s in ("pilot_delay", "uncertainty", "rate_limits")
               for c in STUDIES[s])
    assert STUDIES["governor"][1].paper_ft == {"cto": 773.0, "rto": 1283.0}
    assert STUDIES["liftoff_speed"][0].paper_ft is None


@pytest.fixture(scope="module")
def weight_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    result = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "study", "weight", "--jobs", "2",
                             "--out", str(out)], capture_output=True, text=True, env=ENV, timeout=900)
    return out, result


def test_weight_study_converges_and_reports_beside_the_paper(weight_study):
    out, result = weight_study
    assert result.returncode == 0, result.stderr
    assert "[3/3]" in result.stderr and "6 of 6 solves optimal" in result.stdout
    data = json.loads((out / "weight.json").read_text())
    runway = {c["label"]: (c["cto"]["runway_ft"], c["rto"]["runway_ft"]) for c in data["cases"]}
    # heavier never needs less CTO runway (STUDIES.md finding)
    assert runway["13,000 lb"][0] < runway["14,000 lb"][0] < runway["15,000 lb"][0]
    report = (out / "report.md").read_text()
    assert "| 13,000 lb |" in report and "| 633 |" in report and " %" in report
    assert (out / "weight.png").stat().st_size > 10_000
    assert len(list((out / "cases").glob("*.json"))) == 3


def test_an_interrupted_sweep_resumes_without_redoing_finished_cases(weight_study, capsys):
    out, _ = weight_study
    kept = sorted((out / "cases").glob("*.json"))
    before = {p.name: p.stat().st_mtime_ns for p in kept}
    kept[0].unlink()  # as if the run had stopped before this one
    kept[1].write_text('{"key": "cut sho')  # and this one had been cut short
    calls = []

    def counting(case):
        calls.append(case.key)
        return run_case(case)

    records = run_sweep(cases("weight"), counting, out, jobs=1)
    assert sorted(calls) == sorted(p.stem for p in kept[:2])
    assert "resuming: 1 of 3" in capsys.readouterr().err
    assert (out / "cases" / kept[2].name).stat().st_mtime_ns == before[kept[2].name]
    assert all(r["cto"]["status"] == "optimal" for r in records)


def test_the_sweep_runs_on_a_dask_cluster(tmp_path):
    from dask.distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        records = run_sweep(cases("governor")[:1], run_case, tmp_path, scheduler=cluster.scheduler_address)
    assert records[0]["cto"]["status"] == "optimal" and records[0]["rto"]["status"] == "optimal"
    assert (tmp_path / "cases" / "governor__nominal.json").exists()


@pytest.mark.parametrize("argv, message", [
    (["study", "nonsense"], "is not one of governor"),
    (["study", "weight", "--jobs", "0"], "--jobs 0 is outside the valid range"),
    (["study", "governor", "--governor", "on"], "varies the governor itself"),
])
def test_study_bad_input_is_refused_before_any_solve(argv, message, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_saved_cases_of_other_code_are_run_again(tmp_path, monkeypatch, capsys):
    """A sweep resumed after a change of the model (or of anything that computes a case) redoes every case:
    resuming from answers of another model would report them as this one's."""
    from tiltrotor_advisor.analysis import sweep
    items = cases("governor")[:1]
    calls = []

    def counting(case):
        calls.append(case.key)
        return {"key": case.key, "value": len(calls)}

    run_sweep(items, counting, tmp_path)
    run_sweep(items, counting, tmp_path)  # same code: resumed
    assert calls == [items[0].key] and "resuming: 1 of 1" in capsys.readouterr().err
    monkeypatch.setattr(sweep, "computed_by", lambda: "another model")
    records = run_sweep(items, counting, tmp_path)
    assert calls == [items[0].key] * 2 and records[0]["value"] == 2
    assert "computed by other code: every case runs again" in capsys.readouterr().err
    assert (tmp_path / "cases" / "source.txt").read_text() == "another model\n"
