"""The study file of `seapkm design` (docs/design.md): model or builder, motion library, design
variables, limits, objectives.

Every mistake in a study file is a :class:`StudyError` whose one-line message names the field,
e.g. ``variables[1].range.count: expected a whole number in 1..10000, got 2.5``. Unknown fields
are errors. The study is resolved against the model: actuator indices (1-based, as in
results.csv), per-actuator limits and the grids of geometry and SEA designs.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import math
import numbers
import os
import re

import numpy as np
import yaml

from seapkm._validate import yaml_error_line

__all__ = ["StudyError", "Study", "Motion", "Variable", "load_study", "study_from_dict", "METRICS",
           "SEA_PARAMETERS", "GEOMETRY_PARAMETERS", "MAX_DESIGNS", "MAX_TASKS"]


class StudyError(ValueError):
    """A study file that does not follow the format; the message names the field."""


# per (design, motion, actuator) figures computed in closed form (seapkm.design_eval)
METRICS = {
    "peak_tau": "peak motor force |tau|",
    "peak_power": "peak motor power |tau dq_m|",
    "peak_deflection": "peak spring deflection |q_m - theta|",
    "peak_motor_speed": "peak motor speed |dq_m|",
    "rms_tau": "RMS motor force",
}
SEA_PARAMETERS = ("stiffness", "motor_inertia", "motor_damping")
# parameters of the Gough-Stewart builder that may be design variables (radii m, angles deg)
GEOMETRY_PARAMETERS = ("base_radius", "platform_radius", "base_half_angle", "platform_half_angle", "rotation",
                       "home_height")
MAX_VALUES = 10_000         # values of one variable
MAX_DESIGNS = 5_000_000     # SEA designs x geometries
MAX_TASKS = 1_000_000       # geometries x motions
MAX_MOTIONS = 100_000
MAX_SAMPLES = 10_000_000   # samples of one motion (a solve holds about 1.5 kB per sample)

_TOP_KEYS = {"seapkm", "kind", "name", "description", "model", "builder", "motions", "variables", "limits",
             "objectives", "solver", "recommend", "closed_loop"}
_VARIABLE_KEYS = {"name", "parameter", "actuators", "values", "range"}
_RANGE_KEYS = {"min", "max", "count", "scale"}
_BUILDER_KEYS = {"type", "parameters"}
_SOLVER_KEYS = {"max_condition", "check_joint_limits"}
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,63}$")


def _fail(where, what):
    raise StudyError(f"{where}: {what}")


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


_FLOAT_TEXT = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+\s*$")


def _number(value, where, positive=False, nonnegative=False) -> float:
    if isinstance(value, str) and _FLOAT_TEXT.match(value):
        value = float(value)  # YAML 1.1 reads 1e4 (no '.', no sign in the exponent) as a string
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        _fail(where, f"expected a number, got {_short(value)}")
    x = float(value)
    if not math.isfinite(x):
        _fail(where, f"expected a finite number, got {x}")
    if abs(x) > 1e15:
        _fail(where, f"number out of range (|x| > 1e15), got {x:g}")
    if positive and not x > 0:
        _fail(where, f"must be positive, got {x:g}")
    if nonnegative and not x >= 0:
        _fail(where, f"must be non-negative, got {x:g}")
    return x


def _whole(value, where, lo, hi) -> int:
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)) or \
            not math.isfinite(float(value)) or float(value) != int(value) or not lo <= int(value) <= hi:
        _fail(where, f"expected a whole number in {lo}..{hi}, got {_short(value)}")
    return int(value)


def _mapping(value, where, allowed):
    if not isinstance(value, dict):
        _fail(where, f"expected a mapping, got {_short(value)}")
    for key in value:
        if key not in allowed:
            _fail(f"{where}.{key}" if where else str(key),
                  f"unknown field (allowed: {', '.join(sorted(allowed))})")
    return value


def _string(value, where) -> str:
    if not isinstance(value, str) or not value.strip():
        _fail(where, f"expected a non-empty string, got {_short(value)}")
    return value


class Variable:
    """One design variable: a parameter (SEA or geometry), the actuators it sets (0-based, None
    for a geometry variable) and its values."""

    def __init__(self, name, parameter, actuators, values):
        self.name = name
        self.parameter = parameter
        self.actuators = actuators
        self.values = np.asarray(values, float)

    @property
    def is_geometry(self) -> bool:
        return self.parameter in GEOMETRY_PARAMETERS

    def __repr__(self):
        return f"Variable({self.name!r}, {self.parameter}, actuators={self.actuators}, {len(self.values)} values)"


class Motion:
    """One motion of the library: name (unique), file, the loaded trajectory and a content hash
    (the trajectory file and, for ``kind: samples``, its CSV)."""

    def __init__(self, name, path, trajectory, content_hash):
        self.name = name
        self.path = path
        self.trajectory = trajectory
        self.content_hash = content_hash

    def __repr__(self):
        return f"Motion({self.name!r})"


class Study:
    """A validated study resolved against its model (see :func:`load_study`)."""

    def __init__(self):
        self.path = None
        self.name = "study"
        self.description = ""
        self.base_model = None          # Pkm when the study names a model file
        self.builder = None             # dict of builder parameters when it names a builder
        self.n_actuators = 0
        self.actuator_names = []
        self.actuated_types = []
        self.base_sea = {}              # parameter -> (L,) values of the model
        self.motions: list[Motion] = []
        self.variables: list[Variable] = []
        self.limits = {}                # metric -> (L,) limit
        self.objectives = []            # (name, "min" | "max")
        self.solver = {"max_condition": 1e8, "check_joint_limits": True}
        self.recommend = "margin"
        self.closed_loop = None         # seapkm.design_closed_loop.ClosedLoop when the study asks for it

    # -- grids -------------------------------------------------------------------------------------
    @property
    def geometry_variables(self):
        return [v for v in self.variables if v.is_geometry]

    @property
    def sea_variables(self):
        return [v for v in self.variables if not v.is_geometry]

    def geometry_grid(self) -> np.ndarray:
        """(G, n_geometry_variables) every combination of the geometry variables (G = 1 without)."""
        return self._grid("_geometry_grid", self.geometry_variables)

    def sea_grid(self) -> np.ndarray:
        """(S, n_sea_variables) every combination of the SEA variables (S = 1 without)."""
        return self._grid("_sea_grid", self.sea_variables)

    def _grid(self, attr, variables):
        key = tuple((v.name, v.values.tobytes()) for v in variables)
        cached = self.__dict__.get(attr)
        if cached is None or cached[0] != key:
            cached = (key, _product([v.values for v in variables]))
            cached[1].setflags(write=False)
            self.__dict__[attr] = cached
        return cached[1]

    def sea_parameters(self, grid=None):
        """K, M_m, D_m as (S, L) arrays for the rows of the SEA grid."""
        grid = self.sea_grid() if grid is None else grid
        S = grid.shape[0]
        out = {p: np.tile(self.base_sea[p], (S, 1)) for p in SEA_PARAMETERS}
        for j, v in enumerate(self.sea_variables):
            out[v.parameter][:, v.actuators] = grid[:, j:j + 1]
        return out["stiffness"], out["motor_inertia"], out["motor_damping"]

    def model_spec(self, geometry_values=None) -> dict:
        """The model dict (docs/formats.md) of one geometry (a row of geometry_grid())."""
        if self.builder is None:
            return self.base_model.to_dict()
        from seapkm.gough_stewart import anchors_on_circle, gough_stewart_spec, hexapod_anchor_angles

        p = dict(self.builder)
        if geometry_values is not None:
            for v, x in zip(self.geometry_variables, geometry_values):
                p[v.parameter] = float(x)
        base_angles, platform_angles = hexapod_anchor_angles(p.pop("base_half_angle"), p.pop("platform_half_angle"),
                                                             rotation=p.pop("rotation", 0.0))
        B = anchors_on_circle(p.pop("base_radius"), base_angles)
        P = anchors_on_circle(p.pop("platform_radius"), platform_angles)
        return gough_stewart_spec(B, P, p.pop("home_height", 0.5), **p)

    def summary(self) -> str:
        G, S = len(self.geometry_grid()), len(self.sea_grid())
        lines = [f"study {self.name!r}: {len(self.motions)} motions, {G} geometr{'y' if G == 1 else 'ies'} x "
                 f"{S} SEA designs = {G * S} designs, {G * len(self.motions)} solves"]
        for v in self.variables:
            who = "geometry" if v.is_geometry else (
                "all actuators" if len(v.actuators) == self.n_actuators else
                "actuator" + ("s " if len(v.actuators) > 1 else " ") + ", ".join(str(i + 1) for i in v.actuators))
            lines.append(f"  {v.name}: {v.parameter} ({who}), {len(v.values)} values in "
                         f"[{v.values.min():.4g}, {v.values.max():.4g}]")
        return "\n".join(lines)


def _product(lists) -> np.ndarray:
    if not lists:
        return np.zeros((1, 0))
    mesh = np.meshgrid(*lists, indexing="ij")
    return np.column_stack([m.ravel() for m in mesh])


def _file_hash(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _load_motion(path, where, names) -> Motion:
    from seapkm.trajectory import TrajectoryError, load_trajectory

    try:
        traj = load_trajectory(path)
    except TrajectoryError as e:
        _fail(where, str(e))
    n = float(traj.duration) * float(traj.rate)
    if not n <= MAX_SAMPLES:
        _fail(where, f"{path}: {n:.3g} samples (duration x rate), more than {MAX_SAMPLES:.0e} per motion")
    h = hashlib.sha256()
    with open(path, "rb") as f:
        raw = f.read()
    # the trajectory's content, not its file name: the parsed YAML (comments do not count) and
    # the CSV of a samples trajectory
    h.update(json.dumps(yaml.safe_load(raw), sort_keys=True, default=str).encode())
    if getattr(traj, "kind", "") == "samples":
        d = yaml.safe_load(raw)
        csv = os.path.join(os.path.dirname(os.path.abspath(path)), str(d.get("file", "")))
        if os.path.isfile(csv):
            h.update(_file_hash(csv).encode())
    name = os.path.splitext(os.path.basename(path))[0]
    if name in names:
        name = os.path.splitext(os.path.relpath(path))[0]
    k = 2
    base = name
    while name in names:
        name, k = f"{base}_{k}", k + 1
    names.add(name)
    return Motion(name, os.path.abspath(path), traj, h.hexdigest())


def _motions(entries, base_dir, where) -> list[Motion]:
    if isinstance(entries, str):
        entries = [entries]
    if not isinstance(entries, list) or not entries:
        _fail(where, "expected a non-empty list of trajectory files or folders")
    out, names, seen = [], set(), set()
    for i, entry in enumerate(entries):
        w = f"{where}[{i}]"
        path = _string(entry, w)
        path = path if os.path.isabs(path) else os.path.join(base_dir, path)
        if os.path.isdir(path):
            files = sorted(f for f in os.listdir(path) if f.endswith((".yaml", ".yml")))
            if not files:
                _fail(w, f"{entry}: no trajectory files (*.yaml) in the folder")
            paths = [os.path.join(path, f) for f in files]
        elif os.path.isfile(path):
            paths = [path]
        else:
            _fail(w, f"{entry}: no such file or folder")
        for p in paths:
            key = os.path.realpath(p)
            if key in seen:
                continue
            seen.add(key)
            out.append(_load_motion(p, w, names))
            if len(out) > MAX_MOTIONS:
                _fail(where, f"more than {MAX_MOTIONS} motions")
    return out


def _values(d, where, parameter) -> np.ndarray:
    if ("values" in d) == ("range" in d):
        _fail(where, "give either 'values' (a list) or 'range' ({min, max, count, scale})")
    positive = parameter in ("stiffness", "motor_inertia", "base_radius", "platform_radius", "home_height")
    nonnegative = parameter == "motor_damping"
    if "values" in d:
        vals = d["values"]
        if isinstance(vals, (numbers.Real, np.floating)) and not isinstance(vals, bool):
            vals = [vals]
        if not isinstance(vals, list) or not vals:
            _fail(f"{where}.values", f"expected a non-empty list of numbers, got {_short(vals)}")
        if len(vals) > MAX_VALUES:
            _fail(f"{where}.values", f"more than {MAX_VALUES} values")
        out = [_number(x, f"{where}.values[{k}]", positive=positive, nonnegative=nonnegative)
               for k, x in enumerate(vals)]
        if len(set(out)) != len(out):
            _fail(f"{where}.values", "repeated value")
        return np.array(out)
    r = _mapping(d["range"], f"{where}.range", _RANGE_KEYS)
    for key in ("min", "max", "count"):
        if key not in r:
            _fail(f"{where}.range.{key}", "missing")
    scale = r.get("scale", "linear")
    if scale not in ("linear", "log"):
        _fail(f"{where}.range.scale", f"expected 'linear' or 'log', got {_short(scale)}")
    lo = _number(r["min"], f"{where}.range.min", positive=positive or scale == "log", nonnegative=nonnegative)
    hi = _number(r["max"], f"{where}.range.max", positive=positive or scale == "log", nonnegative=nonnegative)
    n = _whole(r["count"], f"{where}.range.count", 1, MAX_VALUES)
    if hi < lo:
        _fail(f"{where}.range.max", f"must not be below min ({hi:g} < {lo:g})")
    if n > 1 and hi == lo:
        _fail(f"{where}.range.count", "min equals max: use count 1 or a wider range")
    if n == 1:
        return np.array([lo])
    return np.geomspace(lo, hi, n) if scale == "log" else np.linspace(lo, hi, n)


def _actuators(value, where, L) -> list[int]:
    if value is None or value == "all":
        return list(range(L))
    if isinstance(value, (numbers.Integral,)) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not value:
        _fail(where, f"expected 'all' or a non-empty list of actuator numbers 1..{L}, got {_short(value)}")
    out = [_whole(a, f"{where}[{k}]", 1, L) - 1 for k, a in enumerate(value)]
    if len(set(out)) != len(out):
        _fail(where, "repeated actuator")
    return sorted(out)


def _per_actuator(value, where, L, positive=True) -> np.ndarray:
    if isinstance(value, list):
        if len(value) != L:
            _fail(where, f"expected one number or {L} numbers (one per actuator), got {len(value)}")
        return np.array([_number(x, f"{where}[{k}]", positive=positive) for k, x in enumerate(value)])
    return np.full(L, _number(value, where, positive=positive))


def _builder(d, where) -> dict:
    from seapkm.gough_stewart import gough_stewart_spec

    d = _mapping(d, where, _BUILDER_KEYS)
    kind = d.get("type", "gough-stewart")
    if kind != "gough-stewart":
        _fail(f"{where}.type", f"expected 'gough-stewart', got {_short(kind)}")
    params = d.get("parameters", {})
    spec_keys = set(inspect.signature(gough_stewart_spec).parameters) - {"base_points", "platform_points",
                                                                          "home_height"}
    allowed = spec_keys | set(GEOMETRY_PARAMETERS)
    params = dict(_mapping(params, f"{where}.parameters", allowed))
    for key in ("base_radius", "platform_radius", "base_half_angle", "platform_half_angle"):
        if key not in params:
            _fail(f"{where}.parameters.{key}", "missing")
    for key in GEOMETRY_PARAMETERS:
        if key in params:
            params[key] = _number(params[key], f"{where}.parameters.{key}",
                                  positive=key in ("base_radius", "platform_radius", "home_height"))
    params.setdefault("rotation", 0.0)
    params.setdefault("home_height", 0.5)
    return params


def _build_model(study, spec, where):
    from seapkm.pkm import ModelError, model_from_dict

    try:
        return model_from_dict(spec)
    except (ModelError, ValueError, TypeError, IndexError, KeyError, AttributeError) as e:
        _fail(where, f"the model is invalid: {str(e).splitlines()[0] if str(e) else type(e).__name__}")


def study_from_dict(d: dict, base_dir: str = ".", extra_motions=(), model_path=None) -> Study:
    """Validate a study dict (relative paths against base_dir). extra_motions: more trajectory
    files or folders (the CLI's TRAJ arguments); model_path replaces the study's model."""
    if not isinstance(d, dict):
        raise StudyError("study: expected a mapping at the top level")
    if "limbs" in d or "platform" in d:
        raise StudyError("this is a model file; seapkm design takes a study file that names the model, the "
                         "motions and the design variables (docs/design.md)")
    if d.get("kind") in ("sinusoid", "point-to-point", "samples"):
        raise StudyError("this is a trajectory file; seapkm design takes a study file that lists it under "
                         "'motions' (docs/design.md)")
    _mapping(d, "", _TOP_KEYS)
    if d.get("seapkm") != 1:
        _fail("seapkm", f"expected format version 1, got {_short(d.get('seapkm'))}")
    if d.get("kind", "design-study") != "design-study":
        _fail("kind", f"expected 'design-study', got {_short(d.get('kind'))}")
    s = Study()
    if "name" in d:
        s.name = _string(d["name"], "name")
    if "description" in d:
        s.description = str(d["description"])

    # model or builder
    if model_path is not None:
        from seapkm.pkm import ModelError, load_model

        try:
            s.base_model = load_model(model_path)
        except ModelError as e:
            _fail("--model", str(e))
    elif ("model" in d) == ("builder" in d):
        _fail("model", "give either 'model' (a model file) or 'builder' (a parametric model)")
    elif "model" in d:
        from seapkm.pkm import ModelError, load_model

        path = _string(d["model"], "model")
        path = path if os.path.isabs(path) else os.path.join(base_dir, path)
        try:
            s.base_model = load_model(path)
        except ModelError as e:
            _fail("model", str(e))
    else:
        s.builder = _builder(d["builder"], "builder")
    model = s.base_model if s.base_model is not None else _build_model(s, _try_spec(s, None), "builder.parameters")
    L = model.n_limbs
    s.n_actuators = L
    s.actuator_names = list(model.limb_names)
    s.actuated_types = list(model.actuated_types)
    s.base_sea = {"stiffness": model.stiffness, "motor_inertia": model.motor_inertia,
                  "motor_damping": model.motor_damping}

    # motions
    motions = list(d["motions"]) if isinstance(d.get("motions"), list) else d.get("motions")
    if extra_motions:
        motions = (motions if isinstance(motions, list) else ([] if motions is None else [motions]))
        motions = motions + [os.path.abspath(m) for m in extra_motions]
    if motions is None:
        _fail("motions", "missing (a list of trajectory files or folders)")
    s.motions = _motions(motions, base_dir, "motions")

    # variables
    variables = d.get("variables", [])
    if not isinstance(variables, list):
        _fail("variables", f"expected a list of design variables, got {_short(variables)}")
    covered = {}
    for i, v in enumerate(variables):
        w = f"variables[{i}]"
        v = _mapping(v, w, _VARIABLE_KEYS)
        if "parameter" not in v:
            _fail(f"{w}.parameter", "missing")
        parameter = v["parameter"]
        if parameter not in SEA_PARAMETERS + GEOMETRY_PARAMETERS:
            _fail(f"{w}.parameter", f"expected one of {', '.join(SEA_PARAMETERS + GEOMETRY_PARAMETERS)}, "
                                    f"got {_short(parameter)}")
        if parameter in GEOMETRY_PARAMETERS:
            if s.builder is None:
                _fail(f"{w}.parameter", f"'{parameter}' is a geometry parameter: it needs a 'builder' model")
            if "actuators" in v:
                _fail(f"{w}.actuators", "a geometry variable applies to the whole mechanism")
            acts = None
            if (parameter,) in covered:
                _fail(f"{w}.parameter", f"'{parameter}' is already set by variable {covered[(parameter,)]!r}")
        else:
            acts = _actuators(v.get("actuators"), f"{w}.actuators", L)
            for a in acts:
                if (parameter, a) in covered:
                    _fail(f"{w}.actuators", f"actuator {a + 1}'s {parameter} is already set by variable "
                                            f"{covered[(parameter, a)]!r}")
        default = parameter if acts is None or len(acts) == L else f"{parameter}_" + "_".join(str(a + 1) for a in acts)
        name = v.get("name", default)
        if not isinstance(name, str) or not _NAME.match(name):
            _fail(f"{w}.name", f"expected a name of letters, digits and '_' (not starting with a digit), "
                               f"got {_short(name)}")
        if name in [x.name for x in s.variables] or name in METRICS or name in ("key", "motion", "geometry"):
            _fail(f"{w}.name", f"name {name!r} is already used")
        if acts is None:
            covered[(parameter,)] = name
        else:
            for a in acts:
                covered[(parameter, a)] = name
        s.variables.append(Variable(name, parameter, acts, _values(v, w, parameter)))
    G = int(np.prod([len(v.values) for v in s.geometry_variables])) if s.geometry_variables else 1
    S = int(np.prod([float(len(v.values)) for v in s.sea_variables])) if s.sea_variables else 1
    if float(G) * S > MAX_DESIGNS:
        _fail("variables", f"{float(G) * S:.3g} designs, more than {MAX_DESIGNS} (fewer values per variable)")
    if float(G) * len(s.motions) > MAX_TASKS:
        _fail("variables", f"{G * len(s.motions)} geometry x motion solves, more than {MAX_TASKS}")

    # limits
    limits = d.get("limits", {})
    _mapping(limits, "limits", set(METRICS))
    for key, value in limits.items():
        s.limits[key] = _per_actuator(value, f"limits.{key}", L)

    # objectives: a list of names (minimised) or a mapping name -> min | max
    obj = d.get("objectives", ["peak_tau"])
    allowed = list(METRICS) + [v.name for v in s.variables]
    if isinstance(obj, str):
        obj = [obj]
    if isinstance(obj, list):
        if not obj:
            _fail("objectives", "expected at least one objective")
        obj = {(_string(o, f"objectives[{k}]")): "min" for k, o in enumerate(obj)} if \
            len(set(map(str, obj))) == len(obj) else _fail("objectives", "repeated objective")
    if not isinstance(obj, dict) or not obj:
        _fail("objectives", f"expected a list of names or a mapping name: min|max, got {_short(obj)}")
    for name, sense in obj.items():
        if name not in allowed:
            _fail(f"objectives.{name}", f"unknown objective (allowed: {', '.join(allowed)})")
        if sense not in ("min", "max"):
            _fail(f"objectives.{name}", f"expected 'min' or 'max', got {_short(sense)}")
        s.objectives.append((name, sense))

    # solver options
    solver = _mapping(d.get("solver", {}), "solver", _SOLVER_KEYS)
    if "max_condition" in solver:
        s.solver["max_condition"] = _number(solver["max_condition"], "solver.max_condition", positive=True)
    if "check_joint_limits" in solver:
        if not isinstance(solver["check_joint_limits"], bool):
            _fail("solver.check_joint_limits", f"expected true or false, got {_short(solver['check_joint_limits'])}")
        s.solver["check_joint_limits"] = solver["check_joint_limits"]
    if "recommend" in d:
        rec = d["recommend"]
        if rec not in ("margin", *[o for o, _ in s.objectives]):
            _fail("recommend", f"expected 'margin' or one of the objectives, got {_short(rec)}")
        s.recommend = rec
    else:
        s.recommend = "margin"

    if "closed_loop" in d:
        from seapkm.design_closed_loop import parse_closed_loop

        s.closed_loop = parse_closed_loop(d["closed_loop"], "closed_loop", [m.name for m in s.motions], _number,
                                          _whole, _fail, _mapping)

    # every geometry must build (checked here so that no worker meets a bad model)
    if s.builder is not None:
        for g in s.geometry_grid():
            spec = _try_spec(s, g)
            _build_model(s, spec, "variables (geometry " + ", ".join(
                f"{v.name} = {x:g}" for v, x in zip(s.geometry_variables, g)) + ")")
    return s


def _try_spec(s, g):
    try:
        return s.model_spec(g)
    except (ValueError, TypeError, IndexError, KeyError, AttributeError, ZeroDivisionError, FloatingPointError) as e:
        _fail("builder.parameters", f"the builder failed: {str(e).splitlines()[0] if str(e) else type(e).__name__}")


def load_study(path: str, extra_motions=(), model_path=None) -> Study:
    """Read and validate a study file (YAML, docs/design.md)."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            d = yaml.safe_load(f)
    except OSError as e:
        raise StudyError(f"{path}: cannot read the study file ({e.strerror})") from None
    except yaml.YAMLError as e:
        raise StudyError(f"{path}: {yaml_error_line(e)}") from None
    except (UnicodeDecodeError, ValueError, RecursionError) as e:
        raise StudyError(f"{path}: not a YAML text file ({type(e).__name__})") from None
    try:
        s = study_from_dict(d, os.path.dirname(os.path.abspath(path)), extra_motions, model_path)
    except StudyError as e:
        raise StudyError(f"{path}: {e}") from None
    except RecursionError:
        raise StudyError(f"{path}: nested too deeply") from None
    s.path = os.path.abspath(path)
    if s.name == "study":
        s.name = os.path.splitext(os.path.basename(path))[0]
    return s
