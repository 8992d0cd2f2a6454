"""Forward dynamics and closed-loop simulation of the SEA-driven PKM (docs/simulation.md).

A model with delta task coordinates and n_a actuators has the state y (2 delta + 2 n_a,): task
coordinates x and rates dx (the model's, in its order; the platform pose is that of x,
seapkm.task_dynamics.task_pose), motor coordinates q_m (n_a) and velocities dq_m (n_a). Equations:

    u = K (q_m - theta_a(x))                            (spring forces, all n_a of them)
    M_t(x) d2x + c_t(x, dx) + g_t(x) = J_IK^T(x) u      (task dynamics, seapkm.task_dynamics)
    M_m d2q_m + D_m dq_m = tau - u                      (motors)

Integration: by default the C++ fixed-step RK4 (seapkm._core.SeaSimulator, docs/simulation.md "C++
integrator"), one step per control period (control_rate, optional substeps), the built-in
controllers evaluated in C++; integrator="adaptive" is the scipy.integrate.solve_ivp route (DOP853
by default, rtol/atol exposed), the reference.
"""

from __future__ import annotations

import copy
import io
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from seapkm import _core
from seapkm.controllers import (Controller, Flatness, MotorPD, Reference, RigidFeedforward, SeaFeedforward, ZeroForce,
                                make_controller)
from seapkm.io_utils import atomic_write_text
from seapkm.pkm import Pkm, model_from_dict
from seapkm.solve import SolveError, Solver
from seapkm.task_dynamics import TaskDynamics, rotation_error, simulation_options, task_pose
from seapkm.trajectory import Trajectory

__all__ = ["SeaPkmPlant", "Simulation", "SimulationError", "simulate", "scaled_model", "initial_state",
           "quat_to_matrix", "matrix_to_quat", "passive", "plot_tracking", "pack", "unpack", "n_state"]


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
    spec["actuators"]["motor_damping"] = [0.0] * model.n_actuators
    return model_from_dict(spec, source=model.source)


def n_state(model: Pkm) -> int:
    """Length of the plant state: 2 delta + 2 n_a."""
    return 2 * model.task_dof + 2 * model.n_actuators


def pack(x, dx, qm, dqm) -> np.ndarray:
    """State vector (x, dx, q_m, dq_m)."""
    return np.concatenate([np.asarray(x, float), np.asarray(dx, float), np.asarray(qm, float),
                           np.asarray(dqm, float)])


def unpack(y, model: Pkm):
    """(x (delta,), dx (delta,), qm (n_a,), dqm (n_a,)) from a state vector of the model."""
    d, n = model.task_dof, model.n_actuators
    return y[:d], y[d:2 * d], y[2 * d:2 * d + n], y[2 * d + n:2 * d + 2 * n]


class SeaPkmPlant:
    """Forward dynamics of the SEA-driven PKM (the 'true' plant; its model may be mismatched)."""

    def __init__(self, model: Pkm, options=None):
        self.model = model
        self.dyn = TaskDynamics(model, options)
        self.K = model.stiffness
        self.M_m = model.motor_inertia
        self.D_m = model.motor_damping
        self.n_state = n_state(model)

    def derivative(self, y, tau) -> np.ndarray:
        """dy/dt (2 delta + 2 n_a,) under the motor forces tau (n_a,)."""
        x, dx, qm, dqm = unpack(y, self.model)
        terms = self.dyn.terms(x, dx)
        u = self.K * (qm - terms.theta)
        d2x = terms.acceleration(u)
        d2qm = (tau - u - self.D_m * dqm) / self.M_m
        return np.concatenate([dx, d2x, dqm, d2qm])

    def spring_forces(self, y) -> np.ndarray:
        x, dx, qm, dqm = unpack(y, self.model)
        X = np.zeros((5, self.model.task_dof))
        X[0] = x
        return self.K * (qm - self.dyn.inverse(X)["theta"])

    def energy(self, y) -> dict:
        """Kinetic (mechanism 1/2 dx^T M_t dx, motors 1/2 M_m dq_m^2), gravity and spring energy (J)."""
        x, dx, qm, dqm = unpack(y, self.model)
        terms = self.dyn.terms(x, dx)
        e = {
            "kinetic_mechanism": terms.kinetic_energy(dx),
            "kinetic_motors": 0.5 * float(np.sum(self.M_m * dqm**2)),
            "gravity": self.dyn.potential_energy(x),
            "spring": 0.5 * float(np.sum(self.K * (qm - terms.theta) ** 2)),
        }
        e["total"] = sum(e.values())
        return e


def check_offset(model: Pkm, offset) -> np.ndarray:
    """The offset as delta floats (one per task coordinate of the model), or a ValueError."""
    off = np.asarray(offset, float).reshape(-1)
    if off.shape != (model.task_dof,) or not np.all(np.isfinite(off)):
        raise ValueError(f"offset: expected {model.task_dof} finite numbers, one per task coordinate "
                         f"[{', '.join(model.task)}] (m, rad), got {np.asarray(offset).tolist()}")
    return off


def initial_state(reference: Reference, t0: float = 0.0, offset=None) -> np.ndarray:
    """State on the reference at t0, optionally with the platform displaced by a task-coordinate offset.

    Without offset: the reference task coordinates and rates, and the motor state q_m, dq_m of the
    SEA feed-forward (the exact initial state). With offset (delta values, one per task coordinate
    of the model, m or rad): the platform at the task coordinates x_d(t0) + offset with the
    reference rates, the motors where the springs carry the reference forces at that pose:
    q_m = theta_a + K^-1 u_d, dq_m = dtheta_a + K^-1 du_d.
    """
    model = reference.model
    ref = reference.at(t0)
    xd = reference.x(t0)
    K = model.stiffness
    if offset is None:
        return pack(xd[0], xd[1], ref["qm"], ref["dqm"])
    off = check_offset(model, offset)
    if not np.any(off):
        return pack(xd[0], xd[1], ref["qm"], ref["dqm"])
    x = xd.copy()
    x[0] += off
    x[2:] = 0.0
    s = Solver(model, reference.solver.options).solve_task(x)
    qm = s["theta"] + ref["u"] / K
    dqm = s["dtheta"] + ref["du"] / K
    return pack(x[0], x[1], qm, dqm)


def pose_errors(model: Pkm, x, x_ref) -> tuple[float, float]:
    """(|r - r_d| in m, angle of R_d^T R in rad) of task coordinates x against x_ref (delta,)."""
    P, Q = task_pose(model, x), task_pose(model, x_ref)
    return float(np.linalg.norm(P[:3, 3] - Q[:3, 3])), rotation_error(Q[:3, :3], P[:3, :3])


@dataclass
class Simulation:
    """A simulated run at the output times, for a model of delta task coordinates and n_a actuators.

    t (N,); y (N, 2 delta + 2 n_a) the plant state; x, dx (N, delta) the plant's task coordinates
    and rates (names in ``task``); x_ref (N, delta) the reference's; pose (N, 4, 4) and twist (N, 6)
    the platform pose and body twist; qm, dqm, tau, u (N, n_a); ref_pose (N, 4, 4); pos_err (N,)
    |r - r_d| in m; rot_err (N,) angle of R_d^T R in rad.
    """

    t: np.ndarray
    y: np.ndarray
    task: list
    x: np.ndarray
    dx: np.ndarray
    x_ref: np.ndarray
    pose: np.ndarray
    twist: np.ndarray
    qm: np.ndarray
    dqm: np.ndarray
    tau: np.ndarray
    u: np.ndarray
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

    @property
    def task_err(self) -> np.ndarray:
        """(N, delta) x_ref - x."""
        return self.x_ref - self.x

    def columns(self) -> dict:
        cols = {"t": self.t, "pos_err": self.pos_err, "rot_err": self.rot_err}
        for j, name in enumerate(self.task):
            cols[name] = self.x[:, j]
        for j, name in enumerate(self.task):
            cols[f"d{name}"] = self.dx[:, j]
        for j, name in enumerate(self.task):
            cols[f"{name}_ref"] = self.x_ref[:, j]
        quat = np.array([matrix_to_quat(P[:3, :3]) for P in self.pose]).reshape(-1, 4)
        for j, name in enumerate(("r_x", "r_y", "r_z")):
            cols[name] = self.pose[:, j, 3]
        for j, name in enumerate(("quat_w", "quat_x", "quat_y", "quat_z")):
            cols[name] = quat[:, j]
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
             gains: dict | None = None, options=None, stop_error: tuple[float, float] | None = (0.05, 0.5),
             integrator: str = "rk4", control_rate: float = 1000.0, substeps: int = 1, hold: bool = False
             ) -> Simulation:
    """Simulate the SEA-PKM plant (plant_model, default: model) under a controller designed on model.

    controller: a name of seapkm.controllers.CONTROLLERS or a Controller; gains: keyword arguments
    of its constructor. duration: simulated time from t0 (default: to the trajectory's end). rate:
    output samples per second (default: the trajectory's rate). offset: initial offset of the
    model's delta task coordinates (see initial_state); y0: an explicit initial state (x, dx, q_m,
    dq_m) instead. stop_error: (m, rad) position and orientation errors at which tracking counts as
    lost and the run stops (the open-loop feed-forward laws are unstable, so long runs diverge);
    info["lost_at"] is then that time. None: never stop. The plant model must have the model's
    task coordinates and actuators (e.g. seapkm.simulate.scaled_model).

    integrator: "rk4" (default) the C++ fixed-step RK4, one step per control period 1/control_rate
    (Hz) split into `substeps` RK4 steps, the controller evaluated in C++ (a custom Controller
    through a Python callback) at every RK4 stage, or with hold=True once per control period and
    held (zero-order hold; integral states advanced by forward Euler); an output rate given must
    divide control_rate (the default is the trajectory's rate, or the nearest rate that divides
    control_rate); tracking loss is checked per control period. rtol, atol, method and
    max_step apply to "adaptive" only: scipy's solve_ivp with the controller evaluated at every
    right-hand side (the reference).
    """
    import time

    options = options if options is not None else simulation_options()
    reference = Reference(model, trajectory, options)
    if isinstance(controller, Controller):
        ctrl = controller
    else:
        ctrl = make_controller(controller, reference, **(gains or {}))
    plant = SeaPkmPlant(plant_model if plant_model is not None else model, options)
    if plant.model.task != model.task or plant.model.n_actuators != model.n_actuators:
        raise ValueError(f"plant_model: task [{', '.join(plant.model.task)}] with {plant.model.n_actuators} "
                         f"actuators, the controller's model [{', '.join(model.task)}] with {model.n_actuators}")
    ns = plant.n_state
    if y0 is None:
        y0 = initial_state(reference, t0, offset)
    y0 = np.asarray(y0, float)
    if y0.shape[0] < ns:
        raise ValueError(f"y0: expected {ns} numbers (x, dx, q_m, dq_m), got {y0.shape[0]}")
    nz = ctrl.n_state
    y0 = np.concatenate([y0[:ns], np.zeros(nz)])
    T = trajectory.duration - t0 if duration is None else float(duration)
    if T <= 0:
        raise ValueError(f"duration: expected a positive simulated time, got {T}")
    if rate is None:
        rate = float(trajectory.rate)
        if integrator == "rk4" and np.isfinite(control_rate) and control_rate > 0:
            # the RK4 route outputs at control ticks: the trajectory's rate if it divides the control
            # rate, else the nearest rate that does (e.g. 125 Hz for a 120 Hz file at 1 kHz)
            rate = float(control_rate) / max(1, round(float(control_rate) / rate))
    else:
        rate = float(rate)
    n = int(np.floor(T * rate + 1e-9)) + 1
    t_eval = t0 + np.arange(n) / rate
    t_eval = t_eval[t_eval <= t0 + T + 1e-12]
    d = model.task_dof
    if integrator == "rk4":
        return _simulate_rk4(reference, ctrl, plant, y0, t0, T, rate, control_rate, substeps, hold, stop_error,
                             options)
    if integrator != "adaptive":
        raise ValueError(f"integrator: expected 'rk4' or 'adaptive', got {integrator!r}")

    def rhs(t, y):
        x, dx, qm, dqm = unpack(y, model)
        tau, dz = ctrl.output(t, x, dx, qm, dqm, y[ns:])
        return np.concatenate([plant.derivative(y, tau), dz]) if nz else plant.derivative(y, tau)

    events = None
    if stop_error is not None:
        pos_stop, rot_stop = float(stop_error[0]), float(stop_error[1])

        def lost(t, y):
            # > 0 while tracking: the larger of the two errors relative to its threshold, minus 1
            pos, rot = pose_errors(model, y[:d], reference.x(t)[0])
            return 1.0 - max(pos / pos_stop, rot / rot_stop)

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
    result.info["integrator"] = "adaptive"
    if sol.status == 1:
        result.info["lost_at"] = float(sol.t_events[0][0])
    return result


def _cpp_controller(ctrl: Controller) -> tuple[str, dict]:
    """The C++ controller of a Python one: (name, keyword arguments of _core.SeaSimulator)."""
    kind = type(ctrl)
    if kind is SeaFeedforward:
        return "sea-feedforward", {}
    if kind is RigidFeedforward:
        return "rigid-feedforward", {}
    if kind is ZeroForce:
        return "zero", {}
    if kind is MotorPD:
        return "pd", {"kp": np.asarray(ctrl.kp, float), "kd": np.asarray(ctrl.kd, float)}
    if kind is Flatness:
        gains = np.concatenate([[ctrl.k_int], ctrl.gains]) if ctrl.integral else np.asarray(ctrl.gains)
        return "flatness", {"pole": ctrl.pole, "integral": ctrl.integral, "gains": [float(g) for g in gains],
                            "internal_pole": ctrl.internal_pole}

    def callback(t, x, dx, qm, dqm, z):
        return ctrl.output(t, x, dx, qm, dqm, z)

    return "python", {"callback": callback, "callback_states": int(ctrl.n_state)}


def _simulate_rk4(reference, ctrl, plant, y0, t0, T, rate, control_rate, substeps, hold, stop_error,
                  options) -> Simulation:
    """The C++ fixed-step RK4 route of simulate()."""
    model = reference.model
    control_rate = float(control_rate)
    substeps = int(substeps)
    if not (np.isfinite(control_rate) and control_rate > 0) or substeps < 1:
        raise ValueError(f"control_rate: expected a positive rate in Hz, substeps >= 1; got {control_rate:g}, "
                         f"{substeps}")
    n_periods = int(np.floor(T * control_rate + 1e-9))
    if n_periods < 1:
        raise ValueError(f"duration: {T:g} s is shorter than one control period (1/{control_rate:g} s)")
    every = control_rate / rate
    record_every = int(round(every))
    if record_every < 1 or abs(every - record_every) > 1e-9 * every:
        raise ValueError(f"rate: the output rate {rate:g} Hz must divide the control rate {control_rate:g} Hz "
                         f"(integrator 'rk4'); choose --rate, or integrator 'adaptive'")
    # the reference at every RK4 stage time: a table at half the integration step
    h = 1.0 / (control_rate * substeps)
    n_ref = 2 * n_periods * substeps + 1
    t_ref = t0 + np.arange(n_ref) * (h / 2)
    table = np.ascontiguousarray(reference.trajectory.derivatives(t_ref), dtype=float)
    name, kwargs = _cpp_controller(ctrl)
    stop = (np.inf, np.inf) if stop_error is None else (float(stop_error[0]), float(stop_error[1]))
    sim = _core.SeaSimulator(plant.model._model, model._model, name, float(t0), h / 2, table, step=1.0 / control_rate,
                             substeps=substeps, hold=bool(hold), options=options, stop_position=stop[0],
                             stop_rotation=stop[1], **kwargs)
    ns = plant.n_state
    y_init = np.zeros(sim.n_state)
    y_init[:ns] = y0[:ns]
    out = sim.run(float(t0), y_init, n_periods, record_every)
    if not out["ok"]:
        raise SimulationError(f"the plant left the solvable workspace at t = {out['failed_time']:.6g} s: "
                              f"{out['message']}")
    k = int(out["records"])
    result = _collect(out["t"][:k], out["y"][:k], reference, ctrl, plant, int(out["plant_evaluations"]),
                      float(out["seconds"]), options, tau=out["tau"][:k])
    result.info.update({"integrator": "rk4", "control_rate": control_rate, "substeps": substeps, "hold": bool(hold),
                        "steps": int(out["steps"]), "controller_evaluations": int(out["controller_evaluations"]),
                        "cpu_seconds": float(out["cpu_seconds"])})
    if out["lost"]:
        result.info["lost_at"] = float(out["lost_at"])
    return result


def _collect(t, Y, reference, ctrl, plant, nfev, seconds, options, tau=None) -> Simulation:
    model = plant.model
    d, ns = model.task_dof, plant.n_state
    N = len(t)
    x, dx = Y[:, :d], Y[:, d:2 * d]
    qm, dqm = Y[:, 2 * d:ns - model.n_actuators], Y[:, ns - model.n_actuators:ns]
    X = np.zeros((N, 5, d))
    X[:, 0], X[:, 1] = x, dx
    out = Solver(model, options).solve_task_batch(X, t)
    u = plant.K * (qm - out["theta"])
    xr = reference.trajectory.derivatives(t)
    ref_pose = np.array([task_pose(reference.model, xr[i, 0]) for i in range(N)]).reshape(N, 4, 4)
    if tau is None:
        tau = np.array([ctrl.output(t[i], x[i], dx[i], qm[i], dqm[i], Y[i, ns:])[0] for i in range(N)])
    poses = out["platform_pose"]
    pos_err = np.linalg.norm(poses[:, :3, 3] - ref_pose[:, :3, 3], axis=1)
    rot_err = np.array([rotation_error(ref_pose[i, :3, :3], poses[i, :3, :3]) for i in range(N)])
    return Simulation(t=t, y=Y[:, :ns], task=list(model.task), x=x.copy(), dx=dx.copy(), x_ref=xr[:, 0].copy(),
                      pose=poses, twist=out["platform_twist"][:, 0].copy(), qm=qm.copy(), dqm=dqm.copy(),
                      tau=tau.reshape(N, model.n_actuators), u=u, ref_pose=ref_pose, pos_err=pos_err,
                      rot_err=rot_err, controller=ctrl.describe(), nfev=nfev, seconds=seconds,
                      info={"controller_state": Y[:, ns:]})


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
