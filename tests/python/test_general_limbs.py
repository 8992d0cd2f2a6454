"""Limbs without a closed-form inverse kinematics go through warm-started Newton iterations."""

import copy

import numpy as np
import pytest

import seapkm

TORSO = "examples/models/recupera_torso.yaml"
TRAJ = seapkm.Sinusoid([0] * 6, [0.01, 0.01, 0.01, 0.1, 0.12, 0.12], [1.2, 1.5, 2.0, 1.0, 1.3, 0.9],
                       [0, 0.4, 1.1, 0.3, 2.0, 1.7], 1.0, 200)


def tilted(spec, angle):
    """Turn each leg's prismatic axis by `angle` about the first U axis: no longer a U-P-S limb
    (the P axis misses the S centre), so the library must fall back to Newton."""
    spec = copy.deepcopy(spec)
    for limb in spec["limbs"]:
        e = np.array(limb["joints"][0]["axis"])
        d = np.array(limb["joints"][2]["axis"])
        d = np.cos(angle) * d + np.sin(angle) * np.cross(e, d) + (1 - np.cos(angle)) * e * e.dot(d)
        limb["joints"][2]["axis"] = d.tolist()
    return spec


def test_tilted_legs_use_newton_and_agree_with_the_closed_form_in_the_limit():
    exact = seapkm.load_model(TORSO)
    assert all(exact.limb_is_ups)
    general = seapkm.model_from_dict(tilted(exact.spec, 1e-7))
    assert not any(general.limb_is_ups)
    a, b = seapkm.solve(exact, TRAJ), seapkm.solve(general, TRAJ)
    # a 1e-7 rad tilt changes the geometry by ~1e-7 relative: everything agrees to ~1e-6
    for key in ("u", "du", "d2u", "theta", "tau"):
        scale = np.abs(getattr(a, key)).max()
        assert np.abs(getattr(a, key) - getattr(b, key)).max() < 1e-5 * scale, key


def test_newton_limbs_close_the_loop_and_match_finite_differences():
    model = seapkm.model_from_dict(tilted(seapkm.load_model(TORSO).spec, 0.05))
    assert not any(model.limb_is_ups)
    res = seapkm.solve(model, TRAJ)
    solver = seapkm.Solver(model)
    for k in (0, 57, 150):
        solver.solve_task(res.x[k])
        poses = solver.limb_body_poses()
        for l in range(6):
            # the terminal body of every limb is the platform: Newton tolerance 1e-12
            assert np.abs(poses[l, 5] - res.platform_pose[k]).max() < 1e-10
    h = 1.0 / TRAJ.rate
    # central differences at h = 5 ms: truncation error ~ h^2/6 u''' ~ 1e-4 relative
    for f, df in (("u", "du"), ("du", "d2u"), ("theta", "dtheta")):
        fd = (getattr(res, f)[2:] - getattr(res, f)[:-2]) / (2 * h)
        assert np.abs(fd - getattr(res, df)[1:-1]).max() < 1e-3 * np.abs(getattr(res, df)).max(), df


def test_newton_failure_names_the_limb_and_the_time():
    model = seapkm.model_from_dict(tilted(seapkm.load_model(TORSO).spec, 0.05))
    # cold start 3 cm and 0.2 rad away from home with a single Newton step allowed: cannot converge
    offset = seapkm.Sinusoid([0.03, 0, 0, 0, 0.2, 0], [0] * 6, [1] * 6, [0] * 6, 0.1, 100)
    options = seapkm.SolverOptions(newton_max_iterations=1)
    with pytest.raises(seapkm.SolveError, match=r"sample 0 \(t = 0 s\): limb leg1: inverse kinematics did not converge"):
        seapkm.solve(model, offset, options=options)
    # the same motion with the default iterations converges
    seapkm.solve(model, offset)


def test_stroke_limit_names_limb_joint_and_time():
    model = seapkm.model_from_dict(tilted(seapkm.load_model(TORSO).spec, 0.05))
    far = seapkm.PointToPoint([[0] * 6, [0, 0, 0.3, 0, 0, 0]], [1.0], rate=50)
    with pytest.raises(seapkm.SolveError, match=r"t = [0-9.]+ s\): limb leg\d: joint limit exceeded \(joint 2 = "):
        seapkm.solve(model, far)
