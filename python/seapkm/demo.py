"""`seapkm demo`: the Recupera-Reha torso example end to end.

Solves examples/models/recupera_torso.yaml along examples/trajectories/torso_rehab.yaml and writes
results.csv, model.yaml, the PNG plots and report.html into the output folder, then prints the
summary table and the folder. The example files are found in the current folder or any parent of
it, or in a parent of this package (the repository's .venv), or under $SEAPKM_EXAMPLES.
"""

from __future__ import annotations

import os
import shutil
import time

__all__ = ["run_demo", "find_examples"]

MODEL = os.path.join("models", "recupera_torso.yaml")
TRAJECTORY = os.path.join("trajectories", "torso_rehab.yaml")


def _parents(path):
    path = os.path.abspath(path)
    while True:
        yield path
        parent = os.path.dirname(path)
        if parent == path:
            return
        path = parent


def find_examples() -> str | None:
    """The examples/ folder holding the torso model and trajectory, or None."""
    candidates = []
    if os.environ.get("SEAPKM_EXAMPLES"):
        candidates.append(os.environ["SEAPKM_EXAMPLES"])
    candidates += [os.path.join(p, "examples") for p in _parents(os.getcwd())]
    candidates += [os.path.join(p, "examples") for p in _parents(os.path.dirname(__file__))]
    for c in candidates:
        if os.path.isfile(os.path.join(c, MODEL)) and os.path.isfile(os.path.join(c, TRAJECTORY)):
            return c
    return None


def run_demo(out_dir: str) -> int:
    from seapkm.cli import EXIT_INPUT, EXIT_OK, EXIT_OUTPUT, UserError, _prepare_out_dir, print_summary
    from seapkm.cli import solve_with_progress
    from seapkm.pkm import load_model
    from seapkm.report import read_results, write_report
    from seapkm.solve import SolverOptions
    from seapkm.trajectory import load_trajectory

    examples = find_examples()
    if examples is None:
        raise UserError("cannot find examples/models/recupera_torso.yaml: run 'seapkm demo' inside the seapkm "
                        "repository (or set SEAPKM_EXAMPLES to its examples/ folder)", EXIT_INPUT)
    model_path = os.path.join(examples, MODEL)
    traj_path = os.path.join(examples, TRAJECTORY)
    model = load_model(model_path)
    traj = load_trajectory(traj_path)
    print(f"model      {os.path.relpath(model_path)}")
    print(f"trajectory {os.path.relpath(traj_path)}: {traj.kind}, {traj.duration:g} s at {traj.rate:g} Hz")
    print(model.summary())

    out = _prepare_out_dir(out_dir)
    start = time.perf_counter()
    results = solve_with_progress(model, traj, SolverOptions())
    csv_path = os.path.join(out, "results.csv")
    try:
        results.to_csv(csv_path)
        # the model file as it was solved, so that `seapkm report DIR` finds it
        tmp = os.path.join(out, ".model.yaml.tmp")
        shutil.copyfile(model_path, tmp)
        os.replace(tmp, os.path.join(out, "model.yaml"))
        print("writing the plots and report.html ...", flush=True)
        table = read_results(csv_path, model)
        table.seconds_per_sample = results.seconds_per_sample
        paths = write_report(out, table, model, note=f"{os.path.basename(traj_path)}")
    except OSError as e:
        raise UserError(f"{out}: cannot write the results ({e.strerror})", EXIT_OUTPUT) from None
    elapsed = time.perf_counter() - start

    print(f"\nsolved {len(results.t)} samples; results, plots and report in {elapsed:.1f} s")
    print_summary(results)
    print("\nwrote:")
    for p in [csv_path, os.path.join(out, "model.yaml")] + paths:
        print(f"  {p}")
    print(f"\noutput folder: {os.path.abspath(out)}")
    print(f"open {os.path.abspath(os.path.join(out, 'report.html'))} in a browser to see the platform move")
    return EXIT_OK
