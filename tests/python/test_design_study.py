"""The study file of `seapkm design` on good and hostile input.

Every mistake (wrong types, unknown keys, NaN, infinite and huge numbers, empty lists, missing
files, impossible grids) ends `seapkm design` with exit code 2 and one line on stderr naming the
field, never a traceback; nothing is computed (no cluster is started). A good study resolves
per-actuator and shared variables, limits and grids as documented. Runtime about 2 s.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from pkm_references import TORSO_MODEL
from seapkm.cli import EXIT_INPUT, main
from seapkm.design_study import StudyError, load_study

MOTION = {"seapkm": 1, "kind": "sinusoid", "duration": 0.5, "rate": 100,
          "amplitude": [0.005, 0, 0.005, 0.05, 0.05, 0.05], "omega": [2, 2, 2, 2, 2, 2]}
GOOD = {
    "seapkm": 1,
    "model": TORSO_MODEL,
    "motions": ["motions"],
    "variables": [
        {"name": "K_a", "parameter": "stiffness", "actuators": [1, 2], "values": [2e4, 6e4]},
        {"name": "K_b", "parameter": "stiffness", "actuators": [3, 4, 5, 6],
         "range": {"min": 1e4, "max": 1e5, "count": 3, "scale": "log"}},
        {"name": "M", "parameter": "motor_inertia", "values": [20, 43]},
    ],
    "limits": {"peak_tau": 80, "peak_deflection": [0.004] * 6},
    "objectives": {"peak_tau": "min", "K_a": "max"},
}


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "motions").mkdir()
    (tmp_path / "motions" / "a.yaml").write_text(yaml.safe_dump(MOTION))
    (tmp_path / "motions" / "b.yaml").write_text(yaml.safe_dump({**MOTION, "duration": 0.6}))
    (tmp_path / "bad_motion.yaml").write_text(yaml.safe_dump({**MOTION, "rate": "fast"}))
    (tmp_path / "huge_motion.yaml").write_text(yaml.safe_dump({**MOTION, "rate": 1e12}))
    return tmp_path


def _study_file(folder, d, name="study.yaml"):
    path = folder / name
    path.write_text(d if isinstance(d, str) else yaml.safe_dump(d, sort_keys=False))
    return str(path)


def test_good_study_resolves(folder):
    s = load_study(_study_file(folder, GOOD))
    assert [m.name for m in s.motions] == ["a", "b"]
    assert s.n_actuators == 6
    assert len(s.sea_grid()) == 2 * 3 * 2 and len(s.geometry_grid()) == 1
    K, M, D = s.sea_parameters()
    assert K.shape == (12, 6)
    assert np.all(K[:, 0] == K[:, 1]) and np.all(K[:, 2] == K[:, 5])
    assert np.allclose(sorted(set(K[:, 3])), [1e4, np.sqrt(1e4 * 1e5), 1e5])
    assert np.all(D == 25.0)  # the model's damping where no variable sets it
    assert np.all(s.limits["peak_tau"] == 80) and s.limits["peak_deflection"].shape == (6,)
    assert s.objectives == [("peak_tau", "min"), ("K_a", "max")]


def _set(path, value):
    def f(d):
        keys = path.split("/")
        node = d
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        last = keys[-1]
        if value is _DELETE:
            del node[int(last) if isinstance(node, list) else last]
        elif isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
        return d
    return f


_DELETE = object()
NAN, INF = float("nan"), float("inf")

HOSTILE = [
    (_set("bogus", 1), "bogus: unknown field"),
    (_set("seapkm", 2), "seapkm: expected format version 1"),
    (_set("kind", "solve"), "kind: expected 'design-study'"),
    (_set("variables", 5), "variables: expected a list"),
    (_set("variables/0/colour", "red"), "variables[0].colour: unknown field"),
    (_set("variables/0/parameter", "stifness"), "variables[0].parameter: expected one of"),
    (_set("variables/0/parameter", _DELETE), "variables[0].parameter: missing"),
    (_set("variables/0/values", []), "variables[0].values: expected a non-empty list"),
    (_set("variables/0/values", ["soft"]), "variables[0].values[0]: expected a number"),
    (_set("variables/0/values", [2e4, True]), "variables[0].values[1]: expected a number"),
    (_set("variables/0/values", [NAN]), "variables[0].values[0]: expected a finite number"),
    (_set("variables/0/values", [INF]), "variables[0].values[0]: expected a finite number"),
    (_set("variables/0/values", [1e300]), "variables[0].values[0]: number out of range"),
    (_set("variables/0/values", [-5e4]), "variables[0].values[0]: must be positive"),
    (_set("variables/0/values", [2e4, 2e4]), "variables[0].values: repeated value"),
    (_set("variables/0/values", {"a": 1}), "variables[0].values: expected a non-empty list"),
    (_set("variables/1/range/count", 1e12), "variables[1].range.count: expected a whole number"),
    (_set("variables/1/range/count", 2.5), "variables[1].range.count: expected a whole number"),
    (_set("variables/1/range/count", "3"), "variables[1].range.count: expected a whole number"),
    (_set("variables/1/range/min", 1e6), "variables[1].range.max: must not be below min"),
    (_set("variables/1/range/scale", "cubic"), "variables[1].range.scale: expected 'linear' or 'log'"),
    (_set("variables/1/range/max", _DELETE), "variables[1].range.max: missing"),
    (_set("variables/1/values", [1, 2]), "variables[1]: give either 'values'"),
    (_set("variables/0/actuators", [0]), "variables[0].actuators[0]: expected a whole number in 1..6"),
    (_set("variables/0/actuators", [7]), "variables[0].actuators[0]: expected a whole number in 1..6"),
    (_set("variables/0/actuators", []), "variables[0].actuators: expected 'all' or a non-empty list"),
    (_set("variables/0/actuators", [1, 1]), "variables[0].actuators: repeated actuator"),
    (_set("variables/1/actuators", [2, 3]), "variables[1].actuators: actuator 2's stiffness is already set"),
    (_set("variables/1/name", "K_a"), "variables[1].name: name 'K_a' is already used"),
    (_set("variables/1/name", "K b!"), "variables[1].name: expected a name"),
    (_set("variables/2/parameter", "base_radius"), "variables[2].parameter: 'base_radius' is a geometry parameter"),
    (_set("variables", [{"parameter": "stiffness", "actuators": [a], "range": {"min": 1e4, "max": 1e5, "count": 1000}}
                        for a in (1, 2, 3)]), "variables: 1e+09 designs, more than"),
    (_set("limits/peak_tau", "high"), "limits.peak_tau: expected a number"),
    (_set("limits/peak_tau", NAN), "limits.peak_tau: expected a finite number"),
    (_set("limits/peak_tau", 0), "limits.peak_tau: must be positive"),
    (_set("limits/peak_speed", 1), "limits.peak_speed: unknown field"),
    (_set("limits/peak_deflection", [0.004] * 5), "limits.peak_deflection: expected one number or 6 numbers"),
    (_set("limits", [1, 2]), "limits: expected a mapping"),
    (_set("objectives", []), "objectives: expected at least one objective"),
    (_set("objectives", {"peak_tau": "up"}), "objectives.peak_tau: expected 'min' or 'max'"),
    (_set("objectives", ["speed"]), "objectives.speed: unknown objective"),
    (_set("objectives", 3), "objectives: expected a list of names"),
    (_set("motions", []), "motions: expected a non-empty list"),
    (_set("motions", ["missing.yaml"]), "motions[0]: missing.yaml: no such file or folder"),
    (_set("motions", [17]), "motions[0]: expected a non-empty string"),
    (_set("motions", ["bad_motion.yaml"]), "motions[0]: "),
    (_set("motions", ["motions", "huge_motion.yaml"]), "motions[1]: "),
    (_set("motions", _DELETE), "motions: missing"),
    (_set("model", "nowhere.yaml"), "model: "),
    (_set("model", _DELETE), "model: give either 'model'"),
    (_set("builder", {"parameters": {}}), "model: give either 'model'"),
    (_set("solver", {"max_condition": -1}), "solver.max_condition: must be positive"),
    (_set("solver", {"check_joint_limits": "yes"}), "solver.check_joint_limits: expected true or false"),
    (_set("solver", {"tolerance": 1}), "solver.tolerance: unknown field"),
    (_set("recommend", "cheapest"), "recommend: expected 'margin' or one of the objectives"),
    (_set("closed_loop", {"controller": "magic"}), "closed_loop.controller: expected one of"),
    (_set("closed_loop", {"gains": {"pole": "fast"}}), "closed_loop.gains.pole: expected a number"),
    (_set("closed_loop", {"gains": {"bandwidth": 3}}), "closed_loop.gains.bandwidth: unknown field"),
    (_set("closed_loop", {"mass_scale": 0}), "closed_loop.mass_scale: must be positive"),
    (_set("closed_loop", {"duration": 1e9}), "closed_loop.duration: at most 3600 s"),
    (_set("closed_loop", {"offset": [0, 0]}), "closed_loop.offset: expected 6 numbers"),
    (_set("closed_loop", {"candidates": 0}), "closed_loop.candidates: expected a whole number in 1..1000"),
    (_set("closed_loop", {"motions": ["nope"]}), "closed_loop.motions[0]: no motion named 'nope'"),
    (_set("closed_loop", {"motions": []}), "closed_loop.motions: expected a non-empty list"),
    (_set("closed_loop", {"max_error": {"position": NAN}}), "closed_loop.max_error.position: expected a finite"),
    (_set("closed_loop", {"max_error": {"speed": 1}}), "closed_loop.max_error.speed: unknown field"),
    (_set("closed_loop", "yes"), "closed_loop: expected a mapping"),
]


@pytest.mark.parametrize("mutate, expected", HOSTILE, ids=[e for _, e in HOSTILE])
def test_hostile_study_gives_one_line_naming_the_field(folder, capsys, mutate, expected):
    d = mutate(copy.deepcopy(GOOD))
    path = _study_file(folder, d)
    code = main(["design", path, "--out", str(folder / "out")])
    out, err = capsys.readouterr()
    assert code == EXIT_INPUT, (out, err)
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"seapkm design: error: {path}: {expected}"), lines[0]
    assert not (folder / "out" / "results").exists()


BUILDER = {"parameters": {"base_radius": 0.14, "platform_radius": 0.11, "base_half_angle": 12,
                          "platform_half_angle": 18, "home_height": 0.28}}

HOSTILE_BUILDER = [
    ({"parameters": {**BUILDER["parameters"], "colour": 1}}, "builder.parameters.colour: unknown field"),
    ({"parameters": {"base_radius": 0.14}}, "builder.parameters.platform_radius: missing"),
    ({"parameters": {**BUILDER["parameters"], "base_radius": -1}}, "builder.parameters.base_radius: must be positive"),
    ({"parameters": {**BUILDER["parameters"], "platform_mass": "heavy"}}, "builder.parameters: "),
    ({"type": "delta", **BUILDER}, "builder.type: expected 'gough-stewart'"),
    ("hexapod", "builder: expected a mapping"),
    ({"parameters": {**BUILDER["parameters"], "leg_names": ["a"]}}, "builder.parameters: the builder failed"),
    ({"parameters": {**BUILDER["parameters"], "platform_inertia": 5}}, "builder.parameters: "),
    ({"parameters": {**BUILDER["parameters"], "stroke": [0.1, -0.1]}}, "builder.parameters: the model is invalid"),
    ({"parameters": {**BUILDER["parameters"], "gravity": "down"}}, "builder.parameters: "),
]


@pytest.mark.parametrize("builder, expected", HOSTILE_BUILDER, ids=[e for _, e in HOSTILE_BUILDER])
def test_hostile_builder(folder, capsys, builder, expected):
    d = copy.deepcopy(GOOD)
    del d["model"]
    d["builder"] = builder
    path = _study_file(folder, d)
    code = main(["design", path, "--out", str(folder / "out")])
    _, err = capsys.readouterr()
    assert code == EXIT_INPUT
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"seapkm design: error: {path}: {expected}"), err


@pytest.mark.parametrize("text, expected", [
    ("seapkm: 1\nvariables: [\n", "malformed YAML"),
    ("- 1\n- 2\n", "study: expected a mapping at the top level"),
    ("", "study: expected a mapping at the top level"),
    (b"\xff\xfe\x00garbage", "not a YAML text file"),
])
def test_malformed_files(folder, capsys, text, expected):
    path = folder / "study.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    code = main(["design", str(path), "--out", str(folder / "out")])
    _, err = capsys.readouterr()
    assert code == EXIT_INPUT and len(err.strip().splitlines()) == 1 and expected in err, err


def test_missing_study_file_and_bad_workers(folder, capsys):
    code = main(["design", str(folder / "none.yaml"), "--out", str(folder / "out")])
    _, err = capsys.readouterr()
    assert code == EXIT_INPUT and "cannot read the study file" in err
    code = main(["design", _study_file(folder, GOOD), "--out", str(folder / "out"), "--workers", "0"])
    _, err = capsys.readouterr()
    assert code == EXIT_INPUT and "--workers" in err
    code = main(["design", _study_file(folder, GOOD), "--out", str(folder / "out"), "--workers", "2",
                 "--scheduler", "tcp://127.0.0.1:9"])
    _, err = capsys.readouterr()
    assert code == EXIT_INPUT and "--workers: applies to the local cluster" in err


def test_study_errors_are_value_errors_naming_the_file(folder):
    with pytest.raises(StudyError, match=r"study\.yaml: limits\.rms_tau: expected a finite number"):
        load_study(_study_file(folder, {**GOOD, "limits": {"rms_tau": NAN}}))


def test_a_model_or_trajectory_file_instead_of_a_study(folder, capsys):
    for path, what in ((TORSO_MODEL, "this is a model file"),
                       (str(folder / "motions" / "a.yaml"), "this is a trajectory file")):
        code = main(["design", path, "--out", str(folder / "out")])
        _, err = capsys.readouterr()
        assert code == EXIT_INPUT and len(err.strip().splitlines()) == 1 and what in err, err


@pytest.mark.parametrize("name", ["torso_springs", "torso_geometry"])
def test_example_studies_load(name):
    import os

    from pkm_references import ROOT

    s = load_study(os.path.join(ROOT, "examples", "studies", f"{name}.yaml"))
    assert len(s.motions) >= (20 if name == "torso_springs" else 6)
    assert len(s.sea_grid()) * len(s.geometry_grid()) >= 100
