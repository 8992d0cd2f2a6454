"""One error discipline for bugs: an unexpected exception inside a command prints one line (what
failed, a request for a bug report with the command line, the exception's type and message) and
exits 4; --debug (before or after the command) shows the traceback as well."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys

import pytest

from pkm_references import ROOT
from seapkm.cli import EXIT_INTERNAL, main

MODEL = os.path.join(ROOT, "examples", "models", "five_bar.yaml")
TRAJ = os.path.join(ROOT, "examples", "trajectories", "five_bar_circle.yaml")


def _boom(*args, **kwargs):
    return 1 / 0


@pytest.fixture
def broken_solve(monkeypatch):
    monkeypatch.setattr(importlib.import_module("seapkm.solve"), "solve_to_file", _boom)


def _check_line(line, command, argv):
    assert line.startswith(f"seapkm {command}: internal error in "), line
    assert "ZeroDivisionError: division by zero" in line
    assert "please report this bug with the command line" in line
    assert " ".join(["seapkm", *argv]) in line


def test_internal_error_is_one_line_and_exit_4(tmp_path, capsys, broken_solve):
    argv = ["solve", MODEL, TRAJ, "--out", str(tmp_path / "o")]
    assert main(argv) == EXIT_INTERNAL == 4
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    _check_line(lines[0], "solve", argv)
    assert "--debug shows the traceback" in lines[0]
    assert not (tmp_path / "o").exists()  # nothing half written
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".tmp")]


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_shows_the_traceback(tmp_path, capsys, broken_solve, where):
    argv = ["solve", MODEL, TRAJ, "--out", str(tmp_path / "o")]
    argv = ["--debug", *argv] if where == "before" else [*argv, "--debug"]
    assert main(argv) == EXIT_INTERNAL
    err = capsys.readouterr().err
    assert err.startswith("Traceback (most recent call last):"), err
    assert "in _boom" in err and "ZeroDivisionError" in err
    _check_line(err.strip().splitlines()[-1].replace("--debug ", "").replace(" --debug", ""), "solve",
                argv[1:] if where == "before" else argv[:-1])


def test_internal_error_names_the_innermost_seapkm_function(tmp_path, capsys, monkeypatch):
    """The line names the innermost seapkm frame (file, line, function): here the CLI's call."""
    plaus = importlib.import_module("seapkm.plausibility")

    def broken_model_warnings(model):
        return {}["missing"]

    monkeypatch.setattr(plaus, "model_warnings", broken_model_warnings)
    assert main(["check", MODEL, TRAJ]) == EXIT_INTERNAL
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "internal error in cli.py:" in line and "(cmd_check)" in line, line
    assert "KeyError: 'missing'" in line


def _sitecustomize(tmp_path):
    """A sitecustomize that breaks seapkm.solve.solve_to_file in a fresh interpreter, so the
    installed command runs unchanged otherwise."""
    d = tmp_path / "inject"
    d.mkdir()
    (d / "sitecustomize.py").write_text(
        "import importlib\n"
        "m = importlib.import_module('seapkm.solve')\n"
        "def _boom(*a, **k):\n    return 1 / 0\n"
        "m.solve_to_file = _boom\n", encoding="utf-8")
    env = dict(os.environ, PYTHONPATH=str(d) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return env


def test_internal_error_in_a_subprocess(tmp_path):
    env = _sitecustomize(tmp_path)
    exe = os.path.join(os.path.dirname(sys.executable), "seapkm")
    cmd = [exe] if os.path.exists(exe) else [sys.executable, "-m", "seapkm.cli"]
    argv = ["solve", MODEL, TRAJ, "--out", str(tmp_path / "o")]
    run = subprocess.run([*cmd, *argv], env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 4, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    _check_line(lines[0], "solve", argv)
    debug = subprocess.run([*cmd, "--debug", *argv], env=env, capture_output=True, text=True, timeout=120)
    assert debug.returncode == 4
    assert "Traceback (most recent call last):" in debug.stderr and "ZeroDivisionError" in debug.stderr
