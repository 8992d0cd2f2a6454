"""Task-space equations of motion of a PKM, from the recursive inverse dynamics of the C++ core.

The solver's assembly is ``A u = b`` (docs/theory.md section 7) with ``A = J_a^T`` and
``b = W_p + sum_l J_l^-T Q_l`` evaluated from the platform pose ``C_p`` and body twist derivatives.
``b`` is affine in the platform's body acceleration ``dV_p``:

    b(C_p, V_p, dV_p) = M_t dV_p + c_t(C_p, V_p) + g_t(C_p),

so one batch of 8 samples at the same pose (``dV_p`` in {0, e_1..e_6}, plus ``V_p = 0, dV_p = 0``)
gives ``u_k = A^-1 b_k``, hence ``U = A^-1 M_t`` (columns ``u_k - u_0``), ``M_t = A U``, the bias
``c_t + g_t = A u_0`` and the gravity wrench ``g_t = A u_static``. The dynamics of the rigid
mechanism driven by actuator forces u is then (poster eq. 1)

    M_t dV_p + c_t + g_t = J_a^T u   <=>   dV_p = U^-1 (u - u_0).

Twists are body-fixed (omega; v), wrenches (moment; force), in the platform frame.
Task coordinates x = (x, y, z, a, b, c): position = home + (x, y, z), R = R_home Rx(a) Ry(b) Rz(c).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seapkm.pkm import Pkm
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
    """(4, 6) task coordinates x, dx, d2x, d3x from the platform pose and body twist derivatives.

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
    return out


# -- task-space dynamics -------------------------------------------------------------------------

@dataclass
class TaskTerms:
    """Task-space dynamics at one platform state (platform frame, body-fixed).

    M (6, 6): task mass matrix M_t (platform and limbs); bias (6,): c_t + g_t; gravity (6,): g_t;
    A (6, 6): actuator matrix J_a^T; U (6, 6): A^-1 M_t = du/d(dV_p); u0 (6,): actuator forces of
    the motion with dV_p = 0 (A u0 = bias); theta, dtheta (6,): actuated joint coordinates and rates;
    actuation_condition: condition number of A.
    """

    M: np.ndarray
    bias: np.ndarray
    gravity: np.ndarray
    A: np.ndarray
    U: np.ndarray
    u0: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    actuation_condition: float

    def acceleration(self, u) -> np.ndarray:
        """Forward dynamics of the rigid mechanism: dV_p with M_t dV_p + bias = A u."""
        return np.linalg.solve(self.U, np.asarray(u, float) - self.u0)

    def kinetic_energy(self, V) -> float:
        """1/2 V_p^T M_t V_p: kinetic energy of platform and limbs."""
        return 0.5 * float(V @ self.M @ V)


class TaskDynamics:
    """Task-space dynamics M_t, bias and gravity wrench of a PKM from the inverse dynamics.

    Each :meth:`terms` call is one C++ batch of 8 samples at the given pose.
    Not thread-safe (one Solver inside).
    """

    def __init__(self, model: Pkm, options=None):
        self.model = model
        self.solver = Solver(model, options if options is not None else simulation_options())
        self._poses = np.zeros((8, 4, 4))
        self._twists = np.zeros((8, 4, 6))
        for k in range(6):
            self._twists[k + 1, 1, k] = 1.0
        self._one_pose = np.zeros((1, 4, 4))
        self._one_twist = np.zeros((1, 4, 6))
        self._potential_data = None

    def _solve(self, poses, twists) -> dict:
        # the C++ batch call without the Python-side input checks (inputs built here, finite
        # unless the integrator diverged, which the solver reports as a failed sample)
        out = self.solver._solver.solve_pose_batch(poses, twists)
        if out["failed_index"] >= 0:
            raise SolveError(f"platform pose {np.round(poses[0], 6).tolist()}: {out['message']}")
        return out

    def terms(self, pose, V) -> TaskTerms:
        """M_t, bias, gravity wrench, A, U, u0, theta, dtheta at the platform pose and body twist."""
        self._poses[:] = pose
        self._twists[:7, 0] = V
        # sample 7: V = 0, dV = 0 -> gravity only (its twist rows stay zero)
        out = self._solve(self._poses, self._twists)
        A = np.array(self.solver._solver.actuator_matrix()[0])
        u = out["u"]
        U = (u[1:7] - u[0]).T
        M = A @ U
        return TaskTerms(M=M, bias=A @ u[0], gravity=A @ u[7], A=A, U=U, u0=u[0].copy(),
                         theta=out["theta"][0].copy(), dtheta=out["dtheta"][0].copy(),
                         actuation_condition=float(out["actuation_condition"][0]))

    def inverse(self, pose, V, dV, d2V=None, d3V=None) -> dict:
        """One sample of the solver at a platform state: its dict of (L,) arrays."""
        self._one_pose[0] = pose
        self._one_twist[0] = 0.0
        self._one_twist[0, 0] = V
        self._one_twist[0, 1] = dV
        if d2V is not None:
            self._one_twist[0, 2] = d2V
        if d3V is not None:
            self._one_twist[0, 3] = d3V
        out = self._solve(self._one_pose, self._one_twist)
        return {k: (v[0] if isinstance(v, np.ndarray) else v) for k, v in out.items()}

    def second_twist_derivative(self, terms: TaskTerms, pose, V, dV, du) -> np.ndarray:
        """d2V_p of a motion whose actuator-force rate is du, given C_p, V_p, dV_p.

        du = A^-1 (db - dA u) is affine in d2V_p with the same matrix U = A^-1 M_t as u in dV_p,
        so d2V_p = U^-1 (du - du|_{d2V_p = 0}).
        """
        du0 = self.inverse(pose, V, dV)["du"]
        return np.linalg.solve(terms.U, np.asarray(du, float) - du0)

    # -- energy --------------------------------------------------------------------------------
    def _potential_setup(self):
        g = np.asarray(self.model.gravity, float)
        bodies = []
        # home body frames: the limb body poses with the platform at home (all joint values 0)
        home_frames = self.limb_body_poses(self.model.platform_home)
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

    def potential_energy(self, pose) -> float:
        """Gravity potential -sum m_i g . c_i of platform and limb bodies (world COMs), zero at z = 0."""
        if self._potential_data is None:
            self._potential_setup()
        g, bodies, m_p, com_p = self._potential_data
        self.inverse(pose, np.zeros(6), np.zeros(6))
        C = self.solver.limb_body_poses()
        e = -m_p * float(g @ (pose @ com_p)[:3])
        for l, k, m, c in bodies:
            e -= m * float(g @ (C[l, k] @ c)[:3])
        return e

    def limb_body_poses(self, pose) -> np.ndarray:
        """(L, 6, 4, 4) world poses of the limb bodies with the platform at pose."""
        self.inverse(pose, np.zeros(6), np.zeros(6))
        return np.array(self.solver.limb_body_poses())

