"""The optimizer's derivatives: two-pass expansion, point-by-point chain rule, compiled code.

Each of the three speed-ups must leave the numbers alone: the tests compare
against CasADi's own automatic differentiation of the direct model.
"""

import sys

import casadi as ca
import numpy as np
import pytest

from tiltrotor_advisor.model import compiled
from tiltrotor_advisor.optimal.composite_nlp import CompositeNlp, Evaluation, Pointwise
from tiltrotor_advisor.model.expansion import Expanded, Recording
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.optimal.ode import N_CONTROLS, takeoff_ode

RNG = np.random.default_rng(7)
P = np.r_[0.5, 2100.0, Parameters().as_vector()]


def _points(kind: str, n: int, speed_bar: float) -> np.ndarray:
    """Scaled points near a forward speed u_bar (9.6: 44 kn; 1: 4.6 kn), with controls and tau."""
    states = np.r_[0.3, speed_bar, 0.05, 0.0, 1.0, 1.0, 34.0]
    controls = np.r_[1.2, 0.1, 1.2, 0.8]  # CTbar, sbar, nacelle, power fraction
    z = np.r_[states, controls, np.zeros(N_CONTROLS), 3.0] if kind == "rates" else np.r_[states, controls, 3.0]
    spread = np.r_[1.0, 2.0, 0.2, 0.1, 0.05, 1.0, 5.0, 0.2, 0.3, 0.2][:len(z) - 1]
    spread = np.r_[spread, np.full(len(z) - 1 - len(spread), 0.1), 1.0]
    return z[:, None] + spread[:, None] * RNG.uniform(-1, 1, (len(z), n))


@pytest.mark.parametrize("speed_bar", [9.6, 1.0])
@pytest.mark.parametrize("kind", ["rates", "values"])
def test_pointwise_matches_automatic_differentiation_of_the_direct_model(kind, speed_bar):
    ode = takeoff_ode()
    names = [f"check_{kind}_{part}" for part in ("value", "first", "jacobian", "hessian")]
    sx = ode._pointwise_sx(kind, names)
    fast = ode.pointwise(kind)  # compiled on this machine
    z = ca.SX.sym("z", sx[0].size1_in(0))
    Ps = ca.SX.sym("P", len(P))
    direct = sx[0](z, Ps)
    nu = ca.SX.sym("nu", direct.numel())
    reference = ca.Function("reference", [z, Ps, nu], [direct, ca.jacobian(direct, z),
                                                       ca.hessian(ca.dot(nu, direct), z)[0]])
    for column in _points(kind, 12, speed_bar).T:
        weights = RNG.normal(size=direct.numel())
        value, jac, hess = (np.array(v) for v in reference(column, P, weights))
        fast_value, point = fast.first(column, P)
        assert np.allclose(np.array(fast.value(column, P)), value, rtol=1e-12, atol=1e-12)
        assert np.allclose(np.array(fast_value), value, rtol=1e-12, atol=1e-12)
        scale_j, scale_h = np.abs(jac).max(), np.abs(hess).max()
        assert np.abs(np.array(fast.jacobian(column, P, point)) - jac).max() <= 1e-8 * scale_j
        assert np.abs(np.array(fast.hessian(column, P, point, weights)) - hess).max() <= 1e-8 * scale_h


def test_expanded_pass_must_consume_exactly_the_recording():
    ode = takeoff_ode()
    recording = Recording()
    ode._expressions("values", recording)
    n = recording.point().numel()
    with pytest.raises(ValueError, match="shorter"):
        ode._expressions("values", Expanded(ca.SX.sym("p", n - 1)))
    longer = Expanded(ca.SX.sym("p", n + 1))
    ode._expressions("values", longer)
    with pytest.raises(ValueError, match="longer"):
        longer.check_complete()


def _toy_nlp():
    """An outer part nonlinear in both w and the evaluations (L_EE and L_wE nonzero)."""
    z, p_sym, nu = ca.SX.sym("z", 2), ca.SX.sym("P", 1), ca.SX.sym("nu", 2)
    phi = ca.vertcat(ca.sin(z[0] * z[1]) * p_sym, z[0] ** 3 + ca.exp(z[1]))
    point = ca.SX.sym("point", 0)
    pointwise = Pointwise(ca.Function("v", [z, p_sym], [phi]),
                          ca.Function("f", [z, p_sym], [phi, ca.SX(0, 1)]),
                          ca.Function("j", [z, p_sym, point], [ca.jacobian(phi, z)]),
                          ca.Function("h", [z, p_sym, point, nu], [ca.hessian(ca.dot(nu, phi), z)[0]]))
    w, p = ca.MX.sym("w", 5), ca.MX.sym("p", 1)
    inputs = ca.vertcat(ca.horzcat(w[0], w[1], w[2]), ca.horzcat(w[1] + 2 * w[3], w[4], 0.5 * w[0]))
    ev = Evaluation(pointwise, inputs, p, "E")
    E = ev.outputs
    f = w[0] ** 2 * E[0, 1] + ca.sum2(E[1, :]) ** 2
    g = ca.vertcat(w[4] * E[0, 0] - w[2], E[1, 2] * E[0, 1] + w[3] ** 3, ca.sin(w[0]) + E[1, 0] * p)
    return pointwise, ev, w, p, f, g


def test_composite_chain_rule_matches_casadi_on_a_problem_nonlinear_in_the_evaluations():
    pointwise, ev, w, p, f, g = _toy_nlp()
    nlp = CompositeNlp(w, p, f, g, [ev])
    lam_f, lam_g = ca.MX.sym("lf"), ca.MX.sym("lg", g.numel())
    f_c, g_c = nlp.nlp["f"], nlp.nlp["g"]  # built on the SX value function: differentiable
    reference = ca.Function("ref", [w, p, lam_f, lam_g],
                            [ca.gradient(f_c, w), ca.jacobian(g_c, w),
                             ca.triu(ca.hessian(lam_f * f_c + ca.dot(lam_g, g_c), w)[0])])
    for _ in range(5):
        wv, pv, lf, lg = RNG.normal(size=5), RNG.normal(size=1), RNG.normal(), RNG.normal(size=3)
        grad, jac, hess = (np.array(ca.densify(v)) for v in reference(wv, pv, lf, lg))
        assert np.allclose(np.array(nlp.options["grad_f"](wv, pv)[1]).ravel(), grad.ravel(), atol=1e-12)
        assert np.allclose(np.array(ca.densify(nlp.options["jac_g"](wv, pv)[1])), jac, atol=1e-12)
        assert np.allclose(np.array(ca.densify(nlp.options["hess_lag"](wv, pv, lf, lg))), hess, atol=1e-12)


def test_composite_rejects_inputs_nonlinear_in_the_decision_variables():
    pointwise, ev, w, p, f, g = _toy_nlp()
    bad = Evaluation(pointwise, ca.vertcat(w[0] * w[1], w[2]), p, "bad")
    with pytest.raises(ValueError, match="linear"):
        CompositeNlp(w, p, bad.outputs[0] + w[3], w[4] - bad.outputs[1], [bad])


def test_the_cache_key_covers_every_module_the_generated_code_imports():
    """Every package module reachable from the generated functions (the model, the optimiser's ODE, the
    procedure's pilot delay) is a file the compiled libraries' key hashes (compiled.source_files)."""
    import importlib
    from pathlib import Path
    package = "tiltrotor_advisor."
    roots = ["tiltrotor_advisor.model.dynamics", "tiltrotor_advisor.model.trim",
             "tiltrotor_advisor.optimal.transcription", "tiltrotor_advisor.takeoff.pilot_delay"]
    seen, stack = set(roots), [importlib.import_module(name) for name in roots]
    while stack:
        module = stack.pop()
        for value in vars(module).values():
            name = getattr(value, "__module__", None) or (value.__name__ if isinstance(value, type(sys)) else None)
            if name and name.startswith(package) and name not in seen:
                seen.add(name)
                stack.append(importlib.import_module(name))
    hashed = {path.resolve() for path in compiled.source_files(compiled.GENERATED_FROM)}
    files = {Path(importlib.import_module(name).__file__).resolve() for name in seen}
    assert files <= hashed, sorted(str(f) for f in files - hashed)
    assert any(path.suffix == ".csv" for path in hashed)  # the GTRS tables too


def _square_library(tmp_path, monkeypatch, **environment):
    monkeypatch.setenv("TILTROTOR_CACHE_DIR", str(tmp_path))
    for key, value in environment.items():
        monkeypatch.setenv(key, value)
    x = ca.SX.sym("x", 2)
    built = []

    def build():
        built.append(True)
        return [ca.Function("square_test", [x], [x * x])]

    return compiled.library("square_test", ["square_test"], build), built


def test_compiled_library_is_built_once_and_cached(tmp_path, monkeypatch):
    (f,), built = _square_library(tmp_path, monkeypatch)
    assert f.class_name() == "External" and built == [True]
    assert np.allclose(np.array(f([3.0, -2.0])).ravel(), [9.0, 4.0])
    assert len(list(tmp_path.glob("square_test_*.so"))) == 1
    (g,), built_again = _square_library(tmp_path, monkeypatch)
    assert built_again == [] and g.class_name() == "External"


def test_without_a_compiler_the_virtual_machine_is_used_and_said(tmp_path, monkeypatch, capsys):
    (f,), _ = _square_library(tmp_path, monkeypatch, CC=str(tmp_path / "no-such-compiler"))
    assert f.class_name() == "SXFunction"
    (f,), _ = _square_library(tmp_path, monkeypatch, CC="false")
    assert f.class_name() == "SXFunction"
    assert "compiling square_test failed" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.so"))


def test_a_damaged_cached_library_is_rebuilt(tmp_path, monkeypatch, capsys):
    damaged = tmp_path / f"square_test_{compiled.source_key()}.so"
    damaged.write_bytes(b"not a shared library")  # never loaded by this process before
    (g,), built = _square_library(tmp_path, monkeypatch)
    assert built == [True] and g.class_name() == "External"
    assert np.allclose(np.array(g([2.0, 3.0])).ravel(), [4.0, 9.0])
    assert "does not load" in capsys.readouterr().err


def test_a_memoized_function_returns_its_values_and_reuses_only_recent_results(tmp_path, monkeypatch):
    monkeypatch.setenv("TILTROTOR_CACHE_DIR", str(tmp_path))
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    reference = ca.Function("memo_test", [x, y], [ca.vertcat(x * y[0], ca.sin(x[0]) + y[1]), ca.exp(x)])
    f, plain = compiled.library("memo_test", ["memo_test", "memo_plain"],
                                lambda: [reference, ca.Function("memo_plain", [x], [2 * x])], memoized=("memo_test",))
    assert np.allclose(np.array(plain([1.0, 2.0, 3.0])).ravel(), [2.0, 4.0, 6.0])  # the others as before

    def counts():
        return compiled.memo_counts("memo_test", "memo_test")

    def check(xv, yv):
        for got, want in zip(f(xv, yv), reference(xv, yv)):
            assert np.array_equal(np.array(got), np.array(want))

    a, b = (RNG.normal(size=3), RNG.normal(size=2)), (RNG.normal(size=3), RNG.normal(size=2))
    calls, hits = counts()
    check(*a)
    check(*a)  # the same input bits again: served from the table
    check(*b)
    check(*a)
    assert counts() == (calls + 4, hits + 2)
    for _ in range(3 * compiled.MEMO_SLOTS):  # more inputs than slots: collisions recompute, values stay right
        check(RNG.normal(size=3), RNG.normal(size=2))
    calls, hits = counts()
    check(*b)  # last seen more than MEMO_WINDOW calls ago: computed afresh
    assert counts() == (calls + 1, hits)
    # outputs not asked for (CasADi passes no buffer) are skipped, inputs not given are zeros
    x_mx = ca.MX.sym("x", 3)
    first_only = ca.Function("first_only", [x_mx], [f(x_mx, ca.DM.zeros(2))[0]])
    xv = RNG.normal(size=3)
    assert np.array_equal(np.array(first_only(xv)), np.array(reference(xv, np.zeros(2))[0]))


def test_a_warm_solve_computes_the_first_pass_once_for_constraints_jacobian_and_hessian():
    from tiltrotor_advisor.optimal.optimizer import optimizer
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
    from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
    if not compiled.compiling_enabled():
        pytest.fail("this test needs the compiled model functions (gcc)")
    params = Parameters()
    opt = optimizer("cto", "radau", 20)
    _, warm = opt.solve(initial_condition(TakeoffProcedure(), params), params, check=False)
    heavier = params.with_values(weight_lb=14100.0)
    calls, hits = compiled.memo_counts("ode_values", "ode_values_first")
    solution, _ = opt.solve(initial_condition(TakeoffProcedure(), heavier), heavier, warm=warm, check=False)
    new_calls, new_hits = compiled.memo_counts("ode_values", "ode_values_first")
    hessians = opt.warm_solver.stats()["n_call_nlp_hess_l"]
    assert solution.status == "optimal"
    # the Jacobian and the Hessian each find the 60 collocation points of the accepted trial point, whose
    # constraints computed them
    assert new_hits - hits >= 2 * 60 * hessians
    assert new_calls - new_hits > calls - hits  # and the trial points were computed
