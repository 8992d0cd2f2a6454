"""Forward dynamics and closed-loop simulation of the SEA-driven PKM (docs/simulation.md).

State y (25,): platform position r (world, 3), orientation as a unit quaternion (w, x, y, z) (4),
platform body twist V_p = (omega; v) (platform frame, 6), motor coordinates q_m (6) and velocities
dq_m (6). Equations:

    dr = R v,   dquat = 1/2 quat * (0, omega)           (no Euler angles inside the integrator)
    u = K (q_m - theta_a(C_p))                          (spring forces)
    M_t dV_p + c_t + g_t = J_a^T u                      (task dynamics, seapkm.task_dynamics)
    M_m d2q_m + D_m dq_m = tau - u                      (motors)

The quaternion is normalised wherever it is read, so its norm drifting at tolerance level never
distorts R. Integration: scipy.integrate.solve_ivp (DOP853 by default) with rtol/atol exposed.
"""

from __future__ import annotations

import copy
import io
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from seapkm.controllers import Controller, Reference, make_controller
from seapkm.io_utils import atomic_write_text
from seapkm.pkm import Pkm, model_from_dict
from seapkm.solve import SolveError, Solver
from seapkm.task_dynamics import TaskDynamics, rotation_error, simulation_options, task_from_platform
from seapkm.trajectory import TASK_NAMES, Trajectory

__all__ = ["SeaPkmPlant", "Simulation", "SimulationError", "simulate", "scaled_model", "initial_state",
           "quat_to_matrix", "matrix_to_quat", "passive", "plot_tracking"]

N_STATE = 25


class SimulationError(RuntimeError):
    """The integration failed (solver error, singular pose); names the time."""


def quat_to_matrix(q) -> np.ndarray:
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(R) -> np.ndarray:
    """Unit quaternion (w, x, y, z) with w >= 0 (Shepperd's branch choice)."""
    tr = np.trace(R)
    cands = [tr, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(cands))
    if k == 0:
        w = 0.5 * np.sqrt(1 + tr)
        q = np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)])
    else:
        i, j, m = k - 1, k % 3, (k + 1) % 3
        s = 0.5 * np.sqrt(1 + R[i, i] - R[j, j] - R[m, m])
        q = np.empty(4)
        q[1 + i] = s
        q[0] = (R[m, j] - R[j, m]) / (4 * s)
        q[1 + j] = (R[j, i] + R[i, j]) / (4 * s)
        q[1 + m] = (R[m, i] + R[i, m]) / (4 * s)
    return q if q[0] >= 0 else -q


def _quat_rate(q, w) -> np.ndarray:
    """1/2 q * (0, w) for a body angular velocity w."""
    qw, qx, qy, qz = q
    return 0.5 * np.array([
        -qx * w[0] - qy * w[1] - qz * w[2],
        qw * w[0] + qy * w[2] - qz * w[1],
        qw * w[1] + qz * w[0] - qx * w[2],
        qw * w[2] + qx * w[1] - qy * w[0],
    ])


def scaled_model(model: Pkm, mass_scale: float) -> Pkm:
    """A copy of the model with every platform and limb mass and inertia multiplied by mass_scale
    (centres of mass unchanged; the motors' M_m, D_m and the springs' K unchanged)."""
    spec = copy.deepcopy(model.spec)
    s = float(mass_scale)
    spec["platform"]["mass"] = float(spec["platform"]["mass"]) * s
    if "inertia" in spec["platform"]:
        spec["platform"]["inertia"] = (np.asarray(spec["platform"]["inertia"], float) * s).tolist()
    for limb in spec["limbs"]:
        for body in limb["bodies"]:
            body["mass"] = float(body["mass"]) * s
            if "inertia" in body:
                body["inertia"] = (np.asarray(body["inertia"], float) * s).tolist()
    spec["name"] = f"{model.name} (masses x{s:g})"
    return model_from_dict(spec, source=model.source)


def passive(model: Pkm) -> Pkm:
    """A copy of the model without motor damping (for the energy check)."""
    spec = copy.deepcopy(model.spec)
    spec["actuators"]["motor_damping"] = [0.0] * model.n_limbs
    return model_from_dict(spec, source=model.source)


def pack(pose, V, qm, dqm) -> np.ndarray:
    return np.concatenate([pose[:3, 3], matrix_to_quat(pose[:3, :3]), V, qm, dqm])


def unpack(y):
    """(pose (4, 4), V (6,), qm (6,), dqm (6,)) from a state vector."""
    pose = np.eye(4)
    pose[:3, :3] = quat_to_matrix(y[3:7])
    pose[:3, 3] = y[:3]
    return pose, y[7:13], y[13:19], y[19:25]


class SeaPkmPlant:
    """Forward dynamics of the SEA-driven PKM (the 'true' plant; its model may be mismatched)."""

    def __init__(self, model: Pkm, options=None):
        self.model = model
        self.dyn = TaskDynamics(model, options)
        self.K = model.stiffness
        self.M_m = model.motor_inertia
        self.D_m = model.motor_damping

    def derivative(self, y, tau) -> np.ndarray:
        pose, V, qm, dqm = unpack(y)
        terms = self.dyn.terms(pose, V)
        u = self.K * (qm - terms.theta)
        dV = terms.acceleration(u)
        d2qm = (tau - u - self.D_m * dqm) / self.M_m
        dy = np.empty(N_STATE)
        dy[:3] = pose[:3, :3] @ V[3:]
        q = y[3:7] / np.linalg.norm(y[3:7])
        dy[3:7] = _quat_rate(q, V[:3])
        dy[7:13] = dV
        dy[13:19] = dqm
        dy[19:25] = d2qm
        return dy

    def spring_forces(self, y) -> np.ndarray:
        pose, V, qm, dqm = unpack(y)
        return self.K * (qm - self.dyn.inverse(pose, V, np.zeros(6))["theta"])

    def energy(self, y) -> dict:
        """Kinetic (mechanism 1/2 V^T M_t V, motors 1/2 M_m dq_m^2), gravity and spring energy (J)."""
        pose, V, qm, dqm = unpack(y)
        terms = self.dyn.terms(pose, V)
        e = {
            "kinetic_mechanism": terms.kinetic_energy(V),
            "kinetic_motors": 0.5 * float(np.sum(self.M_m * dqm**2)),
            "gravity": self.dyn.potential_energy(pose),
            "spring": 0.5 * float(np.sum(self.K * (qm - terms.theta) ** 2)),
        }
        e["total"] = sum(e.values())
        return e


def initial_state(reference: Reference, t0: float = 0.0, offset=None) -> np.ndarray:
    """State on the reference at t0, optionally with the platform displaced by a task-coordinate offset.

    Without offset: the reference pose, twist and motor state q_m, dq_m of the SEA feed-forward
    (the exact initial state). With offset (x, y, z in m, a, b, c in rad): the platform at the task
    coordinates x_d(t0) + offset with the reference task velocity, the motors where the springs
    carry the reference forces at that pose: q_m = theta_a + K^-1 u_d, dq_m = dtheta_a + K^-1 du_d.
    """
    ref = reference.at(t0)
    K = reference.model.stiffness
    if offset is None or not np.any(np.asarray(offset, float)):
        return pack(ref["platform_pose"], ref["platform_twist"][0], ref["qm"], ref["dqm"])
    x = reference.x(t0).copy()
    x[0] += np.asarray(offset, float)
    x[2:] = 0.0
    s = Solver(reference.model, reference.solver.options).solve_task(x)
    qm = s["theta"] + ref["u"] / K
    dqm = s["dtheta"] + ref["du"] / K
    return pack(s["platform_pose"], s["platform_twist"][0], qm, dqm)


@dataclass
class Simulation:
    """A simulated run at the output times.

    t (N,); pose (N, 4, 4); twist (N, 6); qm, dqm, tau, u (N, 6); x (N, 6) task coordinates of the
    platform; ref_pose (N, 4, 4); pos_err (N,) |r - r_d| in m; rot_err (N,) angle of R_d^T R in rad.
    """

    t: np.ndarray
    y: np.ndarray
    pose: np.ndarray
    twist: np.ndarray
    qm: np.ndarray
    dqm: np.ndarray
    tau: np.ndarray
    u: np.ndarray
    x: np.ndarray
    ref_pose: np.ndarray
    pos_err: np.ndarray
    rot_err: np.ndarray
    controller: str
    nfev: int
    seconds: float
    info: dict = field(default_factory=dict)

    @property
    def max_pos_err(self) -> float:
        return float(self.pos_err.max())

    @property
    def max_rot_err(self) -> float:
        return float(self.rot_err.max())

    def columns(self) -> dict:
        cols = {"t": self.t, "pos_err": self.pos_err, "rot_err": self.rot_err}
        for j, name in enumerate(TASK_NAMES):
            cols[name] = self.x[:, j]
        for j, name in enumerate(("r_x", "r_y", "r_z", "quat_w", "quat_x", "quat_y", "quat_z")):
            cols[name] = self.y[:, j]
        for j, name in enumerate(("omega_x", "omega_y", "omega_z", "v_x", "v_y", "v_z")):
            cols[name] = self.twist[:, j]
        for key in ("qm", "dqm", "tau", "u"):
            arr = getattr(self, key)
            for i in range(arr.shape[1]):
                cols[f"{key}_{i + 1}"] = arr[:, i]
        return cols

    def to_csv(self, path: str) -> None:
        """tracking.csv (whole or not at all)."""
        cols = self.columns()
        buf = io.StringIO()
        buf.write(",".join(cols) + "\n")
        np.savetxt(buf, np.column_stack(list(cols.values())), delimiter=",", fmt="%.17g")
        atomic_write_text(path, buf.getvalue())


def simulate(model: Pkm, trajectory: Trajectory, controller="sea-feedforward", *, plant_model: Pkm | None = None,
             duration: float | None = None, t0: float = 0.0, offset=None, y0=None, rtol: float = 1e-8,
             atol: float = 1e-10, method: str = "DOP853", rate: float | None = None, max_step: float = np.inf,
             gains: dict | None = None, options=None, stop_error: tuple[float, float] | None = (0.05, 0.5)
             ) -> Simulation:
    """Simulate the SEA-PKM plant (plant_model, default: model) under a controller designed on model.

    controller: a name of seapkm.controllers.CONTROLLERS or a Controller; gains: keyword arguments
    of its constructor. duration: simulated time from t0 (default: to the trajectory's end). rate:
    output samples per second (default: the trajectory's rate). offset: initial task-coordinate
    offset (see initial_state); y0: an explicit initial state instead. stop_error: (m, rad) position
    and orientation errors at which tracking counts as lost and the run stops (the open-loop
    feed-forward laws are unstable, so long runs diverge); info["lost_at"] is then that time.
    None: never stop.
    """
    import time

    options = options if options is not None else simulation_options()
    reference = Reference(model, trajectory, options)
    if isinstance(controller, Controller):
        ctrl = controller
    else:
        ctrl = make_controller(controller, reference, **(gains or {}))
    plant = SeaPkmPlant(plant_model if plant_model is not None else model, options)
    if y0 is None:
        y0 = initial_state(reference, t0, offset)
    nz = ctrl.n_state
    y0 = np.concatenate([np.asarray(y0, float)[:N_STATE], np.zeros(nz)])
    T = trajectory.duration - t0 if duration is None else float(duration)
    if T <= 0:
        raise ValueError(f"duration: expected a positive simulated time, got {T}")
    rate = trajectory.rate if rate is None else float(rate)
    n = int(np.floor(T * rate + 1e-9)) + 1
    t_eval = t0 + np.arange(n) / rate
    t_eval = t_eval[t_eval <= t0 + T + 1e-12]

    def rhs(t, y):
        pose, V, qm, dqm = unpack(y)
        tau, dz = ctrl.output(t, pose, V, qm, dqm, y[N_STATE:])
        return np.concatenate([plant.derivative(y, tau), dz]) if nz else plant.derivative(y, tau)

    events = None
    if stop_error is not None:
        pos_stop, rot_stop = float(stop_error[0]), float(stop_error[1])

        def lost(t, y):
            # > 0 while tracking: the larger of the two errors relative to its threshold, minus 1
            P = reference.at(t)["platform_pose"]
            R = quat_to_matrix(y[3:7])
            return 1.0 - max(np.linalg.norm(y[:3] - P[:3, 3]) / pos_stop, rotation_error(P[:3, :3], R) / rot_stop)

        lost.terminal = True
        lost.direction = -1
        events = [lost]

    start = time.perf_counter()
    try:
        sol = solve_ivp(rhs, (t0, t0 + T), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                        max_step=max_step, events=events)
    except SolveError as e:
        raise SimulationError(f"the plant left the solvable workspace: {e}") from None
    seconds = time.perf_counter() - start
    if sol.status == -1:
        raise SimulationError(f"integration failed at t = {sol.t[-1]:.6g} s: {sol.message}")
    result = _collect(sol.t, sol.y.T, reference, ctrl, plant, sol.nfev, seconds, options)
    if sol.status == 1:
        result.info["lost_at"] = float(sol.t_events[0][0])
    return result


def _collect(t, Y, reference, ctrl, plant, nfev, seconds, options) -> Simulation:
    N = len(t)
    Y = Y.copy()
    Y[:, 3:7] /= np.linalg.norm(Y[:, 3:7], axis=1)[:, None]
    poses = np.empty((N, 4, 4))
    for i in range(N):
        poses[i] = unpack(Y[i])[0]
    twists = np.zeros((N, 4, 6))
    twists[:, 0] = Y[:, 7:13]
    out = Solver(plant.model, options).solve_pose_batch(poses, twists, t)
    u = plant.K * (Y[:, 13:19] - out["theta"])
    ref = reference.batch(t)
    tau = np.array([ctrl.output(t[i], poses[i], Y[i, 7:13], Y[i, 13:19], Y[i, 19:25], Y[i, N_STATE:])[0]
                    for i in range(N)])
    pos_err = np.linalg.norm(poses[:, :3, 3] - ref["platform_pose"][:, :3, 3], axis=1)
    rot_err = np.array([rotation_error(ref["platform_pose"][i, :3, :3], poses[i, :3, :3]) for i in range(N)])
    x = np.array([task_from_platform(plant.model, poses[i], np.zeros(6), np.zeros(6), np.zeros(6))[0]
                  for i in range(N)])
    return Simulation(t=t, y=Y[:, :N_STATE], pose=poses, twist=Y[:, 7:13], qm=Y[:, 13:19], dqm=Y[:, 19:25], tau=tau, u=u, x=x,
                      ref_pose=ref["platform_pose"], pos_err=pos_err, rot_err=rot_err, controller=ctrl.describe(),
                      nfev=nfev, seconds=seconds, info={"controller_state": Y[:, N_STATE:]})


def plot_tracking(sims: dict, path: str, title: str = "") -> None:
    """Error plots comparing runs (e.g. one per controller): position and orientation error over
    time on log axes, one line per entry of sims (label -> Simulation); written to path (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, sim in sims.items():
        floor = 1e-16
        axes[0].semilogy(sim.t, np.maximum(sim.pos_err, floor), label=label)
        axes[1].semilogy(sim.t, np.maximum(sim.rot_err, floor), label=label)
    axes[0].set_ylabel("position error (m)")
    axes[1].set_ylabel("orientation error (rad)")
    axes[1].set_xlabel("t (s)")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
