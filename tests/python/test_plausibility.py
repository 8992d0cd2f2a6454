"""Plausibility warnings (seapkm.plausibility): valid results the hardware cannot deliver or the
user probably did not mean are named on stderr; --strict makes them a failure (exit 1)."""

from __future__ import annotations

import copy
import os

import pytest
import yaml

import seapkm
from seapkm.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODEL = os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml")
TRAJ = os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_circle.yaml")


def write_model(tmp_path, **actuators):
    spec = copy.deepcopy(seapkm.load_model(MODEL).spec)
    spec["actuators"].update(actuators)
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    return str(path)


def test_within_the_limits_no_warning(tmp_path, capsys):
    assert main(["solve", write_model(tmp_path, stroke=1.0, force_limit=100.0), TRAJ, "--out", str(tmp_path / "o"),
                 "--strict", "--quiet"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_stroke_and_force_limit_are_named(tmp_path, capsys):
    """The circle's peak |tau| is about 1 N m and its deflection about 5 mrad."""
    path = write_model(tmp_path, stroke=[1e-3, 1.0, 1.0], force_limit=0.5)
    assert main(["solve", path, TRAJ, "--out", str(tmp_path / "o"), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "actuator 1 (limb1): peak spring deflection" in err and "actuators.stroke 0.001" in err
    assert "motor force |tau|" in err and "actuators.force_limit 0.5" in err
    assert main(["solve", path, TRAJ, "--out", str(tmp_path / "o2"), "--quiet", "--strict"]) == 1


def test_a_model_in_millimetres_is_suspected(tmp_path, capsys):
    spec = copy.deepcopy(seapkm.load_model(os.path.join(ROOT, "examples", "models", "five_bar.yaml")).spec)
    s = 1000.0  # every length in mm
    spec["platform"]["position"] = [v * s for v in spec["platform"]["position"]]
    for limb in spec["limbs"]:
        for j in limb["joints"]:
            if "point" in j:
                j["point"] = [v * s for v in j["point"]]
        for b in limb["bodies"]:
            if "com" in b:
                b["com"] = [v * s for v in b["com"]]
            if "inertia" in b:
                b["inertia"] = [[v * s * s for v in row] for row in b["inertia"]]
        limb["attach"] = [v * s for v in limb.get("attach", [0, 0, 0])]
    path = tmp_path / "mm.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    traj = tmp_path / "t.yaml"
    traj.write_text("seapkm: 1\nkind: sinusoid\nduration: 0.2\nrate: 50\namplitude: [10, 10]\nomega: [1, 1]\n",
                    encoding="utf-8")
    main(["solve", str(path), str(traj), "--out", str(tmp_path / "o"), "--quiet"])
    assert "is the model in millimetres?" in capsys.readouterr().err


@pytest.mark.parametrize("value,why", [(-1, "positive"), ([1, 2], "expected 3 numbers"), ("big", "numbers")])
def test_bad_limits_are_named(tmp_path, value, why):
    with pytest.raises(seapkm.ModelError, match=f"actuators.stroke.*{why}|actuators.stroke"):
        seapkm.load_model(write_model(tmp_path, stroke=value))
