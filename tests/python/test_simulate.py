"""Closed-loop simulation of the SEA-driven PKM (python/seapkm/simulate.py, controllers.py).

Figures measured on the shipped examples (docs/simulation.md): the torso hexapod in detail, and
every example model (planar 3-RRR, five-bar, Delta 3-RUU, redundant planar 4-RRR, torso) on short
runs; every bound below is stated with its margin. Runtime: about 25 s on one loaded core (each
simulated second costs 1-5 s of Python).
"""

import os

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from seapkm import load_model, load_trajectory
from seapkm.controllers import Flatness, Reference, pole_placement_gains
from seapkm.simulate import (
    SeaPkmPlant,
    initial_state,
    matrix_to_quat,
    passive,
    quat_to_matrix,
    scaled_model,
    simulate,
    unpack,
)

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
MODEL = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
REHAB = os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml")
SINUSOID = os.path.join(ROOT, "examples", "trajectories", "torso_sinusoid.yaml")
OFFSET = [0.002, -0.001, 0.001, 0.01, -0.01, 0.005]  # m, m, m, rad, rad, rad

# every example model with its trajectory and an initial offset (one value per task coordinate)
EXAMPLES = {
    "recupera_torso": ("torso_sinusoid", OFFSET),
    "planar_3rrr": ("planar_3rrr_circle", [0.002, -0.001, 0.01]),
    "five_bar": ("five_bar_circle", [0.002, -0.001]),
    "delta_3ruu": ("delta_pick", [0.002, -0.001, 0.001]),
    "planar_4rrr_redundant": ("planar_4rrr_circle", [0.002, -0.001, 0.01]),
}


@pytest.fixture(scope="module", params=list(EXAMPLES))
def example(request):
    """(name, model, trajectory, offset) of each example model."""
    name = request.param
    traj_name, offset = EXAMPLES[name]
    model = load_model(os.path.join(ROOT, "examples", "models", f"{name}.yaml"))
    traj = load_trajectory(os.path.join(ROOT, "examples", "trajectories", f"{traj_name}.yaml"))
    return name, model, traj, offset


@pytest.fixture(scope="module")
def model():
    return load_model(MODEL)


@pytest.fixture(scope="module")
def rehab():
    return load_trajectory(REHAB)


def test_quaternion_and_rotation_matrix_round_trip():
    rng = np.random.default_rng(5)
    Rs = list(Rotation.random(200, random_state=7).as_matrix())
    # near 180 degrees about each axis (the non-trace branches)
    Rs += [Rotation.from_rotvec((np.pi - 1e-9) * e).as_matrix() for e in np.eye(3)]
    for R in Rs:
        q = matrix_to_quat(R)
        assert abs(np.linalg.norm(q) - 1.0) < 1e-14
        assert np.abs(quat_to_matrix(q) - R).max() < 1e-14
        # a non-unit quaternion reads as the same rotation
        assert np.abs(quat_to_matrix(q * rng.uniform(0.5, 2.0)) - R).max() < 1e-14


def test_plant_on_the_reference_has_the_reference_accelerations(example):
    """At the exact state, with the SEA feed-forward tau, d2x and d2q_m are the reference's (every
    model; for the redundant one all n_a springs carry the minimum-norm forces)."""
    _, model, traj, _ = example
    ref = Reference(model, traj)
    plant = SeaPkmPlant(model)
    d, n = model.task_dof, model.n_actuators
    for t in (0.3, 1.1, 1.9):
        r = ref.at(t)
        x = ref.x(t)
        y = initial_state(ref, t)
        assert y.shape == (2 * d + 2 * n,)
        dy = plant.derivative(y, r["tau"])
        # rounding level: relative 1e-10 of the accelerations' scale
        assert np.allclose(dy[d:2 * d], x[2], rtol=0, atol=1e-10 * (1 + np.abs(x[2]).max()))
        assert np.allclose(dy[2 * d + n:], r["d2qm"], rtol=0, atol=1e-10 * (1 + np.abs(r["d2qm"]).max()))
        assert np.allclose(dy[2 * d:2 * d + n], r["dqm"], rtol=0, atol=1e-15)
        assert np.allclose(dy[:d], x[1], rtol=0, atol=0)


def test_sea_feedforward_tracks_to_integration_tolerance_and_rigid_feedforward_does_not(model, rehab):
    """First second of the rehab exercise from the exact initial state, rtol 1e-10, atol 1e-12.

    Measured: sea-feedforward 2.3e-13 m / 1.2e-12 rad (rounding/integration level), rigid-feedforward
    4.4e-4 m / 1.3e-3 rad (the spring deflection K^-1 u is not commanded, so the platform lags and
    rings). Bounds: 1e-6 m and 1e-5 rad for the SEA law (the issue's figure), rigid at least 1e-5 m and
    1e3 times the SEA error.
    """
    kw = dict(duration=1.0, rtol=1e-10, atol=1e-12, rate=200)
    sea = simulate(model, rehab, "sea-feedforward", **kw)
    rigid = simulate(model, rehab, "rigid-feedforward", **kw)
    print(f"\nsea-feedforward: {sea.max_pos_err:.2e} m, {sea.max_rot_err:.2e} rad; rigid-feedforward: "
          f"{rigid.max_pos_err:.2e} m, {rigid.max_rot_err:.2e} rad; ratio "
          f"{rigid.max_pos_err / max(sea.max_pos_err, 1e-300):.2e} (pos)")
    assert sea.max_pos_err < 1e-6 and sea.max_rot_err < 1e-5
    assert rigid.max_pos_err > 1e-5 and rigid.max_rot_err > 1e-5
    assert rigid.max_pos_err > 1e3 * sea.max_pos_err
    assert rigid.max_rot_err > 1e3 * sea.max_rot_err


@pytest.mark.parametrize("controller", ["pd", "flatness"])
def test_feedback_converges_with_5pct_mass_mismatch_and_initial_offset(model, rehab, controller):
    """Plant masses x1.05, platform displaced by OFFSET (2.4 mm, 0.015 rad), 1.5 s of the exercise.

    Measured (rtol 1e-8): pd (30 rad/s motor PD) 8.9e-5 m / 2.1e-4 rad over 0.8-1.5 s; flatness (poles
    at -30, integral) 4.4e-5 m / 4.9e-4 rad. Bounds: the error over [0.8 s, 1.5 s] below 2e-4 m and 1.5e-3
    rad (a few times the measured floor the mismatch leaves during the motion) and below a tenth of
    the initial error.
    """
    plant = scaled_model(model, 1.05)
    s = simulate(model, rehab, controller, plant_model=plant, offset=OFFSET, duration=1.5, rtol=1e-8,
                 atol=1e-10, rate=50)
    late = s.t >= 0.8
    print(f"\n{controller}: initial {s.pos_err[0]:.2e} m / {s.rot_err[0]:.2e} rad, after 0.8 s max "
          f"{s.pos_err[late].max():.2e} m / {s.rot_err[late].max():.2e} rad ({s.seconds:.1f} s, {s.nfev} evals)")
    assert s.pos_err[0] > 2e-3
    assert s.pos_err[late].max() < min(2e-4, 0.1 * s.pos_err[0])
    assert s.rot_err[late].max() < min(1.5e-3, 0.1 * s.rot_err[0])


def test_flatness_tracks_every_example_model_from_the_exact_state(example):
    """Exact model and initial state, 0.3 s at rtol 1e-10: the closed loop is x^(4) = nu with zero
    error, so what remains is integration and rounding error. Measured 1e-15 .. 6.4e-13 m and
    0 .. 3.6e-13 rad (rot_err is 0 for the translational Delta and the five-bar). Bounds 1e-9 m and
    1e-8 rad: far below any physical error (a 1 um tracking error would mean a wrong model or law)."""
    name, model, traj, _ = example
    s = simulate(model, traj, "flatness", duration=0.3, rtol=1e-10, atol=1e-12, rate=100)
    print(f"\n{name}: flatness, exact start: {s.max_pos_err:.2e} m, {s.max_rot_err:.2e} rad ({s.seconds:.2f} s)")
    assert s.t[-1] == pytest.approx(0.3) and "lost_at" not in s.info
    assert s.x.shape == (31, model.task_dof) and s.u.shape == (31, model.n_actuators)
    assert s.max_pos_err < 1e-9 and s.max_rot_err < 1e-8
    assert np.abs(s.task_err).max() < 1e-8


def test_sea_feedforward_tracks_every_example_model_and_rigid_feedforward_does_not(example):
    """Open loop from the exact state, 0.3 s at rtol 1e-10: the SEA feed-forward (the core's tau, the
    redundant model's from the minimum-norm u) tracks to integration level, the rigid feed-forward
    (springs ignored) does not. Measured: SEA 3e-14 .. 9e-13 m, 0 .. 3.6e-13 rad; rigid 7.9e-6 (4-RRR)
    .. 7.5e-4 m (Delta). Bounds: SEA below 1e-9 m / 1e-8 rad (integration level on a short run), rigid
    at least 1e3 times the SEA error (measured x1e7 .. x1e9)."""
    name, model, traj, _ = example
    kw = dict(duration=0.3, rtol=1e-10, atol=1e-12, rate=100)
    sea = simulate(model, traj, "sea-feedforward", **kw)
    rigid = simulate(model, traj, "rigid-feedforward", **kw)
    print(f"\n{name}: sea-feedforward {sea.max_pos_err:.2e} m, {sea.max_rot_err:.2e} rad; rigid-feedforward "
          f"{rigid.max_pos_err:.2e} m, {rigid.max_rot_err:.2e} rad")
    assert sea.max_pos_err < 1e-9 and sea.max_rot_err < 1e-8
    assert rigid.max_pos_err > 1e3 * max(sea.max_pos_err, 1e-12)


def _internal_force_error(ctrl, x, dx, qm, dqm):
    """|u - u*|: measured spring forces against the minimum-norm ones of the same motion."""
    X, u, du = ctrl.plant_task_derivatives(x, dx, qm, dqm)
    Y = np.zeros((5, len(x)))
    Y[:4] = X
    return float(np.abs(u - ctrl.dyn.inverse(Y)["u"]).max())


def test_flatness_error_follows_the_placed_linear_error_dynamics(example):
    """Exact model, initial offset (2.2-2.4 mm, 0.01 rad): the task-coordinate error e = x_d - x must
    obey e^(4) = -sum K_j e^(j) - K_I z, z' = e (all poles at -p, p = 30 rad/s) exactly, for every
    coordinate of every model, the redundant one included (its law keeps x^(4) = nu with the measured,
    not minimum-norm, spring forces). Measured agreement with the expm solution 1e-11 .. 2e-10 of the
    initial error at rtol 1e-10; bound 1e-6 of it (integration level). The redundant model's internal
    forces (u - u*, J_IK^T (u - u*) = 0) decay with the placed (s + p)^2: measured 7.0e-3 -> 9.0e-6 N m.
    Without the redundant correction of the law the agreement is 2e-5 of the initial error (the test's
    sensitivity)."""
    name, model, traj, offset = example
    p = 30.0
    ref = Reference(model, traj)
    ctrl = Flatness(ref, pole=p)
    y0 = initial_state(ref, 0.0, offset)
    x, dx, qm, dqm = unpack(y0, model)
    X0, _, _ = ctrl.plant_task_derivatives(x, dx, qm, dqm)
    e0 = ref.x(0.0)[:4] - X0  # (4, delta)
    s = simulate(model, traj, ctrl, y0=y0, duration=0.3, rtol=1e-10, atol=1e-12, rate=50)
    g = pole_placement_gains(p, 5)  # K_I, K_0..K_3
    Acl = np.zeros((5, 5))
    Acl[:4, 1:] = np.eye(4)
    Acl[4] = -g
    xi0 = np.vstack([np.zeros(model.task_dof), e0])  # (5, delta): z, e, de, d2e, d3e
    worst = 0.0
    for i, t in enumerate(s.t):
        e_lin = (expm(Acl * t) @ xi0)[1]
        worst = max(worst, np.abs(s.task_err[i] - e_lin).max())
    scale = np.abs(e0[0]).max()
    final = np.abs(s.task_err[-1]).max()
    print(f"\n{name}: flatness vs linear error dynamics: worst {worst:.2e} (initial error {scale:.2e}, "
          f"final {final:.2e}; {s.seconds:.2f} s)")
    assert worst < 1e-6 * scale
    # and the error has decayed: (s + 30)^5 from this start leaves ~12% at 0.3 s
    assert final < 0.25 * scale
    if model.redundant:
        ctrl_state = lambda i: unpack(s.y[i], model)  # noqa: E731
        first = _internal_force_error(ctrl, *ctrl_state(0))
        last = _internal_force_error(ctrl, *ctrl_state(-1))
        print(f"  internal forces |u - u*|: {first:.2e} -> {last:.2e}")
        # (s + 30)^2 over 0.3 s: e^-9 (1 + 9) ~ 1e-3 of the start; bound 1e-2
        assert first > 1e-3 and last < 1e-2 * first


def test_passive_system_conserves_energy(example):
    """tau = 0, D_m = 0, from a moving state of the trajectory (t0 = 0.8 s), 0.1 s: kinetic (mechanism
    1/2 dx^T M_t dx and motors) + gravity + spring energy is constant, for every model (the redundant
    one with all four springs acting). Measured drift 1.3e-12 .. 9.8e-12 J against 0.1-0.7 J exchanged
    between the forms at rtol 1e-10; bound 1e-9 of the energy exchanged (x100 margin)."""
    name, model, traj, _ = example
    plant_model = passive(model)
    assert np.all(plant_model.motor_damping == 0) and len(plant_model.motor_damping) == model.n_actuators
    ref = Reference(plant_model, traj)
    y0 = initial_state(ref, 0.8)
    s = simulate(plant_model, traj, "zero", y0=y0, t0=0.8, duration=0.1, rtol=1e-10, atol=1e-12, rate=100,
                 stop_error=None, integrator="adaptive")
    plant = SeaPkmPlant(plant_model)
    E = [plant.energy(y) for y in s.y]
    total = np.array([e["total"] for e in E])
    exchanged = max(np.ptp([e[k] for e in E]) for k in ("kinetic_mechanism", "kinetic_motors", "gravity", "spring"))
    drift = np.abs(total - total[0]).max()
    print(f"\n{name}: passive energy: drift {drift:.2e} J, energy exchanged {exchanged:.2e} J")
    assert exchanged > 1e-2  # the system really moves (the motors fall freely)
    assert drift < 1e-9 * exchanged


def test_open_loop_feedforward_loses_a_mismatched_plant_and_the_run_stops(model, rehab):
    """The open loop is unstable (docs/simulation.md): with 5% heavier masses the SEA feed-forward
    loses the platform (measured at 0.67 s) and the run stops at the 0.05 m / 0.5 rad threshold."""
    s = simulate(model, rehab, "sea-feedforward", plant_model=scaled_model(model, 1.05), duration=2.0, rate=50)
    assert "lost_at" in s.info and s.info["lost_at"] < 2.0
    assert s.t[-1] <= s.info["lost_at"]
    assert s.pos_err[-1] > 0.01 and s.max_pos_err <= 0.05 + 1e-9


def test_flatness_keeps_the_redundant_model_with_a_mass_mismatch():
    """Redundant 4-RRR (4 springs, 3 task coordinates), plant masses x1.05, offset 2.2 mm / 0.01 rad,
    1.5 s of the circle at rtol 1e-8: the loop stays stable with all four springs acting and the
    internal forces regulated. Measured over [0.8 s, 1.5 s]: 1.3e-4 m / 1.8e-3 rad (the 5% mass error's
    phantom acceleration, as on the torso), internal forces |u - u*| up to 6.6e-4 N m (against the
    nominal model's minimum-norm u* of the plant's motion). Bounds 3e-4 m and 3e-3 rad (x1.6 margin on
    the rotation), internal forces below 1e-2 N m (|u| up to 0.73 N m)."""
    name = "planar_4rrr_redundant"
    traj_name, offset = EXAMPLES[name]
    model = load_model(os.path.join(ROOT, "examples", "models", f"{name}.yaml"))
    traj = load_trajectory(os.path.join(ROOT, "examples", "trajectories", f"{traj_name}.yaml"))
    ref = Reference(model, traj)
    ctrl = Flatness(ref)
    s = simulate(model, traj, ctrl, plant_model=scaled_model(model, 1.05), offset=offset, duration=1.5, rate=20)
    late = s.t >= 0.8
    internal = max(_internal_force_error(ctrl, *unpack(y, model)) for y in s.y[late])
    print(f"\n{name}, masses x1.05: after 0.8 s max {s.pos_err[late].max():.2e} m / {s.rot_err[late].max():.2e} rad, "
          f"internal forces {internal:.2e} N m, |u| {np.abs(s.u).max():.2e} ({s.seconds:.1f} s)")
    assert "lost_at" not in s.info
    assert s.pos_err[late].max() < 3e-4 and s.rot_err[late].max() < 3e-3
    assert internal < 1e-2
