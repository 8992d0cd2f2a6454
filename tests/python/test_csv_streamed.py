"""The streamed results.csv of `seapkm solve` (seapkm.solve._CsvSink): formatted in C++ straight
from the columns (_core._CsvFormatter, any strides, reused buffers), written and hashed on a writer
thread while the next chunk is solved, the manifest taking that hash. The characters stay those of
numpy.savetxt(fmt="%.17g"); the C++ formatter itself is tested byte for byte in
tests/cpp/test_format_g17.cpp."""

from __future__ import annotations

import errno
import hashlib
import importlib
import io
import json
import os
import threading

import numpy as np
import pytest

import seapkm
from pkm_references import ROOT, disk_full_on_call
from seapkm import _core
from seapkm.cli import main

solve_module = importlib.import_module("seapkm.solve")


def _savetxt(a) -> bytes:
    ref = io.StringIO()
    np.savetxt(ref, a, delimiter=",", fmt="%.17g")
    return ref.getvalue().encode("ascii")


def _joined(blocks) -> bytes:
    return b"".join(bytes(b) for b in blocks)


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_formatter_takes_strided_columns(threads):
    """Columns that are views into other arrays (every k-th element, a transpose's rows, a
    reversed array) give the characters of savetxt on their column_stack."""
    rng = np.random.default_rng(11)
    big = rng.normal(size=(3000, 5, 4)) * 10.0 ** rng.integers(-30, 30, size=(3000, 5, 4))
    t = np.arange(3000) / 7.0
    cols = [t, big[:, 0, 1], big[:, 4, 3], np.ascontiguousarray(big[:, 2, :].T)[1], big[::-1, 1, 0],
            np.array([0.1, -0.0, np.inf, -np.inf, np.nan, 5e-324] * 500)]
    want = _savetxt(np.column_stack(cols))
    f = _core._CsvFormatter()
    assert _joined(f.format(cols, threads)) == want
    assert _joined(f.format([np.arange(3000)], threads)) == _savetxt(np.arange(3000.0)[:, None])  # ints: converted


def test_formatter_never_overwrites_a_block_still_viewed():
    """A later call reuses only the buffers no Python array views any more: blocks kept by a
    pending write stay intact, and released ones are reused (same bytes as fresh ones)."""
    rng = np.random.default_rng(2)
    a = [rng.normal(size=4000) for _ in range(6)]
    b = [rng.normal(size=4000) * 1e9 for _ in range(6)]
    f = _core._CsvFormatter()
    first = f.format(a, 2)
    kept = _joined(first)
    second = f.format(b, 2)
    assert _joined(first) == kept  # not overwritten by the second call
    assert _joined(second) == _savetxt(np.column_stack(b))
    del first
    for _ in range(5):  # the released blocks are reused, over and over
        assert _joined(f.format(a, 2)) == kept


def test_formatter_rejects_bad_input():
    f = _core._CsvFormatter()
    with pytest.raises(ValueError, match="one length"):
        f.format([np.zeros(3), np.zeros(4)], 1)
    with pytest.raises(ValueError, match="threads"):
        f.format([np.zeros(3)], -1)
    assert _joined(f.format([], 1)) == b""
    assert _joined(f.format([np.zeros(0)], 2)) == b""


def _torso():
    model = seapkm.load_model(os.path.join(ROOT, "examples", "models", "recupera_torso.yaml"))
    traj = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml"))
    return model, traj


def test_streamed_csv_is_the_whole_run_and_its_hash(tmp_path):
    """Many small chunks (so the writer queue fills up): the streamed file has the bytes of the
    whole-run Results.to_csv, and the summary's SHA-256 is the file's."""
    model, traj = _torso()
    path = tmp_path / "results.csv"
    summary = solve_module.solve_to_csv(model, traj, str(path), chunk=700)
    whole = tmp_path / "whole.csv"
    seapkm.solve(model, traj).to_csv(str(whole))
    data = path.read_bytes()
    assert data == whole.read_bytes()
    assert summary.sha256 == hashlib.sha256(data).hexdigest()
    assert summary.n_samples == data.count(b"\n") - 1
    assert not [t for t in threading.enumerate() if t.name.startswith("seapkm-csv-writer")]


def test_a_write_error_on_the_writer_thread_reaches_the_caller(tmp_path, monkeypatch):
    """An error of the writer thread (a full disk) is raised by solve_to_csv, the file is absent
    and no writer thread is left running."""
    model, traj = _torso()
    disk_full_on_call(monkeypatch, solve_module._CsvSink, "_put", 3)
    with pytest.raises(OSError) as e:
        solve_module.solve_to_csv(model, traj, str(tmp_path / "results.csv"), chunk=500)
    assert e.value.errno == errno.ENOSPC
    assert os.listdir(tmp_path) == []  # neither the file nor its temporary
    assert not [t for t in threading.enumerate() if t.name.startswith("seapkm-csv-writer")]


def test_cli_manifest_holds_the_hash_of_the_written_file(tmp_path, capsys):
    """The manifest takes results.csv's hash from the writer (the file is not read back): it is
    the SHA-256 of the file on disk."""
    out = tmp_path / "out"
    model = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
    traj = os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml")
    assert main(["solve", model, traj, "--out", str(out), "--quiet"]) == 0
    files = json.loads((out / "manifest.json").read_text())["files"]
    for name in ("results.csv", "model.yaml", "actuators.csv"):
        assert files[name] == hashlib.sha256((out / name).read_bytes()).hexdigest(), name
