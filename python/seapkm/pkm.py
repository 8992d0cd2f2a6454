"""Parallel kinematic manipulators: the model (from a dict or a model file) and its C++ core.

The schema is documented in docs/formats.md. Every validation error names the field path,
e.g. ``limbs[2].joints[4].axis: expected 3 numbers``.
"""

from __future__ import annotations

import copy
import os

import numpy as np
import yaml

from seapkm import _core, _yaml
from seapkm._validate import TASK_NAMES, yaml_error_line, as_matrix3, as_number, as_vector, fail, task_names
from seapkm.chain import body_spec, joint_spec

__all__ = ["Pkm", "load_model", "model_from_dict", "rpy_matrix", "ModelError"]

_TOP_KEYS = {"seapkm", "name", "gravity", "platform", "limbs", "actuators", "description", "notes"}
_PLATFORM_KEYS = {"position", "rpy", "rpy_urdf", "quaternion", "matrix", "mass", "com", "inertia", "task"}
_ORIENTATION_KEYS = ("rpy", "rpy_urdf", "quaternion", "matrix")
_LIMB_KEYS = {"name", "joints", "bodies", "attach"}
_ACTUATOR_KEYS = {"stiffness", "motor_inertia", "motor_damping", "redundancy", "weights", "stroke", "force_limit"}


class ModelError(ValueError):
    """A model file or dict that does not follow the schema; the message names the field path."""


def _axis_rotations(angles):
    """Rx(r), Ry(p), Rz(y) of three angles."""
    r, p, y = angles
    cx, sx, cy, sy, cz, sz = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rx, Ry, Rz


def rpy_matrix(rpy) -> np.ndarray:
    """R = Rx(r) Ry(p) Rz(y): this format's order (that of the task coordinates a, b, c)."""
    Rx, Ry, Rz = _axis_rotations(rpy)
    return Rx @ Ry @ Rz


def urdf_rpy_matrix(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of rpy = (roll, pitch, yaw): URDF's and ROS's order."""
    Rx, Ry, Rz = _axis_rotations(rpy)
    return Rz @ Ry @ Rx


def _merged_body(a: dict, b: dict, where: str) -> dict:
    """One body with the mass properties of two rigidly joined ones (world coordinates at home:
    masses add, the COM is the mass-weighted mean, each inertia moves to it by the parallel-axis
    theorem)."""
    bodies = []
    for body, w in ((a, f"{where}"), (b, f"{where} (fixed)")):
        m = as_number(body.get("mass", 0.0), f"{w}.mass", nonnegative=True)
        c = as_vector(body.get("com", [0, 0, 0]), 3, f"{w}.com")
        inertia = as_matrix3(body.get("inertia", np.zeros((3, 3))), f"{w}.inertia")
        bodies.append((m, c, inertia))
    m = bodies[0][0] + bodies[1][0]
    if m == 0.0:
        return {"mass": 0.0}
    com = (bodies[0][0] * bodies[0][1] + bodies[1][0] * bodies[1][1]) / m
    inertia = np.zeros((3, 3))
    for mk, ck, Ik in bodies:
        d = ck - com
        inertia += Ik + mk * (d @ d * np.eye(3) - np.outer(d, d))
    out = {k: v for k, v in a.items() if k == "name"}
    out.update({"mass": float(m), "com": com.tolist(), "inertia": inertia.tolist()})
    return out


def merge_fixed_joints(spec: dict) -> dict:
    """The spec with every `type: fixed` joint of a limb removed and its body merged into the body
    before it (rigidly attached; a fixed joint first in a limb welds its body to the ground, which
    carries it). Returns spec itself when there is none. Errors name the joint."""
    limbs = spec.get("limbs") if isinstance(spec, dict) else None
    if not isinstance(limbs, list) or not any(
            isinstance(limb, dict) and isinstance(limb.get("joints"), list)
            and any(isinstance(j, dict) and j.get("type") == "fixed" for j in limb["joints"]) for limb in limbs):
        return spec
    spec = copy.deepcopy(spec)
    for l, limb in enumerate(spec["limbs"]):
        if not isinstance(limb, dict):
            continue  # the loader names the problem
        joints, bodies = limb.get("joints"), limb.get("bodies")
        if not isinstance(joints, list) or not isinstance(bodies, list) or len(bodies) != len(joints):
            continue  # the loader names the problem
        kept_j, kept_b = [], []
        for k, (j, b) in enumerate(zip(joints, bodies)):
            where = f"limbs[{l}].joints[{k}]"
            if not (isinstance(j, dict) and j.get("type") == "fixed"):
                kept_j.append(j)
                kept_b.append(b)
                continue
            extra = set(j) - {"type", "name"}
            if extra:
                fail(f"{where}.{sorted(extra, key=str)[0]}", "a fixed joint takes only 'type' and 'name'")
            if not isinstance(b, dict):
                fail(f"limbs[{l}].bodies[{k}]", "expected a mapping with 'mass'")
            if kept_b:
                kept_b[-1] = _merged_body(kept_b[-1], b, f"limbs[{l}].bodies[{k - 1}]")
        if not kept_j:
            fail(f"limbs[{l}].joints", "only fixed joints: a limb needs at least one moving joint")
        limb["joints"], limb["bodies"] = kept_j, kept_b
    return spec


def platform_orientation(p: dict) -> np.ndarray:
    """R_home from at most one of: rpy (Rx(r) Ry(p) Rz(y), this format's order), rpy_urdf (URDF/ROS
    order: Rz(yaw) Ry(pitch) Rx(roll), the same three angles roll, pitch, yaw), quaternion
    [w, x, y, z] (normalised), matrix (3 x 3, a rotation to 1e-9). Default: identity."""
    given = [k for k in _ORIENTATION_KEYS if k in p]
    if len(given) > 1:
        fail("platform", f"give one orientation, not {' and '.join(given)}")
    if not given:
        return np.eye(3)
    key = given[0]
    where = f"platform.{key}"
    if key == "rpy":
        return rpy_matrix(as_vector(p[key], 3, where))
    if key == "rpy_urdf":
        return urdf_rpy_matrix(as_vector(p[key], 3, where))
    if key == "quaternion":
        q = as_vector(p[key], 4, where)
        norm = np.linalg.norm(q)
        if not norm > 1e-9:
            fail(where, "a zero quaternion")
        w, x, y, z = q / norm
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    R = as_matrix3(p[key], where)
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0:
        fail(where, "not a rotation matrix (R^T R = I and det R = +1, to 1e-9)")
    return R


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


def parse_task(value, where: str = "platform.task") -> list[str]:
    """Task coordinate names: an ordered, non-empty subset of x y z a b c."""
    return task_names(value, where)


class Pkm:
    """A PKM: a platform with delta task coordinates on limbs of one-DOF joints, SEA actuators on
    any joints (docs/formats.md says what a model can be).

    Build with :func:`load_model`, :func:`model_from_dict`, :func:`seapkm.gough_stewart` or the
    builders in :mod:`seapkm.mechanisms`.
    """

    def __init__(self, spec: dict, source: str | None = None):
        try:
            spec = merge_fixed_joints(spec)
            self._build(spec)
        except ValueError as e:
            raise ModelError(str(e)) from None
        self.spec = copy.deepcopy(spec)  # with fixed joints merged: every joint is one DOF of the core
        self.source = source

    def _build(self, d: dict):
        _check_keys(d, _TOP_KEYS, "")
        version = _require(d, "seapkm", "")
        if version != 1:
            fail("seapkm", f"unsupported format version {version!r} (this library reads version 1)")
        for key in ("name", "description", "notes"):
            if key in d and not isinstance(d[key], str):
                fail(key, "expected a string")
        self.name = str(d.get("name", "pkm"))
        self.gravity = as_vector(d.get("gravity", [0.0, 0.0, -9.81]), 3, "gravity")

        p = _require(d, "platform", "")
        _check_keys(p, _PLATFORM_KEYS, "platform")
        platform = _core.PlatformSpec()
        home = np.eye(4)
        home[:3, 3] = as_vector(_require(p, "position", "platform"), 3, "platform.position")
        home[:3, :3] = platform_orientation(p)
        platform.home = home
        platform.mass = as_number(_require(p, "mass", "platform"), "platform.mass", nonnegative=True)
        platform.com = as_vector(p.get("com", [0, 0, 0]), 3, "platform.com")
        platform.inertia = as_matrix3(p.get("inertia", np.zeros((3, 3))), "platform.inertia")
        self.task = parse_task(p["task"]) if "task" in p else list(TASK_NAMES)
        platform.task = [TASK_NAMES.index(n) for n in self.task]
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
            if "name" in limb and not isinstance(limb["name"], str):
                fail(f"{where}.name", "expected a string")
            s.name = str(limb.get("name", f"limb{l + 1}"))
            s.joints = [joint_spec(j, f"{where}.joints[{k}]") for k, j in enumerate(joints)]
            s.bodies = [body_spec(b, f"{where}.bodies[{k}]") for k, b in enumerate(bodies)]
            for k, j in enumerate(joints):
                if isinstance(j, dict) and "actuated" in j and not isinstance(j["actuated"], bool):
                    fail(f"{where}.joints[{k}].actuated", "expected true or false")
            s.actuated_joints = [k for k, j in enumerate(joints) if j.get("actuated", False) is True]
            if "attach" in limb:
                s.attach = as_vector(limb["attach"], 3, f"{where}.attach")
            specs.append(s)
            self.limb_names.append(s.name)
        if len(set(self.limb_names)) != len(self.limb_names):
            fail("limbs", "limb names must be unique")

        a = _require(d, "actuators", "")
        _check_keys(a, _ACTUATOR_KEYS, "actuators")
        n_act = sum(len(s.actuated_joints) for s in specs)
        if n_act == 0:
            fail("limbs", "no joint has 'actuated: true'")
        counts = [len(s.actuated_joints) for s in specs]
        odd = "; ".join(f"limbs[{l}] ({self.limb_names[l]}) has {c}" for l, c in enumerate(counts) if c != 1)
        for key in ("stiffness", "motor_inertia", "motor_damping", "weights", "stroke", "force_limit"):
            v = a.get(key)
            if isinstance(v, list) and len(v) != n_act:
                fail(f"actuators.{key}", f"expected {n_act} numbers, one per actuated joint in limb order then "
                     f"joint order{f' ({odd} actuated joints)' if odd else ''}, got {len(v)}")
        K = as_vector(_require(a, "stiffness", "actuators"), n_act, "actuators.stiffness")
        Mm = as_vector(_require(a, "motor_inertia", "actuators"), n_act, "actuators.motor_inertia")
        Dm = as_vector(a.get("motor_damping", [0.0] * n_act), n_act, "actuators.motor_damping")
        acts = []
        for i in range(n_act):
            act = _core.ActuatorSpec()
            act.stiffness, act.motor_inertia, act.motor_damping = float(K[i]), float(Mm[i]), float(Dm[i])
            acts.append(act)
        redundancy = _core.RedundancySpec()
        if "redundancy" in a:
            if a["redundancy"] != "minimum-norm":
                fail("actuators.redundancy", f"expected 'minimum-norm', got {a['redundancy']!r}")
            redundancy.minimum_norm = True
        if "weights" in a:
            redundancy.weights = [float(w) for w in as_vector(a["weights"], n_act, "actuators.weights")]
        # optional hardware limits, checked by seapkm.plausibility after a solve (warnings)
        self.stroke = self.force_limit = None
        for key in ("stroke", "force_limit"):
            if key in a:
                v = a[key]
                v = [v] * n_act if isinstance(v, (int, float)) and not isinstance(v, bool) else v
                lim = as_vector(v, n_act, f"actuators.{key}", allow_inf=True)
                if np.any(lim <= 0):
                    fail(f"actuators.{key}", "expected positive limits (.inf for none)")
                setattr(self, key, lim)
        self._model = _core.PkmModel(specs, platform, acts, self.gravity, redundancy)
        self.joint_types = [[j["type"] for j in limb["joints"]] for limb in limbs]

    # -- properties ------------------------------------------------------------------------
    @property
    def n_limbs(self) -> int:
        return self._model.L

    @property
    def n_actuators(self) -> int:
        """n_a, the number of actuated joints (= the task coordinates unless redundant)."""
        return self._model.n_actuators

    @property
    def task_dof(self) -> int:
        return self._model.task_dof

    @property
    def redundant(self) -> bool:
        return self._model.redundant

    @property
    def actuators(self) -> list[tuple[int, int]]:
        """(limb, joint) of each actuator, in limb order then joint order."""
        return list(zip(self._model.actuator_limb, self._model.actuator_joint))

    @property
    def actuator_names(self) -> list[str]:
        """A label per actuator: the limb name, with the joint index when a limb has several."""
        per_limb = [sum(1 for l, _ in self.actuators if l == m) for m in range(self.n_limbs)]
        return [self.limb_names[l] if per_limb[l] == 1 else f"{self.limb_names[l]}.j{k}" for l, k in self.actuators]

    @property
    def limb_joint_counts(self) -> list[int]:
        return list(self._model.limb_joint_counts)

    @property
    def actuated(self) -> list[int]:
        """Actuated joint index of each actuator (its limb is ``actuators[i][0]``)."""
        return list(self._model.actuator_joint)

    @property
    def actuated_types(self) -> list[str]:
        return [self.joint_types[l][k] for l, k in self.actuators]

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
    def actuator_weights(self) -> np.ndarray:
        return np.array(self._model.actuator_weights)

    @property
    def massless_free_directions(self) -> np.ndarray:
        """(k, 6) platform twists (platform frame, home) the limbs leave free that move no mass."""
        return np.array(self._model.massless_free_directions).reshape(-1, 6)

    @property
    def is_planar(self) -> bool:
        """Task within the plane motions x, y, c (the report then shows the mechanism from above)."""
        return set(self.task) <= {"x", "y", "c"}

    @property
    def limb_is_ups(self) -> list[bool]:
        return list(self._model.limb_is_ups)

    def joint_limits(self, limb: int) -> np.ndarray:
        """(n_l, 2) lower and upper joint limits of a limb (inf where unlimited)."""
        out = np.tile([-np.inf, np.inf], (len(self.spec["limbs"][limb]["joints"]), 1))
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
        kind = f"{self.task_dof} task coordinates [{', '.join(self.task)}]"
        lines = [f"model {self.name!r}: {self.n_limbs} limbs, {self.n_actuators} actuators"
                 f"{' (redundant, minimum-norm u)' if self.redundant else ''}, {kind}, "
                 f"total mass {self.total_mass():.3f} kg"]
        pos = self.platform_home[:3, 3]
        lines.append(f"  platform home position {np.round(pos, 4).tolist()} m, mass {self.spec['platform']['mass']} kg")
        for l, name in enumerate(self.limb_names):
            types = "".join("R" if t == "revolute" else "P" for t in self.joint_types[l])
            acts = [(i, k) for i, (m, k) in enumerate(self.actuators) if m == l]
            lines.append(f"  {name}: joints {types}{', closed-form UPS IK' if self.limb_is_ups[l] else ''}"
                         f"{', passive' if not acts else ''}")
            for i, k in acts:
                lim = self.joint_limits(l)[k]
                unit = "m" if self.joint_types[l][k] == "prismatic" else "rad"
                kunit, munit, dunit = (("N/m", "kg", "N s/m") if unit == "m" else ("N m/rad", "kg m^2", "N m s/rad"))
                lines.append(
                    f"    actuator {i + 1}: joint {k} ({self.joint_types[l][k]}), limits [{lim[0]:.4g}, {lim[1]:.4g}] "
                    f"{unit}, K = {self.stiffness[i]:.4g} {kunit}, M_m = {self.motor_inertia[i]:.4g} {munit}, "
                    f"D_m = {self.motor_damping[i]:.4g} {dunit}")
        for xi in self.massless_free_directions:
            lines.append(f"  free, massless platform direction (platform frame twist): {np.round(xi, 4).tolist()}")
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
        text = _yaml.read_text(path)
    except OSError as e:
        raise ModelError(f"{path}: cannot read model file ({e.strerror})") from None
    except ValueError as e:
        raise ModelError(f"{path}: {e}") from None
    try:
        spec = _yaml.load(text)
    except yaml.YAMLError as e:
        raise ModelError(f"{path}: {yaml_error_line(e)}") from None
    if not isinstance(spec, dict):
        raise ModelError(f"{path}: expected a mapping at the top level")
    try:
        return Pkm(spec, source=path)
    except ModelError as e:
        raise ModelError(f"{path}: {e}") from None
