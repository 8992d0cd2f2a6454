"""What a real controller sees and can do, around any seapkm controller (docs/simulation.md):
sensors with a resolution (encoder quantisation) and Gaussian noise (seeded), and motors with a
force limit (saturation, recorded when hit). The wrapped law is evaluated once per control period
from the measured state and held (simulate(..., integrator="rk4", hold=True)), as on hardware.

Measured quantities: the task coordinates x and their rates dx (link side: in a robot from the
actuated joints' encoders by forward kinematics; here the result of that, quantised and noisy) and
the motor coordinates q_m and rates dq_m (motor encoders). Rates are measured with the same noise
scaled by the control rate (a difference of two noisy positions over one period).
"""

from __future__ import annotations

import copy

import numpy as np

from seapkm.controllers import Controller
from seapkm.pkm import Pkm, model_from_dict

__all__ = ["HardwareController", "perturbed_model"]


def _per(value, n: int, name: str) -> np.ndarray | None:
    if value is None:
        return None
    a = np.broadcast_to(np.asarray(value, float), (n,)).copy() if np.ndim(value) == 0 else np.asarray(value, float)
    if a.shape != (n,) or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"{name}: expected one non-negative number or {n} of them, got {np.asarray(value).tolist()}")
    return a


class HardwareController(Controller):
    """inner, measured through sensors and acting through force-limited motors.

    force_limit: |tau_i| <= limit (N or N m; one value or one per actuator). resolution,
    motor_resolution: quantisation steps of x (m, rad; one or one per task coordinate) and q_m (one
    or per actuator). noise, motor_noise: standard deviations of the position measurements, the
    same units. seed: of the noise. After a run, ``saturated`` holds (t, actuator indices) of every
    control tick that hit the force limit.
    """

    name = "hardware"

    def __init__(self, inner: Controller, force_limit=None, resolution=None, motor_resolution=None, noise=None,
                 motor_noise=None, seed: int = 0, control_rate: float = 1000.0):
        super().__init__(inner.reference)
        self.inner = inner
        self.n_state = inner.n_state
        d, n = self.delta, self.n_a
        self.force_limit = _per(force_limit, n, "force_limit")
        if self.force_limit is not None and np.any(self.force_limit <= 0):
            raise ValueError("force_limit: expected positive limits")
        self.resolution = _per(resolution, d, "resolution")
        self.motor_resolution = _per(motor_resolution, n, "motor_resolution")
        self.noise = _per(noise, d, "noise")
        self.motor_noise = _per(motor_noise, n, "motor_noise")
        self.rng = np.random.default_rng(seed)
        self.rate_gain = float(control_rate) * np.sqrt(2.0)  # std of a two-sample difference over 1/rate
        self.saturated: list[tuple[float, list[int]]] = []

    @staticmethod
    def _quantise(v, step):
        return v if step is None else np.where(step > 0, np.round(v / np.where(step > 0, step, 1.0)) * step, v)

    def _measure(self, v, dv, noise, step):
        if noise is not None:
            v = v + noise * self.rng.standard_normal(v.shape)
            dv = dv + noise * self.rate_gain * self.rng.standard_normal(dv.shape)
        return self._quantise(v, step), dv

    def output(self, t, x, dx, qm, dqm, z):
        xm, dxm = self._measure(np.asarray(x, float), np.asarray(dx, float), self.noise, self.resolution)
        qmm, dqmm = self._measure(np.asarray(qm, float), np.asarray(dqm, float), self.motor_noise,
                                  self.motor_resolution)
        tau, dz = self.inner.output(t, xm, dxm, qmm, dqmm, z)
        tau = np.asarray(tau, float)
        if self.force_limit is not None:
            hit = np.abs(tau) > self.force_limit
            if np.any(hit):
                self.saturated.append((float(t), [int(i) for i in np.flatnonzero(hit)]))
                tau = np.clip(tau, -self.force_limit, self.force_limit)
        return tau, dz

    def __call__(self, t, x, dx, qm, dqm):
        return self.output(t, x, dx, qm, dqm, np.zeros(self.n_state))[0]

    def describe(self) -> str:
        parts = [self.inner.describe()]
        if self.force_limit is not None:
            parts.append("force-limited motors")
        if self.noise is not None or self.motor_noise is not None:
            parts.append("noisy sensors")
        if self.resolution is not None or self.motor_resolution is not None:
            parts.append("quantised encoders")
        return ", ".join(parts)


def perturbed_model(model: Pkm, mass_scale: float = 1.0, stiffness_scale=None) -> Pkm:
    """A plant that differs from the controller's model: every mass and inertia times mass_scale,
    each actuator's spring stiffness times stiffness_scale (one value or one per actuator)."""
    from seapkm.simulate import scaled_model

    plant = scaled_model(model, mass_scale) if mass_scale != 1.0 else model
    if stiffness_scale is None:
        return plant
    s = _per(stiffness_scale, model.n_actuators, "stiffness_scale")
    if np.any(s <= 0):
        raise ValueError("stiffness_scale: expected positive factors")
    spec = copy.deepcopy(plant.spec)
    spec["actuators"]["stiffness"] = (np.asarray(spec["actuators"]["stiffness"], float) * s).tolist()
    spec["name"] = f"{plant.name} (stiffness x{np.round(s, 4).tolist()})"
    return model_from_dict(spec, source=model.source)
