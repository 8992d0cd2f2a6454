"""Python API of the PKM layer: single sample vs batch, warm vs cold start, shapes, model file
round trips, the shipped example files, and the trajectory classes' derivatives."""

from __future__ import annotations

import importlib.util
import os

import numpy as np
import pytest

import seapkm
from pkm_references import (
    general_limb_model,
    ROOT,
    TORSO_MODEL,
    TRAJ_DIR,
    fd_derivative,
    fd_stencil_times,
    rel_error,
    torso_model,
    torso_point_to_point,
    torso_sinusoid,
)

OUTPUT_KEYS = ("u", "du", "d2u", "theta", "dtheta", "d2theta", "qm", "dqm", "d2qm", "tau")


def test_batch_output_shapes():
    model = torso_model()
    traj = torso_sinusoid(0.5)
    r = seapkm.solve(model, traj)
    N = len(traj.times())
    assert r.t.shape == (N,) and r.x.shape == (N, 5, 6)
    for key in OUTPUT_KEYS + ("deflection", "limb_condition"):
        assert r[key].shape == (N, 6), key
    assert r.actuation_condition.shape == (N,)
    for key in ("q", "dq", "d2q", "d3q", "d4q"):
        assert r[key].shape == (N, 6, 6), key
    assert r.platform_pose.shape == (N, 4, 4) and r.platform_twist.shape == (N, 4, 6)
    assert np.all(np.isfinite(r.u)) and r.seconds_per_sample > 0


@pytest.mark.parametrize("which", ["torso", "general-limb"])
def test_single_sample_equals_the_batch_row(which):
    """solve_task on a fresh solver at sample i equals row i of the batch: bit for bit for the
    closed-form UPS IK, 1e-10 relative with a Newton limb (converged to 1e-12 from different
    starting points)."""
    model = torso_model() if which == "torso" else general_limb_model()
    traj = torso_sinusoid(2.0)
    x = traj.derivatives(traj.times())
    batch = seapkm.Solver(model).solve_task_batch(x)
    for i in (0, 57, 123, len(x) - 1):
        single = seapkm.Solver(model).solve_task(x[i])
        for key in OUTPUT_KEYS:
            if which == "torso":
                assert np.array_equal(single[key], batch[key][i]), (i, key)
            else:
                scale = np.max(np.abs(batch[key]))
                assert rel_error(single[key], batch[key][i], scale) < 1e-10, (i, key)


@pytest.mark.parametrize("which", ["torso", "general-limb"])
def test_warm_start_gives_the_same_result_as_a_cold_start(which):
    """One solver stepping through the trajectory (warm-started IK) vs reset() before every
    sample (IK from home): same u, du, d2u, q to 1e-10 relative."""
    model = torso_model() if which == "torso" else general_limb_model()
    traj = torso_point_to_point()
    x = traj.derivatives(traj.times()[::7])
    warm = seapkm.Solver(model)
    cold = seapkm.Solver(model)
    for xi in x:
        a = warm.solve_task(xi)
        cold.reset()
        b = cold.solve_task(xi)
        for key in ("u", "du", "d2u", "q", "d4q"):
            scale = max(np.max(np.abs(a[key])), 1e-3)
            assert np.max(np.abs(a[key] - b[key])) < 1e-10 * scale, key


def test_solve_equals_solver_batch_and_pose_batch():
    """seapkm.solve, Solver.solve_task_batch and Solver.solve_pose_batch (fed the platform poses
    and twists the task solve produced) agree (1e-12 relative: same arithmetic after the
    platform motion, which is recomputed from the pose)."""
    model = torso_model()
    traj = torso_sinusoid(1.0)
    r = seapkm.solve(model, traj)
    b = seapkm.Solver(model).solve_task_batch(r.x)
    p = seapkm.Solver(model).solve_pose_batch(r.platform_pose, r.platform_twist)
    for key in OUTPUT_KEYS:
        assert np.array_equal(r[key], b[key]), key
        assert rel_error(p[key], r[key]) < 1e-12, key


def test_model_save_then_load_gives_identical_forces(tmp_path):
    model = torso_model()
    path = tmp_path / "saved.yaml"
    model.save(str(path))
    again = seapkm.load_model(str(path))
    x = torso_sinusoid(1.0).derivatives(np.linspace(0, 1, 11))
    a = seapkm.Solver(model).solve_task_batch(x)
    b = seapkm.Solver(again).solve_task_batch(x)
    for key in OUTPUT_KEYS:
        assert np.array_equal(a[key], b[key]), key
    assert again.to_dict() == model.to_dict()


def _diff(a, b, path=""):
    """First difference between two plain YAML-like trees, or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return f"{path}: keys {sorted(set(a) ^ set(b))}"
        for k in a:
            d = _diff(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return f"{path}: lengths {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = _diff(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        # the file holds repr() of the builder's floats: equal to within a last-digit rounding
        return None if abs(a - b) <= 1e-15 * max(1.0, abs(a), abs(b)) else f"{path}: {a!r} vs {b!r}"
    return None if a == b else f"{path}: {a!r} vs {b!r}"


def test_shipped_torso_model_is_what_its_generator_builds():
    path = os.path.join(ROOT, "examples", "models", "make_recupera_torso.py")
    spec = importlib.util.spec_from_file_location("make_recupera_torso", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    built = seapkm.model_from_dict(module.build()).to_dict()
    shipped = seapkm.load_model(TORSO_MODEL).to_dict()
    d = _diff(shipped, built)
    assert d is None, f"recupera_torso.yaml is stale: {d} (rerun make_recupera_torso.py)"


@pytest.mark.parametrize("name", sorted(f for f in os.listdir(TRAJ_DIR) if f.startswith("torso") and f.endswith(".yaml")))
def test_shipped_trajectories_solve_within_stroke_limits(name):
    model = torso_model()
    traj = seapkm.load_trajectory(os.path.join(TRAJ_DIR, name))
    r = seapkm.solve(model, traj)  # raises on any limit or singularity
    assert len(r.t) == len(traj.times()) and r.t[-1] == pytest.approx(traj.duration)
    for l in range(6):
        lo, hi = model.joint_limits(l)[model.actuated[l]]
        assert np.all(r.theta[:, l] > lo) and np.all(r.theta[:, l] < hi)
    assert np.all(np.isfinite(r.tau))


# ----------------------------------------------------------------------------------------------
# trajectories

# Trajectory derivatives by 5-point differences of the next-lower derivative, h = 1e-3:
# truncation h^4 |x^(k+2)| / 30 (for a 1 s blend segment the 9th-order polynomial's high
# derivatives are <~ 1e5, giving ~3e-9 relative), roundoff ~eps / h ~ 1e-13. Tolerance 1e-7.
H_TRAJ = 1e-3


def trajectories():
    return {
        "sinusoid": torso_sinusoid(),
        "p2p": torso_point_to_point(),
        "p2p-fast": seapkm.PointToPoint(
            [[0] * 6, [0.1, -0.2, 0.3, 0.5, -0.4, 0.2], [0.3, 0, 0, 0, 0, 1.0]],
            [0.4, 0.7], rate=100),
    }


@pytest.mark.parametrize("name", ["sinusoid", "p2p", "p2p-fast"])
def test_trajectory_derivatives_match_finite_differences(name):
    traj = trajectories()[name]
    avoid = getattr(traj, "starts", [])
    t = np.linspace(0.03, traj.duration - 0.03, 23)
    t = t[np.all(np.abs(t[:, None] - np.asarray(list(avoid) or [1e9])[None, :]) > 0.01, axis=1)]
    x = traj.derivatives(t)
    xs = traj.derivatives(fd_stencil_times(t, H_TRAJ))
    for k in range(4):
        fd = fd_derivative(xs[:, k], len(t), H_TRAJ)
        err = rel_error(x[:, k + 1], fd)
        assert err < 1e-7, f"derivative {k + 1}: {err:.3g}"


@pytest.mark.parametrize("name", ["p2p", "p2p-fast"])
def test_point_to_point_is_c4_and_at_rest_at_the_waypoints(name):
    """At each waypoint: position = the waypoint, derivatives 1..4 vanish (1e-12 absolute: the
    blend's derivatives are exactly zero there), and every derivative 0..4 is continuous
    (left and right limits at +- 1e-7 s agree to 1e-4 of the derivative's scale: the 5th
    derivative is bounded, so the jump over 2e-7 s is ~1e-7 * |x^(5)|). Rest before the start
    and after the end."""
    traj = trajectories()[name]
    dense = traj.derivatives(np.linspace(0, traj.duration, 2001))
    scale = np.max(np.abs(dense), axis=(0, 2)) + 1e-12
    for i, ts in enumerate(traj.starts):
        at = traj.derivatives([ts])[0]
        assert np.allclose(at[0], traj.waypoints[i], rtol=0, atol=1e-12)
        assert np.max(np.abs(at[1:])) < 1e-12 * max(1.0, np.max(scale))
        left, right = traj.derivatives([ts - 1e-7, ts + 1e-7])
        for k in range(5):
            assert np.max(np.abs(left[k] - right[k])) < 1e-4 * scale[k], (i, k)
    before, after = traj.derivatives([-1.0, traj.duration + 1.0])
    assert np.allclose(before[0], traj.waypoints[0]) and np.allclose(after[0], traj.waypoints[-1])
    assert np.max(np.abs(before[1:])) == 0 and np.max(np.abs(after[1:])) == 0


def test_point_to_point_fifth_derivative_is_not_identically_zero():
    """Guard for the continuity test: the 4th derivative really changes near a waypoint (the
    test above would pass trivially for a piecewise-constant trajectory)."""
    traj = trajectories()["p2p"]
    ts = traj.starts[1]
    d4 = traj.derivatives([ts + 0.05])[0, 4]
    assert np.max(np.abs(d4)) > 1e-3


def test_sinusoid_matches_its_formula():
    """x_k(t) = offset_k + amplitude_k sin(omega_k t + phase_k), evaluated directly."""
    traj = torso_sinusoid()
    t = np.linspace(0, traj.duration, 17)
    expect = traj.offset + traj.amplitude * np.sin(traj.omega * t[:, None] + traj.phase)
    assert np.allclose(traj.derivatives(t)[:, 0], expect, rtol=0, atol=1e-15)
    assert np.allclose(traj.times()[[0, -1]], [0.0, traj.duration])
