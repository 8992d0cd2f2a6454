"""Motor-force laws for the simulated SEA-driven PKM, selectable by name (docs/simulation.md).

Every controller is called as ``tau = controller(t, x, dx, qm, dqm)`` with the plant state: the
model's delta task coordinates and their rates (delta,), motor coordinates and velocities (n_a,).
Controllers use their own (nominal) model; the plant may differ (mass mismatch).

- ``sea-feedforward``: tau(t) of the PKM core along the reference (u, du, d2u through the SEA model;
  a redundant model's minimum-norm u).
- ``rigid-feedforward``: tau = u + M_m d2theta_a + D_m dtheta_a, as if the springs were rigid.
- ``pd``: sea-feedforward plus a motor-side PD around the SEA reference q_m, dq_m.
- ``flatness``: the flatness-based law of docs/theory.md section 8, x^(4) replaced by
  nu = x_d^(4) + sum_j K_j (x_d^(j) - x^(j)) with x^(2), x^(3) reconstructed from the plant state,
  plus integral action by default; a redundant model's internal forces are regulated to the
  minimum-norm distribution.
- ``zero``: tau = 0 (the passive system).
"""

from __future__ import annotations

from math import comb

import numpy as np

from seapkm.pkm import Pkm
from seapkm.solve import Solver
from seapkm.task_dynamics import TaskDynamics, simulation_options
from seapkm.trajectory import Trajectory

__all__ = ["Reference", "Controller", "SeaFeedforward", "RigidFeedforward", "MotorPD", "Flatness", "ZeroForce",
           "CONTROLLERS", "make_controller", "pole_placement_gains"]


class Reference:
    """The reference motion: solver outputs of the nominal model along the trajectory at any t.

    ``at(t)`` is one C++ sample (the last one is cached); ``x(t)`` the task derivatives (5, delta).
    """

    def __init__(self, model: Pkm, trajectory: Trajectory, options=None):
        trajectory.check_model(model.task)
        self.model = model
        self.trajectory = trajectory
        self.solver = Solver(model, options if options is not None else simulation_options())
        self._t = None
        self._out = None

    def x(self, t) -> np.ndarray:
        return self.trajectory.derivatives([t])[0]

    def at(self, t) -> dict:
        if t != self._t:
            self._out = self.solver.solve_task(self.x(t))
            self._t = t
        return self._out

    def batch(self, t) -> dict:
        """Solver outputs at many times (one C++ call)."""
        t = np.asarray(t, float)
        return Solver(self.model, self.solver.options).solve_task_batch(self.trajectory.derivatives(t), t)


class Controller:
    name = "?"

    def __init__(self, reference: Reference):
        self.reference = reference
        self.model = reference.model
        self.K = reference.model.stiffness
        self.M_m = reference.model.motor_inertia
        self.D_m = reference.model.motor_damping
        self.delta = reference.model.task_dof
        self.n_a = reference.model.n_actuators

    # number of internal controller states integrated with the plant (integral action)
    n_state = 0

    def __call__(self, t, x, dx, qm, dqm) -> np.ndarray:
        raise NotImplementedError

    def output(self, t, x, dx, qm, dqm, z):
        """(tau, dz): motor forces (n_a,) and the rate of the controller's own state z (n_state,)."""
        return self(t, x, dx, qm, dqm), np.zeros(0)

    def describe(self) -> str:
        return self.name


class SeaFeedforward(Controller):
    """tau = M_m (d2theta + K^-1 d2u) + D_m dq_m,ref + u along the reference (open loop)."""

    name = "sea-feedforward"

    def __call__(self, t, x, dx, qm, dqm):
        return self.reference.at(t)["tau"].copy()


class RigidFeedforward(Controller):
    """tau = u + M_m d2theta_a + D_m dtheta_a: the rigid-actuator feed-forward, springs ignored."""

    name = "rigid-feedforward"

    def __call__(self, t, x, dx, qm, dqm):
        r = self.reference.at(t)
        return r["u"] + self.M_m * r["d2theta"] + self.D_m * r["dtheta"]


class ZeroForce(Controller):
    """tau = 0: the passive system (motors free), for the energy check."""

    name = "zero"

    def __call__(self, t, x, dx, qm, dqm):
        return np.zeros(self.n_a)


def default_pd_gains(model: Pkm, bandwidth: float = 30.0, damping: float = 1.0):
    """Motor-side PD gains placing the poles of the motor alone (M_m s^2 + D s + P) at the given
    bandwidth (rad/s) and damping ratio: P = M_m w^2, D = 2 zeta M_m w."""
    M_m = model.motor_inertia
    return M_m * bandwidth**2, 2.0 * damping * M_m * bandwidth


class MotorPD(Controller):
    """tau = tau_sea-ff + P (q_m,ref - q_m) + D (dq_m,ref - dq_m), per actuator."""

    name = "pd"

    def __init__(self, reference, kp=None, kd=None, bandwidth: float = 30.0, damping: float = 1.0):
        super().__init__(reference)
        P, D = default_pd_gains(reference.model, bandwidth, damping)
        n = reference.model.n_actuators
        self.kp = P if kp is None else np.broadcast_to(np.asarray(kp, float), (n,)).copy()
        self.kd = D if kd is None else np.broadcast_to(np.asarray(kd, float), (n,)).copy()
        self.bandwidth, self.damping = bandwidth, damping

    def __call__(self, t, x, dx, qm, dqm):
        r = self.reference.at(t)
        return r["tau"] + self.kp * (r["qm"] - qm) + self.kd * (r["dqm"] - dqm)

    def describe(self):
        return f"pd (P = {self.kp[0]:.6g}, D = {self.kd[0]:.6g} per actuator)"


def pole_placement_gains(pole: float, order: int = 4) -> np.ndarray:
    """Gains of e^(n) + K_{n-1} e^(n-1) + ... + K_0 e = 0 with all n = order poles at -pole: the
    binomial coefficients of (s + pole)^n, K_j = C(n, j) pole^(n - j), j = 0..n-1."""
    return np.array([comb(order, j) * pole ** (order - j) for j in range(order)], float)


class Flatness(Controller):
    """Flatness-based tracking law (docs/theory.md section 8), optionally with integral action.

    With pure springs the delta task coordinates x are flat outputs and tau is affine in x^(4).
    From the plant state (x, dx, q_m, dq_m) the nominal model reconstructs x^(2) (the task
    dynamics driven by the spring forces u = K (q_m - theta_a)) and x^(3) (from
    du = K (dq_m - dtheta_a)); tau is the SEA inverse dynamics of the motion (x..x^(3), nu) with

        nu = x_d^(4) + sum_{j=0..3} K_j (x_d^(j) - x^(j)) [+ K_I z,  dz/dt = x_d - x],

    written with the measured spring force and motor velocity:
    tau = M_m (d2theta_a + K^-1 d2u_c) + D_m dq_m + u, d2u_c the solver's d2u(nu). With an exact
    model the closed loop is x^(4) = nu, a linear error equation per task coordinate with the poles
    placed by the gains: (s + p)^4 without, (s + p)^5 with integral action (K_I = p^5).

    Redundant actuation (n_a > delta): the measured u differs from the solver's minimum-norm u* by
    internal forces (J_IK^T (u - u*) = 0), so d2u_c = d2u* + W^-1 J_IK N^-1 r + P (-k_1 e' - k_0 e)
    with r = 2 dJ_IK^T (du* - du) + d2J_IK^T (u* - u) keeps x^(4) = nu exact (N = J_IK^T W^-1 J_IK),
    and the internal-force error e = u - u* is driven to 0 through the projector
    P = I - W^-1 J_IK N^-1 J_IK^T on them (gains of (s + internal_pole)^2, default p).

    A model error makes the reconstructed x^(2) wrong by a bias (a 5% mass error: ~5% of the
    gravity load seen as an acceleration), which the pure law turns into a steady offset; the
    integral removes it (docs/simulation.md).
    """

    name = "flatness"

    def __init__(self, reference, pole: float = 30.0, integral: bool = True, gains=None,
                 internal_pole: float | None = None):
        super().__init__(reference)
        self.pole = float(pole)
        self.integral = bool(integral)
        order = 5 if self.integral else 4
        if gains is None:
            g = pole_placement_gains(self.pole, order)
        else:
            g = np.asarray(gains, float)
            if g.shape != (order,):
                raise ValueError(f"gains: expected {order} numbers (K_I, K_0..K_3 with integral, else K_0..K_3)")
        # with integral action the error is e_int = z (its derivatives e, de, ...): shift by one
        self.k_int = g[0] if self.integral else 0.0
        self.gains = g[1:] if self.integral else g
        self.n_state = self.delta if self.integral else 0
        self.redundant = bool(reference.model.redundant)
        self.internal_pole = self.pole if internal_pole is None else float(internal_pole)
        self.k_internal = pole_placement_gains(self.internal_pole, 2)  # k_0, k_1
        self.w_inv = 1.0 / reference.model.actuator_weights
        options = reference.solver.options
        self.dyn = TaskDynamics(reference.model, options)
        self._X = np.zeros((5, self.delta))

    def plant_task_derivatives(self, x, dx, qm, dqm):
        """((4, delta) x, dx, d2x, d3x of the plant reconstructed with the nominal model, u, du)."""
        terms = self.dyn.terms(x, dx)
        u = self.K * (qm - terms.theta)
        du = self.K * (dqm - terms.dtheta)
        d2x = terms.acceleration(u)
        d3x = self.dyn.third_derivative(terms, x, dx, d2x, u, du)
        return np.array([x, dx, d2x, d3x]), u, du

    def output(self, t, x, dx, qm, dqm, z):
        X, u, du = self.plant_task_derivatives(x, dx, qm, dqm)
        xd = self.reference.x(t)
        nu = xd[4] + sum(self.gains[j] * (xd[j] - X[j]) for j in range(4))
        if self.integral:
            nu = nu + self.k_int * z
        self._X[:4] = X
        self._X[4] = nu
        out = self.dyn.inverse(self._X)
        d2qm = out["d2qm"]
        if self.redundant:
            J_T, dJ_T, d2J_T = self.dyn.task_equations()
            e, de = u - out["u"], du - out["du"]
            r = -2.0 * (dJ_T @ de) - d2J_T @ e
            WJ = self.w_inv[:, None] * J_T.T  # W^-1 J_IK (n_a, delta)
            N = J_T @ WJ
            internal = -self.k_internal[1] * de - self.k_internal[0] * e
            internal -= WJ @ np.linalg.solve(N, J_T @ internal)  # its part among the internal forces
            d2qm = d2qm + (WJ @ np.linalg.solve(N, r) + internal) / self.K
        tau = self.M_m * d2qm + self.D_m * dqm + u
        return tau, (xd[0] - X[0]) if self.integral else np.zeros(0)

    def __call__(self, t, x, dx, qm, dqm, z=None):
        if z is None:
            z = np.zeros(self.n_state)
        return self.output(t, x, dx, qm, dqm, z)[0]

    def describe(self):
        kind = "with integral action, (s + p)^5" if self.integral else "(s + p)^4"
        gains = np.concatenate([[self.k_int], self.gains]) if self.integral else self.gains
        extra = f", internal forces (s + {self.internal_pole:g})^2" if self.redundant else ""
        return f"flatness ({kind}, p = {self.pole:g} rad/s, gains {np.array2string(gains, precision=6)}{extra})"


CONTROLLERS = {
    "sea-feedforward": SeaFeedforward,
    "rigid-feedforward": RigidFeedforward,
    "pd": MotorPD,
    "flatness": Flatness,
    "zero": ZeroForce,
}


def make_controller(name: str, reference: Reference, **gains) -> Controller:
    """A controller by name (CONTROLLERS); keyword gains go to its constructor."""
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r} (choose from {', '.join(CONTROLLERS)})")
    return CONTROLLERS[name](reference, **gains)
