"""Hostile model and trajectory files: each gives one line naming the file and the field, fast,
never a traceback, a hang or a huge allocation (docs/formats.md, limits of the YAML reader)."""

from __future__ import annotations

import os
import time

import pytest

import seapkm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BASE = open(os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"), encoding="utf-8").read()

MODEL_CASES = {
    "alias bomb": ("".join(f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}" if i else "x"] * 9) + "]\n" for i in range(9))
                   + "notes: *l8\n", "expands to more than"),
    "recursive alias": ("notes: &a [*a]\n", "contains it"),
    "deep nesting": ("notes: " + "[" * 5000 + "]" * 5000 + "\n", "nested deeper"),
    "binary": (b"\x89PNG\r\n\x1a\n\x00\xff\xfe" * 50, "not UTF-8"),
    "400-digit integer": (BASE.replace("mass: 0.5", "mass: " + "9" * 400, 1), "too large for a double"),
    "1e308 mass": (BASE.replace("mass: 0.5", "mass: 1e308", 1), "above"),
    "notes not text": (BASE + "notes: {a: 1}\n", "notes: expected a string"),
    "name a list": (BASE.replace("name: planar-3rrr", "name: [a, b]", 1), "name: expected a string"),
    "unknown keys of mixed types": (BASE + "1: a\nfoo: b\n", "unknown field"),
}


@pytest.mark.parametrize("name", list(MODEL_CASES))
def test_hostile_model_files(tmp_path, name):
    content, expect = MODEL_CASES[name]
    path = tmp_path / "m.yaml"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    start = time.perf_counter()
    with pytest.raises(seapkm.ModelError) as info:
        seapkm.load_model(path)
    msg = str(info.value)
    assert expect in msg and "\n" not in msg and str(path) in msg, msg
    assert time.perf_counter() - start < 2.0


TRAJ_CASES = {
    "kind a list": ("kind: [sinusoid]\n", "kind"),
    "duration 1e308": ("kind: sinusoid\nduration: 1e308\nrate: 1000\namplitude: [0.01]\nomega: [1]\n", "per solve"),
    "1e9 samples": ("kind: sinusoid\nduration: 1e6\nrate: 1000\namplitude: [0.01]\nomega: [1]\n", "per solve"),
    "huge integer": ("kind: sinusoid\nduration: 1\nrate: 100\namplitude: [0.01]\nomega: [" + "9" * 400 + "]\n",
                     "too large"),
    "alias bomb": ("kind: sinusoid\n" + "".join(f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}" if i else "x"] * 9)
                                                + "]\n" for i in range(9)), "expands to more than"),
    "description not text": ("kind: sinusoid\nduration: 1\nrate: 100\namplitude: [0.01]\nomega: [1]\n"
                             "description: [1]\n", "description"),
}


@pytest.mark.parametrize("name", list(TRAJ_CASES))
def test_hostile_trajectory_files(tmp_path, name):
    content, expect = TRAJ_CASES[name]
    path = tmp_path / "t.yaml"
    path.write_text("seapkm: 1\n" + content, encoding="utf-8")
    with pytest.raises(seapkm.TrajectoryError) as info:
        seapkm.load_trajectory(path)
    msg = str(info.value)
    assert expect in msg and "\n" not in msg, msg


def test_a_directory_is_not_a_model(tmp_path):
    with pytest.raises(seapkm.ModelError, match="not a regular file"):
        seapkm.load_model(tmp_path)


def test_a_few_aliases_are_fine(tmp_path):
    """Aliases that expand to a small document (a repeated inertia) load as the values they name."""
    text = BASE.replace("seapkm: 1", "seapkm: 1\ndescription: &d a planar 3-RRR\nnotes: *d", 1)
    path = tmp_path / "m.yaml"
    path.write_text(text, encoding="utf-8")
    assert seapkm.load_model(path).spec["notes"] == "a planar 3-RRR"
