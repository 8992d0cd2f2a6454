"""seapkm's SEA-PKM simulator against MuJoCo on every example model (seapkm.mjcf's sea=True export:
motor slide joints with armature M_m and damping D_m, tendon springs K to the actuated joints, loops
closed by connect or weld constraints as seapkm.mjcf's docstring explains).

Both are driven open loop by the same tau(t) from the same state (t0 with the platform moving) for
0.5 s; MuJoCo with RK4, dt = 2.5e-4 s, tau sampled at the middle of each step; seapkm with DOP853 at
rtol 1e-10. The five-bar's massless end pin has no MuJoCo body (its position only).

- tau = SEA feed-forward: both follow the reference. Measured: seapkm <= 3.4e-12 m / 2.9e-12 rad,
  MuJoCo <= 5.9e-8 m / 4.3e-7 rad (Delta; torso 1.1e-8 m / 3.8e-8 rad). Bounds 1e-6 m / 1e-5 rad.
- tau = rigid feed-forward: the platform leaves the reference (lag and ringing, 1e-5 .. 1.7e-3 m),
  and the two simulators must agree on that motion. Measured disagreement <= 5.5e-8 m / 4.5e-7 rad
  (MuJoCo's soft-constraint drift and its RK4 step error). Bounds 1e-6 m, 1e-5 rad, and below 1e-2
  of the deviation (of the rotation's too where the platform turns: not the Delta's).
Runtime: about 6 s on one core.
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
# model, trajectory, t0 (s): every example, the platform moving at t0
EXAMPLES = {
    "torso": ("recupera_torso", "torso_sinusoid", 0.5),
    "planar_3rrr": ("planar_3rrr", "planar_3rrr_circle", 0.5),
    "five_bar": ("five_bar", "five_bar_circle", 0.5),
    "delta_3ruu": ("delta_3ruu", "delta_pick", 0.1),
    "planar_4rrr_redundant": ("planar_4rrr_redundant", "planar_4rrr_circle", 0.5),
}
HORIZON, DT, EVERY = 0.5, 2.5e-4, 4  # output every 4 MuJoCo steps = 1 ms


@pytest.fixture(scope="module", params=list(EXAMPLES))
def setup(request):
    model_name, traj_name, t0 = EXAMPLES[request.param]
    model = load_model(os.path.join(ROOT, "examples", "models", f"{model_name}.yaml"))
    traj = load_trajectory(os.path.join(ROOT, "examples", "trajectories", f"{traj_name}.yaml"))
    mj_model = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(model, sea=True, timestep=DT, integrator="RK4"))
    return request.param, model, traj, t0, mj_model


def _tau(model, traj, name, t):
    ref = Reference(model, traj).batch(t)
    if name == "sea-feedforward":
        return ref["tau"]
    return ref["u"] + model.motor_inertia * ref["d2theta"] + model.motor_damping * ref["dtheta"]


def _mujoco_run(model, traj, t0, mj_model, name):
    """Platform poses of MuJoCo at t0 + k * EVERY * DT, driven by the controller's tau(t) (for an
    export without a platform body, the five-bar's massless pin: its position, identity rotation)."""
    n = int(round(HORIZON / DT))
    steps = t0 + np.arange(n) * DT
    tau = _tau(model, traj, name, steps + 0.5 * DT)
    start = Solver(model, simulation_options()).solve_task_batch(traj.derivatives([t0]))
    data = mujoco.MjData(mj_model)
    qpos, qvel, _ = mjcf.mujoco_state(mj_model, model, start["q"][0], start["dq"][0], start["platform_pose"][0],
                                      start["platform_twist"][0, 0], qm=start["qm"][0], dqm=start["dqm"][0])
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    mujoco.mj_forward(mj_model, data)  # body poses of the initial state
    body = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "platform")
    site = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_SITE, "platform")
    poses = []
    for k in range(n + 1):
        if k % EVERY == 0:
            P = np.eye(4)
            if body >= 0:
                P[:3, :3] = data.xmat[body].reshape(3, 3)
                P[:3, 3] = data.xpos[body]
            else:
                P[:3, 3] = data.site_xpos[site]
            poses.append(P)
        if k < n:
            data.ctrl[:] = tau[k]
            mujoco.mj_step(mj_model, data)
            mujoco.mj_kinematics(mj_model, data)  # body poses of the new state
    assert np.all(np.isfinite(data.qpos)), "MuJoCo diverged"
    return np.array(poses), body >= 0


def _errors(A, B, rotation=True):
    pos = np.linalg.norm(A[:, :3, 3] - B[:, :3, 3], axis=1)
    rot = np.array([rotation_error(a[:3, :3], b[:3, :3]) for a, b in zip(A, B)]) if rotation else np.zeros(len(A))
    return pos, rot


@pytest.mark.parametrize("name", ["sea-feedforward", "rigid-feedforward"])
def test_seapkm_simulator_and_mujoco_agree_under_the_same_motor_forces(setup, name):
    example, model, traj, t0, mj_model = setup
    sim = simulate(model, traj, name, t0=t0, duration=HORIZON, rtol=1e-10, atol=1e-12, rate=1.0 / (EVERY * DT))
    mj, has_rotation = _mujoco_run(model, traj, t0, mj_model, name)
    assert mj.shape == sim.pose.shape
    dev_pos, dev_rot = sim.pos_err, sim.rot_err                       # seapkm vs reference
    mj_pos, mj_rot = _errors(mj, sim.ref_pose, has_rotation)          # MuJoCo vs reference
    gap_pos, gap_rot = _errors(mj, sim.pose, has_rotation)            # MuJoCo vs seapkm
    print(f"\n{example} {name}: seapkm vs reference {dev_pos.max():.2e} m / {dev_rot.max():.2e} rad, MuJoCo vs "
          f"reference {mj_pos.max():.2e} m / {mj_rot.max():.2e} rad, MuJoCo vs seapkm {gap_pos.max():.2e} m / "
          f"{gap_rot.max():.2e} rad")
    assert gap_pos.max() < 1e-6 and gap_rot.max() < 1e-5
    if name == "sea-feedforward":
        assert dev_pos.max() < 1e-6 and dev_rot.max() < 1e-5
        assert mj_pos.max() < 1e-6 and mj_rot.max() < 1e-5
    else:
        assert dev_pos.max() > 1e-5
        assert gap_pos.max() < 1e-2 * dev_pos.max()
        if has_rotation and dev_rot.max() > 1e-5:  # (the Delta's platform cannot turn)
            assert gap_rot.max() < 1e-2 * dev_rot.max()
