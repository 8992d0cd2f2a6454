"""The installed CMake package: `cmake --install` gives find_package(seapkm CONFIG) with target
seapkm::seapkm (and its yaml-cpp dependency), and the example consumer in examples/cpp (a 1 kHz
loop over the torso trajectory) builds against it, reads the shipped model.yaml itself and prints
the same tau as the Python package.

Runtime: about 60-90 s on 2 cores (most of it compiling the library once, Release).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import seapkm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "examples", "cpp"))
import export_text  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake not found")


def _cmeel_prefix() -> str:
    for p in sys.path:
        c = os.path.join(p, "cmeel.prefix")
        if os.path.isdir(c):
            return c
    return ""


def _run(cmd, cwd=None):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r.stdout


def test_installed_package_builds_the_example_and_it_prints_the_python_tau(tmp_path):
    build, prefix, ex = tmp_path / "build", tmp_path / "prefix", tmp_path / "example"
    # `make test` has just built the library in build/cpp (the C++ tests): install that build
    # rather than compiling the library a third time; standalone, configure a fresh one
    existing = os.path.join(ROOT, "build", "cpp")
    if os.path.isfile(os.path.join(existing, "CMakeCache.txt")):
        build = existing
    else:
        _run(["cmake", "-S", ROOT, "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
              f"-DPython_EXECUTABLE={sys.executable}"])
    _run(["cmake", "--build", str(build), "--target", "seapkm", "-j2"])
    _run(["cmake", "--install", str(build), "--prefix", str(prefix)])
    assert (prefix / "lib" / "cmake" / "seapkm" / "seapkmConfig.cmake").is_file() or \
        (prefix / "lib64" / "cmake" / "seapkm" / "seapkmConfig.cmake").is_file()
    assert (prefix / "include" / "seapkm" / "seapkm.hpp").is_file()

    # a consumer outside the source tree, found only through CMAKE_PREFIX_PATH
    _run(["cmake", "-S", os.path.join(ROOT, "examples", "cpp"), "-B", str(ex), "-DCMAKE_BUILD_TYPE=Release",
          f"-DCMAKE_PREFIX_PATH={prefix};{_cmeel_prefix()}"])
    _run(["cmake", "--build", str(ex)])

    # the shipped torso model file as it is, and 1 kHz samples of the rehabilitation trajectory
    model_path = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
    model = seapkm.load_model(model_path)
    traj = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml"))
    t = np.arange(0.0, traj.times()[-1], 1e-3)
    x = traj.derivatives(t)
    export_text.write_task_samples(t, x, str(tmp_path / "samples.txt"))
    out = _run([str(ex / "control_loop"), model_path, str(tmp_path / "samples.txt"), "--every", "100"])

    rows = np.array([[float(v) for v in line.split()] for line in out.splitlines() if not line.startswith("#")])
    summary = [line for line in out.splitlines() if line.startswith("# ticks")]
    assert summary and summary[0].split()[2] == str(len(t)), summary
    every = np.arange(0, len(t), 100)
    assert rows.shape == (len(every), 7)
    np.testing.assert_allclose(rows[:, 0], t[every], atol=1e-6)  # printed with 6 decimals
    ref = seapkm.Solver(model).solve_task_batch(x)["tau"][every]
    # the same C++ code and the same model (test_model_yaml_cpp.py checks the two readers build
    # identical models): equal up to the 13 printed digits; 1e-10 relative to the largest |tau|
    # leaves room for the printing only
    err = np.max(np.abs(rows[:, 1:] - ref)) / np.max(np.abs(ref))
    assert err < 1e-10, err

    # a broken copy of the model: the consumer stops before the loop with the Python loader's message
    text = open(model_path, encoding="utf-8").read()
    broken = tmp_path / "broken.yaml"
    broken.write_text(text.replace("  position: [0.0, 0.0, 0.28]", "  position: [0.0, 0.28]", 1), encoding="utf-8")
    r = subprocess.run([str(ex / "control_loop"), str(broken), str(tmp_path / "samples.txt")],
                       capture_output=True, text=True)
    with pytest.raises(seapkm.ModelError) as e:
        seapkm.load_model(str(broken))
    assert r.returncode == 1 and r.stdout == ""
    assert r.stderr.strip() == f"error: {e.value}", (r.stderr, str(e.value))
