"""seapkm's SEA-PKM simulator against MuJoCo (seapkm.mjcf's sea=True export: motor slide joints with
armature M_m and damping D_m, tendon springs K to the legs' actuated joints, platform closed with
connect constraints at the S centres).

Both are driven open loop by the same tau(t) from the same state on the torso sinusoid (t0 = 0.5 s,
the platform moving) for 0.5 s; MuJoCo with RK4, dt = 2.5e-4 s, tau sampled at the middle of each
step; seapkm with DOP853 at rtol 1e-10.

- tau = SEA feed-forward: both follow the reference. Measured: seapkm 1.8e-13 m / 3.7e-13 rad, MuJoCo
  1.1e-8 m / 3.8e-8 rad. Bounds 1e-6 m / 1e-5 rad.
- tau = rigid feed-forward: the platform leaves the reference (lag and ringing, 6.4e-5 m / 3.5e-4 rad),
  and the two simulators must agree on that motion. Measured disagreement 1.1e-8 m / 3.8e-8 rad
  (MuJoCo's soft-constraint drift and its RK4 step error). Bounds 1e-6 m, 1e-5 rad (x30 margin), and
  below 1e-2 of the deviation.
Runtime: about 3 s.
"""

import os

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
mjcf = pytest.importorskip("seapkm.mjcf")

from seapkm import Solver, load_model, load_trajectory  # noqa: E402
from seapkm.controllers import Reference  # noqa: E402
from seapkm.simulate import simulate  # noqa: E402
from seapkm.task_dynamics import rotation_error, simulation_options  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
MODEL = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
SINUSOID = os.path.join(ROOT, "examples", "trajectories", "torso_sinusoid.yaml")
T0, HORIZON, DT, EVERY = 0.5, 0.5, 2.5e-4, 4  # output every 4 MuJoCo steps = 1 ms


@pytest.fixture(scope="module")
def setup():
    model = load_model(MODEL)
    traj = load_trajectory(SINUSOID)
    mj_model = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(model, sea=True, timestep=DT, integrator="RK4"))
    return model, traj, mj_model


def _tau(model, traj, name, t):
    ref = Reference(model, traj).batch(t)
    if name == "sea-feedforward":
        return ref["tau"]
    return ref["u"] + model.motor_inertia * ref["d2theta"] + model.motor_damping * ref["dtheta"]


def _mujoco_run(model, traj, mj_model, name):
    """Platform poses of MuJoCo at t0 + k * EVERY * DT, driven by the controller's tau(t)."""
    n = int(round(HORIZON / DT))
    steps = T0 + np.arange(n) * DT
    tau = _tau(model, traj, name, steps + 0.5 * DT)
    start = Solver(model, simulation_options()).solve_task_batch(traj.derivatives([T0]))
    data = mujoco.MjData(mj_model)
    qpos, qvel, _ = mjcf.mujoco_state(mj_model, model, start["q"][0], start["dq"][0], start["platform_pose"][0],
                                      start["platform_twist"][0, 0], qm=start["qm"][0], dqm=start["dqm"][0])
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    mujoco.mj_forward(mj_model, data)  # body poses of the initial state
    body = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "platform")
    poses = []
    for k in range(n + 1):
        if k % EVERY == 0:
            P = np.eye(4)
            P[:3, :3] = data.xmat[body].reshape(3, 3)
            P[:3, 3] = data.xpos[body]
            poses.append(P)
        if k < n:
            data.ctrl[:] = tau[k]
            mujoco.mj_step(mj_model, data)
    assert np.all(np.isfinite(data.qpos)), "MuJoCo diverged"
    return np.array(poses)


def _errors(A, B):
    pos = np.linalg.norm(A[:, :3, 3] - B[:, :3, 3], axis=1)
    rot = np.array([rotation_error(a[:3, :3], b[:3, :3]) for a, b in zip(A, B)])
    return pos, rot


@pytest.mark.parametrize("name", ["sea-feedforward", "rigid-feedforward"])
def test_seapkm_simulator_and_mujoco_agree_under_the_same_motor_forces(setup, name):
    model, traj, mj_model = setup
    sim = simulate(model, traj, name, t0=T0, duration=HORIZON, rtol=1e-10, atol=1e-12, rate=1.0 / (EVERY * DT))
    mj = _mujoco_run(model, traj, mj_model, name)
    assert mj.shape == sim.pose.shape
    dev_pos, dev_rot = sim.pos_err, sim.rot_err            # seapkm vs reference
    mj_pos, mj_rot = _errors(mj, sim.ref_pose)              # MuJoCo vs reference
    gap_pos, gap_rot = _errors(mj, sim.pose)                # MuJoCo vs seapkm
    print(f"\n{name}: seapkm vs reference {dev_pos.max():.2e} m / {dev_rot.max():.2e} rad, MuJoCo vs reference "
          f"{mj_pos.max():.2e} m / {mj_rot.max():.2e} rad, MuJoCo vs seapkm {gap_pos.max():.2e} m / "
          f"{gap_rot.max():.2e} rad")
    assert gap_pos.max() < 1e-6 and gap_rot.max() < 1e-5
    if name == "sea-feedforward":
        assert dev_pos.max() < 1e-6 and dev_rot.max() < 1e-5
        assert mj_pos.max() < 1e-6 and mj_rot.max() < 1e-5
    else:
        assert dev_pos.max() > 1e-5
        assert gap_pos.max() < 1e-2 * dev_pos.max() and gap_rot.max() < 1e-2 * dev_rot.max()
