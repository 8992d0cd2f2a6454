"""Seed corpora of the fuzz harnesses (docs/reliability.md, "Fuzzing"), from the examples:

    python tests/fuzz/make_seeds.py OUT_DIR

writes OUT_DIR/text_model/*.txt (every example model in the C++ text format, written by
examples/cpp/export_text.py), OUT_DIR/text_samples/*.txt (12 samples of every example
trajectory, same format), OUT_DIR/model_yaml/*.yaml, OUT_DIR/trajectory_yaml/*.yaml (the example
files), OUT_DIR/samples_csv/*.csv (the first rows and columns of the example samples CSV).
"""

from __future__ import annotations

import glob
import os
import shutil
import sys
import warnings

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "examples", "cpp"))

import seapkm  # noqa: E402
from export_text import write_model_text, write_task_samples  # noqa: E402

def main(out: str) -> int:
    for d in ("text_model", "text_samples", "model_yaml", "trajectory_yaml", "samples_csv"):
        os.makedirs(os.path.join(out, d), exist_ok=True)
    for path in sorted(glob.glob(os.path.join(ROOT, "examples", "models", "*.yaml"))):
        name = os.path.splitext(os.path.basename(path))[0]
        write_model_text(seapkm.load_model(path), os.path.join(out, "text_model", name + ".txt"))
        shutil.copy(path, os.path.join(out, "model_yaml"))
    for path in sorted(glob.glob(os.path.join(ROOT, "examples", "trajectories", "*.yaml"))):
        name = os.path.splitext(os.path.basename(path))[0]
        shutil.copy(path, os.path.join(out, "trajectory_yaml"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            traj = seapkm.load_trajectory(path)
            t = np.linspace(0.0, traj.duration, 12)
            write_task_samples(t, traj.derivatives(t), os.path.join(out, "text_samples", name + ".txt"))
    for path in sorted(glob.glob(os.path.join(ROOT, "examples", "trajectories", "*.csv"))):
        with open(path, encoding="utf-8") as f:
            rows = f.read().splitlines()[:41]
        name = os.path.splitext(os.path.basename(path))[0]
        with open(os.path.join(out, "samples_csv", name + ".csv"), "w", encoding="utf-8") as f:
            f.write("\n".join(rows) + "\n")
        for keep in (2, 4):  # fewer task coordinates, fewer rows
            cut = [",".join(r.split(",")[:keep]) for r in rows[: 4 * keep + 2]]
            with open(os.path.join(out, "samples_csv", f"{name}_{keep - 1}.csv"), "w", encoding="utf-8") as f:
                f.write("\n".join(cut) + "\n")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    raise SystemExit(main(sys.argv[1]))
