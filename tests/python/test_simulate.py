"""Closed-loop simulation of the SEA-driven torso PKM (python/seapkm/simulate.py, controllers.py).

Figures measured on the shipped torso example (docs/simulation.md); every bound below is stated
with its margin. Runtime: about 35 s on one loaded core (each simulated second costs 1-5 s of Python).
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


def test_plant_on_the_reference_has_the_reference_accelerations(model, rehab):
    """At the exact state, with the SEA feed-forward tau, dV_p and d2q_m are the reference's."""
    ref = Reference(model, rehab)
    plant = SeaPkmPlant(model)
    for t in (0.3, 1.1, 4.2):
        r = ref.at(t)
        y = initial_state(ref, t)
        dy = plant.derivative(y, r["tau"])
        # rounding level: relative 1e-10 of the accelerations' scale
        assert np.allclose(dy[7:13], r["platform_twist"][1], rtol=0, atol=1e-9)
        assert np.allclose(dy[19:25], r["d2qm"], rtol=0, atol=1e-9)
        assert np.allclose(dy[13:19], r["dqm"], rtol=0, atol=1e-15)


def test_sea_feedforward_tracks_to_integration_tolerance_and_rigid_feedforward_does_not(model, rehab):
    """First second of the rehab exercise from the exact initial state, rtol 1e-10, atol 1e-12.

    Measured: sea-feedforward 4.7e-13 m / 8.8e-13 rad (rounding/integration level), rigid-feedforward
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


def test_flatness_error_follows_the_placed_linear_error_dynamics(model, rehab):
    """Exact model, initial offset: the task-coordinate error e = x_d - x must obey
    e^(4) = -sum K_j e^(j) - K_I z, z' = e (all poles at -p) exactly, for every coordinate."""
    p = 20.0
    ref = Reference(model, rehab)
    ctrl = Flatness(ref, pole=p)
    y0 = initial_state(ref, 0.0, OFFSET)
    pose, V, qm, dqm = unpack(y0)
    x0, _ = ctrl.plant_task_derivatives(pose, V, qm, dqm)
    e0 = ref.x(0.0)[:4] - x0  # (4, 6)
    s = simulate(model, rehab, ctrl, y0=y0, duration=0.6, rtol=1e-10, atol=1e-12, rate=50)
    g = pole_placement_gains(p, 5)  # K_I, K_0..K_3
    Acl = np.zeros((5, 5))
    Acl[:4, 1:] = np.eye(4)
    Acl[4] = -g
    xi0 = np.vstack([np.zeros(6), e0])  # (5, 6): z, e, de, d2e, d3e
    xd = rehab.derivatives(s.t)[:, 0]
    worst = 0.0
    for i, t in enumerate(s.t):
        e_lin = (expm(Acl * t) @ xi0)[1]
        worst = max(worst, np.abs((xd[i] - s.x[i]) - e_lin).max())
    scale = np.abs(e0[0]).max()
    print(f"\nflatness vs linear error dynamics: worst {worst:.2e} (initial error {scale:.2e})")
    # integration-level agreement: 1e-6 of the initial error
    assert worst < 1e-6 * scale
    # and the error has decayed (measured to 2.2% of the start by 0.6 s with (s + 20)^5)
    assert np.abs(xd[-1] - s.x[-1]).max() < 5e-2 * scale


def test_passive_system_conserves_energy(model):
    """tau = 0, D_m = 0, from a moving state of the sinusoid: kinetic (mechanism and motors) + gravity
    + spring energy is constant. Measured drift 6.6e-12 J against 5.3 J exchanged between the forms
    over 0.3 s at rtol 1e-10; bound 1e-9 of the energy exchanged (x1000 margin)."""
    traj = load_trajectory(SINUSOID)
    plant_model = passive(model)
    ref = Reference(plant_model, traj)
    y0 = initial_state(ref, 0.8)
    s = simulate(plant_model, traj, "zero", y0=y0, t0=0.8, duration=0.3, rtol=1e-10, atol=1e-12, rate=100)
    plant = SeaPkmPlant(plant_model)
    E = [plant.energy(y) for y in s.y]
    total = np.array([e["total"] for e in E])
    exchanged = max(np.ptp([e[k] for e in E]) for k in ("kinetic_mechanism", "kinetic_motors", "gravity", "spring"))
    drift = np.abs(total - total[0]).max()
    print(f"\npassive energy: drift {drift:.2e} J, energy exchanged {exchanged:.2e} J")
    assert exchanged > 1e-2  # the system really moves (the motors fall freely)
    assert drift < 1e-9 * exchanged


def test_open_loop_feedforward_loses_a_mismatched_plant_and_the_run_stops(model, rehab):
    """The open loop is unstable (docs/simulation.md): with 5% heavier masses the SEA feed-forward
    loses the platform (measured at 0.67 s) and the run stops at the 0.05 m / 0.5 rad threshold."""
    s = simulate(model, rehab, "sea-feedforward", plant_model=scaled_model(model, 1.05), duration=2.0, rate=50)
    assert "lost_at" in s.info and s.info["lost_at"] < 2.0
    assert s.t[-1] <= s.info["lost_at"]
    assert s.pos_err[-1] > 0.01 and s.max_pos_err <= 0.05 + 1e-9
