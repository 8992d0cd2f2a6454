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


SATURATION_HEADER = "t,actuator,limit"


def write_saturation_events(path: str, saturated, force_limit) -> None:
    """saturation.csv of `seapkm simulate --force-limit`: one line per control tick and actuator
    clipped at its limit, ``t`` (s), ``actuator`` (1-based, as the _i columns of tracking.csv) and
    ``limit`` (N or N m); only the header when the limit was never hit. Written whole or not at all."""
    from seapkm.io_utils import atomic_write_text

    limit = np.asarray(force_limit, float)
    lines = [SATURATION_HEADER] + [f"{t!r},{i + 1},{float(limit[i])!r}" for t, idx in saturated for i in idx]
    atomic_write_text(path, "\n".join(lines) + "\n")


def read_saturation_events(path: str, n_actuators: int):
    """(t, actuator index 0-based, limit) arrays of a saturation.csv; ValueError naming the file
    and line for anything else."""
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip()
            rows = []
            for k, line in enumerate(f, start=2):
                if len(rows) > 10_000_000:
                    raise ValueError(f"{path}: more than 10^7 saturation events")
                parts = line.strip().split(",")
                try:
                    t, i, lim = float(parts[0]), int(parts[1]), float(parts[2])
                except (ValueError, IndexError):
                    raise ValueError(f"{path}, line {k}: expected t,actuator,limit") from None
                if len(parts) != 3 or not (np.isfinite(t) and np.isfinite(lim) and lim > 0) \
                        or not 1 <= i <= n_actuators:
                    raise ValueError(f"{path}, line {k}: expected a finite t, an actuator 1..{n_actuators} "
                                     "and a positive limit")
                rows.append((t, i - 1, lim))
    except OSError as e:
        raise ValueError(f"{path}: cannot read ({e.strerror})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not UTF-8 text") from None
    if header != SATURATION_HEADER:
        raise ValueError(f"{path}: expected the header {SATURATION_HEADER!r}")
    a = np.array(rows, float).reshape(-1, 3)
    return a[:, 0], a[:, 1].astype(int), a[:, 2]
