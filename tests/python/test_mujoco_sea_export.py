"""The SEA variant of the MJCF export (seapkm.mjcf.to_mjcf(sea=True)) against seapkm's SEA feed-forward.

Each leg gets a motor slide joint q_m (armature = M_m, damping = D_m, axis normal to gravity) coupled
to the leg's actuated joint by a fixed tendon q_m - theta_a with stiffness K; the motors take tau.

(i) tau from MuJoCo's equations of motion at seapkm's state (now including q_m, dq_m, d2q_m):
    M qacc + bias - qfrc_passive = B_m tau + J_eq^T lambda, with the spring and motor damping forces
    in qfrc_passive. Exact but for the 1e-9 kg stand-in mass of each motor body (against M_m >= 10 kg):
    measured <= 2e-12 relative to max|tau|; tolerance 1e-9.
(ii) MuJoCo driven open loop by seapkm's tau(t) (at the middle of each RK4 step, dt = 2.5e-4 s) from
    the state at t0 tracks the platform trajectory: over 1 s of the torso example measured 4.5e-8 m
    and 1.7e-7 rad; tolerances 5e-6 m and 2e-5 rad (x100). With motor 1's torque +1% the error reaches
    ~9e-3 m: we require > 100x the nominal error and > 1e-3 m.
Runtime: about 3-6 s on one core.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import seapkm
from mujoco_references import (
    compile_mjcf,
    mujoco_inverse_forces,
    random_hexapod,
    random_sinusoid,
    simulate_open_loop,
)

TORSO = "examples/models/recupera_torso.yaml"
TORSO_TRAJ = "examples/trajectories/torso_sinusoid.yaml"
TAU_REL = 1e-9
HORIZON, DT = 1.0, 2.5e-4
POS_TOL, ROT_TOL = 5e-6, 2e-5


@pytest.fixture(scope="module")
def torso(request):
    root = request.config.rootpath
    return seapkm.load_model(str(root / TORSO)), seapkm.load_trajectory(str(root / TORSO_TRAJ))


def test_sea_export_has_motor_joints_springs_and_motor_actuators(torso):
    model, _ = torso
    mj_model, _ = compile_mjcf(model, sea=True)
    assert (mj_model.nv, mj_model.ntendon, mj_model.nu) == (30, 6, 6)
    for l, name in enumerate(model.limb_names):
        jm = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_qm")
        dof = mj_model.jnt_dofadr[jm]
        assert mj_model.dof_armature[dof] == model.motor_inertia[l]
        assert mj_model.dof_damping[dof] == model.motor_damping[l]
        assert abs(mj_model.jnt_axis[jm] @ model.gravity) < 1e-12  # gravity does no work on the motor
        assert mj_model.tendon_stiffness[l] == model.stiffness[l]
        assert mj_model.actuator_trnid[l, 0] == jm


@pytest.mark.parametrize("which", ["torso", "random"])
def test_tau_matches_mujoco_equations_of_motion_with_sea_export(torso, which):
    if which == "torso":
        model, traj = torso
    else:
        model, traj = random_hexapod(17), random_sinusoid(17)
    times = np.linspace(0.0, traj.duration, 7)
    res = seapkm.solve(model, traj, times=times)
    mj_model, mj_data = compile_mjcf(model, sea=True)
    worst = 0.0
    for i in range(len(times)):
        tau, info = mujoco_inverse_forces(model, res, i, mj_model, mj_data, sea=True)
        assert info["residual"] < 1e-12 and info["gap_pos"] < 1e-10, info
        worst = max(worst, float(np.abs(tau - res.tau[i]).max() / np.abs(res.tau[i]).max()))
    print(f"\n(i) SEA export, {which}: worst relative tau disagreement vs MuJoCo {worst:.2e}")
    assert worst < TAU_REL


def test_mujoco_sea_driven_by_tau_tracks_the_platform_and_1pct_error_is_detected(torso):
    model, traj = torso
    _, pe, re, secs = simulate_open_loop(model, traj, 0.0, HORIZON, DT, sea=True)
    scale = np.ones(6)
    scale[0] = 1.01
    _, pp, rp, _ = simulate_open_loop(model, traj, 0.0, HORIZON, DT, sea=True, scale=scale)
    print(f"\n(ii) SEA torso, {HORIZON} s, dt {DT}: nominal max error {pe.max():.2e} m, {re.max():.2e} rad; "
          f"motor 1 +1%: {pp.max():.2e} m, {rp.max():.2e} rad ({secs:.2f} s of MuJoCo per run)")
    assert pe.max() < POS_TOL and re.max() < ROT_TOL
    assert pp.max() > 1e-3 and pp.max() > 100 * pe.max() and rp.max() > 100 * re.max()
