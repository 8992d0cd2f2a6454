"""Where `seapkm solve`'s results.csv time goes: the stages of the streamed CSV route run one after
the other (no overlap), wall clock, summed over the chunks (docs/performance.md "End to end").

    python benchmarks/csv_stages.py MODEL TRAJECTORY [--old]

--old formats as the route did before format_g17 and the streamed formatter: np.column_stack, then
seapkm.solve.format_csv_bytes (with an older installed package that is std::to_chars; with this one
the stack and the bytes copy are still measured). The file is written to the system temporary folder and removed.
"""
import argparse
import hashlib
import importlib
import os
import tempfile
import time

import numpy as np

import seapkm
from seapkm import _core

S = importlib.import_module("seapkm.solve")

ap = argparse.ArgumentParser()
ap.add_argument("model")
ap.add_argument("trajectory")
ap.add_argument("--old", action="store_true")
args = ap.parse_args()
m = seapkm.load_model(args.model)
tr = seapkm.load_trajectory(args.trajectory)
n = tr.sample_count(tr.MAX_STREAMED_SAMPLES)
solver = S.Solver(m)
st = dict.fromkeys(["trajectory", "solve", "columns", "format", "write", "hash", "fsync"], 0.0)
h = hashlib.sha256()
fmt = None if args.old else _core._CsvFormatter()
size = 0
fd, path = tempfile.mkstemp(suffix=".csv")
try:
    with os.fdopen(fd, "wb") as f:
        for lo in range(0, n, 20000):
            hi = min(lo + 20000, n)
            c0 = time.perf_counter()
            t = np.arange(lo, hi) / tr.rate
            x = tr.derivatives(t)
            c1 = time.perf_counter()
            out = solver.solve_task_batch(x, t)
            c2 = time.perf_counter()
            arrays = {k: v for k, v in out.items() if k not in ("failed_index", "message")}
            cols = S.Results(m, t, x, arrays, 0.0).columns()
            if args.old:
                data = np.column_stack(list(cols.values()))
            c3 = time.perf_counter()
            blocks = [S.format_csv_bytes(data)] if args.old else fmt.format(list(cols.values()), 0)
            c4 = time.perf_counter()
            for b in blocks:
                f.write(b)
            c5 = time.perf_counter()
            for b in blocks:
                h.update(b)
                size += len(b)
            c6 = time.perf_counter()
            for k, a, b in (("trajectory", c0, c1), ("solve", c1, c2), ("columns", c2, c3), ("format", c3, c4),
                            ("write", c4, c5), ("hash", c5, c6)):
                st[k] += b - a
            del blocks
        c0 = time.perf_counter()
        f.flush()
        os.fsync(f.fileno())
        st["fsync"] = time.perf_counter() - c0
finally:
    os.unlink(path)
print("old" if args.old else "new", f"{size / 1e9:.3f} GB", " ".join(f"{k} {v:.2f}" for k, v in st.items()),
      f"total {sum(st.values()):.2f} s")
