"""Task-space dynamics M_t, bias, gravity wrench (python/seapkm/task_dynamics.py).

Runtime: about 2 s. Samples come from the shipped torso model and sinusoid trajectory.
"""

import os

import numpy as np
import pytest

from seapkm import Solver, load_model, load_trajectory
from seapkm.task_dynamics import (
    TaskDynamics,
    se3_exp,
    se3_log,
    simulation_options,
    spatial_inertia,
    task_from_platform,
)

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
MODEL = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
SINUSOID = os.path.join(ROOT, "examples", "trajectories", "torso_sinusoid.yaml")


@pytest.fixture(scope="module")
def model():
    return load_model(MODEL)


@pytest.fixture(scope="module")
def samples(model):
    """Solver output at 12 instants of the sinusoid (nonzero velocities and accelerations)."""
    traj = load_trajectory(SINUSOID)
    t = np.linspace(0.0, traj.duration, 12)
    x = traj.derivatives(t)
    out = Solver(model, simulation_options()).solve_task_batch(x)
    out["x"] = x
    return out


def test_task_mass_matrix_is_symmetric_positive_definite(model, samples):
    dyn = TaskDynamics(model)
    for i in range(len(samples["x"])):
        terms = dyn.terms(samples["platform_pose"][i], samples["platform_twist"][i, 0])
        M = terms.M
        scale = np.abs(M).max()
        # M = A U is assembled from differences of solver outputs: symmetric up to rounding
        assert np.abs(M - M.T).max() < 1e-10 * scale
        eig = np.linalg.eigvalsh(0.5 * (M + M.T))
        # the platform alone has mass 12 kg and inertia ~0.2 kg m^2: all eigenvalues clearly positive
        assert eig.min() > 1e-2


def test_task_dynamics_reproduce_the_inverse_dynamics(model, samples):
    """M_t dV_p + c_t + g_t = J_a^T u with u from the full solve of the trajectory sample."""
    dyn = TaskDynamics(model)
    for i in range(len(samples["x"])):
        pose, tw = samples["platform_pose"][i], samples["platform_twist"][i]
        terms = dyn.terms(pose, tw[0])
        lhs = terms.M @ tw[1] + terms.bias
        rhs = terms.A @ samples["u"][i]
        # b is affine in dV_p (exactly, up to rounding): relative 1e-10
        assert np.abs(lhs - rhs).max() < 1e-10 * (1.0 + np.abs(rhs).max())
        # and the forward dynamics inverts it
        assert np.allclose(terms.acceleration(samples["u"][i]), tw[1], rtol=0, atol=1e-9)


def test_velocity_bias_is_quadratic_in_the_twist(model, samples):
    dyn = TaskDynamics(model)
    pose, V = samples["platform_pose"][3], samples["platform_twist"][3, 0]
    c1 = dyn.terms(pose, V)
    c2 = dyn.terms(pose, 2.0 * V)
    assert np.allclose(c1.gravity, c2.gravity, rtol=0, atol=1e-10)
    # c_t(2 V) = 4 c_t(V): rounding-level agreement
    assert np.allclose(c2.bias - c2.gravity, 4.0 * (c1.bias - c1.gravity), rtol=1e-9, atol=1e-11)


def _body_inertias(model):
    """Spatial inertias of every massive limb body in the library's body frames, built here from the
    model file (COM and inertia at home, world axes), not taken from the library."""
    out = []
    # the library's home body frames: limb body poses with the platform at home (joint values 0)
    home_frames = TaskDynamics(model).limb_body_poses(model.platform_home)
    for l in range(model.n_limbs):
        frames = home_frames[l]
        for k, body in enumerate(model.spec["limbs"][l]["bodies"]):
            if float(body["mass"]) == 0.0:
                continue
            A = frames[k]
            com = np.linalg.inv(A) @ np.append(body["com"], 1.0)
            I = A[:3, :3].T @ np.asarray(body["inertia"], float) @ A[:3, :3]
            out.append((l, k, spatial_inertia(float(body["mass"]), com[:3], I)))
    p = model.spec["platform"]
    Mp = spatial_inertia(float(p["mass"]), np.asarray(p["com"], float), np.asarray(p["inertia"], float))
    return out, Mp


def test_task_mass_matrix_equals_kinetic_energy_of_all_bodies(model, samples):
    """Closed form cross-check: M_t = M_p + sum_i J_i^T M_i J_i, the body Jacobians J_i of every
    limb body obtained by central differences of the limb body poses along exp(+-h e_k)."""
    dyn = TaskDynamics(model)
    bodies, Mp = _body_inertias(model)
    h = 1e-5
    for i in (0, 5, 9):
        pose = samples["platform_pose"][i]
        terms = dyn.terms(pose, np.zeros(6))
        cols = []
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            Cp = dyn.limb_body_poses(pose @ se3_exp(e))
            Cm = dyn.limb_body_poses(pose @ se3_exp(-e))
            cols.append([se3_log(np.linalg.inv(Cm[l, j]) @ Cp[l, j]) / (2 * h) for l, j, _ in bodies])
        M = Mp.copy()
        for b, (_, _, Mi) in enumerate(bodies):
            J = np.column_stack([cols[k][b] for k in range(6)])
            M += J.T @ Mi @ J
        # central differences: truncation ~h^2 * (pose curvature), rounding ~1e-16 / h: relative 1e-7
        assert np.abs(M - terms.M).max() < 1e-7 * np.abs(terms.M).max()


def test_gravity_wrench_is_the_gradient_of_the_potential(model, samples):
    dyn = TaskDynamics(model)
    h = 1e-5
    for i in (2, 7):
        pose = samples["platform_pose"][i]
        g = dyn.terms(pose, np.zeros(6)).gravity
        grad = np.empty(6)
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            grad[k] = (dyn.potential_energy(pose @ se3_exp(e)) - dyn.potential_energy(pose @ se3_exp(-e))) / (2 * h)
        # central differences of a potential of size ~50 J: absolute 1e-6 N or N m
        assert np.allclose(grad, g, rtol=0, atol=1e-6)


def test_task_coordinates_are_recovered_from_the_platform_motion(model, samples):
    for i in range(len(samples["x"])):
        tw = samples["platform_twist"][i]
        x = task_from_platform(model, samples["platform_pose"][i], tw[0], tw[1], tw[2])
        # the inverse of the C++ virtual-chain map to third order: rounding level
        assert np.allclose(x, samples["x"][i, :4], rtol=0, atol=1e-10)


def test_second_twist_derivative_is_recovered_from_du(model, samples):
    dyn = TaskDynamics(model)
    for i in (1, 6, 10):
        pose, tw = samples["platform_pose"][i], samples["platform_twist"][i]
        terms = dyn.terms(pose, tw[0])
        d2V = dyn.second_twist_derivative(terms, pose, tw[0], tw[1], samples["du"][i])
        assert np.allclose(d2V, tw[2], rtol=0, atol=1e-8)
