"""Parallel kinematic manipulators: the model (from a dict or a model file) and its C++ core.

The schema is documented in docs/formats.md. Every validation error names the field path,
e.g. ``limbs[2].joints[4].axis: expected 3 numbers``.
"""

from __future__ import annotations

import copy
import os

import numpy as np
import yaml

from seapkm import _core
from seapkm._validate import yaml_error_line, as_matrix3, as_number, as_vector, fail
from seapkm.chain import body_spec, joint_spec

__all__ = ["Pkm", "load_model", "model_from_dict", "rpy_matrix", "ModelError"]

_TOP_KEYS = {"seapkm", "name", "gravity", "platform", "limbs", "actuators", "description", "notes"}
_PLATFORM_KEYS = {"position", "rpy", "mass", "com", "inertia"}
_LIMB_KEYS = {"name", "joints", "bodies", "attach"}
_ACTUATOR_KEYS = {"stiffness", "motor_inertia", "motor_damping"}


class ModelError(ValueError):
    """A model file or dict that does not follow the schema; the message names the field path."""


def rpy_matrix(rpy) -> np.ndarray:
    """R = Rx(r) Ry(p) Rz(y)."""
    r, p, y = rpy
    cx, sx, cy, sy, cz, sz = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rx @ Ry @ Rz


def _check_keys(d, allowed, where):
    if not isinstance(d, dict):
        fail(where or "model", "expected a mapping")
    for key in d:
        if key not in allowed:
            fail(f"{where}.{key}" if where else str(key), f"unknown field (allowed: {', '.join(sorted(allowed))})")


def _require(d, key, where):
    if key not in d:
        fail(f"{where}.{key}" if where else key, "missing")
    return d[key]


class Pkm:
    """A spatial PKM: platform, six limbs (six one-DOF joints each, one actuated), SEA actuators.

    Build with :func:`load_model`, :func:`model_from_dict` or :func:`seapkm.gough_stewart`.
    """

    def __init__(self, spec: dict, source: str | None = None):
        try:
            self._build(spec)
        except ValueError as e:
            raise ModelError(str(e)) from None
        self.spec = copy.deepcopy(spec)
        self.source = source

    def _build(self, d: dict):
        _check_keys(d, _TOP_KEYS, "")
        version = _require(d, "seapkm", "")
        if version != 1:
            fail("seapkm", f"unsupported format version {version!r} (this library reads version 1)")
        self.name = str(d.get("name", "pkm"))
        self.gravity = as_vector(d.get("gravity", [0.0, 0.0, -9.81]), 3, "gravity")

        p = _require(d, "platform", "")
        _check_keys(p, _PLATFORM_KEYS, "platform")
        platform = _core.PlatformSpec()
        home = np.eye(4)
        home[:3, 3] = as_vector(_require(p, "position", "platform"), 3, "platform.position")
        home[:3, :3] = rpy_matrix(as_vector(p.get("rpy", [0, 0, 0]), 3, "platform.rpy"))
        platform.home = home
        platform.mass = as_number(_require(p, "mass", "platform"), "platform.mass", nonnegative=True)
        platform.com = as_vector(p.get("com", [0, 0, 0]), 3, "platform.com")
        platform.inertia = as_matrix3(p.get("inertia", np.zeros((3, 3))), "platform.inertia")
        self.platform_home = home

        limbs = _require(d, "limbs", "")
        if not isinstance(limbs, list) or not limbs:
            fail("limbs", "expected a list of limbs")
        specs = []
        self.limb_names = []
        for l, limb in enumerate(limbs):
            where = f"limbs[{l}]"
            _check_keys(limb, _LIMB_KEYS, where)
            joints = _require(limb, "joints", where)
            bodies = _require(limb, "bodies", where)
            if not isinstance(joints, list):
                fail(f"{where}.joints", "expected a list")
            if not isinstance(bodies, list):
                fail(f"{where}.bodies", "expected a list")
            if len(bodies) != len(joints):
                fail(f"{where}.bodies", f"expected one body per joint ({len(joints)}), got {len(bodies)}")
            s = _core.LimbSpec()
            s.name = str(limb.get("name", f"limb{l + 1}"))
            s.joints = [joint_spec(j, f"{where}.joints[{k}]") for k, j in enumerate(joints)]
            s.bodies = [body_spec(b, f"{where}.bodies[{k}]") for k, b in enumerate(bodies)]
            actuated = [k for k, j in enumerate(joints) if j.get("actuated", False) is True]
            for k, j in enumerate(joints):
                if "actuated" in j and not isinstance(j["actuated"], bool):
                    fail(f"{where}.joints[{k}].actuated", "expected true or false")
            if len(actuated) != 1:
                fail(f"{where}.joints", f"exactly one joint must have 'actuated: true', found {len(actuated)}")
            s.actuated = actuated[0]
            if "attach" in limb:
                s.attach = as_vector(limb["attach"], 3, f"{where}.attach")
            specs.append(s)
            self.limb_names.append(s.name)
        if len(set(self.limb_names)) != len(self.limb_names):
            fail("limbs", "limb names must be unique")

        a = _require(d, "actuators", "")
        _check_keys(a, _ACTUATOR_KEYS, "actuators")
        L = len(limbs)
        K = as_vector(_require(a, "stiffness", "actuators"), L, "actuators.stiffness")
        Mm = as_vector(_require(a, "motor_inertia", "actuators"), L, "actuators.motor_inertia")
        Dm = as_vector(a.get("motor_damping", [0.0] * L), L, "actuators.motor_damping")
        acts = []
        for i in range(L):
            act = _core.ActuatorSpec()
            act.stiffness, act.motor_inertia, act.motor_damping = float(K[i]), float(Mm[i]), float(Dm[i])
            acts.append(act)
        self._model = _core.PkmModel(specs, platform, acts, self.gravity)
        self.joint_types = [[j["type"] for j in limb["joints"]] for limb in limbs]

    # -- properties ------------------------------------------------------------------------
    @property
    def n_limbs(self) -> int:
        return self._model.L

    @property
    def actuated(self) -> list[int]:
        """Index of the actuated joint in each limb."""
        return list(self._model.actuated)

    @property
    def actuated_types(self) -> list[str]:
        return [types[k] for types, k in zip(self.joint_types, self.actuated)]

    @property
    def stiffness(self) -> np.ndarray:
        return np.array(self._model.stiffness)

    @property
    def motor_inertia(self) -> np.ndarray:
        return np.array(self._model.motor_inertia)

    @property
    def motor_damping(self) -> np.ndarray:
        return np.array(self._model.motor_damping)

    @property
    def limb_is_ups(self) -> list[bool]:
        return list(self._model.limb_is_ups)

    def joint_limits(self, limb: int) -> np.ndarray:
        """(6, 2) lower and upper joint limits of a limb (inf where unlimited)."""
        out = np.tile([-np.inf, np.inf], (6, 1))
        for k, j in enumerate(self.spec["limbs"][limb]["joints"]):
            if j.get("limits") is not None:
                out[k] = j["limits"]
        return out

    def base_points(self) -> np.ndarray:
        """(L, 3) first joint point of each limb (world): the base anchors of a hexapod."""
        return np.array([limb["joints"][0].get("point", [0, 0, 0]) for limb in self.spec["limbs"]], float)

    def platform_points(self) -> np.ndarray:
        """(L, 3) last joint point of each limb in the platform frame (the platform anchors)."""
        T = np.linalg.inv(self.platform_home)
        pts = np.array([limb["joints"][-1].get("point", [0, 0, 0]) for limb in self.spec["limbs"]], float)
        return pts @ T[:3, :3].T + T[:3, 3]

    def total_mass(self) -> float:
        m = float(self.spec["platform"]["mass"])
        for limb in self.spec["limbs"]:
            m += sum(float(b["mass"]) for b in limb["bodies"])
        return m

    def summary(self) -> str:
        lines = [f"model {self.name!r}: {self.n_limbs} limbs, total mass {self.total_mass():.3f} kg"]
        pos = self.platform_home[:3, 3]
        lines.append(f"  platform home position {np.round(pos, 4).tolist()} m, mass {self.spec['platform']['mass']} kg")
        for l, name in enumerate(self.limb_names):
            types = "".join("R" if t == "revolute" else "P" for t in self.joint_types[l])
            k = self.actuated[l]
            lim = self.joint_limits(l)[k]
            lines.append(
                f"  {name}: joints {types}, actuated joint {k} ({self.joint_types[l][k]}), limits "
                f"[{lim[0]:.4g}, {lim[1]:.4g}], K = {self.stiffness[l]:.4g}, M_m = {self.motor_inertia[l]:.4g}, "
                f"D_m = {self.motor_damping[l]:.4g}{', closed-form UPS IK' if self.limb_is_ups[l] else ''}"
            )
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return copy.deepcopy(self.spec)

    def save(self, path: str) -> None:
        """Write the model file (YAML) atomically."""
        from seapkm.io_utils import atomic_write_text

        atomic_write_text(path, yaml.safe_dump(_plain(self.spec), sort_keys=False, default_flow_style=None, width=120))

    def __repr__(self) -> str:
        return f"Pkm(name={self.name!r}, limbs={self.n_limbs})"


def _plain(x):
    """numpy scalars/arrays to plain Python for YAML output."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    return x


def model_from_dict(spec: dict, source: str | None = None) -> Pkm:
    return Pkm(_plain(spec), source=source)


def load_model(path: str) -> Pkm:
    """Read and validate a model file (YAML, docs/formats.md)."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ModelError(f"{path}: cannot read model file ({e.strerror})") from None
    try:
        spec = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ModelError(f"{path}: {yaml_error_line(e)}") from None
    if not isinstance(spec, dict):
        raise ModelError(f"{path}: expected a mapping at the top level")
    try:
        return Pkm(spec, source=path)
    except ModelError as e:
        raise ModelError(f"{path}: {e}") from None
