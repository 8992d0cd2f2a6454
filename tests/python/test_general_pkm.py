"""Every shipped mechanism through the same checks: the hexapod torso, the planar 3-RRR, the five-bar
(massless end pin), the Delta 3-RUU and the redundantly actuated 4-RRR (docs/theory.md section 9).

- Time derivatives against 5-point central differences in time (u, du, d2u, theta.., q..d4q, q_m..)
  at h = 5e-4, away from waypoints. Errors: roundoff ~ eps |f| cond / h (~1e-11) plus truncation
  h^4 |f^(5)| / 30 (measured worst 2e-10 on the Delta's pick-and-place blends). Tolerance 1e-8
  relative to max |reference|: a wrong derivative term is O(1e-3..1) relative (see the guard).
- Power balance u . dtheta = dE/dt of all bodies (energy by nested finite differences of the body
  poses, tests/python/pkm_references.py, h = 5e-4). Tolerance 1e-8 relative to max sum
  |u_i dtheta_i| (measured worst 4.5e-9, the Delta; a 10 % mass error in one link gives > 1e-4).
- Statics: at rest, u . dtheta/dx_j = dU/dx_j along every task coordinate (virtual work).
- Redundant actuation: J_IK^T u = b to rounding, u equals the weighted minimum-norm solution from
  numpy (lstsq and an explicit KKT solve), and du/d2u are the exact derivatives of that solution
  (a re-solve that drops the projector's derivative is wrong by O(1), which the test shows).
- The load-time checks reject what cannot be solved, with one-line messages naming the culprit.
"""

from __future__ import annotations

import copy
import os

import numpy as np
import pytest
import yaml

import seapkm
from pkm_references import (
    fd_derivative,
    fd_stencil_times,
    home_body_poses,
    mechanical_energy,
    potential_energy,
    rel_error,
    sample_times_away_from,
    solve_with_body_poses,
    world_mass_points,
)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODELS = os.path.join(ROOT, "examples", "models")
TRAJS = os.path.join(ROOT, "examples", "trajectories")

EXAMPLES = {
    "torso": ("recupera_torso.yaml", "torso_rehab.yaml"),
    "planar_3rrr": ("planar_3rrr.yaml", "planar_3rrr_circle.yaml"),
    "five_bar": ("five_bar.yaml", "five_bar_circle.yaml"),
    "delta_3ruu": ("delta_3ruu.yaml", "delta_pick.yaml"),
    "planar_4rrr_redundant": ("planar_4rrr_redundant.yaml", "planar_4rrr_circle.yaml"),
}
IDS = list(EXAMPLES)

H = 5e-4
TOL = 1e-8
N_SAMPLES = 6

_cache = {}


def example(name):
    if name not in _cache:
        m, t = EXAMPLES[name]
        _cache[name] = (seapkm.load_model(os.path.join(MODELS, m)), seapkm.load_trajectory(os.path.join(TRAJS, t)))
    return _cache[name]


def sample_times(traj, n, margin=0.05):
    avoid = traj.starts if isinstance(traj, seapkm.PointToPoint) else ()
    return sample_times_away_from(0.0, traj.duration, n, avoid=avoid, margin=margin)


def weighted_4rrr():
    """The redundant 4-RRR with unequal actuator weights (minimise sum w_i u_i^2)."""
    model, traj = example("planar_4rrr_redundant")
    spec = copy.deepcopy(model.spec)
    spec["actuators"]["weights"] = [1.0, 2.0, 0.5, 4.0]
    return seapkm.model_from_dict(spec), traj


def solve_at(model, traj, t):
    """Solve at the samples and their stencil in one batch: (at, stencil) dicts."""
    tt = fd_stencil_times(t, H)
    out = seapkm.Solver(model).solve_task_batch(traj.derivatives(np.concatenate([t, tt])))
    N = len(t)
    at = {k: v[:N] for k, v in out.items() if isinstance(v, np.ndarray)}
    st = {k: v[N:] for k, v in out.items() if isinstance(v, np.ndarray)}
    return at, st


PAIRS = [("du", "u"), ("d2u", "du"), ("dtheta", "theta"), ("d2theta", "dtheta"), ("dq", "q"), ("d2q", "dq"),
         ("d3q", "d2q"), ("d4q", "d3q"), ("dqm", "qm"), ("d2qm", "dqm")]


@pytest.mark.parametrize("name", IDS + ["weighted_4rrr"])
def test_derivatives_match_finite_differences(name):
    model, traj = weighted_4rrr() if name == "weighted_4rrr" else example(name)
    t = sample_times(traj, N_SAMPLES)
    at, st = solve_at(model, traj, t)
    errors = {d: rel_error(at[d], fd_derivative(st[f], len(t), H)) for d, f in PAIRS}
    bad = {k: v for k, v in errors.items() if not v < TOL}
    assert not bad, f"{name}: relative errors above {TOL}: {bad}"
    # guard: a perturbation of 1e-6 of d2u's scale is resolved
    fd = fd_derivative(st["du"], len(t), H)
    assert rel_error(at["d2u"] + 1e-6 * np.max(np.abs(fd)), fd) > TOL


@pytest.mark.parametrize("name", IDS)
def test_actuator_power_equals_rate_of_mechanical_energy(name):
    model, traj = example(name)
    t = sample_times(traj, 4, margin=0.1)
    out = seapkm.Solver(model).solve_task_batch(traj.derivatives(t))
    power = np.sum(out["u"] * out["dtheta"], axis=1)
    scale = np.max(np.sum(np.abs(out["u"] * out["dtheta"]), axis=1))
    # h^4 truncation dominates on the Delta's fast blends: 7.1e-7 / 4.4e-8 / 4.5e-9 relative at
    # h = 2e-3 / 1e-3 / 5e-4, roundoff takes over below (6.5e-9 at 2.5e-4)
    h = 5e-4
    E = mechanical_energy(model, fd_stencil_times(t, h), h, traj.derivatives)
    dE = fd_derivative(E, len(t), h)
    err = float(np.max(np.abs(power - dE)) / scale)
    assert err < 1e-8, f"{name}: |u.dtheta - dE/dt| / {scale:.3g} W = {err:.3g}"


def rest(model, x0):
    x = np.zeros((5, model.task_dof))
    x[0] = x0
    return x


@pytest.mark.parametrize("name", IDS)
def test_static_forces_satisfy_virtual_work(name):
    """At rest at a pose off home, along each task direction j: u . dtheta/dx_j = dU/dx_j, with the
    potential energy U of all bodies differenced over x_j (5-point, h = 1e-4: roundoff
    eps |U| / h ~ 1e-11). Tolerance 1e-8 relative to max |u| (a gravity or mass error is O(1))."""
    model, traj = example(name)
    x0 = traj.derivatives([traj.duration * 0.37])[0, 0]
    u = seapkm.Solver(model).solve_task(rest(model, x0))["u"]
    h = 1e-4
    home = home_body_poses(model)
    for j in range(model.task_dof):
        xv = rest(model, x0)
        xv[1, j] = 1.0
        dtheta_dx = seapkm.Solver(model).solve_task(xv)["dtheta"]
        e = np.eye(model.task_dof)[j]
        xs = np.array([rest(model, x0 + o * h * e) for o in (-2, -1, 1, 2)])
        out, poses = solve_with_body_poses(model, xs)
        coms, _, masses, _ = world_mass_points(model, poses, out["platform_pose"], home)
        dU = fd_derivative(potential_energy(model, coms, masses), 1, h)[0]
        assert abs(u @ dtheta_dx - dU) < 1e-8 * np.max(np.abs(u)), f"{name}: task coordinate {model.task[j]}"


@pytest.mark.parametrize("name", [n for n in IDS if n != "torso"])
def test_actuator_jacobian_maps_task_rates_to_actuator_rates(name):
    """dtheta = J_IK dx at every sample (J_IK^T from the solver's task-space equations)."""
    model, traj = example(name)
    s = seapkm.Solver(model)
    for t in sample_times(traj, 4):
        x = traj.derivatives([t])[0]
        out = s.solve_task(x)
        JIK_T = s._solver.task_equations()[0]
        assert np.allclose(JIK_T.T @ x[1], out["dtheta"], rtol=0, atol=1e-12 * (1 + np.max(np.abs(out["dtheta"]))))


@pytest.mark.parametrize("weighted", [False, True], ids=["unweighted", "weighted"])
def test_redundant_u_is_the_weighted_minimum_norm_solution(weighted):
    model, traj = weighted_4rrr() if weighted else example("planar_4rrr_redundant")
    assert model.redundant and model.n_actuators == 4 and model.task_dof == 3
    w = model.actuator_weights
    s = seapkm.Solver(model)
    for t in sample_times(traj, 5):
        u = s.solve_task(traj.derivatives([t])[0])["u"]
        JIK_T, _, _, b, _, _ = s._solver.task_equations()
        # the equations hold to rounding
        assert np.max(np.abs(JIK_T @ u - b)) < 1e-12 * np.max(np.abs(JIK_T)) * np.max(np.abs(u))
        # minimum of sum w u^2: v = sqrt(w) u is numpy's minimum-norm solution of (J^T W^-1/2) v = b
        v, *_ = np.linalg.lstsq(JIK_T / np.sqrt(w), b, rcond=None)
        assert np.allclose(u, v / np.sqrt(w), rtol=0, atol=1e-12 * np.max(np.abs(u)))
        # and the KKT system [[W, J], [J^T, 0]] [u; lam] = [0; b]
        n, d = JIK_T.shape[1], JIK_T.shape[0]
        K = np.block([[np.diag(w), JIK_T.T], [JIK_T, np.zeros((d, d))]])
        sol = np.linalg.solve(K, np.concatenate([np.zeros(n), b]))
        assert np.allclose(u, sol[:n], rtol=0, atol=1e-12 * np.max(np.abs(u)))


def test_redundant_du_is_not_a_fresh_minimum_norm_solve():
    """du is the derivative of u(t) = W^-1 J (J^T W^-1 J)^-1 b: the minimum-norm solution of the
    differentiated equations J^T du = db - dJ^T u misses the projector's derivative and is off by
    O(1e-2..1) against finite differences, while the solver's du agrees to < 1e-8."""
    model, traj = weighted_4rrr()
    t = sample_times(traj, 3)
    at, st = solve_at(model, traj, t)
    fd = fd_derivative(st["u"], len(t), H)
    assert rel_error(at["du"], fd) < TOL
    s = seapkm.Solver(model)
    w = model.actuator_weights
    naive = []
    for x in traj.derivatives(t):
        u = s.solve_task(x)["u"]
        JIK_T, dJIK_T, _, _, db, _ = s._solver.task_equations()
        v, *_ = np.linalg.lstsq(JIK_T / np.sqrt(w), db - dJIK_T @ u, rcond=None)
        naive.append(v / np.sqrt(w))
    assert rel_error(np.array(naive), fd) > 1e-3


# ------------------------------------------------------------------------------------------------
# load-time checks


def spec_of(name):
    return copy.deepcopy(example(name)[0].spec)


def model_error(spec) -> str:
    with pytest.raises(seapkm.ModelError) as info:
        seapkm.model_from_dict(spec)
    msg = str(info.value)
    assert "\n" not in msg, msg
    return msg


def test_limb_that_cannot_follow_a_task_coordinate_is_named():
    spec = spec_of("five_bar")
    spec["platform"]["task"] = ["x", "z"]
    msg = model_error(spec)
    assert "limbs[0] (limb1)" in msg and "cannot follow task coordinate 'z'" in msg and "3-RPS" in msg, msg


def test_under_actuated_model_is_rejected():
    spec = spec_of("planar_3rrr")
    spec["limbs"][2]["joints"][0].pop("actuated")
    for key in ("stiffness", "motor_inertia", "motor_damping"):
        spec["actuators"][key] = spec["actuators"][key][:2]
    msg = model_error(spec)
    assert "under-actuated" in msg and "2 actuated joint" in msg and "3 task coordinate" in msg, msg


def test_platform_left_free_with_inertia_says_which_direction():
    """The five-bar's pin may turn freely only because it is massless: with inertia it is an error."""
    spec = spec_of("five_bar")
    spec["platform"]["mass"] = 0.1
    spec["platform"]["inertia"] = [[1e-5, 0, 0], [0, 1e-5, 0], [0, 0, 1e-5]]
    msg = model_error(spec)
    assert "platform.task" in msg and "free to rotate about the axis (0, 0, 1)" in msg and "0.26" in msg, msg


def test_massless_free_pin_is_accepted_and_reported():
    model = example("five_bar")[0]
    xi = model.massless_free_directions
    assert xi.shape == (1, 6)
    assert np.allclose(np.abs(xi[0]), [0, 0, 1, 0, 0, 0], atol=1e-9)


def test_limb_with_dependent_joints_is_named():
    spec = spec_of("planar_3rrr")
    limb = spec["limbs"][1]
    limb["joints"].insert(1, copy.deepcopy(limb["joints"][1]))  # two coaxial elbow revolutes
    limb["joints"][1].pop("actuated", None)
    limb["joints"][1]["name"] = "elbow_twin"
    limb["bodies"].insert(1, {"mass": 0})
    msg = model_error(spec)
    assert "limbs[1]" in msg and "not independent" in msg and "rank 3" in msg, msg


def test_limb_with_seven_joints_is_rejected():
    spec = spec_of("torso")
    limb = spec["limbs"][0]
    limb["joints"].append(copy.deepcopy(limb["joints"][-1]))
    limb["bodies"].append({"mass": 0})
    msg = model_error(spec)
    assert "limbs[0].joints" in msg and "7 one-DOF joints cannot be independent" in msg, msg


def test_redundant_model_without_a_rule_says_what_to_add():
    spec = spec_of("planar_4rrr_redundant")
    spec["actuators"].pop("redundancy")
    msg = model_error(spec)
    assert "redundancy: minimum-norm" in msg and "4 actuators for 3 task coordinates" in msg, msg


def test_redundancy_on_a_square_model_and_bad_weights_are_rejected():
    spec = spec_of("planar_3rrr")
    spec["actuators"]["redundancy"] = "minimum-norm"
    assert "not redundantly actuated" in model_error(spec)
    spec = spec_of("planar_4rrr_redundant")
    spec["actuators"]["weights"] = [1, 1, -1, 1]
    assert "actuators.weights[2]" in model_error(spec)
    spec["actuators"]["weights"] = [1, 1, 1]
    assert "actuators.weights" in model_error(spec) and "4" in model_error(spec)


@pytest.mark.parametrize("task,why", [(["x", "x"], "distinct"), (["y", "x"], "order"), (["q"], "unknown"),
                                      ([], "expected a list"), ("xy", "expected a list")])
def test_malformed_task_is_rejected(task, why):
    spec = spec_of("planar_3rrr")
    spec["platform"]["task"] = task
    msg = model_error(spec)
    assert "platform.task" in msg and why in msg, msg


def test_yaml_1_2_floats_are_numbers(tmp_path):
    text = open(os.path.join(MODELS, "planar_3rrr.yaml"), encoding="utf-8").read()
    spec = yaml.safe_load(text)
    spec["actuators"]["stiffness"] = ["STIFF"] * 3
    out = yaml.safe_dump(spec, sort_keys=False).replace("- STIFF", "- 2E+3")
    path = tmp_path / "m.yaml"
    path.write_text(out.replace("mass: 0.5", "mass: 5e-1"), encoding="utf-8")
    model = seapkm.load_model(path)
    assert np.all(model.stiffness == 2000.0)


def test_trajectory_coordinates_must_match_the_model():
    model, _ = example("planar_3rrr")
    traj = seapkm.trajectory_from_dict({"seapkm": 1, "kind": "sinusoid", "duration": 1, "rate": 10,
                                        "coordinates": ["x", "y", "z"], "amplitude": [0.01] * 3,
                                        "omega": [1] * 3})
    with pytest.raises(seapkm.SolveError) as info:
        seapkm.solve(model, traj)
    assert "[x, y, z]" in str(info.value) and "[x, y, c]" in str(info.value)
    traj = seapkm.trajectory_from_dict({"seapkm": 1, "kind": "sinusoid", "duration": 1, "rate": 10,
                                        "amplitude": [0.01] * 6, "omega": [1] * 6})
    with pytest.raises(seapkm.SolveError, match="6 task coordinates per sample but the model has 3"):
        seapkm.solve(model, traj)


def test_platform_motion_outside_the_task_names_sample_and_coordinate():
    """The pose route: a planar model given a pose lifted out of its plane fails naming the
    sample and the coordinate, never a least-squares answer."""
    model, traj = example("planar_3rrr")
    r = seapkm.solve(model, traj, times=[0.0, 0.5, 1.0])
    poses, twists = r.platform_pose.copy(), r.platform_twist.copy()
    ok = seapkm.Solver(model).solve_pose_batch(poses, twists)
    assert np.allclose(ok["u"], r.u, rtol=0, atol=1e-9 * np.max(np.abs(r.u)))
    poses[1, 2, 3] += 1e-3  # z lifted by 1 mm
    with pytest.raises(seapkm.SolveError) as info:
        seapkm.Solver(model).solve_pose_batch(poses, twists)
    msg = str(info.value)
    assert "sample 1" in msg and "'z'" in msg, msg
    twists = r.platform_twist.copy()
    twists[2, 1, 0] = 0.5  # angular acceleration about x: out of the plane
    with pytest.raises(seapkm.SolveError) as info:
        seapkm.Solver(model).solve_pose_batch(r.platform_pose, twists)
    assert "sample 2" in str(info.value) and "'a'" in str(info.value), str(info.value)


def test_wrong_task_shapes_name_the_model_dimension():
    model, _ = example("five_bar")
    with pytest.raises(ValueError, match=r"\(5, 2\)"):
        seapkm.Solver(model).solve_task(np.zeros((5, 6)))
    with pytest.raises(ValueError, match=r"\(N, 5, 2\)"):
        seapkm.Solver(model).solve_task_batch(np.zeros((3, 5, 3)))
    with pytest.raises(ValueError, match="x: expected shape"):
        seapkm.Solver(model)._solver.solve_task_batch(np.zeros((3, 5, 6)))


def three_rps_spec():
    """A 3-RPS (base revolute tangent to the base circle, actuated prismatic leg, spherical joint
    at the platform) with task [z, a, b]: its platform also moves in x, y, c (parasitic motion),
    but only at second order, so the first-order range check at home passes."""
    R, r, h = 0.2, 0.1, 0.3
    limbs = []
    for i in range(3):
        phi = 2 * np.pi * i / 3
        rad, t = np.array([np.cos(phi), np.sin(phi), 0.0]), np.array([-np.sin(phi), np.cos(phi), 0.0])
        b, p = R * rad, np.array([0.0, 0.0, h]) + r * rad
        d = (p - b) / np.linalg.norm(p - b)
        joints = [{"type": "revolute", "axis": t.tolist(), "point": b.tolist()},
                  {"type": "prismatic", "axis": d.tolist(), "actuated": True}]
        joints += [{"type": "revolute", "axis": e, "point": p.tolist()} for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1])]
        bodies = [{"mass": 0.2, "com": ((b + p) / 2).tolist(), "inertia": (1e-3 * np.eye(3)).tolist()}]
        limbs.append({"name": f"leg{i + 1}", "joints": joints, "bodies": bodies + [{"mass": 0}] * 4})
    return {"seapkm": 1, "limbs": limbs, "actuators": {"stiffness": [1e4] * 3, "motor_inertia": [1] * 3},
            "platform": {"position": [0, 0, h], "mass": 1.0, "inertia": (1e-2 * np.eye(3)).tolist(),
                         "task": ["z", "a", "b"]}}


def test_parasitic_motion_mechanism_is_rejected_at_load():
    msg = model_error(three_rps_spec())
    assert "limbs[0] (leg1)" in msg and "parasitic motion" in msg and "beyond first order" in msg, msg


def test_platform_orientation_forms_agree():
    """rpy (this format's Rx Ry Rz), rpy_urdf (URDF's Rz Ry Rx), quaternion and matrix describe the
    same home orientation; two at once, a non-rotation matrix and a zero quaternion are errors."""
    from scipy.spatial.transform import Rotation

    spec = spec_of("planar_3rrr")
    base = seapkm.model_from_dict(spec)
    rpy = [0.0, 0.0, 0.0]
    R = Rotation.from_euler("XYZ", rpy).as_matrix()  # intrinsic x, y, z = Rx Ry Rz
    for key, value in (("rpy_urdf", Rotation.from_matrix(R).as_euler("xyz").tolist()),
                       ("quaternion", np.roll(Rotation.from_matrix(R).as_quat(), 1).tolist()),
                       ("matrix", R.tolist())):
        s = spec_of("planar_3rrr")
        s["platform"].pop("rpy", None)
        s["platform"][key] = value
        assert np.allclose(seapkm.model_from_dict(s).platform_home, base.platform_home, atol=1e-12), key
    # a turned frame: URDF order differs from this format's order, and both are what they say
    angles = [0.3, -0.2, 0.5]
    for key, seq in (("rpy", "XYZ"), ("rpy_urdf", "xyz")):
        s = spec_of("torso")
        s["platform"].pop("rpy", None)
        s["platform"][key] = angles
        with pytest.raises(seapkm.ModelError):  # the limbs were built for the old frame: attach fails
            seapkm.model_from_dict(s)
        from seapkm.pkm import platform_orientation

        assert np.allclose(platform_orientation({key: angles}), Rotation.from_euler(seq, angles).as_matrix())
    s = spec_of("planar_3rrr")
    s["platform"]["quaternion"] = [1, 0, 0, 0]
    assert "one orientation" in model_error(s)
    s["platform"].pop("rpy", None)
    s["platform"]["quaternion"] = [0, 0, 0, 0]
    assert "zero quaternion" in model_error(s)
    s["platform"].pop("quaternion")
    s["platform"]["matrix"] = (1.5 * np.eye(3)).tolist()
    assert "not a rotation" in model_error(s)


def test_fixed_joint_merges_its_body_into_the_one_before():
    """A distal link split into two bodies welded by a `type: fixed` joint solves exactly like the
    one-body link (mass properties combined by the parallel-axis theorem at load)."""
    model, traj = example("planar_3rrr")
    spec = spec_of("planar_3rrr")
    limb = spec["limbs"][0]
    whole = limb["bodies"][1]
    m, c, inertia = whole["mass"], np.array(whole["com"]), np.array(whole["inertia"])
    # two halves of the link: masses m/2 at c -+ d; inertias chosen so the sum is the original
    d = np.array([0.01, -0.02, 0.0])
    half = inertia / 2 - (m / 2) * (d @ d * np.eye(3) - np.outer(d, d))
    limb["bodies"][1] = {"mass": m / 2, "com": (c - d).tolist(), "inertia": half.tolist()}
    limb["joints"].insert(2, {"type": "fixed", "name": "weld"})
    limb["bodies"].insert(2, {"mass": m / 2, "com": (c + d).tolist(), "inertia": half.tolist()})
    welded = seapkm.model_from_dict(spec)
    assert welded.limb_joint_counts == model.limb_joint_counts
    t = sample_times(traj, 3)
    a, b = seapkm.solve(model, traj, times=t), seapkm.solve(welded, traj, times=t)
    for key in ("u", "du", "d2u"):
        assert np.allclose(a[key], b[key], rtol=0, atol=1e-12 * np.abs(a[key]).max()), key
    spec["limbs"][0]["joints"][2]["axis"] = [0, 0, 1]
    assert "limbs[0].joints[2].axis" in model_error(spec) and "only 'type' and 'name'" in model_error(spec)
