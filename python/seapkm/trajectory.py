"""Platform trajectories in task coordinates x = (x, y, z, a, b, c) with analytic time derivatives
up to fourth order (the inverse dynamics' second derivative needs the platform's fourth).

Kinds (docs/formats.md): ``sinusoid``, ``point-to-point`` (rest-to-rest, C^4), ``samples``
(a CSV fitted by a quintic-or-higher smoothing spline, see seapkm.samples_trajectory).
"""

from __future__ import annotations

import math
import os

import numpy as np
import yaml

from seapkm import _yaml
from seapkm._validate import TASK_NAMES, yaml_error_line, as_number, as_vector, fail, task_names

__all__ = ["Trajectory", "Sinusoid", "PointToPoint", "load_trajectory", "trajectory_from_dict", "TrajectoryError"]


class TrajectoryError(ValueError):
    """A trajectory file or dict that does not follow the schema."""


def vector_length(value, where: str) -> int:
    """The number of task coordinates a trajectory vector gives (1..6)."""
    if isinstance(value, (str, bytes, dict)) or value is None or not hasattr(value, "__len__"):
        fail(where, "expected a list of 1 to 6 numbers, one per task coordinate")
    if not 1 <= len(value) <= 6:
        fail(where, f"expected 1 to 6 numbers (one per task coordinate), got {len(value)}")
    return len(value)


def parse_coordinates(value, n: int | None, where: str = "coordinates") -> list[str]:
    """Names of the task coordinates of a trajectory (n entries when n is given)."""
    names = task_names(value, where)
    if n is not None and len(names) != n:
        fail(where, f"{len(names)} coordinates named but the vectors have {n} entries")
    return names


class Trajectory:
    """Base class: subclasses implement derivatives(t) -> (N, 5, dof), dof task coordinates.

    ``coordinates`` names them when the file does (else None: the model's, in its order).
    """

    kind = "?"
    duration: float
    rate: float
    dof: int = 6
    coordinates: list[str] | None = None

    def check_model(self, task: list[str]) -> None:
        """A ValueError naming both lists unless this trajectory drives exactly these coordinates."""
        if self.coordinates is not None and list(self.coordinates) != list(task):
            fail("coordinates", f"the trajectory gives [{', '.join(self.coordinates)}] but the model's task "
                 f"coordinates are [{', '.join(task)}]")
        if self.dof != len(task):
            fail("trajectory", f"{self.dof} task coordinates per sample but the model has {len(task)} "
                 f"([{', '.join(task)}]); give one entry per task coordinate of the model")

    # samples a solve holds in memory at once (about 2.5 kB each for a hexapod): beyond it the
    # trajectory must be split (or this raised knowingly: seapkm.Trajectory.MAX_SAMPLES = ...)
    MAX_SAMPLES = 2_000_000

    # a streamed solve (seapkm solve, seapkm.solve_to_csv) holds one chunk at a time
    MAX_STREAMED_SAMPLES = 100_000_000

    def sample_count(self, limit: int | None = None) -> int:
        """Number of output samples, or a ValueError when duration x rate is beyond the limit
        (default MAX_SAMPLES, the in-memory cap)."""
        limit = self.MAX_SAMPLES if limit is None else limit
        n = self.duration * self.rate
        if not math.isfinite(n) or n + 1 > limit:
            fail("duration", f"{self.duration:g} s at {self.rate:g} samples/s is {n:.3g} samples, more than "
                 f"{limit} per solve: split the trajectory or lower the rate")
        return int(math.floor(n + 1e-9)) + 1

    def times(self) -> np.ndarray:
        """Output sample times t = 0, 1/rate, ..., duration."""
        return np.arange(self.sample_count()) / self.rate

    def derivatives(self, t) -> np.ndarray:
        """(N, 5, dof): x and its first four time derivatives at times t."""
        raise NotImplementedError

    def __call__(self, t) -> np.ndarray:
        return self.derivatives(t)


class Sinusoid(Trajectory):
    """x_k(t) = offset_k + amplitude_k sin(omega_k t + phase_k)."""

    kind = "sinusoid"

    def __init__(self, offset, amplitude, omega, phase, duration, rate, coordinates=None):
        given = {k: v for k, v in (("offset", offset), ("amplitude", amplitude), ("omega", omega), ("phase", phase))
                 if v is not None}
        lengths = {k: vector_length(v, k) for k, v in given.items()}
        # the coordinates' count is the length most vectors agree on; the odd one out is named
        n = max(sorted(set(lengths.values())), key=lambda m: sum(1 for v in lengths.values() if v == m))
        for k, m in lengths.items():
            if m != n:
                others = ", ".join(o for o in lengths if lengths[o] == n)
                fail(k, f"expected {n} numbers (one per task coordinate, as {others}), got {m}")
        self.dof = n
        self.coordinates = None if coordinates is None else parse_coordinates(coordinates, n)
        self.offset = as_vector([0.0] * n if offset is None else offset, n, "offset")
        self.amplitude = as_vector(amplitude, n, "amplitude")
        self.omega = as_vector(omega, n, "omega")
        self.phase = as_vector([0.0] * n if phase is None else phase, n, "phase")
        self.duration = as_number(duration, "duration", positive=True)
        self.rate = as_number(rate, "rate", positive=True)

    def derivatives(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((t.size, 5, self.dof))
        arg = self.omega[None, :] * t[:, None] + self.phase[None, :]
        for k in range(5):
            # d^k/dt^k sin(w t + phi) = w^k sin(w t + phi + k pi / 2)
            out[:, k, :] = self.amplitude * self.omega**k * np.sin(arg + k * np.pi / 2)
        out[:, 0, :] += self.offset
        return out

    def to_dict(self) -> dict:
        d = {"seapkm": 1, "kind": self.kind, "duration": self.duration, "rate": self.rate,
             "offset": self.offset.tolist(), "amplitude": self.amplitude.tolist(),
             "omega": self.omega.tolist(), "phase": self.phase.tolist()}
        if self.coordinates is not None:
            d["coordinates"] = list(self.coordinates)
        return d


# s(tau) = 126 tau^5 - 420 tau^6 + 540 tau^7 - 315 tau^8 + 70 tau^9: s(0) = 0, s(1) = 1, and the
# first four derivatives vanish at both ends, so joined segments are C^4 (rest-to-rest).
_BLEND = np.polynomial.Polynomial([0, 0, 0, 0, 0, 126, -420, 540, -315, 70])
_BLEND_DERIVS = [_BLEND.deriv(k) for k in range(5)]


class PointToPoint(Trajectory):
    """Rest-to-rest motion through waypoints with given segment durations, C^4 smooth.

    Each segment blends between consecutive waypoints with the 9th-order polynomial above, with
    zero velocity, acceleration, jerk and snap at every waypoint. Before the first and after the
    last waypoint the platform rests; ``duration`` defaults to the sum of the segment durations.
    """

    kind = "point-to-point"

    def __init__(self, waypoints, durations, rate, duration=None, coordinates=None):
        if not isinstance(waypoints, (list, tuple, np.ndarray)) or len(waypoints) < 2:
            fail("waypoints", "expected a list of at least 2 waypoints, each one number per task coordinate")
        n = vector_length(waypoints[0], "waypoints[0]")
        self.dof = n
        self.coordinates = None if coordinates is None else parse_coordinates(coordinates, n)
        self.waypoints = np.array([as_vector(p, n, f"waypoints[{i}]") for i, p in enumerate(waypoints)])
        if not isinstance(durations, (list, tuple, np.ndarray)):
            fail("durations", "expected a list of segment durations")
        if len(durations) != len(self.waypoints) - 1:
            fail("durations", f"expected {len(self.waypoints) - 1} segment durations (one per segment), got {len(durations)}")
        self.durations = np.array([as_number(d, f"durations[{i}]", positive=True) for i, d in enumerate(durations)])
        self.rate = as_number(rate, "rate", positive=True)
        total = float(self.durations.sum())
        self.duration = total if duration is None else as_number(duration, "duration", positive=True)
        self.starts = np.concatenate([[0.0], np.cumsum(self.durations)])

    def derivatives(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((t.size, 5, self.dof))
        seg = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.durations) - 1)
        T = self.durations[seg]
        tau = np.clip((t - self.starts[seg]) / T, 0.0, 1.0)
        delta = self.waypoints[seg + 1] - self.waypoints[seg]
        for k in range(5):
            factor = _BLEND_DERIVS[k](tau) / T**k
            out[:, k, :] = factor[:, None] * delta
        out[:, 0, :] += self.waypoints[seg]
        return out

    def to_dict(self) -> dict:
        d = {"seapkm": 1, "kind": self.kind, "rate": self.rate, "duration": self.duration,
             "waypoints": self.waypoints.tolist(), "durations": self.durations.tolist()}
        if self.coordinates is not None:
            d["coordinates"] = list(self.coordinates)
        return d


_KEYS = {
    "sinusoid": {"seapkm", "kind", "duration", "rate", "offset", "amplitude", "omega", "phase", "description",
                 "coordinates"},
    "point-to-point": {"seapkm", "kind", "duration", "rate", "waypoints", "durations", "description",
                       "coordinates"},
    "samples": {"seapkm", "kind", "duration", "rate", "file", "columns", "smoothing", "cutoff", "degree",
                "description", "coordinates"},
}


def _checked(traj: Trajectory) -> Trajectory:
    traj.sample_count(Trajectory.MAX_STREAMED_SAMPLES)
    return traj


def trajectory_from_dict(d: dict, base_dir: str = ".") -> Trajectory:
    if not isinstance(d, dict):
        raise TrajectoryError("trajectory: expected a mapping at the top level")
    try:
        if d.get("seapkm") != 1:
            fail("seapkm", f"expected format version 1, got {d.get('seapkm')!r}")
        kind = d.get("kind")
        if not isinstance(kind, str) or kind not in _KEYS:
            fail("kind", f"expected one of {', '.join(sorted(_KEYS))}, got {kind!r}")
        for key in d:
            if not isinstance(key, str) or key not in _KEYS[kind]:
                fail(str(key), f"unknown field for kind '{kind}' (allowed: {', '.join(sorted(_KEYS[kind]))})")
        if "description" in d and not isinstance(d["description"], str):
            fail("description", "expected a string")

        def need(key):
            if key not in d:
                fail(key, "missing")
            return d[key]

        if kind == "sinusoid":
            return _checked(Sinusoid(d.get("offset"), need("amplitude"), need("omega"), d.get("phase"),
                                     need("duration"), need("rate"), d.get("coordinates")))
        if kind == "point-to-point":
            return _checked(PointToPoint(need("waypoints"), need("durations"), need("rate"), d.get("duration"),
                                         d.get("coordinates")))
        from seapkm.samples_trajectory import SamplesTrajectory

        return _checked(SamplesTrajectory.from_dict(d, base_dir))
    except ValueError as e:
        if isinstance(e, TrajectoryError):
            raise
        raise TrajectoryError(str(e)) from None


def load_trajectory(path: str) -> Trajectory:
    """Read and validate a trajectory file (YAML, docs/formats.md)."""
    path = os.fspath(path)
    try:
        d = _yaml.load(_yaml.read_text(path))
    except OSError as e:
        raise TrajectoryError(f"{path}: cannot read trajectory file ({e.strerror})") from None
    except yaml.YAMLError as e:
        raise TrajectoryError(f"{path}: {yaml_error_line(e)}") from None
    except ValueError as e:
        raise TrajectoryError(f"{path}: {e}") from None
    try:
        return trajectory_from_dict(d, os.path.dirname(os.path.abspath(path)))
    except TrajectoryError as e:
        raise TrajectoryError(f"{path}: {e}") from None
