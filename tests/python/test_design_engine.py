"""The Dask engine of `seapkm design`: local cluster vs separate processes, killed workers, reruns.

A scheduler and two workers are started as separate processes (`dask scheduler`, `dask worker`
on 127.0.0.1, random port, no dashboards) once for the module and always stopped (by their
process ids) at the end. On a small torso study (10 motions of 6000 samples, 45 SEA designs):

- the default LocalCluster run and the run on the separate-process cluster give identical result
  tables (every column, exact) and identical designs.csv;
- killing one worker (SIGKILL) while the study runs loses no row and duplicates none: the table
  equals the reference, every key is in exactly one part file, a rerun computes nothing;
- a rerun after part files were lost recomputes exactly those tasks; adding values to a variable
  computes only the new designs;
- a motion the mechanism cannot perform gives rows with the solver's message and makes every
  design infeasible, limited by that motion ("unreachable");
- the closed-loop evaluation of the best candidates runs once per (candidate, motion) and is
  skipped by a rerun.

Runtime about 40 s on two cores (cluster start-up, three runs of the study, a local cluster).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import yaml

pytest.importorskip("dask.distributed", reason="dask[distributed] not installed (pip install 'seapkm[design]')")
pytest.importorskip("pyarrow", reason="pyarrow not installed (pip install 'seapkm[design]')")

from pkm_references import TORSO_MODEL  # noqa: E402
from seapkm.design_engine import read_dataset, results_folder  # noqa: E402
from seapkm.design_run import design  # noqa: E402
from seapkm.design_study import load_study  # noqa: E402

DASK = os.path.join(os.path.dirname(sys.executable), "dask")
START_TIMEOUT = 60.0
N_MOTIONS = 10


def _motion(k, duration=6.0, rate=1000):
    return {"seapkm": 1, "kind": "sinusoid", "duration": duration, "rate": rate,
            "amplitude": [0.01, 0.01, 0.01, 0.08 + 0.005 * k, 0.1, 0.1],
            "omega": [1.2, 1.5, 2.0 + 0.1 * k, 1.0, 1.3, 0.9], "phase": [0, 0.4, 1.1, 0.3 * k, 2.0, 1.7]}


def _study(folder, extra=None, motions_dir="motions"):
    d = {
        "seapkm": 1, "name": "tiny", "model": TORSO_MODEL, "motions": [motions_dir],
        "variables": [
            {"name": "K", "parameter": "stiffness", "range": {"min": 1e4, "max": 1e5, "count": 5, "scale": "log"}},
            {"name": "M", "parameter": "motor_inertia", "values": [20, 43, 80]},
            {"name": "D_1", "parameter": "motor_damping", "actuators": [1], "values": [0, 25, 50]},
        ],
        "limits": {"peak_tau": 70, "peak_deflection": 0.004},
        "objectives": {"peak_tau": "min", "peak_deflection": "min"},
    }
    if extra:
        extra(d)
    path = os.path.join(folder, "study.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(d, f, sort_keys=False)
    return path


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("design_engine")
    (root / "motions").mkdir()
    for k in range(N_MOTIONS):
        (root / "motions" / f"m{k:02d}.yaml").write_text(yaml.safe_dump(_motion(k)))
    return root


def _stop(proc):
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


class Cluster:
    """A `dask scheduler` and `dask worker` processes on 127.0.0.1, stopped by their pids."""

    def __init__(self, root, n_workers=2):
        self.root = str(root)
        self.procs, self.workers = [], []
        self.logs = []
        sched_file = os.path.join(self.root, "scheduler.json")
        self.scheduler = self._spawn("scheduler", [DASK, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                                   "--no-dashboard", "--scheduler-file", sched_file])
        deadline = time.monotonic() + START_TIMEOUT
        while not os.path.exists(sched_file):
            if time.monotonic() > deadline or self.scheduler.poll() is not None:
                raise RuntimeError(f"dask scheduler did not start: {self.log('scheduler')}")
            time.sleep(0.1)
        time.sleep(0.2)
        with open(sched_file) as f:
            self.address = json.load(f)["address"]
        for i in range(n_workers):
            self.workers.append(self._spawn(f"worker{i}", [
                DASK, "worker", self.address, "--nthreads", "1", "--nworkers", "1", "--no-nanny", "--no-dashboard",
                "--host", "127.0.0.1", "--name", f"w{i}", "--local-directory", os.path.join(self.root, f"w{i}")]))
        self.wait_for_workers(n_workers, deadline)

    def _spawn(self, name, argv):
        log = open(os.path.join(self.root, f"{name}.log"), "w")
        self.logs.append(log)
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             env=os.environ.copy())
        self.procs.append(p)
        return p

    def log(self, name):
        with open(os.path.join(self.root, f"{name}.log")) as f:
            return f.read()[-2000:]

    def wait_for_workers(self, n, deadline):
        from dask.distributed import Client

        with Client(self.address, timeout=START_TIMEOUT) as c:
            while len(c.scheduler_info(n_workers=-1)["workers"]) < n:
                if time.monotonic() > deadline:
                    raise RuntimeError("dask workers did not connect: " + self.log("worker0"))
                time.sleep(0.1)

    def close(self):
        for p in reversed(self.procs):
            _stop(p)
        for log in self.logs:
            log.close()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("dask_cluster"))
    try:
        yield c
    finally:
        c.close()


@pytest.fixture(scope="module")
def local_run(folder):
    out = str(folder / "local")
    run = design(_study(str(folder)), out, workers=2, progress=False, png=False)
    return out, run


def _same_tables(a, b):
    assert sorted(a) == sorted(b)
    for k in a:
        assert a[k].dtype == b[k].dtype, k
        if a[k].dtype.kind == "f":
            assert np.array_equal(a[k], b[k], equal_nan=True), k
        else:
            assert list(a[k]) == list(b[k]), k


def test_local_cluster_and_separate_processes_give_identical_tables(folder, local_run, cluster):
    out_local, run_local = local_run
    assert run_local.stats.tasks_run == N_MOTIONS and run_local.stats.workers == 2
    out = str(folder / "remote")
    run = design(_study(str(folder)), out, scheduler=cluster.address, progress=False, png=False)
    assert run.stats.tasks_run == N_MOTIONS and run.stats.workers == 2
    a, b = read_dataset(out_local), read_dataset(out)
    assert len(a["task"]) == N_MOTIONS * 45
    _same_tables(a, b)
    with open(os.path.join(out_local, "designs.csv")) as f1, open(os.path.join(out, "designs.csv")) as f2:
        assert f1.read() == f2.read()


def _raw_keys(out):
    import pyarrow.parquet as pq

    keys = []
    folder = results_folder(out)
    for name in os.listdir(folder):
        if name.endswith(".parquet"):
            t = pq.read_table(os.path.join(folder, name), columns=["task", "design"])
            keys += list(zip(t.column("task").to_pylist(), t.column("design").to_pylist()))
    return keys


def test_killed_worker_loses_nothing_and_duplicates_nothing(folder, local_run, cluster):
    out = str(folder / "killed")
    study = _study(str(folder))
    box = {}

    def run():
        try:
            box["run"] = design(study, out, scheduler=cluster.address, progress=False, png=False)
        except BaseException as e:  # noqa: BLE001 - reported below
            box["error"] = e

    th = threading.Thread(target=run, daemon=True)
    th.start()
    deadline = time.monotonic() + 60
    parts = results_folder(out)
    while not (os.path.isdir(parts) and any(n.endswith(".parquet") for n in os.listdir(parts))):
        assert time.monotonic() < deadline and th.is_alive(), box
        time.sleep(0.01)
    victim = cluster.workers[0]
    os.kill(victim.pid, signal.SIGKILL)
    done_at_kill = len([n for n in os.listdir(parts) if n.endswith(".parquet")])
    th.join(timeout=120)
    assert not th.is_alive(), "the study did not finish after a worker was killed"
    assert "error" not in box, box.get("error")
    assert victim.wait(timeout=10) == -signal.SIGKILL
    assert done_at_kill < N_MOTIONS, "the worker was killed after the study had finished"
    keys = _raw_keys(out)
    assert len(keys) == len(set(keys)) == N_MOTIONS * 45
    _same_tables(read_dataset(local_run[0]), read_dataset(out))
    again = design(study, out, scheduler=cluster.address, progress=False, png=False)
    assert again.stats.tasks_run == 0 and again.stats.rows_written == 0


def test_rerun_computes_only_what_is_missing(folder, local_run, cluster):
    out = str(folder / "rerun")
    shutil.copytree(local_run[0], out)
    parts = sorted(n for n in os.listdir(results_folder(out)) if n.endswith(".parquet"))
    for name in parts[:3]:
        os.unlink(os.path.join(results_folder(out), name))
    run = design(_study(str(folder)), out, scheduler=cluster.address, progress=False, png=False)
    assert run.stats.tasks_run == 3 and run.stats.tasks_skipped == N_MOTIONS - 3
    _same_tables(read_dataset(local_run[0]), read_dataset(out))

    # one more value of M: only the 5 x 3 new designs of every motion are computed
    def more(d):
        d["variables"][1]["values"].append(60)

    run = design(_study(str(folder), more), out, scheduler=cluster.address, progress=False, png=False)
    assert run.stats.tasks_run == N_MOTIONS and run.stats.rows_written == N_MOTIONS * 15
    keys = _raw_keys(out)
    assert len(keys) == len(set(keys)) == N_MOTIONS * 60
    assert len(run.table) == 60


def test_unreachable_motion_makes_every_design_infeasible(folder, cluster, capsys):
    d = folder / "unreachable"
    d.mkdir()
    (d / "ok.yaml").write_text(yaml.safe_dump(_motion(0, duration=1.0, rate=200)))
    far = _motion(1, duration=1.0, rate=200)
    far["offset"] = [0, 0, 0.2, 0, 0, 0]  # 0.2 m up: beyond the +-45 mm stroke
    (d / "far.yaml").write_text(yaml.safe_dump(far))
    out = str(folder / "unreachable_out")
    run = design(_study(str(folder), motions_dir="unreachable"), out, scheduler=cluster.address, progress=True)
    err = capsys.readouterr().err
    assert "design [" in err and "2/2 tasks" in err and "ETA" in err  # the progress bar
    T = run.table
    assert not T.feasible.any() and run.recommended is None
    assert set(T.limiting) == {"unreachable"}
    assert {T.motion_names[m] for m in T.limiting_motion} == {"far"}
    data = read_dataset(out)
    errors = set(data["error"][data["motion"] == "far"])
    assert len(errors) == 1 and "limit" in errors.pop()
    assert set(data["error"][data["motion"] == "ok"]) == {""}
    assert os.path.exists(os.path.join(out, "report.html"))
    again = design(_study(str(folder), motions_dir="unreachable"), out, scheduler=cluster.address, progress=False,
                   report=False)
    assert again.stats.tasks_run == 0


def test_unreachable_scheduler_is_one_line(folder, capsys, monkeypatch):
    import seapkm.design_engine as engine
    from seapkm.cli import EXIT_FAILED, main

    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", 2.0)

    code = main(["design", _study(str(folder)), "--out", str(folder / "none"), "--scheduler", "tcp://127.0.0.1:9"])
    _, err = capsys.readouterr()
    assert code == EXIT_FAILED and len(err.strip().splitlines()) == 1 and "--scheduler" in err, err


def test_closed_loop_candidates_run_once(folder, cluster):
    def closed(d):
        d["variables"] = d["variables"][:2]
        d["closed_loop"] = {"controller": "flatness", "mass_scale": 1.05, "duration": 0.2, "rate": 50,
                            "candidates": 2, "motions": ["m00"], "max_error": {"position": 0.01}}

    out = str(folder / "closed")
    path = _study(str(folder), closed)
    run = design(path, out, scheduler=cluster.address, progress=False, png=False)
    rows = run.table.closed_loop
    assert len(rows) == 2 and [r["rank"] for r in rows] == [0, 1]
    assert rows[0]["design_index"] == run.table.recommended
    for r in rows:
        assert r["error"] == "" and r["stable"] and 0 < r["max_pos_err"] < 0.01
    assert os.path.exists(os.path.join(out, "closed_loop.csv"))
    with open(os.path.join(out, "report.html")) as f:
        assert '"closed_loop":[{' in f.read()
    t0 = time.perf_counter()
    again = design(path, out, scheduler=cluster.address, progress=False, png=False)
    assert [r["max_pos_err"] for r in again.table.closed_loop] == [r["max_pos_err"] for r in rows]
    assert again.stats.tasks_run == 0 and time.perf_counter() - t0 < 10


def test_redundant_planar_mechanism_with_four_actuators(folder, cluster):
    from pkm_references import ROOT

    model = os.path.join(ROOT, "examples", "models", "planar_4rrr_redundant.yaml")
    traj = os.path.join(ROOT, "examples", "trajectories", "planar_4rrr_circle.yaml")
    if not os.path.exists(model):
        pytest.skip("planar_4rrr_redundant.yaml not in this checkout")
    d = {"seapkm": 1, "model": model, "motions": [traj],
         "variables": [{"name": "K_4", "parameter": "stiffness", "actuators": [4], "values": [50.0, 500.0, 5000.0]},
                       {"name": "M", "parameter": "motor_inertia", "values": [0.01, 0.05]}],
         "limits": {"peak_tau": [5, 5, 5, 5], "peak_deflection": 0.5},
         "closed_loop": {"duration": 0.1, "rate": 100, "candidates": 1}}
    path = str(folder / "planar.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(d, f)
    run = design(path, str(folder / "planar_out"), scheduler=cluster.address, progress=False, png=False)
    assert run.study.n_actuators == 4 and len(run.table) == 6
    data = read_dataset(str(folder / "planar_out"))
    assert "peak_tau_4" in data and "peak_tau_5" not in data and len(data["task"]) == 6
    assert set(data["stiffness_4"]) == {50.0, 500.0, 5000.0}
    assert run.table.closed_loop and run.table.closed_loop[0]["error"] == ""


def _descendants(pid):
    """Process ids of every descendant of pid (from /proc)."""
    children = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(d))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        for c in children.get(p, []):
            out.append(c)
            todo.append(c)
    return out


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_ctrl_c_stops_cleanly_and_a_rerun_completes(folder):
    """Ctrl-C (SIGINT to the process group, as a terminal sends it) mid-study: exit code 130, one
    line, no process left behind; the rerun computes exactly the missing tasks."""
    MOTIONS = 12
    long_dir = folder / "long_motions"
    long_dir.mkdir()
    # long enough that the signal lands mid-study (with the hexapod's SIMD lanes a 30 s motion
    # solves in about 0.15 s)
    for k in range(MOTIONS):
        (long_dir / f"l{k}.yaml").write_text(yaml.safe_dump(_motion(k, duration=60.0, rate=1000)))
    study = _study(str(folder), motions_dir="long_motions")
    out = str(folder / "interrupted")
    proc = subprocess.Popen([sys.executable, "-m", "seapkm.cli", "design", study, "--out", out, "--workers", "2",
                             "--no-report"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            # as from a terminal: a test run started in the background by a shell
                            # without job control inherits SIGINT ignored, and Python keeps that
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        parts = results_folder(out)
        deadline = time.monotonic() + 90
        while not (os.path.isdir(parts) and any(n.endswith(".parquet") for n in os.listdir(parts))):
            assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
            time.sleep(0.01)
        family = _descendants(proc.pid)
        os.killpg(proc.pid, signal.SIGINT)
        done_at_signal = len([n for n in os.listdir(parts) if n.endswith(".parquet")])
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert done_at_signal < MOTIONS, "the study finished before the interruption"
    assert proc.returncode == 130, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines and lines[-1] == "seapkm design: interrupted", err
    assert "Traceback" not in err, err
    deadline = time.monotonic() + 15
    while any(_alive(p) for p in family) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(_alive(p) for p in family), "worker processes left behind"
    written = len(_raw_keys(out)) // 45
    assert written < MOTIONS
    run = design(study, out, workers=2, progress=False, report=False)
    assert run.stats.tasks_run == MOTIONS - written
    keys = _raw_keys(out)
    assert len(keys) == len(set(keys)) == MOTIONS * 45
