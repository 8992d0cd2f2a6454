"""The engine of `seapkm design`: (geometry, motion) tasks on Dask, results streamed to Parquet.

A task solves one geometry along one motion (one C++ batch call) and evaluates every SEA design
of the study in closed form from that solve (seapkm.design_eval); its rows go to
``OUT/results/part-*.parquet`` as soon as it finishes, written by the client (a worker needs no
access to the output folder) to a temporary file and renamed, so a part file is whole or absent.

Every row is keyed by ``(task, design)``: ``task`` a hash of the model without its actuators
(the geometry and masses: what the solve depends on), the motion's content and the solver
options; ``design`` a hash of the SEA parameters (K, M_m, D_m of every actuator, exact bits).
Before submitting, the engine reads the keys already in the dataset and computes only missing
rows: a rerun after an interruption, or after a worker died, does only what is left, and no key
is ever written twice.

The cluster: ``dask.distributed.LocalCluster`` (worker processes, one thread each, as many as
cores) unless a scheduler address is given (``dask scheduler`` / ``dask worker``, docs/design.md).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import sys
import time
import uuid

import numpy as np

from seapkm.design_study import METRICS, SEA_PARAMETERS, Study
from seapkm.io_utils import atomic_writer

__all__ = ["DesignError", "EngineStats", "plan_tasks", "run_tasks", "read_dataset", "task_key", "design_keys",
           "results_folder", "solve_task", "study_tasks"]

ALGORITHM = "seapkm-design-1"
CONNECT_TIMEOUT = 20.0  # s, to reach a --scheduler


class DesignError(RuntimeError):
    """The study could not be run (cluster unreachable, a task failed); one line."""


class EngineStats:
    """What a run did: tasks in the study, tasks run, rows written, seconds, workers."""

    def __init__(self):
        self.tasks_total = 0
        self.tasks_run = 0
        self.tasks_skipped = 0
        self.rows_written = 0
        self.seconds = 0.0
        self.workers = 0
        self.scheduler = ""

    def as_dict(self):
        return dict(vars(self))


def _canonical(obj) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=float).encode()


def task_key(model_spec: dict, motion_hash: str, solver: dict) -> str:
    """Hash of what a solve depends on: the model without its SEA parameters, the motion, the options."""
    spec = {k: v for k, v in model_spec.items() if k not in ("actuators", "name", "description", "notes")}
    # what else the actuators section holds (e.g. a redundancy rule and its weights) changes u
    spec["actuators"] = {k: v for k, v in model_spec.get("actuators", {}).items() if k not in SEA_PARAMETERS}
    from seapkm import __version__

    h = hashlib.sha256(f"{ALGORITHM} {__version__}".encode())  # another seapkm version recomputes
    h.update(_canonical(spec))
    h.update(motion_hash.encode())
    h.update(_canonical(solver))
    return h.hexdigest()[:32]


def design_keys(K, M_m, D_m) -> list[str]:
    """Hash of each SEA design (rows of the (S, L) arrays, exact float64 bits)."""
    P = np.ascontiguousarray(np.stack([K, M_m, D_m], axis=1).astype("<f8"))  # (S, 3, L)
    return [hashlib.sha256(row.tobytes()).hexdigest()[:32] for row in P]


def results_folder(out: str) -> str:
    return os.path.join(out, "results")


class Task:
    def __init__(self, key, geometry, motion, spec):
        self.key = key
        self.geometry = geometry    # index into study.geometry_grid()
        self.motion = motion        # index into study.motions
        self.spec = spec
        self.missing = None         # indices of the SEA designs to compute (None: all)


def study_tasks(study: Study):
    """Every (geometry, motion) task of the study, the design keys and the SEA arrays K, M_m, D_m (S, L)."""
    K, M, D = study.sea_parameters()
    dkeys = design_keys(K, M, D)
    tasks = []
    for g, gv in enumerate(study.geometry_grid()):
        spec = study.model_spec(gv)
        for m, motion in enumerate(study.motions):
            tasks.append(Task(task_key(spec, motion.content_hash, study.solver), g, m, spec))
    return tasks, dkeys, (K, M, D)


def plan_tasks(study: Study, out: str):
    """The tasks of the study with the SEA designs they still lack in OUT/results/.

    Returns (tasks to run, all tasks, design keys, the SEA arrays K, M_m, D_m (S, L)).
    """
    tasks_all, dkeys, sea = study_tasks(study)
    present = _present_keys(results_folder(out))
    todo = []
    for t in tasks_all:
        have = present.get(t.key)
        if have is None:
            todo.append(t)
            continue
        missing = [s for s, k in enumerate(dkeys) if k not in have]
        if missing:
            t.missing = np.array(missing)
            todo.append(t)
    return todo, tasks_all, dkeys, sea


def solve_task(spec: dict, trajectory, solver: dict, K, M_m, D_m, rows=None) -> dict:
    """The work of one task (runs on a worker): solve, then every SEA design in closed form.

    Returns the metrics (metric -> (S, L)), ``samples``, ``worst_condition`` and ``error``
    (the solver's message when the motion cannot be performed by this geometry, else "").
    """
    from seapkm.design_eval import design_metrics
    from seapkm.pkm import model_from_dict
    from seapkm.solve import SolveError, SolverOptions, solve

    if rows is not None:
        K, M_m, D_m = K[rows], M_m[rows], D_m[rows]
    model = model_from_dict(spec)
    options = SolverOptions(max_condition=solver["max_condition"], check_joint_limits=solver["check_joint_limits"])
    try:
        res = solve(model, trajectory, options)
    except SolveError as e:
        nan = np.full(K.shape, np.nan)
        return {"metrics": {m: nan for m in METRICS}, "samples": 0, "worst_condition": np.nan,
                "error": str(e).splitlines()[0]}
    metrics = design_metrics(res, K, M_m, D_m)
    worst = float(max(np.max(res.limb_condition), np.max(res.actuation_condition)))
    return {"metrics": metrics, "samples": int(len(res.t)), "worst_condition": worst, "error": ""}


def _present_keys(folder: str) -> dict:
    """task -> set of design keys already in the dataset."""
    out = {}
    if not os.path.isdir(folder):
        return out
    import pyarrow.parquet as pq

    for name in sorted(os.listdir(folder)):
        if not (name.startswith("part-") and name.endswith(".parquet")):
            continue
        try:
            t = pq.read_table(os.path.join(folder, name), columns=["task", "design"])
        except Exception:  # a foreign or damaged file: its rows are recomputed
            continue
        for task, design in zip(t.column("task").to_pylist(), t.column("design").to_pylist()):
            out.setdefault(task, set()).add(design)
    return out


def _write_part(folder, study: Study, task: Task, dkeys, sea, result) -> int:
    import pyarrow as pa
    import pyarrow.parquet as pq

    K, M, D = sea
    rows = np.arange(len(dkeys)) if task.missing is None else task.missing
    n, L = len(rows), study.n_actuators
    cols = {
        "task": pa.array([task.key] * n, pa.string()),
        "design": pa.array([dkeys[s] for s in rows], pa.string()),
        "motion": pa.array([study.motions[task.motion].name] * n, pa.string()),
    }
    gv = study.geometry_grid()[task.geometry]
    for v, x in zip(study.geometry_variables, gv):
        cols[v.name] = pa.array(np.full(n, x))
    grid = study.sea_grid()
    for j, v in enumerate(study.sea_variables):
        cols[v.name] = pa.array(grid[rows, j])
    for p, arr in zip(SEA_PARAMETERS, (K, M, D)):
        for i in range(L):
            cols[f"{p}_{i + 1}"] = pa.array(arr[rows, i])
    for m in METRICS:
        for i in range(L):
            cols[f"{m}_{i + 1}"] = pa.array(np.asarray(result["metrics"][m])[:, i])
    cols["samples"] = pa.array(np.full(n, result["samples"], dtype=np.int64))
    cols["worst_condition"] = pa.array(np.full(n, result["worst_condition"]))
    cols["error"] = pa.array([result["error"]] * n, pa.string())
    table = pa.table(cols)
    os.makedirs(folder, exist_ok=True)
    name = f"part-{task.key[:16]}-{uuid.uuid4().hex[:8]}.parquet"
    with atomic_writer(os.path.join(folder, name), "wb") as f:  # a part is whole or absent
        pq.write_table(table, f)
    return n


class _Progress:
    """tasks done / total and an ETA on a terminal (stderr), one line redrawn."""

    def __init__(self, total, enabled):
        self.total, self.done, self.enabled = total, 0, enabled and total > 0
        self.start = time.perf_counter()
        self.last = 0.0

    def step(self, force=False):
        self.done += 1
        now = time.perf_counter()
        if not self.enabled or (now - self.last < 0.2 and self.done < self.total and not force):
            return
        self.last = now
        elapsed = now - self.start
        eta = elapsed / self.done * (self.total - self.done)
        bar = "#" * int(30 * self.done / self.total)
        sys.stderr.write(f"\rdesign [{bar:<30}] {self.done}/{self.total} tasks, {elapsed:5.1f} s, ETA {eta:5.1f} s ")
        sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


class LazyClient:
    """The Dask client of a run, started on first use (a rerun with nothing to compute starts no
    cluster); close() stops what it started."""

    def __init__(self, scheduler=None, workers=None):
        self.scheduler, self.workers = scheduler, workers
        self.client = self.cluster = None

    def __call__(self):
        if self.client is None:
            self.client, self.cluster = _client(self.scheduler, self.workers)
        return self.client

    def n_workers(self):
        if self.client is None:
            return 0
        if self.cluster is not None:
            return len(self.cluster.workers)
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    def close(self):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        self.client = self.cluster = None


def _client(scheduler, workers):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise DesignError("seapkm design needs Dask: pip install 'seapkm[design]' "
                          "(dask[distributed] and pyarrow)") from None
    if scheduler:
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT), None
        except (OSError, TimeoutError, ValueError) as e:
            raise DesignError(f"--scheduler {scheduler}: cannot connect ({type(e).__name__}: "
                              f"{str(e).splitlines()[0] if str(e) else 'no answer'})") from None
    n = workers or os.cpu_count() or 1
    # the worker processes ignore Ctrl-C (a terminal sends SIGINT to the whole process group):
    # the client stops them when it is interrupted, without a traceback from every worker
    import signal
    import threading

    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        # workers log only CRITICAL: a task's failure reaches the client as its exception, and at
        # ERROR a worker whose scheduler stops under Ctrl-C prints a heartbeat traceback
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                               silence_logs=logging.CRITICAL)
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def run_tasks(study: Study, out: str, scheduler: str | None = None, workers: int | None = None,
              progress: bool | None = None, client: LazyClient | None = None) -> EngineStats:
    """Run the study's missing tasks on Dask and stream their rows to OUT/results/.

    client: a LazyClient to use (and leave open) instead of one made and closed here."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        raise DesignError("seapkm design needs pyarrow: pip install 'seapkm[design]'") from None
    stats = EngineStats()
    start = time.perf_counter()
    todo, tasks_all, dkeys, sea = plan_tasks(study, out)
    stats.tasks_total, stats.tasks_skipped = len(tasks_all), len(tasks_all) - len(todo)
    folder = results_folder(out)
    os.makedirs(folder, exist_ok=True)
    if not todo:
        stats.seconds = time.perf_counter() - start
        return stats
    show = sys.stderr.isatty() if progress is None else progress
    own = client is None
    lazy = LazyClient(scheduler, workers) if own else client
    failures = []
    try:
        from dask.distributed import as_completed

        client = lazy()
        stats.scheduler = client.scheduler.address if lazy.cluster is None else "LocalCluster"
        stats.workers = lazy.n_workers()
        K, M, D = sea
        if 3 * K.nbytes > 2_000_000:
            # a large SEA grid goes to every worker once (a replica per worker: losing a worker
            # loses no data); tasks carry the rows they need
            K_f, M_f, D_f = client.scatter([K, M, D], broadcast=True)
        else:
            K_f, M_f, D_f = K, M, D
        futures = {}
        for t in todo:
            motion = study.motions[t.motion]
            fut = client.submit(solve_task, t.spec, motion.trajectory, study.solver, K_f, M_f, D_f, t.missing,
                                key=f"design-{t.key}-{uuid.uuid4().hex[:6]}", pure=False)
            futures[fut] = t
        bar = _Progress(len(todo), show)
        for fut in as_completed(futures):
            t = futures[fut]
            try:
                result = fut.result()
            except Exception as e:  # a crashed task, or a task that killed its workers (KilledWorker)
                failures.append(f"motion {study.motions[t.motion].name}: {type(e).__name__}: "
                                f"{str(e).splitlines()[0] if str(e) else ''}")
                bar.step()
                continue
            stats.rows_written += _write_part(folder, study, t, dkeys, sea, result)
            stats.tasks_run += 1
            fut.release()
            bar.step()
        bar.close()
    finally:
        if own:
            lazy.close()
    stats.seconds = time.perf_counter() - start
    if failures:
        raise DesignError(f"{len(failures)} of {len(todo)} tasks failed (their rows are missing; rerun to retry): "
                          f"{failures[0]}")
    return stats


def read_dataset(out: str, columns=None) -> dict:
    """Every row of OUT/results/ as numpy arrays (strings as object arrays), sorted by
    (task, design), one row per key."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = results_folder(out)
    tables = []
    if os.path.isdir(folder):
        for name in sorted(os.listdir(folder)):
            if name.startswith("part-") and name.endswith(".parquet"):
                t = pq.read_table(os.path.join(folder, name))
                tables.append(t if columns is None else t.select([c for c in columns if c in t.column_names]))
    if not tables:
        return {}
    table = pa.concat_tables(tables, promote_options="default")
    data = {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}
    key = np.char.add(data["task"].astype(str), data["design"].astype(str))
    _, first = np.unique(key, return_index=True)  # sorted by key, first occurrence of each
    return {k: v[first] for k, v in data.items()}
