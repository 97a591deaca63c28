"""A local defect (``catenary.irregularity`` kind ``local``) shorter than the time step or the
wire elements resolve: the ``local_defect_unresolved`` warning (workbench/plausibility.py), its
thresholds, and the measurement that justifies the time-step one."""
from __future__ import annotations

import json

import numpy as np

from workbench import plausibility
from workbench.engine import solvers
from workbench.cli import main
from workbench.config import build_case

from test_solver_lines import CHAIN, HZ, KC, LINE, SPEED   # the stiff test line (tests/conftest.py's path)


def _case(length, **over):
    return build_case("en50318-2002", "en50318-2002", 250.0, overrides={**over, "catenary.irregularity": [
        {"kind": "harmonic", "amplitude": 0.003, "wavelength": 0.5},
        {"kind": "local", "position": 300.0, "length": length, "amplitude": 0.005}]})


def _codes(case):
    return [w["code"] for w in plausibility.local_defect_warnings(case)]


def test_the_warning_names_the_shorter_of_steps_and_elements():
    # 250 km/h, dt = 1 ms: v dt = 0.0694 m, 10 steps = 0.694 m; 4 elements of 0.5 m = 2 m
    assert _codes(_case(1.9)) == ["local_defect_unresolved"]
    assert _codes(_case(2.1)) == []
    fine = {"solver.element_length": 0.1}          # 4 elements = 0.4 m: the time step decides
    assert _codes(_case(0.65, **fine)) == ["local_defect_unresolved"]
    assert _codes(_case(0.72, **fine)) == []
    w = plausibility.local_defect_warnings(_case(0.65, **fine))[0]["message"]
    assert w.startswith("catenary.irregularity.1: local defect 0.65 m") and "9.4 time steps" in w
    # a harmonic shorter than both is not a local defect: no warning of this kind
    assert _codes(build_case("en50318-2002", "en50318-2002", 250.0)) == []


def test_simulate_json_and_the_study_path_carry_the_warning(capsys):
    over = ["--set", "catenary.spans.count=4", "--set",
            "catenary.irregularity=[{kind: local, position: 100, length: 0.5, amplitude: 0.002}]"]
    assert main(["simulate", "--catenary", "en50318-2002", "--pantograph", "en50318-2002", "--speed", "250",
                 "--json", *over]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "local_defect_unresolved" in [w["code"] for w in out["warnings"]]
    # the studies' runner summarises through solvers.iter_jobs: the same warnings per run
    case = build_case("en50318-2002", "en50318-2002", 250.0, overrides={
        "catenary.spans.count": 4, "solver.kind": "modal",
        "catenary.irregularity": [{"kind": "local", "position": 100.0, "length": 0.5, "amplitude": 0.002}]})
    (res,) = solvers.run_jobs([case])
    assert "local_defect_unresolved" in [w["code"] for w in res["warnings"]]


def test_ten_steps_resolve_the_bump_within_five_percent():
    """DEFECT_STEPS' reasoning checked: a 1 mm, 1 m bump on the stiff line at 20 m/s (T = 50 ms)
    kicks the contact force by ~60 N; the kick's peak at T / dt = 10 steps is within 5 % of the
    one at 200 steps (measured 3.4 %; 200 steps is 0.013 % from 5000), at 5 steps it is not
    (measured 10.8 %)."""
    from solvers import rigid
    from solvers.params import ContactParams, Irregularity, ModalParams, RunParams

    irr = Irregularity(local=((50.0, 1.0, 1e-3),))

    def kick(steps):
        run = RunParams(speed=SPEED, time_step=1.0 / SPEED / steps, element_length=0.5, window=(30.0, 70.0),
                        irregularity=irr)
        res = rigid.simulate(LINE, HZ, [CHAIN], ContactParams(stiffness=KC), run, ModalParams(modes=5))
        return float(np.max(res.force[0]) - CHAIN.lift_force)

    ref = kick(200)
    assert abs(kick(plausibility.DEFECT_STEPS) / ref - 1) < 0.05
    assert abs(kick(plausibility.DEFECT_STEPS // 2) / ref - 1) > 0.05
