"""One model format for both languages: the C++ model file reader (seapkm/io/model_yaml.hpp,
bound as seapkm._core.read_model_yaml) against the Python loader (seapkm.load_model).

- Every shipped model gives the identical PkmModel: u, du, d2u, tau of a trajectory bitwise equal.
- Models written in the other accepted forms (rpy_urdf, quaternion, matrix, fixed joints, aliases and
  merge keys, YAML 1.1 booleans, hexadecimal integers, duplicate keys) give the same model too.
- A corpus of broken models (wrong types, missing and unknown fields, wrong lengths, NaN/Inf,
  out-of-range values, bad rotations and quaternions, hostile YAML: aliases, depth, size, bytes):
  both readers refuse each, and the messages agree: the whole message wherever the schema decides,
  the "malformed YAML" prefix where the two YAML parsers word their own syntax errors.
"""

from __future__ import annotations

import copy
import glob
import os

import numpy as np
import pytest
import yaml

import seapkm
from seapkm import _core, _yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODELS = os.path.join(ROOT, "examples", "models")
TRAJECTORIES = os.path.join(ROOT, "examples", "trajectories")

# a trajectory of each shipped model
MOTION = {
    "recupera_torso": "torso_rehab.yaml",
    "planar_3rrr": "planar_3rrr_circle.yaml",
    "planar_4rrr_redundant": "planar_4rrr_circle.yaml",
    "five_bar": "five_bar_circle.yaml",
    "delta_3ruu": "delta_pick.yaml",
}


def _packaged_models() -> list[str]:
    """The model files the installed package ships (seapkm demo / seapkm examples)."""
    here = os.path.dirname(seapkm.__file__)
    return sorted(glob.glob(os.path.join(here, "examples", "models", "*.yaml")))


def _samples(name: str, n: int = 400) -> np.ndarray:
    traj = seapkm.load_trajectory(os.path.join(TRAJECTORIES, MOTION[name]))
    t = np.linspace(0.0, traj.times()[-1], n)
    return traj.derivatives(t)


def _solve(model, x):
    out = _core.Solver(model).solve_task_batch(np.ascontiguousarray(x), 1)
    assert out["failed_index"] == -1, out["message"]
    return out


def _same_model(py: seapkm.Pkm, cpp: dict, x=None, rtol=0.0):
    m = cpp["model"]
    assert cpp["name"] == py.name and cpp["task"] == py.task
    for key in ("stroke", "force_limit"):
        ref = getattr(py, key)
        assert (cpp[key] == []) if ref is None else np.array_equal(cpp[key], ref), key
    for attr in ("L", "task_dof", "n_actuators", "task_axes", "limb_names", "actuator_limb", "actuator_joint",
                 "redundant", "twist_space_square", "limb_joint_counts", "limb_is_ups"):
        assert getattr(m, attr) == getattr(py._model, attr), attr
    for attr in ("stiffness", "motor_inertia", "motor_damping", "actuator_weights", "gravity", "platform_home"):
        np.testing.assert_allclose(getattr(m, attr), getattr(py._model, attr), rtol=rtol, atol=0, err_msg=attr)
    for l in range(m.L):
        for attr in ("Y", "body_frames_home", "spatial_inertias"):
            a, b = getattr(m.limb(l), attr), getattr(py._model.limb(l), attr)
            np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.abs(b).max(), err_msg=f"limb {l} {attr}")
    if x is not None:
        a, b = _solve(m, x), _solve(py._model, x)
        for key in ("u", "du", "d2u", "tau", "theta"):
            if rtol == 0.0:
                assert np.array_equal(a[key], b[key]), key  # bitwise
            else:
                scale = np.abs(b[key]).max()
                np.testing.assert_allclose(a[key], b[key], rtol=0, atol=rtol * scale, err_msg=key)


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(MODELS, "*.yaml"))) + _packaged_models(),
                         ids=lambda p: os.path.relpath(p, os.path.dirname(os.path.dirname(p))))
def test_every_shipped_model_builds_the_identical_model(path):
    name = os.path.splitext(os.path.basename(path))[0]
    _same_model(seapkm.load_model(path), _core.read_model_yaml(path), _samples(name))


def test_the_packaged_examples_are_found():
    assert len(_packaged_models()) >= 5


# -- the other accepted forms ------------------------------------------------------------------

def _base(name: str = "planar_3rrr") -> dict:
    with open(os.path.join(MODELS, f"{name}.yaml"), encoding="utf-8") as f:
        return _yaml.load(f.read())


def _write(tmp_path, spec_or_text, name="model.yaml") -> str:
    path = tmp_path / name
    if isinstance(spec_or_text, bytes):
        path.write_bytes(spec_or_text)
    elif isinstance(spec_or_text, str):
        path.write_text(spec_or_text, encoding="utf-8")
    else:
        path.write_text(yaml.safe_dump(spec_or_text, sort_keys=False), encoding="utf-8")
    return str(path)


def _torso_rotated(form: str) -> dict:
    """The torso with its platform frame turned (any frame fixed to the platform may be it)."""
    d = _base("recupera_torso")
    p = d["platform"]
    del p["rpy"]
    angles = [0.3, -0.2, 0.7]
    R = seapkm.pkm.rpy_matrix(angles) if form == "rpy" else seapkm.pkm.urdf_rpy_matrix(angles)
    # the same mechanism: platform-frame quantities turned with the frame
    p["com"] = (R.T @ p["com"]).tolist()
    p["inertia"] = (R.T @ np.array(p["inertia"]) @ R).tolist()
    for limb in d["limbs"]:
        if "attach" in limb:
            limb["attach"] = (R.T @ limb["attach"]).tolist()
    if form == "rpy":
        p["rpy"] = angles
    elif form == "rpy_urdf":
        p["rpy_urdf"] = angles
    else:
        if form == "matrix":
            p["matrix"] = R.tolist()
        else:  # quaternion [w, x, y, z] of R, not normalised
            w = 0.5 * np.sqrt(1 + np.trace(R))
            q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)]
            p["quaternion"] = [float(2.0 * v) for v in q]
    return d


@pytest.mark.parametrize("form", ["rpy", "rpy_urdf", "quaternion", "matrix"])
def test_platform_orientation_forms_give_the_same_model(tmp_path, form):
    path = _write(tmp_path, _torso_rotated(form))
    # quaternion and matrix: the same scalar operations, bitwise. rpy and rpy_urdf: numpy's 3x3
    # products go through BLAS, whose kernel may or may not fuse multiply-adds (the C++ reader does
    # as x86-64 kernels with FMA do, and is bitwise equal on such CPUs); 1e-15 allows the other
    rtol = 0.0 if form in ("quaternion", "matrix") else 1e-15
    _same_model(seapkm.load_model(path), _core.read_model_yaml(path), _samples("recupera_torso", 100), rtol=rtol)


def test_fixed_joints_merge_to_the_same_model(tmp_path):
    d = _base("planar_3rrr")
    limb = d["limbs"][0]
    # a welded body after the first and the last joint, and one at the base (carried by the ground)
    limb["joints"].insert(1, {"type": "fixed", "name": "flange"})
    limb["bodies"].insert(1, {"mass": 0.05, "com": [0.1, 0.05, 0.01], "inertia": np.diag([1e-5, 2e-5, 3e-5]).tolist()})
    limb["joints"].append({"type": "fixed"})
    limb["bodies"].append({"mass": 0.02, "com": [0.02, -0.01, 0.0], "inertia": np.diag([1e-6, 1e-6, 2e-6]).tolist()})
    d["limbs"][1]["joints"].insert(0, {"type": "fixed"})
    d["limbs"][1]["bodies"].insert(0, {"mass": 3.0, "com": [0, 0, 0], "inertia": np.eye(3).tolist()})
    path = _write(tmp_path, d)
    # elementwise numpy operations and one 3-term dot product (BLAS again): 1e-15 (bitwise here)
    _same_model(seapkm.load_model(path), _core.read_model_yaml(path), _samples("planar_3rrr", 100), rtol=1e-15)


YAML_FORMS = {
    # anchors and aliases (one axis written once), and merge keys (one body the base of others)
    "aliases and merge keys": None,
    "yes/no booleans": ("actuated: true", "actuated: yes"),
    "hexadecimal and underscore integers": ("seapkm: 1\n", "seapkm: 0x1\n"),
    "explicit tags": ("name: planar-3rrr", "name: !!str planar-3rrr"),
    "a duplicate key (the last wins)": ("  mass: 0.5\n", "  mass: 7.0\n  mass: 0.5\n"),
    "a byte order mark and a document start": ("seapkm: 1\n", "---\nseapkm: 1\n"),
    "YAML 1.2 floats": ("  mass: 0.5\n", "  mass: 5e-1\n"),
}


def _alias_model() -> str:
    """The planar 3-RRR with its z axes as aliases of the first, and limb 2 and 3's proximal
    bodies merged from limb 1's (mass from the merge, com and inertia their own)."""
    text = yaml.safe_dump(_base("planar_3rrr"), sort_keys=False, default_flow_style=None, width=1000)
    axis = "axis: [0.0, 0.0, 1.0]"
    n = text.count(axis)
    assert n >= 9
    k = text.index(axis)
    text = text[:k] + "axis: &z [0.0, 0.0, 1.0]" + text[k + len(axis):].replace(axis, "axis: *z")
    text = text.replace("  - name: proximal1\n", "  - &prox\n    name: proximal1\n", 1)
    for l in (2, 3):
        old = f"  - name: proximal{l}\n    mass: 0.25\n"
        assert old in text
        text = text.replace(old, f"  - <<: *prox\n    name: proximal{l}\n", 1)
    return text


@pytest.mark.parametrize("case", list(YAML_FORMS))
def test_yaml_forms_give_the_same_model(tmp_path, case):
    if YAML_FORMS[case] is None:
        text = _alias_model()
        assert "*prox" in text and "*z" in text
    else:
        text = open(os.path.join(MODELS, "planar_3rrr.yaml"), encoding="utf-8").read()
        old, new = YAML_FORMS[case]
        assert old in text
        text = text.replace(old, new)
        if "byte order mark" in case:
            text = "\ufeff" + text
    path = _write(tmp_path, text)
    _same_model(seapkm.load_model(path), _core.read_model_yaml(path), _samples("planar_3rrr", 100))


# -- broken models: the same errors ------------------------------------------------------------

def _set(path_keys, value):
    def f(d):
        node = d
        for k in path_keys[:-1]:
            node = node[k]
        if value is _DELETE:
            del node[path_keys[-1]]
        else:
            node[path_keys[-1]] = value
    return f


_DELETE = object()


def _do(*fs):
    def f(d):
        for g in fs:
            g(d)
    return f


def _fixed(limb, index, joint=None, body=None):
    def f(d):
        d["limbs"][limb]["joints"].insert(index, joint if joint is not None else {"type": "fixed"})
        d["limbs"][limb]["bodies"].insert(index, body if body is not None else {"mass": 0.1, "com": [0, 0, 0],
                                                                                "inertia": np.eye(3).tolist()})
    return f


def _all_passive(d):
    for limb in d["limbs"]:
        for j in limb["joints"]:
            j.pop("actuated", None)


L, J, B = "limbs", "joints", "bodies"
P, A = "platform", "actuators"

# (case id, base model, mutation of its dict)
DICT_CASES = [
    ("unknown top-level field", "planar_3rrr", _set(["colour"], "red")),
    ("no format version", "planar_3rrr", _set(["seapkm"], _DELETE)),
    ("format version 2", "planar_3rrr", _set(["seapkm"], 2)),
    ("format version as a string", "planar_3rrr", _set(["seapkm"], "1")),
    ("name not a string", "planar_3rrr", _set(["name"], 5)),
    ("notes a list", "planar_3rrr", _set(["notes"], ["a", "b"])),
    ("gravity of 2 numbers", "planar_3rrr", _set(["gravity"], [0, -9.81])),
    ("gravity a string", "planar_3rrr", _set(["gravity"], "down")),
    ("gravity null", "planar_3rrr", _set(["gravity"], None)),
    ("gravity NaN", "planar_3rrr", _set(["gravity"], [0.0, float("nan"), 0.0])),
    ("gravity infinite", "planar_3rrr", _set(["gravity"], [0.0, float("-inf"), 0.0])),
    ("gravity out of range", "planar_3rrr", _set(["gravity"], [0.0, -2000.0, 0.0])),
    ("gravity a huge integer", "planar_3rrr", _set(["gravity"], [0, 10 ** 400, 0])),
    ("no platform", "planar_3rrr", _set([P], _DELETE)),
    ("platform a list", "planar_3rrr", _set([P], [1, 2])),
    ("platform unknown field", "planar_3rrr", _set([P, "colour"], "red")),
    ("platform position missing", "planar_3rrr", _set([P, "position"], _DELETE)),
    ("platform position of 2", "planar_3rrr", _set([P, "position"], [0, 0])),
    ("platform position with a string", "planar_3rrr", _set([P, "position"], [0, "a", 0])),
    ("platform position with a boolean", "planar_3rrr", _set([P, "position"], [0, True, 0])),
    ("platform position with a list", "planar_3rrr", _set([P, "position"], [0, [1, 2], 0])),
    ("platform far away", "planar_3rrr", _set([P, "position"], [0, 0, 5000.0])),
    ("two orientations", "planar_3rrr", _set([P, "quaternion"], [1, 0, 0, 0])),
    ("rpy of 2", "planar_3rrr", _set([P, "rpy"], [0, 0])),
    ("rpy_urdf with NaN", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "rpy_urdf"], [0, float("nan"), 0]))),
    ("zero quaternion", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "quaternion"], [0, 0, 0, 0]))),
    ("quaternion of 3", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "quaternion"], [1, 0, 0]))),
    ("quaternion a number", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "quaternion"], 1))),
    ("matrix not a rotation", "planar_3rrr",
     _do(_set([P, "rpy"], _DELETE), _set([P, "matrix"], [[1, 0, 0], [0, 1, 0], [0, 0, 2]]))),
    ("matrix a reflection", "planar_3rrr",
     _do(_set([P, "rpy"], _DELETE), _set([P, "matrix"], [[1, 0, 0], [0, 1, 0], [0, 0, -1]]))),
    ("matrix of 2 rows", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "matrix"], [[1, 0, 0], [0, 1, 0]]))),
    ("matrix a string", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "matrix"], "abc"))),
    ("matrix a long string", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "matrix"], "identity"))),
    ("matrix a mapping", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "matrix"], {"a": 1, "b": 2, "c": 3}))),
    ("matrix row of 2", "planar_3rrr", _do(_set([P, "rpy"], _DELETE), _set([P, "matrix"], [[1, 0, 0], [0, 1], [0, 0, 1]]))),
    ("platform mass missing", "planar_3rrr", _set([P, "mass"], _DELETE)),
    ("platform mass negative", "planar_3rrr", _set([P, "mass"], -1.0)),
    ("platform mass a string", "planar_3rrr", _set([P, "mass"], "heavy")),
    ("platform mass a long string", "planar_3rrr", _set([P, "mass"], "x" * 100)),
    ("platform mass infinite", "planar_3rrr", _set([P, "mass"], float("inf"))),
    ("platform mass a boolean", "planar_3rrr", _set([P, "mass"], True)),
    ("platform mass a huge integer", "planar_3rrr", _set([P, "mass"], 10 ** 400)),
    ("platform mass out of range", "planar_3rrr", _set([P, "mass"], 1e7)),
    ("platform com of 2", "planar_3rrr", _set([P, "com"], [0, 0])),
    ("platform inertia of 2 rows", "planar_3rrr", _set([P, "inertia"], [[1, 0, 0], [0, 1, 0]])),
    ("platform inertia not symmetric", "planar_3rrr", _set([P, "inertia"], [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])),
    ("platform inertia a number", "planar_3rrr", _set([P, "inertia"], 3)),
    ("task out of order", "planar_3rrr", _set([P, "task"], ["c", "x", "y"])),
    ("task unknown coordinate", "planar_3rrr", _set([P, "task"], ["x", "y", "w"])),
    ("task empty", "planar_3rrr", _set([P, "task"], [])),
    ("task a string", "planar_3rrr", _set([P, "task"], "xyc")),
    ("task repeated", "planar_3rrr", _set([P, "task"], ["x", "x", "c"])),
    ("task with a number", "planar_3rrr", _set([P, "task"], ["x", 1, "c"])),
    ("no limbs", "planar_3rrr", _set([L], _DELETE)),
    ("limbs empty", "planar_3rrr", _set([L], [])),
    ("limbs a mapping", "planar_3rrr", _set([L], {"a": 1})),
    ("a limb not a mapping", "planar_3rrr", _set([L, 1], 5)),
    ("limb unknown field", "planar_3rrr", _set([L, 1, "colour"], "red")),
    ("limb joints missing", "planar_3rrr", _set([L, 1, J], _DELETE)),
    ("limb bodies missing", "planar_3rrr", _set([L, 2, B], _DELETE)),
    ("limb joints a string", "planar_3rrr", _set([L, 1, J], "RRR")),
    ("limb bodies a mapping", "planar_3rrr", _set([L, 1, B], {"mass": 1})),
    ("limb one body short", "planar_3rrr", lambda d: d[L][2][B].pop()),
    ("limb name a number", "planar_3rrr", _set([L, 1, "name"], 7)),
    ("limb names repeated", "planar_3rrr", _set([L, 2, "name"], "limb1")),
    ("joint not a mapping", "planar_3rrr", _set([L, 2, J, 1], 5)),
    ("joint unknown field", "planar_3rrr", _set([L, 2, J, 1, "colour"], "red")),
    ("joint two unknown fields", "planar_3rrr", _do(_set([L, 2, J, 1, "zeta"], 1), _set([L, 2, J, 1, "alpha"], 2))),
    ("joint type missing", "planar_3rrr", _set([L, 2, J, 1, "type"], _DELETE)),
    ("joint type spherical", "planar_3rrr", _set([L, 2, J, 1, "type"], "spherical")),
    ("joint type a number", "planar_3rrr", _set([L, 2, J, 1, "type"], 3)),
    ("revolute without point", "planar_3rrr", _set([L, 2, J, 1, "point"], _DELETE)),
    ("prismatic with a bad point", "recupera_torso", _set([L, 3, J, 2, "point"], [0, 0])),
    ("joint axis missing", "planar_3rrr", _set([L, 2, J, 1, "axis"], _DELETE)),
    ("joint axis of 2", "planar_3rrr", _set([L, 2, J, 1, "axis"], [0, 1])),
    ("joint axis zero", "planar_3rrr", _set([L, 2, J, 1, "axis"], [0, 0, 0])),
    ("joint axis NaN", "planar_3rrr", _set([L, 2, J, 1, "axis"], [0, 0, float("nan")])),
    ("joint point far away", "planar_3rrr", _set([L, 2, J, 0, "point"], [0, 0, 1e5])),
    ("joint limits of 1", "planar_3rrr", _set([L, 0, J, 0, "limits"], [1.0])),
    ("joint limits NaN", "planar_3rrr", _set([L, 0, J, 0, "limits"], [-1.0, float("nan")])),
    ("joint limits not containing 0", "planar_3rrr", _set([L, 0, J, 0, "limits"], [0.1, 0.2])),
    ("joint limits a string", "planar_3rrr", _set([L, 0, J, 0, "limits"], "wide")),
    ("actuated a string", "planar_3rrr", _set([L, 1, J, 0, "actuated"], "yes")),
    ("actuated a number", "planar_3rrr", _set([L, 1, J, 0, "actuated"], 1)),
    ("body not a mapping", "planar_3rrr", _set([L, 1, B, 1], "rod")),
    ("body unknown field", "planar_3rrr", _set([L, 1, B, 1, "colour"], "red")),
    ("body mass missing", "planar_3rrr", _set([L, 1, B, 1, "mass"], _DELETE)),
    ("body mass a string", "planar_3rrr", _set([L, 1, B, 1, "mass"], "a")),
    ("body mass a list", "planar_3rrr", _set([L, 1, B, 1, "mass"], [1, 2])),
    ("body mass negative", "planar_3rrr", _set([L, 1, B, 1, "mass"], -0.1)),
    ("body mass out of range", "planar_3rrr", _set([L, 1, B, 1, "mass"], 2e6)),
    ("body com missing", "planar_3rrr", _set([L, 1, B, 1, "com"], _DELETE)),
    ("body inertia missing", "planar_3rrr", _set([L, 1, B, 1, "inertia"], _DELETE)),
    ("body com of 2", "planar_3rrr", _set([L, 1, B, 1, "com"], [0, 0])),
    ("body inertia negative", "planar_3rrr", _set([L, 1, B, 1, "inertia"], (-np.eye(3)).tolist())),
    ("body inertia with infinity", "planar_3rrr", _set([L, 1, B, 1, "inertia"], [[1, 0, 0], [0, float("inf"), 0], [0, 0, 1]])),
    ("attach of 2", "planar_3rrr", _set([L, 0, "attach"], [0, 0])),
    ("attach off the axis", "planar_3rrr", _set([L, 0, "attach"], [0.5, 0.5, 0])),
    ("no actuators", "planar_3rrr", _set([A], _DELETE)),
    ("actuators a number", "planar_3rrr", _set([A], 5)),
    ("actuators unknown field", "planar_3rrr", _set([A, "gear"], 3)),
    ("stiffness missing", "planar_3rrr", _set([A, "stiffness"], _DELETE)),
    ("stiffness of 2", "planar_3rrr", _set([A, "stiffness"], [1.0, 2.0])),
    ("stiffness of 2 with odd limbs", "planar_3rrr", _do(_set([L, 1, J, 1, "actuated"], True),
                                                          _set([A, "stiffness"], [1.0, 2.0]))),
    ("stiffness zero", "planar_3rrr", _set([A, "stiffness"], [0.0, 1.0, 1.0])),
    ("stiffness a string", "planar_3rrr", _set([A, "stiffness"], "stiff")),
    ("motor inertia missing", "planar_3rrr", _set([A, "motor_inertia"], _DELETE)),
    ("motor inertia out of range", "planar_3rrr", _set([A, "motor_inertia"], [1e10, 1.0, 1.0])),
    ("motor damping negative", "planar_3rrr", _set([A, "motor_damping"], [-1.0, 0.0, 0.0])),
    ("redundancy unknown rule", "planar_3rrr", _set([A, "redundancy"], "maximum")),
    ("redundancy a list", "planar_3rrr", _set([A, "redundancy"], ["minimum-norm"])),
    ("redundancy on a square model", "planar_3rrr", _set([A, "redundancy"], "minimum-norm")),
    ("weights on a square model", "planar_3rrr", _set([A, "weights"], [1.0, 1.0, 1.0])),
    ("redundant without a rule", "planar_4rrr_redundant", _set([A, "redundancy"], _DELETE)),
    ("weights of 3 for 4", "planar_4rrr_redundant", _set([A, "weights"], [1.0, 1.0, 1.0])),
    ("weights negative", "planar_4rrr_redundant", _set([A, "weights"], [1.0, -1.0, 1.0, 1.0])),
    ("stroke zero", "planar_3rrr", _set([A, "stroke"], 0)),
    ("stroke NaN", "planar_3rrr", _set([A, "stroke"], [0.1, float("nan"), 0.1])),
    ("stroke a string", "planar_3rrr", _set([A, "stroke"], "long")),
    ("stroke a boolean", "planar_3rrr", _set([A, "stroke"], True)),
    ("force limit of 2", "planar_3rrr", _set([A, "force_limit"], [1.0, 2.0])),
    ("force limit negative", "planar_3rrr", _set([A, "force_limit"], [-1.0, 2.0, 3.0])),
    ("no actuated joint", "planar_3rrr", _all_passive),
    ("dependent joints", "planar_3rrr",
     lambda d: (d[L][0][J].append({"type": "revolute", "axis": [0, 0, 1], "point": [0.3, 0.1, 0]}),
                d[L][0][B].append({"mass": 0.0}))),
    ("fixed joint with an axis", "planar_3rrr", _fixed(0, 1, {"type": "fixed", "axis": [0, 0, 1]})),
    ("fixed joint's body not a mapping", "planar_3rrr", _fixed(0, 1, body=[1, 2])),
    ("fixed joint's body with a negative mass", "planar_3rrr", _fixed(0, 1, body={"mass": -1.0})),
    ("fixed joint's body with a bad com", "planar_3rrr", _fixed(0, 1, body={"mass": 1.0, "com": [1, 2]})),
    ("body before a fixed joint with a bad inertia", "planar_3rrr",
     _do(_fixed(0, 1), _set([L, 0, B, 0, "inertia"], [[1, 0], [0, 1], [0, 0]]))),
    ("only fixed joints", "planar_3rrr",
     lambda d: (d[L][1].__setitem__(J, [{"type": "fixed"}]), d[L][1].__setitem__(B, [{"mass": 1.0}]))),
    ("fixed joint then a broken joint (indices after the merge)", "planar_3rrr",
     _do(_fixed(0, 0), _set([L, 0, J, 3, "axis"], [1, 0]))),
    ("keys of mixed types in a joint", "planar_3rrr", lambda d: d[L][0][J][0].update({1: 2, "zz": 3})),
    ("a limb that is not a mapping beside a fixed joint", "planar_3rrr", _do(_fixed(0, 1), lambda d: d[L].append(5))),
]

# (case id, text of the file: str or bytes)
_TEXT = open(os.path.join(MODELS, "planar_3rrr.yaml"), encoding="utf-8").read()
_BOMB = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"{chr(98 + k)}: &{chr(98 + k)} [{', '.join(['*' + chr(97 + k)] * 10)}]\n" for k in range(7))
TEXT_CASES = [
    ("not UTF-8", _TEXT.encode().replace(b"planar-3rrr", b"planar-\xff3rrr")),
    ("a truncated UTF-8 sequence", _TEXT.encode() + b"\xe2\x82"),
    ("binary data", bytes(range(256)) * 4),
    ("a NUL byte", _TEXT.replace("name: planar-3rrr", "name: planar\x003rrr")),
    ("a control character", _TEXT.replace("name: planar-3rrr", "name: planar\x1b3rrr")),
    ("an empty file", ""),
    ("only a comment", "# nothing here\n"),
    ("a list at the top level", "- 1\n- 2\n"),
    ("a number at the top level", "42\n"),
    ("two documents", _TEXT + "---\nseapkm: 1\n"),
    ("unclosed flow sequence", _TEXT.replace("gravity: [0.0, -9.81, 0.0]", "gravity: [0.0, -9.81, 0.0")),
    ("bad indentation", _TEXT.replace("  mass: 0.5\n", "   mass: 0.5\n  com: 3\n", 1)),
    ("nesting deeper than 32 levels", _TEXT + "description: " + "[" * 40 + "]" * 40 + "\n"),
    ("nesting of exactly 32 levels", _TEXT.replace("\nlimbs:", "\nnotes: " + "[" * 31 + "]" * 31 + "\nlimbs:")),
    ("an alias bomb", _TEXT + _BOMB.replace("a:", "description:", 1)),
    ("an alias bomb inside a known field", _BOMB.replace("\n", "\n  ").join(["notes:\n  ", ""]) + _TEXT),
    ("an alias inside its own anchor", _TEXT + "notes: &n [1, *n]\n"),
    ("an undefined alias", _TEXT + "notes: *nothing\n"),
    ("an anchor given twice", _TEXT.replace("gravity: [0.0, -9.81, 0.0]", "gravity: &a [0.0, -9.81, 0.0]\nnotes: &a x")),
    ("a tab in the indentation", _TEXT.replace("  mass: 0.5\n", "\tmass: 0.5\n", 1)),
    ("a mapping value in a plain scalar", _TEXT.replace("name: planar-3rrr", "name: a: b")),
    ("a huge integer", _TEXT.replace("  mass: 0.5\n", "  mass: 1" + "0" * 400 + "\n", 1)),
    ("a huge hexadecimal integer", _TEXT.replace("  mass: 0.5\n", "  mass: 0x" + "f" * 300 + "\n", 1)),
    ("a float beyond a double", _TEXT.replace("  mass: 0.5\n", "  mass: 1e400\n", 1)),
    ("a huge integer in a vector", _TEXT.replace("[0.0, -9.81, 0.0]", "[0.0, -1" + "0" * 400 + ", 0.0]")),
    ("a negative exponent without a dot (YAML 1.2 float)", _TEXT.replace("  mass: 0.5\n", "  mass: -5e-1\n", 1)),
    ("a quoted number", _TEXT.replace("  mass: 0.5\n", "  mass: '0.5'\n", 1)),
    ("a tagged string", _TEXT.replace("  mass: 0.5\n", "  mass: !!str 0.5\n", 1)),
    ("an unknown tag", _TEXT.replace("  mass: 0.5\n", "  mass: !kg 0.5\n", 1)),
    ("a date", _TEXT.replace("  mass: 0.5\n", "  mass: 2024-01-01\n", 1)),
    ("an integer without digits", _TEXT.replace("  mass: 0.5\n", "  mass: 0b_\n", 1)),
    ("a null", _TEXT.replace("  mass: 0.5\n", "  mass: ~\n", 1)),
    ("an empty value", _TEXT.replace("  mass: 0.5\n", "  mass:\n", 1)),
    ("a sequence as a key", _TEXT + "? [1, 2]\n: 3\n"),
    ("a number as a key", _TEXT + "12: 3\n"),
    ("a null as a key", _TEXT + "~: 3\n"),
    ("a boolean as a key", _TEXT.replace("  task: [x, y, c]\n", "  task: [x, y, c]\n  on: 1\n", 1)),
    ("a long unicode string", _TEXT.replace("  mass: 0.5\n", "  mass: \"" + "äöü€𝄞" * 30 + "\"\n", 1)),
    ("a string with quotes", _TEXT.replace("  mass: 0.5\n", "  mass: \"it's \\\"heavy\\\"\\t\"\n", 1)),
    ("a string with an apostrophe", _TEXT.replace("  mass: 0.5\n", "  mass: \"it's\"\n", 1)),
    ("a string with escapes", _TEXT.replace("  mass: 0.5\n", "  mass: \"a\\x01b\\u00a0c\\\\\"\n", 1)),
    ("a merge of a scalar", _TEXT.replace("  mass: 0.5\n", "  mass: 0.5\n  <<: 3\n", 1)),
    ("a version of 1.0", _TEXT.replace("seapkm: 1\n", "seapkm: 1.0\n", 1)),
    ("a version of 1.5", _TEXT.replace("seapkm: 1\n", "seapkm: 1.5\n", 1)),
    ("a version of a list", _TEXT.replace("seapkm: 1\n", "seapkm: [1, 'a', 2.5e20, null, true, 1e-7]\n", 1)),
]


def _messages(path: str) -> tuple[str | None, str | None]:
    py = cpp = None
    try:
        seapkm.load_model(path)
    except seapkm.ModelError as e:
        py = str(e)
    try:
        _core.read_model_yaml(path)
    except ValueError as e:
        cpp = str(e)
    return py, cpp


def _field_path(message: str) -> str:
    return message.split(": ", 1)[0]


def _compare(path: str, expect_error: bool | None = True):
    py, cpp = _messages(path)
    if expect_error is not None:
        assert (py is not None) == expect_error, py
    assert (py is None) == (cpp is None), (py, cpp)
    if py is None:
        return
    prefix = f"{path}: "
    assert py.startswith(prefix) and cpp.startswith(prefix), (py, cpp)
    py, cpp = py[len(prefix):], cpp[len(prefix):]
    if py.startswith("malformed YAML") and not cpp.startswith("malformed YAML"):
        pytest.fail(f"Python: {py}\nC++:    {cpp}")
    if py.startswith("malformed YAML"):
        # each YAML parser words (and places) its own syntax errors; the limits' messages agree
        for what in ("nested deeper than", "expands to more than", "refers to a node that contains it",
                     "unacceptable character", "larger than"):
            if what in py:
                assert what in cpp and py.split(": ", 1)[1] == cpp.split(": ", 1)[1], (py, cpp)
        return
    assert _field_path(cpp) == _field_path(py), f"\nPython: {py}\nC++:    {cpp}"
    assert cpp == py, f"\nPython: {py}\nC++:    {cpp}"


@pytest.mark.parametrize("case, base, mutate", DICT_CASES, ids=[c[0] for c in DICT_CASES])
def test_broken_model_same_error(tmp_path, case, base, mutate):
    d = copy.deepcopy(_base(base))
    mutate(d)
    _compare(_write(tmp_path, d))


_ACCEPTED_TEXT = {"a version of 1.0"}


@pytest.mark.parametrize("case, text", TEXT_CASES, ids=[c[0] for c in TEXT_CASES])
def test_broken_yaml_same_error(tmp_path, case, text):
    _compare(_write(tmp_path, text), expect_error=case not in _ACCEPTED_TEXT)


def test_files_that_cannot_be_read(tmp_path):
    _compare(str(tmp_path / "missing.yaml"))
    _compare(str(tmp_path))  # a folder
    big = tmp_path / "big.yaml"
    with open(big, "w", encoding="utf-8") as f:
        f.write(_TEXT)
        f.write("notes: '" + "x" * (17 << 20) + "'\n")
    _compare(str(big))


def test_the_corpus_covers_each_kind_of_message():
    """The corpus reaches the loader's checks of every stage (Python's side, as the reference)."""
    seen = set()
    for case, base, mutate in DICT_CASES:
        d = copy.deepcopy(_base(base))
        mutate(d)
        try:
            seapkm.model_from_dict(d)
        except seapkm.ModelError as e:
            seen.add(str(e).split(": ", 1)[1].split(" ")[0])
    for word in ("unknown", "missing", "expected", "non-finite", "not", "must", "give", "a", "NaN", "the"):
        assert word in seen, (word, sorted(seen))
