"""Task-space equations of motion of a PKM, from the recursive inverse dynamics of the C++ core.

A model has delta task coordinates x (an ordered subset of x, y, z, a, b, c; the others stay 0):
platform position = home + (x, y, z), R = R_home Rx(a) Ry(b) Rz(c) (docs/formats.md). The solver
assembles the task-space equations ``J_IK^T u = b`` (docs/theory.md sections 7 and 9), J_IK^T
(delta x n_a) the transposed actuator inverse-kinematics Jacobian (dtheta_a = J_IK dx) and
b = H^T (W_p + sum_l J_l^+T Q_l), H (6 x delta) the task screws (V_p = H dx). b is affine in the task
acceleration d2x:

    b(x, dx, d2x) = M_t(x) d2x + c_t(x, dx) + g_t(x),

so one batch of delta + 2 samples at the same x (d2x in {0, e_1..e_delta} at the given dx, and
dx = d2x = 0) gives every term: with u_k the solver's forces (the unique solution, or the
weighted minimum-norm one of a redundant model; J_IK^T u_k = b_k either way),

    U = [u_k - u_0] (n_a x delta),   M_t = J_IK^T U,   c_t + g_t = J_IK^T u_0,   g_t = J_IK^T u_rest.

The rigid mechanism driven by any actuator forces u (n_a,; for a redundant model all of them act)
then moves with (poster eq. 1)

    M_t d2x + c_t + g_t = J_IK^T u   =>   d2x = M_t^-1 J_IK^T (u - u_0)   (= U^-1 (u - u_0) if n_a = delta).

J_IK^T comes from the solver's task equations, or for the 6-DOF hexapod (solved in platform-twist
space, A u = b_twist) as H^T A with H from :func:`task_screws`. Twists are body-fixed (omega; v),
wrenches (moment; force), in the platform frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seapkm.pkm import TASK_NAMES, Pkm
from seapkm.solve import SolveError, Solver, SolverOptions

__all__ = [
    "TaskDynamics",
    "TaskTerms",
    "skew",
    "so3_log",
    "se3_log",
    "se3_exp",
    "spatial_inertia",
    "rotation_error",
    "task_from_platform",
    "task_index",
    "full_task",
    "task_pose",
    "task_screws",
    "euler_body_rates",
    "simulation_options",
]


def simulation_options(max_condition: float = 1e8):
    """Solver options for simulation: joint-limit checks off (a simulated plant may leave the
    planned stroke), singularities still reported."""
    return SolverOptions(max_condition=max_condition, check_joint_limits=False)


# -- small Lie-group helpers (numpy, single samples) --------------------------------------------

def skew(a) -> np.ndarray:
    """3x3 skew matrix: skew(a) @ b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def so3_log(R) -> np.ndarray:
    """Rotation vector of R (angle in [0, pi])."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = np.linalg.norm(w) / 2.0
    angle = np.arctan2(s, c)
    if angle < 1e-6:
        return w / 2.0 * (1.0 + angle**2 / 6.0)
    if np.pi - angle < 1e-6:
        # near pi: axis from the symmetric part
        B = (R + np.eye(3)) / 2.0
        k = int(np.argmax(np.diag(B)))
        axis = B[:, k] / np.sqrt(max(B[k, k], 1e-300))
        axis *= np.sign(axis @ w) if axis @ w != 0 else 1.0
        return axis * angle
    return w * (angle / (2.0 * s))


def rotation_error(R_a, R_b) -> float:
    """Angle (rad) of R_a^T R_b."""
    return float(np.linalg.norm(so3_log(R_a.T @ R_b)))


def se3_log(C) -> np.ndarray:
    """Twist X = (omega; v) with exp(X^) = C."""
    R, p = C[:3, :3], C[:3, 3]
    w = so3_log(R)
    th = np.linalg.norm(w)
    W = skew(w)
    if th < 1e-4:
        coef = 1.0 / 12.0 + th**2 / 720.0
    else:
        coef = (1.0 - th * np.sin(th) / (2.0 * (1.0 - np.cos(th)))) / th**2
    Vinv = np.eye(3) - 0.5 * W + coef * W @ W
    return np.concatenate([w, Vinv @ p])


def se3_exp(X) -> np.ndarray:
    """4x4 pose exp(X^) for a twist X = (omega; v)."""
    w, v = np.asarray(X[:3], float), np.asarray(X[3:], float)
    th = np.linalg.norm(w)
    W = skew(w)
    if th < 1e-4:
        a, b, c = 1.0 - th**2 / 6.0, 0.5 - th**2 / 24.0, 1.0 / 6.0 - th**2 / 120.0
    else:
        a, b, c = np.sin(th) / th, (1.0 - np.cos(th)) / th**2, (th - np.sin(th)) / th**3
    C = np.eye(4)
    C[:3, :3] = np.eye(3) + a * W + b * W @ W
    C[:3, 3] = (np.eye(3) + b * W + c * W @ W) @ v
    return C


def spatial_inertia(mass, com, inertia_com) -> np.ndarray:
    """6x6 body inertia [[Theta, m d~], [-m d~, m I]] in a frame, COM at d, inertia about the COM."""
    d = skew(com)
    M = np.zeros((6, 6))
    M[:3, :3] = inertia_com + mass * d.T @ d
    M[:3, 3:] = mass * d
    M[3:, :3] = -mass * d
    M[3:, 3:] = mass * np.eye(3)
    return M


# -- task coordinates <-> platform motion -------------------------------------------------------

_AXES = np.eye(3)


def _cross(a, b) -> np.ndarray:
    # np.cross is slow for single 3-vectors
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _rot(k, q):
    c, s = np.cos(q), np.sin(q)
    if k == 0:
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if k == 1:
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def euler_body_rates(th, dth, d2th, d3th):
    """Body angular velocity and its first two derivatives of R = Rx(a) Ry(b) Rz(c).

    The forward recursion of docs/theory.md section 3 (angular parts) on the chain of three
    rotations about their own x, y, z axes: (omega, domega, d2omega), each (3,).
    """
    w = np.zeros(3)
    dw = np.zeros(3)
    d2w = np.zeros(3)
    for k in range(3):
        Rt = _rot(k, th[k]).T
        X = _AXES[k]
        w = Rt @ w + X * dth[k]
        dw = Rt @ dw + X * d2th[k] - dth[k] * _cross(X, w)
        d2w = (Rt @ d2w + X * d3th[k]
               - _cross(X, d2th[k] * w + 2.0 * dth[k] * dw + dth[k] ** 2 * _cross(X, w)))
    return w, dw, d2w


def task_from_platform(model: Pkm, pose, V, dV, d2V) -> np.ndarray:
    """(4, delta) task coordinates x, dx, d2x, d3x of the model from the platform pose and body
    twist derivatives.

    Inverse of the task -> platform map (R = R_home Rx(a) Ry(b) Rz(c)); valid away from b = +-pi/2.
    """
    H = model.platform_home
    R, r = pose[:3, :3], pose[:3, 3]
    Rr = H[:3, :3].T @ R
    a = np.arctan2(-Rr[1, 2], Rr[2, 2])
    b = np.arctan2(Rr[0, 2], np.hypot(Rr[1, 2], Rr[2, 2]))
    c = np.arctan2(-Rr[0, 1], Rr[0, 0])
    th = np.array([a, b, c])
    w, v = V[:3], V[3:]
    dw, dv = dV[:3], dV[3:]
    d2w, d2v = d2V[:3], d2V[3:]
    # omega = E dth, E = [Rz^T Ry^T e_x, Rz^T e_y, e_z]; higher orders by the affine structure
    Rz, Ry = _rot(2, c), _rot(1, b)
    E = np.column_stack([Rz.T @ Ry.T @ _AXES[0], Rz.T @ _AXES[1], _AXES[2]])
    zero = np.zeros(3)
    dth = np.linalg.solve(E, w)
    _, f1, _ = euler_body_rates(th, dth, zero, zero)
    d2th = np.linalg.solve(E, dw - f1)
    _, _, f2 = euler_body_rates(th, dth, d2th, zero)
    d3th = np.linalg.solve(E, d2w - f2)
    # position: d/dt (R y) = R (dy + omega x y)
    w2 = dv + _cross(w, v)
    w3 = d2v + _cross(dw, v) + _cross(w, dv) + _cross(w, w2)
    out = np.empty((4, 6))
    out[0, :3] = r - H[:3, 3]
    out[1, :3] = R @ v
    out[2, :3] = R @ w2
    out[3, :3] = R @ w3
    out[:, 3:] = np.array([th, dth, d2th, d3th])
    return out[:, task_index(model)]


# -- task coordinates of a model ------------------------------------------------------------------

def task_index(model: Pkm) -> np.ndarray:
    """Indices of the model's task coordinates in (x, y, z, a, b, c)."""
    return np.array([TASK_NAMES.index(n) for n in model.task], int)


def full_task(model: Pkm, x) -> np.ndarray:
    """The six coordinates (x, y, z, a, b, c) of the model's delta task coordinates (others 0);
    x (..., delta) -> (..., 6)."""
    x = np.asarray(x, float)
    out = np.zeros(x.shape[:-1] + (6,))
    out[..., task_index(model)] = x
    return out


def task_pose(model: Pkm, x) -> np.ndarray:
    """4x4 platform pose of the task coordinates x (delta,): position home + (x, y, z),
    R = R_home Rx(a) Ry(b) Rz(c), the coordinates outside the task at 0."""
    q = full_task(model, x)
    C = model.platform_home.copy()
    C[:3, 3] = C[:3, 3] + q[:3]
    C[:3, :3] = C[:3, :3] @ _rot(0, q[3]) @ _rot(1, q[4]) @ _rot(2, q[5])
    return C


def task_screws(model: Pkm, x) -> np.ndarray:
    """H (6, delta): the platform body twist V_p = H dx of task-coordinate rates (platform frame).

    Columns of the task chain's Jacobian: v = R^T d(x, y, z), omega = E d(a, b, c) with
    E = [Rz^T Ry^T e_x, Rz^T e_y, e_z].
    """
    q = full_task(model, x)
    R = task_pose(model, x)[:3, :3]
    Ry, Rz = _rot(1, q[4]), _rot(2, q[5])
    H = np.zeros((6, 6))
    H[3:, :3] = R.T
    H[:3, 3:] = np.column_stack([Rz.T @ Ry.T @ _AXES[0], Rz.T @ _AXES[1], _AXES[2]])
    return H[:, task_index(model)]


# -- task-space dynamics -------------------------------------------------------------------------

@dataclass
class TaskTerms:
    """Task-space dynamics at one state (x, dx) of a model with delta task coordinates, n_a actuators.

    M (delta, delta): task mass matrix M_t (platform and limbs); bias (delta,): c_t + g_t; gravity
    (delta,): g_t; J_T (delta, n_a): J_IK^T; U (n_a, delta): du/d(d2x) of the solver's forces (U =
    J_IK^-T M_t unless redundant); u0 (n_a,): the solver's forces of the motion with d2x = 0
    (J_IK^T u0 = bias); theta, dtheta (n_a,): actuated joint coordinates and rates; pose (4, 4),
    twist (6,): platform pose and body twist; actuation_condition: the solver's condition number.
    """

    M: np.ndarray
    bias: np.ndarray
    gravity: np.ndarray
    J_T: np.ndarray
    U: np.ndarray
    u0: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    pose: np.ndarray
    twist: np.ndarray
    actuation_condition: float
    redundant: bool = False

    def acceleration(self, u) -> np.ndarray:
        """Forward dynamics of the rigid mechanism: d2x with M_t d2x + bias = J_IK^T u, for any u (n_a,)."""
        du = np.asarray(u, float) - self.u0
        if not self.redundant:
            return np.linalg.solve(self.U, du)
        return np.linalg.solve(self.M, self.J_T @ du)

    def kinetic_energy(self, dx) -> float:
        """1/2 dx^T M_t dx: kinetic energy of platform and limbs."""
        dx = np.asarray(dx, float)
        return 0.5 * float(dx @ self.M @ dx)


class TaskDynamics:
    """Task-space dynamics M_t, bias and gravity force of a PKM from the inverse dynamics.

    Each :meth:`terms` call is one C++ batch of delta + 2 samples at the given task coordinates.
    Not thread-safe (one Solver inside).
    """

    def __init__(self, model: Pkm, options=None):
        self.model = model
        self.delta = model.task_dof
        self.n_a = model.n_actuators
        self.redundant = bool(model.redundant)
        self.twist_space = bool(model._model.twist_space_square)
        self.solver = Solver(model, options if options is not None else simulation_options())
        n = self.delta
        # sample 0: at rest (gravity); 1: (x, dx, 0); 2..n+1: (x, dx, e_k)
        self._X = np.zeros((n + 2, 5, n))
        for k in range(n):
            self._X[k + 2, 2, k] = 1.0
        self._one = np.zeros((1, 5, n))
        self._potential_data = None

    def _solve(self, X) -> dict:
        # the C++ batch call without the Python-side input checks (inputs built here, finite
        # unless the integrator diverged, which the solver reports as a failed sample)
        out = self.solver._solver.solve_task_batch(X)
        if out["failed_index"] >= 0:
            raise SolveError(f"task coordinates {np.round(X[0, 0], 9).tolist()}: {out['message']}")
        return out

    def jacobian_transpose(self, x) -> np.ndarray:
        """J_IK^T (delta, n_a) at the solver's last sample, which must be at task coordinates x."""
        if self.twist_space:
            return task_screws(self.model, x).T @ np.asarray(self.solver._solver.actuator_matrix()[0])
        return np.array(self.solver._solver.task_equations()[0])

    def task_equations(self):
        """(J_IK^T, dJ_IK^T, d2J_IK^T) at the solver's last sample (not for the 6-DOF hexapod)."""
        if self.twist_space:
            raise NotImplementedError("the 6-DOF hexapod is solved in platform-twist space")
        out = self.solver._solver.task_equations()
        return np.array(out[0]), np.array(out[1]), np.array(out[2])

    def terms(self, x, dx) -> TaskTerms:
        """M_t, bias, gravity, J_IK^T, U, u0, theta, dtheta at the task coordinates x and rates dx."""
        X = self._X
        X[:, 0] = x
        X[1:, 1] = dx
        out = self._solve(X)
        J_T = self.jacobian_transpose(x)
        u = out["u"]
        U = (u[2:] - u[1]).T
        return TaskTerms(M=J_T @ U, bias=J_T @ u[1], gravity=J_T @ u[0], J_T=J_T, U=U, u0=u[1].copy(),
                         theta=out["theta"][1].copy(), dtheta=out["dtheta"][1].copy(),
                         pose=out["platform_pose"][1].copy(), twist=out["platform_twist"][1, 0].copy(),
                         actuation_condition=float(out["actuation_condition"][1]), redundant=self.redundant)

    def inverse(self, X) -> dict:
        """One sample of the solver for X (5, delta) (x and 4 derivatives): its dict of outputs."""
        self._one[0] = X
        out = self._solve(self._one)
        return {k: (v[0] if isinstance(v, np.ndarray) else v) for k, v in out.items()}

    def third_derivative(self, terms: TaskTerms, x, dx, d2x, u, du) -> np.ndarray:
        """d3x of a motion (x, dx, d2x) whose actuator forces are u and their rate du (n_a,).

        Differentiating the task equations, J_IK^T du + dJ_IK^T u = db with db affine in d3x
        through M_t. Unless redundant the solver's du is J_IK^-T (db - dJ_IK^T u), affine in d3x
        with the matrix U: d3x = U^-1 (du - du|_{d3x = 0}). Redundant: with (u*, du*) the solver's
        minimum-norm forces at d3x = 0, M_t d3x = J_IK^T (du - du*) + dJ_IK^T (u - u*).
        """
        X = np.zeros((5, self.delta))
        X[0], X[1], X[2] = x, dx, d2x
        s = self.inverse(X)
        du = np.asarray(du, float)
        if not self.redundant:
            return np.linalg.solve(terms.U, du - s["du"])
        J_T, dJ_T, _ = self.task_equations()
        return np.linalg.solve(terms.M, J_T @ (du - s["du"]) + dJ_T @ (np.asarray(u, float) - s["u"]))

    # -- energy --------------------------------------------------------------------------------
    def _potential_setup(self):
        g = np.asarray(self.model.gravity, float)
        bodies = []
        # home body frames: the limb body poses with the platform at home (task coordinates 0)
        home_frames = self.limb_body_poses(np.zeros(self.delta))
        for l in range(self.model.n_limbs):
            frames = home_frames[l]
            for k, body in enumerate(self.model.spec["limbs"][l]["bodies"]):
                m = float(body["mass"])
                if m == 0.0:
                    continue
                com_home = np.append(np.asarray(body["com"], float), 1.0)
                bodies.append((l, k, m, (np.linalg.inv(frames[k]) @ com_home)))
        p = self.model.spec["platform"]
        self._potential_data = (g, bodies, float(p["mass"]), np.append(np.asarray(p.get("com", [0, 0, 0]), float), 1.0))

    def potential_energy(self, x) -> float:
        """Gravity potential -sum m_i g . c_i of platform and limb bodies (world COMs), zero at the origin."""
        if self._potential_data is None:
            self._potential_setup()
        g, bodies, m_p, com_p = self._potential_data
        C = self.limb_body_poses(x)
        e = -m_p * float(g @ (task_pose(self.model, x) @ com_p)[:3])
        for l, k, m, c in bodies:
            e -= m * float(g @ (C[l, k] @ c)[:3])
        return e

    def limb_body_poses(self, x) -> np.ndarray:
        """(L, 6, 4, 4) world poses of the limb bodies with the platform at task coordinates x."""
        X = np.zeros((5, self.delta))
        X[0] = x
        self.inverse(X)
        return np.array(self.solver.limb_body_poses())
