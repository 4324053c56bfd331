import json
import subprocess
import sys

import pytest


def tiltrotor(*args):
    return subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", *args], capture_output=True, text=True)


def test_trim_json_has_every_field():
    run = tiltrotor("trim", "--speed", "44", "--flight-path-angle", "8", "--nacelle", "70", "--acceleration", "0.2",
                    "--json")
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    for key in ["status", "thrust_lb", "thrust_coefficient", "stick_in", "pitch_deg", "power_required_hp",
                "induced_velocity_ft_s", "download_lb", "residual_norm"]:
        assert key in data
    assert data["status"] == "trimmed" and data["residual_norm"] < 1e-8
    assert 1500 < data["power_required_hp"] < 3100
    assert abs(sum(data["rotor_power_hp"].values()) - data["power_required_hp"]) < 1e-6  # power_breakdown.py
    assert set(data["surfaces_lb"]) == {"fuselage", "wing", "tail", "pylons", "spinners"}


@pytest.mark.parametrize("args, code, fragment", [
    (["trim", "--speed", "40", "--nacelle", "120"], 2, "nacelle angle = 120 deg is outside the valid range 0 to 95"),
    (["trim", "--speed", "40", "--nacelle", "90", "--weight", "-100"], 2, "weight_lb = -100 lb"),
    (["trim", "--speed", "20", "--nacelle", "0"], 1, "no trim at speed 20 kn"),
    (["trim", "--speed", "40", "--nacelle", "90", "--set", "k_ind=9"], 2, "valid range 1 to 1.5"),
    (["params", "--set", "bogus=1"], 2, "unknown parameter 'bogus'"),
    (["solve", "rto", "--set", "braking_g=0"], 2, "braking_g = 0 g is outside its valid range 0.05 to 1"),
    (["solve", "rto", "--set", "braking_g=-0.2"], 2, "braking_g = -0.2 g is outside its valid range 0.05 to 1"),
    (["demo", "--lockstep-latencies", "0.5", "0.5", "0.1"], 2, "--lockstep-latencies: only with --lockstep"),
    (["demo", "--lockstep", "--lockstep-latencies", "0.5", "-1", "0.1"], 2,
     "rto_latency_s = -1.0 s is outside its valid range 0 to 10 s"),
])
def test_bad_input_exits_non_zero_with_a_clear_message(args, code, fragment):
    run = tiltrotor(*args)
    assert run.returncode == code
    assert fragment in run.stderr


def test_power_curve_writes_json_and_plot_with_a_bucket(tmp_path):
    run = tiltrotor("power-curve", "--nacelle", "90", "60", "--weight", "13000", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    data = json.loads((tmp_path / "power_curve.json").read_text())
    assert (tmp_path / "power_curve.png").stat().st_size > 10_000
    for curve in data["curves"]:
        trimmed = [p for p in curve["points"] if p["status"] == "trimmed"]
        powers = [p["power_required_hp"] for p in trimmed]
        low = curve["minimum_power"]
        assert 40 <= low["speed_kn"] <= 110  # a bucket, not a monotone curve
        assert powers[0] > low["power_required_hp"] * 1.5 and powers[-1] > low["power_required_hp"]
        for point in trimmed:  # where the power goes (power_breakdown.py)
            assert abs(sum(point["rotor_power_hp"].values()) - point["power_required_hp"]) < 1e-6
            assert set(point["surfaces_lb"]) == {"fuselage", "wing", "tail", "pylons", "spinners"}
    hover = data["curves"][0]["points"][0]
    assert hover["speed_kn"] == 0 and 1900 < hover["power_required_hp"] < 2300


def test_power_curve_refuses_an_unwritable_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("keep me")
    run = tiltrotor("power-curve", "--out", str(blocker))
    assert run.returncode == 2 and "not a folder" in run.stderr
    assert blocker.read_text() == "keep me"


def test_fit_figures_are_generated(tmp_path):
    run = tiltrotor("fit-figures", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert names == ["fit_fuselage.png", "fit_tail_downwash.png", "fit_wing.png", "fit_wing_moment.png"]


@pytest.mark.parametrize("args, fragment", [
    (["--weight", "9000"], "weight_lb = 9000 lb is outside its valid range 10000 to 16000"),
    (["--weight", "17000"], "weight_lb = 17000 lb is outside its valid range 10000 to 16000"),
    (["--pilot-delay", "-0.5"], "pilot_delay_s = -0.5 s is outside its valid range 0 to 5"),
    (["--failure-height", "-1"], "failure_height_ft = -1.0 ft is outside its valid range 0 to 100 ft"),
    (["--set", "warp_factor=2"], "unknown parameter 'warp_factor'"),
    (["--set", "eta_p=1.3"], "eta_p = 1.3 - is outside its valid range 0.8 to 1"),
    (["--rate-limit-scale", "0"], "--rate-limit-scale 0 is outside the valid range 0.1 to 10"),
    (["--wind", "40"], "wind_kn = 40 kn is outside its valid range -15 to 30"),
    (["--wind", "-20"], "wind_kn = -20 kn is outside its valid range -15 to 30"),
    (["--set", "wind_kn=31"], "wind_kn = 31 kn is outside its valid range -15 to 30"),
    (["--wind", "25", "--liftoff-speed", "25"], "wind_kn = 25 kn: a headwind must be below the lift-off speed"),
    (["--set", "braking_g=0"], "braking_g = 0 g is outside its valid range 0.05 to 1"),
])
def test_solve_rejects_bad_input_before_any_solve(args, fragment):
    run = tiltrotor("solve", "cto", *args)
    assert run.returncode == 2, run.stderr
    assert fragment in run.stderr
    assert run.stdout == ""


def test_solve_json_has_every_field_and_out_writes_json_and_figure(tmp_path):
    run = tiltrotor("solve", "cto", "--transcription", "paper", "--json", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    for key in ["case", "status", "runway_ft", "final_time_s", "solve_time_s", "iterations", "inputs",
                "initial_state", "failure_point", "terminal", "max_resimulation_error_ft", "trajectory"]:
        assert key in data, key
    assert data["case"] == "cto" and data["status"] == "optimal"
    for key in ["distance_ft", "height_ft", "speed_kn"]:
        assert key in data["failure_point"]
    for key in ["height_ft", "climb_rate_fpm", "pitch_deg", "nacelle_deg"]:
        assert key in data["terminal"]
    trajectory = data["trajectory"]
    for key in ["time_s", "w_ft_s", "u_ft_s", "theta_deg", "q_deg_s", "omega_rad_s", "h_ft", "x_ft", "thrust_lb",
                "stick_in", "nacelle_deg", "power_required_hp", "power_available_hp"]:
        assert len(trajectory[key]) == len(trajectory["time_s"]), key
    assert json.loads((tmp_path / "cto.json").read_text())["runway_ft"] == data["runway_ft"]
    assert (tmp_path / "cto.png").stat().st_size > 20_000
