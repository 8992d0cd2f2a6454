"""The closed-form SEA evaluation of `seapkm design` equals full solves of each design.

For several designs (per-actuator K, M_m, D_m, including extreme ones) the motor trajectory
q_m, dq_m, d2q_m and the motor force tau from one solve of the torso plus the closed form equal a
full `seapkm.solve` of the model with those parameters to 1e-12 relative; the figures of merit
(peak |tau|, RMS tau, peak power, deflection, motor speed) equal those computed from the full
solves; the per-actuator de-duplication changes nothing; a Gough-Stewart builder geometry
(seapkm.design_engine.solve_task) gives the same figures as a full solve of that geometry; the
shipped mechanisms with 2, 3 and 4 (redundant) actuators pass the same comparison. Runtime about 3 s.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import seapkm
from pkm_references import torso_model, torso_point_to_point, torso_sinusoid
from seapkm.design_eval import actuator_metrics, design_metrics, sea_signals
from seapkm.design_study import METRICS

RTOL = 1e-12


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _designs(L, rng):
    """(S, L) K, M_m, D_m: uniform, per actuator random over decades, extreme values."""
    pad = max(0, L - 6)
    K = [np.full(L, 6e4), 10 ** rng.uniform(3, 6, L), np.array([1e2, 1e7, 3e4, 5e4, 1e3, 2e5][:L] + [4e4] * pad)]
    M = [np.full(L, 43.0), 10 ** rng.uniform(0, 2.5, L), np.array([1e-3, 500, 43, 1, 80, 20][:L] + [10] * pad)]
    D = [np.zeros(L), rng.uniform(0, 200, L), np.array([0, 1e3, 25, 0, 5, 50][:L] + [1] * max(0, L - 6))]
    return np.array(K), np.array(M), np.array(D)


def _full_solve(model, traj, K, M, D):
    spec = copy.deepcopy(model.to_dict())
    spec["actuators"].update({"stiffness": K.tolist(), "motor_inertia": M.tolist(), "motor_damping": D.tolist()})
    return seapkm.solve(seapkm.model_from_dict(spec), traj)


@pytest.fixture(scope="module", params=["sinusoid", "point-to-point"])
def case(request):
    model = torso_model()
    traj = torso_sinusoid(2.0) if request.param == "sinusoid" else torso_point_to_point()
    return model, traj, seapkm.solve(model, traj)


def test_closed_form_equals_full_solve_of_every_design(case):
    model, traj, base = case
    L = base.u.shape[1]
    K, M, D = _designs(L, np.random.default_rng(7))
    for s in range(len(K)):
        full = _full_solve(model, traj, K[s], M[s], D[s])
        # the signals the closed form starts from do not depend on the SEA parameters
        for key in ("theta", "dtheta", "d2theta", "u", "du", "d2u"):
            assert _rel(getattr(full, key), getattr(base, key)) == 0.0, key
        closed = sea_signals(base, K[s], M[s], D[s])
        for key in ("qm", "dqm", "d2qm", "tau", "deflection"):
            assert _rel(closed[key], getattr(full, key)) <= RTOL, (s, key, _rel(closed[key], getattr(full, key)))


def test_figures_of_merit_equal_those_of_full_solves(case):
    model, traj, base = case
    L = base.u.shape[1]
    K, M, D = _designs(L, np.random.default_rng(11))
    got = design_metrics(base, K, M, D)
    for s in range(len(K)):
        full = _full_solve(model, traj, K[s], M[s], D[s])
        want = {"peak_tau": np.abs(full.tau).max(0), "rms_tau": np.sqrt(np.mean(full.tau ** 2, axis=0)),
                "peak_power": np.abs(full.tau * full.dqm).max(0), "peak_deflection": np.abs(full.deflection).max(0),
                "peak_motor_speed": np.abs(full.dqm).max(0)}
        for name in METRICS:
            assert got[name].shape == (len(K), L)
            assert _rel(got[name][s], want[name]) <= RTOL, (s, name)


def test_deduplication_and_chunking_change_nothing(monkeypatch):
    model, traj = torso_model(), torso_sinusoid(1.0)
    base = seapkm.solve(model, traj)
    L = base.u.shape[1]
    rng = np.random.default_rng(3)
    # a grid: 3 values for actuators 1-2, 4 for 3-6, 2 inertias (24 designs, few distinct triples)
    Ka, Kb, Mm = [2e4, 5e4, 9e4], [1e4, 3e4, 6e4, 1e5], [20.0, 60.0]
    rows = [(a, b, m) for a in Ka for b in Kb for m in Mm]
    K = np.array([[a, a] + [b] * (L - 2) for a, b, _ in rows])
    M = np.array([[m] * L for *_, m in rows])
    D = np.full_like(K, 25.0)
    grid = design_metrics(base, K, M, D)
    import seapkm.design_eval as ev

    monkeypatch.setattr(ev, "CHUNK_ELEMENTS", 700)  # many small chunks
    for s in rng.choice(len(K), 6, replace=False):
        for i in range(L):
            one = actuator_metrics(*(getattr(base, k)[:, i] for k in ev.SIGNALS), K[s:s + 1, i], M[s:s + 1, i],
                                   D[s:s + 1, i])
            for name in METRICS:
                assert one[name][0] == grid[name][s, i], (name, s, i)


def test_builder_geometry_task_equals_a_full_solve(tmp_path):
    from seapkm.design_engine import solve_task
    from seapkm.design_study import study_from_dict

    traj = {"seapkm": 1, "kind": "sinusoid", "duration": 1.0, "rate": 200,
            "amplitude": [0.005, 0.005, 0.005, 0.04, 0.04, 0.04], "omega": [2, 2.5, 3, 2, 2.5, 3]}
    import yaml

    (tmp_path / "m.yaml").write_text(yaml.safe_dump(traj))
    study = study_from_dict({
        "seapkm": 1, "motions": ["m.yaml"],
        "builder": {"parameters": {"base_radius": 0.14, "platform_radius": 0.11, "base_half_angle": 12,
                                   "platform_half_angle": 18, "rotation": 90, "home_height": 0.28,
                                   "platform_mass": 12.0, "motor_damping": 10.0}},
        "variables": [{"name": "rb", "parameter": "base_radius", "values": [0.13, 0.15]},
                      {"name": "K", "parameter": "stiffness", "values": [2e4, 8e4]},
                      {"name": "M", "parameter": "motor_inertia", "actuators": [1, 3, 5], "values": [10, 50]}],
    }, str(tmp_path))
    K, M, D = study.sea_parameters()
    for g, gv in enumerate(study.geometry_grid()):
        spec = study.model_spec(gv)
        expected = seapkm.gough_stewart(base_radius=gv[0], platform_radius=0.11, home_height=0.28,
                                        base_angles=seapkm.hexapod_anchor_angles(12, 18, 90)[0],
                                        platform_angles=seapkm.hexapod_anchor_angles(12, 18, 90)[1],
                                        platform_mass=12.0, motor_damping=10.0)
        assert spec["limbs"] == expected.to_dict()["limbs"]
        out = solve_task(spec, study.motions[0].trajectory, study.solver, K, M, D)
        assert out["error"] == ""
        for s in range(len(K)):
            full = _full_solve(seapkm.model_from_dict(spec), study.motions[0].trajectory, K[s], M[s], D[s])
            assert _rel(out["metrics"]["peak_tau"][s], np.abs(full.tau).max(0)) <= RTOL
            assert _rel(out["metrics"]["peak_motor_speed"][s], np.abs(full.dqm).max(0)) <= RTOL


# every shipped mechanism with its trajectory: 2, 3, 4 (redundant) and 6 actuators
MECHANISMS = [("five_bar", "five_bar_circle"), ("planar_3rrr", "planar_3rrr_circle"),
              ("planar_4rrr_redundant", "planar_4rrr_circle"), ("delta_3ruu", "delta_pick")]


@pytest.mark.parametrize("model_name, traj_name", MECHANISMS)
def test_closed_form_on_any_number_of_actuators(model_name, traj_name):
    import os

    from pkm_references import ROOT

    path = os.path.join(ROOT, "examples", "models", f"{model_name}.yaml")
    if not os.path.exists(path):
        pytest.skip(f"{path} not in this checkout")
    model = seapkm.load_model(path)
    traj = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", f"{traj_name}.yaml"))
    base = seapkm.solve(model, traj)
    L = base.u.shape[1]
    assert L == len(model.stiffness)
    K, M, D = _designs(L, np.random.default_rng(L))
    got = design_metrics(base, K, M, D)
    for s in range(len(K)):
        full = _full_solve(model, traj, K[s], M[s], D[s])
        closed = sea_signals(base, K[s], M[s], D[s])
        for key in ("qm", "dqm", "d2qm", "tau"):
            assert _rel(closed[key], getattr(full, key)) <= RTOL, (model_name, s, key)
        assert _rel(got["peak_tau"][s], np.abs(full.tau).max(0)) <= RTOL
        assert _rel(got["peak_power"][s], np.abs(full.tau * full.dqm).max(0)) <= RTOL
