"""SIGKILL while `seapkm solve --out DIR` writes: DIR holds the old complete output or the new
complete output, never a mix or a partial results.csv (manifest hashes match the files), and the
next run removes what the killed one left (.tmp-* beside and inside DIR). The folder is written
under a temporary name beside DIR and swapped into place (seapkm.io_utils.output_folder).

Two tests: kills after seeded random delays into a folder holding a previous run's output (and
one into a folder that does not exist yet), and a process that ends itself (os._exit, as a kill
would) at every rename, exchange and removal of a run, with and without renameat2."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from pkm_references import ROOT

MODEL = os.path.join(ROOT, "examples", "models", "five_bar.yaml")
OUTPUTS = ["actuators.csv", "manifest.json", "model.yaml", "results.csv"]


def _command():
    exe = os.path.join(os.path.dirname(sys.executable), "seapkm")
    return [exe] if os.path.exists(exe) else [sys.executable, "-m", "seapkm.cli"]


def _trajectory(tmp_path, name, duration):
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"seapkm: 1\nkind: sinusoid\ncoordinates: [x, y]\nduration: {duration}\nrate: 1000\n"
                    "amplitude: [0.05, 0.05]\nomega: [3.141592653589793, 3.141592653589793]\n"
                    "phase: [0, 1.5707963267948966]\n", encoding="utf-8")
    return str(path)


def _sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _state(folder):
    """None if folder does not exist, else the SHA-256 of its results.csv after checking that it is
    one complete output: exactly the four files (besides .tmp-*), each matching the manifest."""
    if not os.path.exists(folder):
        return None
    names = sorted(n for n in os.listdir(folder) if not n.startswith(".tmp-"))
    assert names == OUTPUTS, names
    with open(os.path.join(folder, "manifest.json"), encoding="utf-8") as f:
        files = json.load(f)["files"]
    assert sorted(files) == ["actuators.csv", "model.yaml", "results.csv"]
    for name, digest in files.items():
        assert _sha(os.path.join(folder, name)) == digest, f"{name} does not match the manifest"
    return files["results.csv"]


def _temporaries(*folders):
    return [os.path.join(f, n) for f in folders if os.path.isdir(f) for n in os.listdir(f) if n.startswith(".tmp-")]


def _solve(traj, out, env=None, check=True):
    run = subprocess.run([*_command(), "solve", MODEL, traj, "--out", str(out), "--quiet"], capture_output=True,
                         text=True, timeout=120, env=env)
    if check:
        assert run.returncode == 0, run.stderr
    return run


def test_sigkill_at_random_points_leaves_the_old_or_the_new_output(tmp_path):
    old_traj = _trajectory(tmp_path, "old", 20.0)
    new_traj = _trajectory(tmp_path, "new", 21.0)  # another result: a mix would show
    base = tmp_path / "runs"
    out, ref = base / "out", base / "ref"
    start = time.perf_counter()
    _solve(old_traj, out)
    full = time.perf_counter() - start  # one whole run, startup included
    old = _state(out)
    _solve(new_traj, ref)
    new = _state(ref)
    assert old != new
    rng = np.random.default_rng(11)
    delays = list(rng.uniform(0.05, 1.1, size=7) * full) + [0.97 * full]  # the last near the end
    seen = set()
    for k, delay in enumerate(delays):
        target = out if k != 3 else base / "fresh"  # one into a folder that does not exist yet
        proc = subprocess.Popen([*_command(), "solve", MODEL, new_traj, "--out", str(target), "--quiet"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        state = _state(target)
        assert state in ((old, new) if target == out else (None, new)), f"kill {k} after {delay:.2f} s"
        seen.add(state)
    # the next run cleans what the killed ones left, beside and inside the folder
    _solve(new_traj, out)
    assert _state(out) == new
    assert _temporaries(base, out) == [], _temporaries(base, out)
    assert old in seen  # at least one kill fell before the swap (all after it would test little)


# the calls after which a run may be cut short: every rename and the removal of the old folder
_INJECT = """
import os, shutil, sys
import seapkm.io_utils as io
_n = [0]
_at = int(os.environ["SEAPKM_TEST_EXIT_AT"])
def _count(name):
    _n[0] += 1
    if _n[0] == _at:
        sys.stderr.write("exit after call %d (%s)\\n" % (_n[0], name))
        sys.stderr.flush()
        os._exit(137)
def _wrap(name, fn):
    def inner(*a, **k):
        r = fn(*a, **k)
        _count(name)
        return r
    return inner
os.replace = _wrap("replace", os.replace)
os.rename = _wrap("rename", os.rename)
io._remove = _wrap("remove", io._remove)
if os.environ.get("SEAPKM_TEST_NO_EXCHANGE"):
    io._exchange = lambda a, b: False
else:
    io._exchange = _wrap("exchange", io._exchange)
"""


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two-renames"])
def test_a_run_cut_short_at_every_step_of_the_swap(tmp_path, exchange):
    """The process ends itself right after the k-th rename, exchange or removal (k = 1, 2, ...,
    until a run completes): the folder is the old output or the new one, and the run after it
    leaves no temporaries. Without renameat2 the old folder is moved aside then the new one in:
    a kill between the two leaves no folder, and the next run puts the old one back first."""
    inject = tmp_path / "inject"
    inject.mkdir()
    (inject / "sitecustomize.py").write_text(_INJECT, encoding="utf-8")
    old_traj = _trajectory(tmp_path, "old", 1.0)
    new_traj = _trajectory(tmp_path, "new", 1.5)
    base = tmp_path / "runs"
    out = base / "out"
    _solve(new_traj, base / "ref")
    new = _state(base / "ref")
    env = dict(os.environ, PYTHONPATH=str(inject) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    if not exchange:
        env["SEAPKM_TEST_NO_EXCHANGE"] = "1"
    _solve(old_traj, out)
    old = _state(out)
    gaps = 0
    for k in range(1, 20):
        if _state(out) != old:  # start each cut from the old output
            _solve(old_traj, out)
        run = _solve(new_traj, out, env=dict(env, SEAPKM_TEST_EXIT_AT=str(k)), check=False)
        if run.returncode == 0:
            assert _state(out) == new
            break
        assert run.returncode == 137, run.stderr
        if not exchange and not out.exists():  # between the two renames: the next run restores it
            gaps += 1
            # (cut right after its first rename: the one putting the old folder back)
            again = _solve(new_traj, out, env=dict(env, SEAPKM_TEST_EXIT_AT="1"), check=False)
            assert again.returncode == 137 and "(rename)" in again.stderr, again.stderr
            assert _state(out) == old
        assert _state(out) in (old, new), run.stderr
    else:
        pytest.fail("the run never completed")
    assert k >= 6  # results, model, actuators, manifest, the swap, the removal
    assert gaps == (0 if exchange else 1)
    _solve(new_traj, out)
    assert _temporaries(base, out) == []


def test_other_files_stay_and_old_outputs_do_not(tmp_path, capsys):
    """The swap keeps what the user put in the folder (hard-linked across, folders too) and the
    folder's permissions, but not an old run's outputs: a results.csv never sits beside a new
    results.parquet."""
    pytest.importorskip("pyarrow")
    from seapkm.cli import main

    traj = _trajectory(tmp_path, "short", 0.5)
    out = tmp_path / "out"
    assert main(["solve", MODEL, traj, "--out", str(out), "--quiet"]) == 0
    (out / "notes.txt").write_text("mine", encoding="utf-8")
    (out / "sub").mkdir()
    (out / "sub" / "x.txt").write_text("also mine", encoding="utf-8")
    os.chmod(out, 0o750)
    inode = os.stat(out).st_ino
    assert main(["solve", MODEL, traj, "--out", str(out), "--quiet", "--format", "parquet"]) == 0
    assert os.stat(out).st_ino != inode  # a new folder in its place
    assert sorted(os.listdir(out)) == ["actuators.csv", "manifest.json", "model.yaml", "notes.txt",
                                       "results.parquet", "sub"]
    assert (out / "notes.txt").read_text(encoding="utf-8") == "mine"
    assert (out / "sub" / "x.txt").read_text(encoding="utf-8") == "also mine"
    assert os.stat(out).st_mode & 0o777 == 0o750
    assert _temporaries(tmp_path, out) == []


def test_the_working_folder_is_written_in_place(tmp_path, capsys, monkeypatch):
    """--out . cannot be swapped (the shell would sit in a removed folder): written in place,
    the manifest last."""
    from seapkm.cli import main

    traj = _trajectory(tmp_path, "short", 0.5)
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    inode = os.stat(here).st_ino
    assert main(["solve", MODEL, traj, "--out", ".", "--quiet"]) == 0
    assert os.stat(here).st_ino == inode
    assert _state(str(here)) is not None
    assert _temporaries(tmp_path, here) == []
