"""Task-space dynamics M_t, bias, gravity force of every example model (python/seapkm/task_dynamics.py).

Each model is checked on its shipped trajectory: the planar 3-RRR and 4-RRR (redundant, n_a = 4 > 3),
the five-bar (2 task coordinates, massless platform), the Delta 3-RUU (translations only) and the
6-DOF torso hexapod (solved in platform-twist space by the core). Runtime: about 5 s.
"""

import os

import numpy as np
import pytest

from seapkm import Solver, load_model, load_trajectory
from seapkm.task_dynamics import (
    TaskDynamics,
    se3_log,
    simulation_options,
    spatial_inertia,
    task_from_platform,
    task_pose,
    task_screws,
)

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
EXAMPLES = {
    "recupera_torso": "torso_sinusoid",
    "planar_3rrr": "planar_3rrr_circle",
    "five_bar": "five_bar_circle",
    "delta_3ruu": "delta_pick",
    "planar_4rrr_redundant": "planar_4rrr_circle",
}


def _load(name):
    model = load_model(os.path.join(ROOT, "examples", "models", f"{name}.yaml"))
    traj = load_trajectory(os.path.join(ROOT, "examples", "trajectories", f"{EXAMPLES[name]}.yaml"))
    return model, traj


@pytest.fixture(scope="module", params=list(EXAMPLES))
def case(request):
    """(model, samples): solver output at 12 instants of the model's trajectory (moving, accelerating)."""
    model, traj = _load(request.param)
    t = np.linspace(0.0, traj.duration, 12)
    x = traj.derivatives(t)
    out = Solver(model, simulation_options()).solve_task_batch(x)
    out["x"] = x
    return model, out


def _random_states(model, samples, n=8, seed=3):
    """(x (5, delta)) near the trajectory: task coordinates displaced by up to 2 mm / 0.02 rad, rates,
    accelerations and higher derivatives random at the trajectory's scale."""
    rng = np.random.default_rng(seed)
    scale = np.abs(samples["x"]).max(axis=0) + 1e-3  # (5, delta)
    for i in rng.choice(len(samples["x"]), n):
        X = samples["x"][i].copy()
        X[0] += rng.uniform(-1, 1, model.task_dof) * np.where([n in "xyz" for n in model.task], 2e-3, 2e-2)
        X[1:] = rng.uniform(-1, 1, (4, model.task_dof)) * scale[1:]
        yield X


def test_task_screws_are_the_task_chain_jacobian(case):
    """H (V_p = H dx): central differences of task_pose; the core's own task screws where it has them."""
    model, samples = case
    dyn = TaskDynamics(model)
    h = 1e-6
    for i in (0, 4, 9):
        x = samples["x"][i, 0]
        H = task_screws(model, x)
        assert np.abs(task_pose(model, x) - samples["platform_pose"][i]).max() < 1e-14
        cols = []
        for k in range(model.task_dof):
            e = np.zeros(model.task_dof)
            e[k] = h
            cols.append(se3_log(np.linalg.inv(task_pose(model, x - e)) @ task_pose(model, x + e)) / (2 * h))
        # the body twist of a central difference about P: truncation ~h^2
        assert np.abs(np.column_stack(cols) - H).max() < 1e-8
        assert np.allclose(H @ samples["x"][i, 1], samples["platform_twist"][i, 0], rtol=0, atol=1e-12)
        if not model._model.twist_space_square:
            dyn.inverse(samples["x"][i])
            assert np.abs(np.array(dyn.solver._solver.task_screws()[0]) - H).max() < 1e-14


def test_task_mass_matrix_is_symmetric_positive_definite(case):
    model, samples = case
    dyn = TaskDynamics(model)
    for i in range(len(samples["x"])):
        terms = dyn.terms(samples["x"][i, 0], samples["x"][i, 1])
        M = terms.M
        assert M.shape == (model.task_dof, model.task_dof)
        assert terms.J_T.shape == (model.task_dof, model.n_actuators)
        scale = np.abs(M).max()
        # M = J_IK^T U is assembled from differences of solver outputs: symmetric up to rounding
        assert np.abs(M - M.T).max() < 1e-10 * scale
        eig = np.linalg.eigvalsh(0.5 * (M + M.T))
        # every task direction moves mass (the lightest: the 3-RRR's rotation, ~2.7e-3 kg m^2)
        assert eig.min() > 1e-3 * min(1.0, scale)


def test_task_dynamics_reproduce_the_inverse_dynamics(case):
    """M_t d2x + c_t + g_t = J_IK^T u with u from the full solve (seapkm's unique or minimum-norm u),
    on the trajectory's samples and at random states near it; the forward dynamics inverts it."""
    model, samples = case
    dyn = TaskDynamics(model)
    solver = Solver(model, simulation_options())
    states = list(samples["x"]) + list(_random_states(model, samples))
    rng = np.random.default_rng(11)
    for X in states:
        s = solver.solve_task(X)
        terms = dyn.terms(X[0], X[1])
        lhs = terms.M @ X[2] + terms.bias
        rhs = terms.J_T @ s["u"]
        # b is affine in d2x (exactly, up to rounding): relative 1e-9
        assert np.abs(lhs - rhs).max() < 1e-9 * (np.abs(rhs).max() + np.abs(terms.bias).max())
        assert np.allclose(terms.acceleration(s["u"]), X[2], rtol=1e-9, atol=1e-9 * np.abs(X[2]).max())
        # any actuator forces (a redundant model's need not be minimum-norm): the acceleration they
        # cause is the one whose inverse dynamics needs the same task force J_IK^T u
        u = s["u"] * (1.0 + 0.2 * rng.uniform(-1, 1, model.n_actuators))
        Y = X.copy()
        Y[2] = terms.acceleration(u)
        Y[3:] = 0.0
        f = terms.J_T @ solver.solve_task(Y)["u"]
        assert np.abs(f - terms.J_T @ u).max() < 1e-9 * np.abs(terms.J_T @ u).max()


def test_velocity_bias_is_quadratic_in_the_rates(case):
    model, samples = case
    dyn = TaskDynamics(model)
    x, dx = samples["x"][3, 0], samples["x"][3, 1]
    c1 = dyn.terms(x, dx)
    c2 = dyn.terms(x, 2.0 * dx)
    scale = np.abs(c1.bias).max()
    assert np.allclose(c1.gravity, c2.gravity, rtol=0, atol=1e-12 * scale)
    # c_t(2 dx) = 4 c_t(dx): rounding-level agreement
    assert np.allclose(c2.bias - c2.gravity, 4.0 * (c1.bias - c1.gravity), rtol=1e-9, atol=1e-11 * scale)


def _body_inertias(model):
    """Spatial inertias of every massive limb body in the library's body frames, built here from the
    model file (COM and inertia at home, world axes), not taken from the library."""
    out = []
    # the library's home body frames: limb body poses with the platform at home (task coordinates 0)
    home_frames = TaskDynamics(model).limb_body_poses(np.zeros(model.task_dof))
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
    Mp = spatial_inertia(float(p["mass"]), np.asarray(p.get("com", [0, 0, 0]), float),
                         np.asarray(p.get("inertia", np.zeros((3, 3))), float))
    return out, Mp


def test_task_mass_matrix_equals_kinetic_energy_of_all_bodies(case):
    """Closed form cross-check: M_t = J_p^T M_p J_p + sum_i J_i^T M_i J_i, the body Jacobians of the
    platform and of every limb body from central differences of their poses along x +- h e_k."""
    model, samples = case
    dyn = TaskDynamics(model)
    bodies, Mp = _body_inertias(model)
    h = 1e-5
    d = model.task_dof
    for i in (0, 5, 9):
        x = samples["x"][i, 0]
        terms = dyn.terms(x, np.zeros(d))
        cols, cols_p = [], []
        for k in range(d):
            e = np.zeros(d)
            e[k] = h
            Cp, Cm = dyn.limb_body_poses(x + e), dyn.limb_body_poses(x - e)
            cols.append([se3_log(np.linalg.inv(Cm[l, j]) @ Cp[l, j]) / (2 * h) for l, j, _ in bodies])
            cols_p.append(se3_log(np.linalg.inv(task_pose(model, x - e)) @ task_pose(model, x + e)) / (2 * h))
        Jp = np.column_stack(cols_p)
        M = Jp.T @ Mp @ Jp
        for b, (_, _, Mi) in enumerate(bodies):
            J = np.column_stack([cols[k][b] for k in range(d)])
            M += J.T @ Mi @ J
        # central differences: truncation ~h^2 * (pose curvature), rounding ~1e-16 / h: relative 1e-7
        assert np.abs(M - terms.M).max() < 1e-7 * np.abs(terms.M).max()


def test_gravity_force_is_the_gradient_of_the_potential(case):
    model, samples = case
    dyn = TaskDynamics(model)
    h = 1e-5
    d = model.task_dof
    for i in (2, 7):
        x = samples["x"][i, 0]
        g = dyn.terms(x, np.zeros(d)).gravity
        grad = np.empty(d)
        for k in range(d):
            e = np.zeros(d)
            e[k] = h
            grad[k] = (dyn.potential_energy(x + e) - dyn.potential_energy(x - e)) / (2 * h)
        # central differences: truncation h^2 * (third derivative of the potential), relative 1e-7
        assert np.allclose(grad, g, rtol=0, atol=1e-7 * (np.abs(g).max() + 1e-3))


def test_task_coordinates_are_recovered_from_the_platform_motion(case):
    model, samples = case
    for i in range(len(samples["x"])):
        tw = samples["platform_twist"][i]
        x = task_from_platform(model, samples["platform_pose"][i], tw[0], tw[1], tw[2])
        # the inverse of the C++ task-chain map to third order: rounding level
        assert np.allclose(x, samples["x"][i, :4], rtol=0, atol=1e-10 * (1 + np.abs(samples["x"][i, :4]).max()))


def test_third_derivative_is_recovered_from_du(case):
    """d3x from (x, dx, d2x, u, du): unless redundant U^-1 (du - du|_{d3x=0}); redundant with u and du
    not minimum-norm (internal forces added), from the differentiated task equations."""
    model, samples = case
    dyn = TaskDynamics(model)
    rng = np.random.default_rng(2)
    for i in (1, 6, 10):
        X = samples["x"][i]
        terms = dyn.terms(X[0], X[1])
        u, du = samples["u"][i], samples["du"][i]
        if model.redundant:
            # add internal forces (J_IK^T n = 0) and a rate of them: same motion, other u, du
            _, _, V = np.linalg.svd(terms.J_T)
            n = V[-1]
            dyn.inverse(X)
            _, dJ_T, _ = dyn.task_equations()
            a, b = rng.uniform(1, 2, 2) * np.abs(u).max()
            u = u + a * n
            # J^T du + dJ^T u = db must hold: du gets -J^+ dJ^T (a n) plus b n
            du = du + b * n - np.linalg.pinv(terms.J_T) @ (dJ_T @ (a * n))
            terms = dyn.terms(X[0], X[1])
            assert np.allclose(terms.acceleration(u), X[2], rtol=0, atol=1e-9 * np.abs(X[2]).max())
        d3x = dyn.third_derivative(terms, X[0], X[1], X[2], u, du)
        assert np.allclose(d3x, X[3], rtol=0, atol=1e-9 * (1 + np.abs(X[3]).max()))
