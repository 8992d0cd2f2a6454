"""seapkm solve --format parquet: the same columns and values as results.csv (compared exactly),
streamed in row groups of one chunk, written atomically and listed in the manifest, readable by
seapkm report; a clear error naming the flag without pyarrow; bounded memory on 10^5 samples."""

from __future__ import annotations

import builtins
import hashlib
import json
import os

import numpy as np
import pytest

from pkm_references import ROOT, TORSO_MODEL, disk_full_on_call, solve_peak_rss_mb
from seapkm.cli import EXIT_INPUT, main

pq = pytest.importorskip("pyarrow.parquet")

MODEL = os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml")
TRAJ = os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_circle.yaml")


def _csv_columns(path):
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return header, data


def test_parquet_holds_exactly_the_csv_columns_and_values(tmp_path, capsys):
    assert main(["solve", MODEL, TRAJ, "--out", str(tmp_path / "csv"), "--quiet"]) == 0
    assert main(["solve", MODEL, TRAJ, "--out", str(tmp_path / "pq"), "--quiet", "--format", "parquet"]) == 0
    header, data = _csv_columns(tmp_path / "csv" / "results.csv")
    table = pq.read_table(tmp_path / "pq" / "results.parquet")
    assert table.column_names == header
    assert table.num_rows == data.shape[0] == 4001
    for k, name in enumerate(header):
        col = table.column(name).to_numpy()
        assert col.dtype == np.float64, name
        # %.17g round-trips a double: the CSV's numbers are the parquet's, bit for bit
        assert np.array_equal(col, data[:, k]), name
    assert sorted(os.listdir(tmp_path / "pq")) == ["actuators.csv", "manifest.json", "model.yaml", "results.parquet"]
    files = json.loads((tmp_path / "pq" / "manifest.json").read_text())["files"]
    digest = hashlib.sha256((tmp_path / "pq" / "results.parquet").read_bytes()).hexdigest()
    assert files["results.parquet"] == digest and "results.csv" not in files


def test_parquet_is_streamed_in_row_groups_and_matches_across_chunks(tmp_path):
    """One row group per chunk: a reader can go chunk by chunk too; chunking changes nothing."""
    import importlib

    import seapkm

    solve_mod = importlib.import_module("seapkm.solve")
    model = seapkm.load_model(MODEL)
    traj = seapkm.load_trajectory(TRAJ)
    solve_mod.solve_to_parquet(model, traj, str(tmp_path / "a.parquet"), chunk=1000)
    solve_mod.solve_to_csv(model, traj, str(tmp_path / "b.csv"), chunk=4001)
    meta = pq.ParquetFile(tmp_path / "a.parquet").metadata
    assert meta.num_row_groups == 5 and meta.num_rows == 4001
    cols = solve_mod.read_results_columns(str(tmp_path / "a.parquet"))
    header, data = _csv_columns(tmp_path / "b.csv")
    assert list(cols) == header
    assert all(np.array_equal(cols[n], data[:, k]) for k, n in enumerate(header))
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".tmp")]


def test_report_reads_a_parquet_folder(tmp_path, capsys):
    out = tmp_path / "pq"
    assert main(["solve", MODEL, TRAJ, "--out", str(out), "--quiet", "--format", "parquet"]) == 0
    assert main(["report", str(out)]) == 0
    assert (out / "report.html").stat().st_size > 0
    # the manifest guards the parquet file as it guards results.csv
    (out / "results.parquet").write_bytes((out / "results.parquet").read_bytes()[:-10])
    assert main(["report", str(out)]) == EXIT_INPUT
    assert "mixes outputs of two runs" in capsys.readouterr().err


def test_without_pyarrow_the_flag_is_named(tmp_path, capsys, monkeypatch):
    real_import = builtins.__import__

    def no_pyarrow(name, *args, **kwargs):
        if name == "pyarrow" or name.startswith("pyarrow."):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pyarrow)
    code = main(["solve", MODEL, TRAJ, "--out", str(tmp_path / "o"), "--format", "parquet"])
    err = capsys.readouterr().err
    assert code == EXIT_INPUT
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--format parquet needs pyarrow" in lines[0] and "seapkm[parquet]" in lines[0], err
    assert not (tmp_path / "o").exists()


def test_parquet_of_a_long_recording_in_bounded_memory(tmp_path):
    """10^5 torso samples to parquet: the peak RSS of the command stays at a chunk's worth (bound
    as the CSV test's, tests/python/test_cli.py); the file has 100001 rows."""
    peak_mb = solve_peak_rss_mb(tmp_path, "--format", "parquet")
    assert peak_mb < 350, f"peak RSS {peak_mb:.0f} MB"
    meta = pq.ParquetFile(tmp_path / "out" / "results.parquet").metadata
    assert meta.num_rows == 100_001 and meta.num_row_groups == 6
    print(f"peak RSS {peak_mb:.0f} MB")


def test_a_write_error_on_the_parquet_writer_thread_reaches_the_caller(tmp_path, monkeypatch):
    """The row groups are written on a writer thread (seapkm.solve._ParquetSink): its error (a full
    disk) is raised by solve_to_parquet, the file is absent and no writer thread is left running;
    without the error the file holds every chunk's rows, in order."""
    import errno
    import sys
    import threading
    import warnings

    import seapkm

    solve_module = sys.modules["seapkm.solve"]  # the module (seapkm.solve is also the function)

    model, traj = seapkm.load_model(MODEL), seapkm.load_trajectory(TRAJ)
    whole = tmp_path / "whole.parquet"
    solve_module.solve_to_parquet(model, traj, str(whole), chunk=300)
    t = pq.read_table(whole).column("t").to_numpy()
    assert np.array_equal(t, np.arange(len(t)) / traj.rate)
    disk_full_on_call(monkeypatch, solve_module._ParquetSink, "_put", 3)
    out = tmp_path / "out"
    out.mkdir()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # pyarrow's writer is closed, not left to its finaliser
        with pytest.raises(OSError) as e:
            solve_module.solve_to_parquet(model, traj, str(out / "results.parquet"), chunk=300)
        import gc

        gc.collect()
    assert e.value.errno == errno.ENOSPC
    assert os.listdir(out) == []  # neither the file nor its temporary
    assert not [th for th in threading.enumerate() if th.name.startswith("seapkm-parquet-writer")]
