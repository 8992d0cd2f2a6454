"""MuJoCo as the plant, seapkm only as the controller (issue 10, item 5): the planar 3-RRR's SEA
export (seapkm.mjcf, sea=True) is stepped by MuJoCo; at every step the flatness-based tracking law
(seapkm.controllers.Flatness) reads MuJoCo's state (platform x, y, c and rates, motor positions and
rates) and sets the motor forces. From the same initial offset, seapkm's own simulator with the
same law must give the same tracking error curve.

Tolerances. The law is sampled as on hardware: evaluated once per period DT = 0.5 ms from the
measured state and held (MuJoCo: one RK4 step per period; seapkm's simulator: hold=True, four RK4
substeps per period). A held law tracks with a residual proportional to the period (measured final
error 8.0e-5 / 4.0e-5 / 1.6e-5 m at DT = 0.5 / 0.25 / 0.1 ms, from an initial 2.2e-3 m); the
continuous law (seapkm, adaptive) brings the error to 8e-9 m. Measured: MuJoCo and seapkm's held
loop end at 7.97e-5 and 7.89e-5 m, the largest gap between their error curves 7e-6 m (MuJoCo's
soft loop-closure constraints and its single RK4 step per period). Bounds: both below 5 % of the
initial error at the end, the curves within 2e-5 m (1 % of the initial error), the continuous law
below 1e-4 of the initial error (measured 3.6e-6: four poles at -20 1/s).
"""

import os

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from seapkm import load_model, load_trajectory  # noqa: E402
from seapkm import mjcf  # noqa: E402
from seapkm.controllers import Flatness, Reference  # noqa: E402
from seapkm.simulate import initial_state, simulate  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
DT, HORIZON, T0, POLE = 5e-4, 1.0, 0.5, 20.0
OFFSET = [0.002, -0.001, 0.01]  # m, m, rad


def _task_state_from_mujoco(mj_model, data, model, body, motor_adr):
    """x, dx (task x, y, c) of the platform body and q_m, dq_m of the motor joints."""
    R_home, p_home = model.platform_home[:3, :3], model.platform_home[:3, 3]
    R = data.xmat[body].reshape(3, 3)
    rel = R_home.T @ R
    x = np.array([data.xpos[body][0] - p_home[0], data.xpos[body][1] - p_home[1], np.arctan2(rel[1, 0], rel[0, 0])])
    vel = np.zeros(6)
    mujoco.mj_objectVelocity(mj_model, data, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)  # (omega, v), world
    dx = np.array([vel[3], vel[4], vel[2]])
    qm = np.array([data.qpos[a] for a, _ in motor_adr])
    dqm = np.array([data.qvel[d] for _, d in motor_adr])
    return x, dx, qm, dqm


def test_flatness_law_drives_mujoco_like_seapkms_simulator():
    model = load_model(os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"))
    traj = load_trajectory(os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_circle.yaml"))
    reference = Reference(model, traj)
    law = Flatness(reference, pole=POLE, integral=False)

    # seapkm's own closed loop from the offset state: the same sampled law (evaluated once per
    # period DT and held), and the continuous law as the ideal
    gains = {"pole": POLE, "integral": False}
    sim = simulate(model, traj, "flatness", t0=T0, duration=HORIZON, offset=OFFSET, rate=100.0, gains=gains,
                   integrator="rk4", control_rate=1.0 / DT, substeps=4, hold=True)
    ideal = simulate(model, traj, "flatness", t0=T0, duration=HORIZON, offset=OFFSET, rate=100.0, gains=gains,
                     integrator="adaptive", rtol=1e-10, atol=1e-12)

    # MuJoCo from the same state: the plant state y0 = (x, dx, q_m, dq_m) mapped to joints
    y0 = initial_state(reference, T0, OFFSET)
    d, n = model.task_dof, model.n_actuators
    x0, dx0, qm0, dqm0 = y0[:d], y0[d:2 * d], y0[2 * d:2 * d + n], y0[2 * d + n:]
    from seapkm import Solver

    X = np.zeros((5, d))
    X[0], X[1] = x0, dx0
    state = Solver(model).solve_task(X)
    mj_model = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(model, sea=True, timestep=DT, integrator="RK4"))
    data = mujoco.MjData(mj_model)
    qpos, qvel, _ = mjcf.mujoco_state(mj_model, model, state["q"], state["dq"], state["platform_pose"],
                                      state["platform_twist"][0], qm=qm0, dqm=dqm0)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(mj_model, data)
    body = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "platform")
    motor_adr = []
    for label in mjcf.actuator_labels(model):
        jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, f"{label}_qm")
        motor_adr.append((mj_model.jnt_qposadr[jid], mj_model.jnt_dofadr[jid]))

    every = int(round(0.01 / DT))
    errors, times = [], []
    for k in range(int(round(HORIZON / DT)) + 1):
        t = T0 + k * DT
        x, dx, qm, dqm = _task_state_from_mujoco(mj_model, data, model, body, motor_adr)
        if k % every == 0:
            times.append(t)
            errors.append(np.linalg.norm(x[:2] - reference.x(t)[0, :2]))
        data.ctrl[:] = law(t, x, dx, qm, dqm)
        mujoco.mj_step(mj_model, data)
    assert np.all(np.isfinite(data.qpos)), "MuJoCo diverged"
    errors = np.array(errors)
    seapkm_errors = np.interp(times, sim.t, sim.pos_err)
    gap = np.abs(errors - seapkm_errors).max()
    print(f"\nMuJoCo in the loop: initial error {errors[0]:.3g} m, final {errors[-1]:.3g} m; seapkm's "
          f"simulator final {seapkm_errors[-1]:.3g} m; largest gap between the curves {gap:.3g} m")
    assert errors[0] > 1e-3
    assert errors[-1] < 0.05 * errors[0] and seapkm_errors[-1] < 0.05 * seapkm_errors[0]
    assert ideal.pos_err[-1] < 1e-4 * errors[0]  # the continuous law: (s + 20)^4 poles, 3.6e-6 measured
    assert gap < 2e-5
