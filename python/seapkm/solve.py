"""Solve a PKM along a trajectory: u, du, d2u, limb IK to fourth order and the SEA feed-forward.

All samples are computed in C++ in one call (Solver.solve_task_batch); Python only shapes arrays.
"""

from __future__ import annotations

import collections
import functools
import hashlib
import os
import threading
import time

import numpy as np

from seapkm import _core
from seapkm.io_utils import atomic_write_text, atomic_writer
from seapkm.pkm import Pkm
from seapkm.trajectory import Trajectory

__all__ = ["Solver", "Results", "ResultsSummary", "SolveError", "solve", "solve_to_csv", "solve_to_parquet",
           "solve_to_file", "read_results_columns", "SolverOptions"]


class SolveError(ValueError):
    """A sample could not be solved (unreachable, limit, singular, non-finite); names the time."""

    def __init__(self, message, index=None, time=None):
        super().__init__(message)
        self.index = index
        self.time = time


def SolverOptions(max_condition: float = 1e8, newton_max_iterations: int = 50, newton_tolerance: float = 1e-12,
                  check_joint_limits: bool = True, consistency_tolerance: float = 1e-8):
    """Options of the C++ solver: condition-number threshold (limb Jacobians and actuator matrix)
    above which a sample fails, Newton settings, joint/stroke limit checks, and the relative
    tolerance on the residual of a limb's rate equations (limbs of fewer than 6 joints)."""
    o = _core.PkmOptions()
    for name, value, ok, what in (
            ("max_condition", max_condition, lambda v: v >= 1, "a number >= 1 (or inf)"),
            ("newton_tolerance", newton_tolerance, lambda v: 0 < v < 1e-3, "in (0, 1e-3)"),
            ("consistency_tolerance", consistency_tolerance, lambda v: 0 < v < 1, "in (0, 1)")):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) or np.isnan(value) \
                or not ok(float(value)):
            raise ValueError(f"{name}: expected {what}, got {value!r}")
    if isinstance(newton_max_iterations, bool) or not isinstance(newton_max_iterations, (int, np.integer)) \
            or not 1 <= newton_max_iterations <= 10000:
        raise ValueError(f"newton_max_iterations: expected an integer in 1..10000, got {newton_max_iterations!r}")
    o.consistency_tolerance = float(consistency_tolerance)
    o.max_condition = float(max_condition)
    o.newton_max_iterations = int(newton_max_iterations)
    o.newton_tolerance = float(newton_tolerance)
    o.check_joint_limits = bool(check_joint_limits)
    return o


# batch keys with shape (N, n_a)
ACTUATOR_FIELDS = ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau", "deflection")
JOINT_FIELDS = ("q", "dq", "d2q", "d3q", "d4q")


class Results:
    """Named arrays over the samples of a solved trajectory.

    Attributes: ``t`` (N,), ``x`` (N, 5, delta) task coordinates and derivatives, per actuator
    (N, n_a): ``theta, dtheta, d2theta, u, du, d2u, qm, dqm, d2qm, tau, deflection``,
    ``limb_condition`` (N, L), ``actuation_condition`` (N,), per limb joint (N, L, 6): ``q .. d4q``
    (rows >= n_l of a shorter limb zero), ``platform_pose`` (N, 4, 4), ``platform_twist`` (N, 4, 6)
    = V_p, dV_p, d2V_p, d3V_p (platform frame), ``seconds_per_sample``.
    """

    def __init__(self, model: Pkm, t, x, arrays: dict, seconds_per_sample: float):
        self.model = model
        self.t = t
        self.x = x
        for key, value in arrays.items():
            setattr(self, key, value)
        self.seconds_per_sample = seconds_per_sample
        self._arrays = arrays

    def __getitem__(self, key):
        return getattr(self, key)

    def keys(self):
        return ["t", "x", *self._arrays.keys()]

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns by name (docs/formats.md)."""
        cols = {"t": self.t}
        for j, name in enumerate(self.model.task):
            cols[name] = self.x[:, 0, j]
        for i in range(self.model.n_actuators):
            n = i + 1
            for key in ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau"):
                cols[f"{key}_{n}"] = getattr(self, key)[:, i]
        for l in range(self.model.n_limbs):
            cols[f"cond_J_{l + 1}"] = self.limb_condition[:, l]
        cols["cond_A"] = self.actuation_condition
        return cols

    def to_csv(self, path: str) -> None:
        """Write results.csv whole or not at all."""
        cols = self.columns()
        data = np.column_stack(list(cols.values()))
        atomic_write_text(path, ",".join(cols.keys()) + "\n" + format_csv_rows(data))


def _exclusive(method):
    """One call at a time per Solver: a second thread gets a clear error instead of corrupting the
    shared workspace (use one Solver per thread; they may share one model)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        if not self._busy.acquire(blocking=False):
            raise RuntimeError("this Solver is in use by another thread: create one Solver per thread "
                               "(they may share one model)")
        try:
            return method(self, *args, **kwargs)
        finally:
            self._busy.release()

    return wrapper


class Solver:
    """One model, one workspace: the single-sample call for control loops and batch calls.

    One call at a time: use one Solver per thread (they may share one model); a concurrent call
    raises RuntimeError. Batch calls use several threads internally (``threads=``).
    """

    def __init__(self, model: Pkm, options=None):
        self.model = model
        self._solver = _core.Solver(model._model)
        self._busy = threading.Lock()
        if options is not None:
            self._solver.options = options

    @property
    def options(self):
        return self._solver.options

    @_exclusive
    def reset(self):
        """Forget the warm start (next IK starts from the home configuration)."""
        self._solver.reset()

    @_exclusive
    def solve_task(self, x, t=None) -> dict:
        """One sample: x (5, delta) task coordinates and derivatives -> dict of (n_a,) arrays.

        The inverse kinematics is warm-started from the previous call. ``t`` (optional) is only
        used to name the time in an error.
        """
        x = _check_task(x, self.model.task_dof, single=True)
        out = self._solver.solve_task_batch(x[None])
        if out["failed_index"] >= 0:
            when = f"t = {float(t):.6g} s: " if t is not None else ""
            raise SolveError(f"{when}{out['message']}", index=None, time=None if t is None else float(t))
        return {k: (v[0] if isinstance(v, np.ndarray) else v) for k, v in out.items()
                if k not in ("failed_index", "message")}

    @_exclusive
    def solve_task_batch(self, x, t=None, threads: int | None = None) -> dict:
        """x (N, 5, delta) -> dict of arrays; raises SolveError naming the first failing sample.

        ``threads`` (default: all cores) splits the samples into contiguous chunks, one per
        thread; each chunk starts from the warm state the single-threaded run has there, so the
        results are bitwise identical for any thread count (chunks under 256 samples are not split).
        """
        x = _check_task(x, self.model.task_dof)
        out = self._solver.solve_task_batch(x, _threads(threads))
        _raise_on_failure(out, t)
        return out

    @_exclusive
    def solve_pose_batch(self, poses, twists, t=None) -> dict:
        """poses (N, 4, 4), twists (N, 4, 6) = V_p, dV_p, d2V_p, d3V_p in the platform frame."""
        poses = np.ascontiguousarray(np.asarray(poses, dtype=float))
        twists = np.ascontiguousarray(np.asarray(twists, dtype=float))
        if poses.ndim != 3 or poses.shape[1:] != (4, 4):
            raise ValueError(f"poses: expected shape (N, 4, 4), got {poses.shape}")
        if twists.shape != (poses.shape[0], 4, 6):
            raise ValueError(f"twists: expected shape ({poses.shape[0]}, 4, 6), got {twists.shape}")
        for name, a in (("poses", poses), ("twists", twists)):
            if not np.all(np.isfinite(a)):
                i = int(np.argwhere(~np.isfinite(a))[0][0])
                raise ValueError(f"{name}: non-finite value in sample {i}")
        out = self._solver.solve_pose_batch(poses, twists)
        _raise_on_failure(out, t)
        return out

    @_exclusive
    def limb_body_poses(self) -> np.ndarray:
        """(L, 6, 4, 4) world poses of every limb body at the last solved sample."""
        return self._solver.limb_body_poses()

    @_exclusive
    def limb_forces(self) -> np.ndarray:
        """(3, L, 6): Q, dQ, d2Q of every limb at the last solved sample."""
        return self._solver.limb_wrenches()


def format_csv_rows(data, threads: int | None = None) -> str:
    """Rows of a (N, C) array as CSV lines, each number as "%.17g" writes it (in C++ by
    seapkm::format_g17, the same characters as numpy.savetxt; on all cores unless threads says)."""
    return format_csv_bytes(data, threads).decode("ascii")


def format_csv_bytes(data, threads: int | None = None) -> bytes:
    """format_csv_rows as ASCII bytes, as written to results.csv (no str in between)."""
    return _core._format_csv_rows(np.ascontiguousarray(np.asarray(data, dtype=float)),
                                  threads=0 if threads is None else _threads(threads))


def _threads(threads) -> int:
    if threads is None:
        return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads: expected a positive integer, got {threads!r}")
    return int(threads)


def _check_task(x, dof: int, single=False) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if single:
        if a.shape != (5, dof):
            raise ValueError(f"x: expected shape (5, {dof}) (x and 4 derivatives of the model's {dof} task "
                             f"coordinates), got {a.shape}")
    elif a.ndim != 3 or a.shape[1:] != (5, dof):
        raise ValueError(f"x: expected shape (N, 5, {dof}) for the model's {dof} task coordinates, got {a.shape}")
    if not np.all(np.isfinite(a)):
        idx = np.argwhere(~np.isfinite(a))[0]
        where = f"sample {int(idx[0])}" if not single else "x"
        raise ValueError(f"x: non-finite value in {where}")
    return np.ascontiguousarray(a)


def _raise_on_failure(out: dict, t) -> None:
    i = out["failed_index"]
    if i < 0:
        return
    when = f"sample {i}" + (f" (t = {float(t[i]):.6g} s)" if t is not None else "")
    raise SolveError(f"{when}: {out['message']}", index=i, time=None if t is None else float(t[i]))


def solve(model: Pkm, trajectory: Trajectory, options=None, times=None, threads: int | None = None) -> Results:
    """Solve the model along the trajectory at its output times (or the given times), on
    ``threads`` threads (default all cores; the results do not depend on it, bit for bit)."""
    try:
        trajectory.check_model(model.task)
    except ValueError as e:
        raise SolveError(str(e)) from None
    t = trajectory.times() if times is None else np.asarray(times, dtype=float)
    x = trajectory.derivatives(t)
    if not np.all(np.isfinite(x)):
        i = int(np.argwhere(~np.isfinite(x))[0][0])
        raise SolveError(f"sample {i} (t = {t[i]:.6g} s): non-finite task coordinates", index=i, time=float(t[i]))
    solver = Solver(model, options)
    start = time.perf_counter()
    out = solver.solve_task_batch(x, t, threads=threads)
    elapsed = time.perf_counter() - start
    arrays = {k: v for k, v in out.items() if k not in ("failed_index", "message")}
    return Results(model, t, x, arrays, elapsed / max(len(t), 1))


class ResultsSummary:
    """What a streamed solve (solve_to_csv) keeps instead of the samples: for every per-sample array
    of Results (theta .. tau, deflection (n_a,), limb_condition (L,), actuation_condition) the
    row-wise minimum and maximum of each chunk, stacked, so min, max and max |.| over the whole run
    are exact; t is the sample times' (first, last) only and n_samples their count. sha256 is the
    hex SHA-256 of the results.csv written (hashed while writing), None for Parquet."""

    sha256 = None

    def __init__(self, model: Pkm, n_samples: int, t_range, extrema: dict, seconds_per_sample: float):
        self.model = model
        self.n_samples = n_samples
        self.t = np.asarray(t_range, float)
        for key, value in extrema.items():
            setattr(self, key, value)
        self.seconds_per_sample = seconds_per_sample


_SUMMARY_KEYS = ACTUATOR_FIELDS + ("limb_condition", "actuation_condition")


FORMATS = ("csv", "parquet")


def require_pyarrow(what: str = "the Parquet output"):
    """pyarrow and pyarrow.parquet, or an ImportError saying how to install them."""
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        raise ImportError(f"{what} needs pyarrow, an optional dependency: pip install 'seapkm[parquet]' "
                          "(or pip install pyarrow)") from None
    return pyarrow, pyarrow.parquet


class _WriterThread:
    """One thread that runs a sink's writes in order while the next chunk is solved (the solver,
    the formatter, pyarrow and file writes release the GIL; docs/performance.md "End to end").
    At most MAX_PENDING chunks wait; a write's error surfaces at the next submit or at close."""

    MAX_PENDING = 2

    def __init__(self, name: str):
        from concurrent.futures import ThreadPoolExecutor

        self.executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix=name)
        self.pending = collections.deque()

    def submit(self, fn, *args) -> None:
        while len(self.pending) >= self.MAX_PENDING:
            self.pending.popleft().result()
        self.pending.append(self.executor.submit(fn, *args))

    def wait(self) -> None:
        """Every submitted write done (raising the first error, if any)."""
        while self.pending:
            self.pending.popleft().result()

    def shutdown(self) -> None:
        """Stop the thread (after wait, or on an error: the pending writes finish or fail first,
        so nothing writes to the file once it is closed)."""
        for fut in self.pending:
            fut.cancel()
        self.executor.shutdown(wait=True)
        self.pending.clear()


class _CsvSink:
    """results.csv: the header, then each chunk's rows as "%.17g" writes them, formatted in C++ on
    the solver's threads (_core._CsvFormatter: straight from the columns, into reused buffers).
    Writing a chunk and hashing it (the SHA-256 of the manifest, so the file is not read back)
    run on the writer thread."""

    def __init__(self, f, threads):
        self.f = f
        self.threads = 0 if threads is None else _threads(threads)
        self.header = False
        self.sha256 = hashlib.sha256()
        self.formatter = _core._CsvFormatter()
        self.writer = _WriterThread("seapkm-csv-writer")

    def _put(self, blocks) -> None:
        for b in blocks:
            self.f.write(b)
            self.sha256.update(b)

    def write(self, cols: dict) -> None:
        if not self.header:
            self.writer.submit(self._put, [(",".join(cols.keys()) + "\n").encode("utf-8")])
            self.header = True
        self.writer.submit(self._put, self.formatter.format([np.asarray(c, dtype=float) for c in cols.values()],
                                                            self.threads))

    def close(self) -> None:
        """Wait for every chunk to be written (raising the writer's error, if any)."""
        self.writer.wait()

    def shutdown(self) -> None:
        self.writer.shutdown()

    def digest(self) -> str:
        return self.sha256.hexdigest()


class _ParquetSink:
    """results.parquet: the same columns as results.csv, float64, one row group per chunk (so a
    reader, like the writer, needs one chunk in memory at a time), encoded, compressed and
    written on the writer thread (the chunk's arrays are the solver's fresh outputs, copied where
    strided, so nothing the next chunk computes can change them)."""

    def __init__(self, f):
        self.pa, self.pq = require_pyarrow()
        self.f = f
        self.parquet = None
        self.writer = _WriterThread("seapkm-parquet-writer")

    def _put(self, table) -> None:
        if self.parquet is None:
            # no dictionary encoding: float results almost never repeat, and trying costs 3/4 of
            # the write time (docs/performance.md "End to end")
            self.parquet = self.pq.ParquetWriter(self.f, table.schema, compression="zstd", use_dictionary=False)
        self.parquet.write_table(table)

    def write(self, cols: dict) -> None:
        self.writer.submit(self._put, self.pa.table({k: np.ascontiguousarray(v, dtype=np.float64)
                                                     for k, v in cols.items()}))

    def close(self) -> None:
        self.writer.wait()
        if self.parquet is not None:
            self.parquet.close()  # the footer: without it the file is unreadable
            self.parquet = None

    def shutdown(self) -> None:
        self.writer.shutdown()
        if self.parquet is not None:  # after an error: close pyarrow's writer while the (discarded)
            try:                      # file is open, not later from its finaliser
                self.parquet.close()
            except Exception:  # noqa: BLE001 - the error that stopped the run is the one to report
                pass
            self.parquet = None

    def digest(self):
        return None  # hashed from the file by write_manifest


def solve_to_csv(model: Pkm, trajectory: Trajectory, path: str, options=None, chunk: int = 20_000,
                 threads: int | None = None, progress=None) -> ResultsSummary:
    """Solve chunk by chunk and stream results.csv (columns as Results.columns) to a temporary file
    renamed to path at the end: memory stays at one chunk however long the trajectory (up to
    Trajectory.MAX_STREAMED_SAMPLES), and the file is complete or absent. progress(done, total) is
    called after each chunk. Raises SolveError naming the first failing sample (nothing written)."""
    return solve_to_file(model, trajectory, path, options, chunk, threads, progress, "csv")


def solve_to_parquet(model: Pkm, trajectory: Trajectory, path: str, options=None, chunk: int = 20_000,
                     threads: int | None = None, progress=None) -> ResultsSummary:
    """As solve_to_csv, writing results.parquet (the same columns and values, float64; needs
    pyarrow: ImportError naming the extra otherwise)."""
    return solve_to_file(model, trajectory, path, options, chunk, threads, progress, "parquet")


def solve_to_file(model: Pkm, trajectory: Trajectory, path: str, options=None, chunk: int = 20_000,
                  threads: int | None = None, progress=None, format: str = "csv") -> ResultsSummary:
    """The streamed solve of solve_to_csv / solve_to_parquet (format "csv" or "parquet")."""
    if format not in FORMATS:
        raise ValueError(f"format: expected one of {', '.join(FORMATS)}, got {format!r}")
    if format == "parquet":
        require_pyarrow()  # before any work
    try:
        trajectory.check_model(model.task)
        n = trajectory.sample_count(trajectory.MAX_STREAMED_SAMPLES)
    except ValueError as e:
        raise SolveError(str(e)) from None
    solver = Solver(model, options)
    extrema = {k: [] for k in _SUMMARY_KEYS}
    solve_seconds = 0.0
    with atomic_writer(path, "wb") as f:
        sink = _CsvSink(f, threads) if format == "csv" else _ParquetSink(f)
        try:
            for lo in range(0, n, chunk):
                hi = min(lo + chunk, n)
                t = np.arange(lo, hi) / trajectory.rate
                x = trajectory.derivatives(t)
                if not np.all(np.isfinite(x)):
                    i = lo + int(np.argwhere(~np.isfinite(x))[0][0])
                    raise SolveError(f"sample {i} (t = {i / trajectory.rate:.6g} s): non-finite task coordinates",
                                     index=i, time=i / trajectory.rate)
                start = time.perf_counter()
                try:
                    out = solver.solve_task_batch(x, t, threads=threads)
                except SolveError as e:  # name the sample of the whole run, not of the chunk
                    import re

                    i = lo + (e.index or 0)
                    raise SolveError(re.sub(r"^sample \d+", f"sample {i}", str(e)), index=i, time=e.time) from None
                solve_seconds += time.perf_counter() - start
                arrays = {k: v for k, v in out.items() if k not in ("failed_index", "message")}
                sink.write(Results(model, t, x, arrays, 0.0).columns())
                for k in _SUMMARY_KEYS:
                    # reduced along contiguous rows of the transpose: 10x faster than axis=0 over a
                    # few columns, which was a tenth of an end-to-end run
                    a = np.ascontiguousarray(np.asarray(arrays[k]).reshape(hi - lo, -1).T)
                    extrema[k] += [a.min(axis=1), a.max(axis=1)]
                if progress is not None:
                    progress(hi, n)
            sink.close()
        finally:
            sink.shutdown()  # no writer thread outlives the file
    stacked = {k: np.array(v) for k, v in extrema.items()}
    stacked["actuation_condition"] = stacked["actuation_condition"].reshape(-1)
    summary = ResultsSummary(model, n, [0.0, (n - 1) / trajectory.rate], stacked, solve_seconds / max(n, 1))
    summary.sha256 = sink.digest()  # of the bytes written (results.csv), for the manifest; None for Parquet
    return summary


def read_results_columns(path: str) -> dict[str, np.ndarray]:
    """The columns of a results.csv or results.parquet by name (float64 arrays), for readers that
    take either (seapkm report)."""
    if str(path).endswith(".parquet"):
        _, pq = require_pyarrow("reading results.parquet")
        table = pq.read_table(path)
        return {name: table.column(name).to_numpy().astype(np.float64, copy=False) for name in table.column_names}
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return {name: data[:, k] for k, name in enumerate(header)}
