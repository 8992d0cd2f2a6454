"""`seapkm demo`: an example end to end, by default the Recupera-Reha torso.

Solves the example's model along its trajectory (the torso: examples/models/recupera_torso.yaml
along examples/trajectories/torso_rehab.yaml; `--example NAME` picks another of EXAMPLES) and
writes results.csv, model.yaml, the PNG plots and report.html into the output folder, with a
closed-loop comparison of controllers, then prints the summary table and the folder. The example files are found in the current folder or any parent of
it, or in a parent of this package (the repository's .venv), or under $SEAPKM_EXAMPLES.
"""

from __future__ import annotations

import os
import shutil
import time

__all__ = ["run_demo", "find_examples"]

MODEL = os.path.join("models", "recupera_torso.yaml")
TRAJECTORY = os.path.join("trajectories", "torso_rehab.yaml")

# name -> (model, trajectory) under examples/
EXAMPLES = {
    "torso": (MODEL, TRAJECTORY),
    "planar-3rrr": (os.path.join("models", "planar_3rrr.yaml"), os.path.join("trajectories", "planar_3rrr_figure8.yaml")),
    "five-bar": (os.path.join("models", "five_bar.yaml"), os.path.join("trajectories", "five_bar_circle.yaml")),
    "delta": (os.path.join("models", "delta_3ruu.yaml"), os.path.join("trajectories", "delta_pick.yaml")),
    "planar-4rrr": (os.path.join("models", "planar_4rrr_redundant.yaml"),
                    os.path.join("trajectories", "planar_4rrr_circle.yaml")),
}


def _parents(path):
    path = os.path.abspath(path)
    while True:
        yield path
        parent = os.path.dirname(path)
        if parent == path:
            return
        path = parent


def packaged_examples() -> str:
    """The examples folder installed with the package."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "examples")


def list_examples(folder: str) -> list[str]:
    """Relative paths of the example files (models, trajectories, URDF) under folder."""
    out = []
    for sub in ("models", "trajectories", "urdf"):
        d = os.path.join(folder, sub)
        if os.path.isdir(d):
            out += [os.path.join(sub, f) for f in sorted(os.listdir(d)) if f.endswith((".yaml", ".csv", ".urdf"))]
    return out


def copy_examples(folder: str, target: str) -> list[str]:
    """Copy the example files into target (which must not hold them already); returns the paths."""
    written = []
    for rel in list_examples(folder):
        dst = os.path.join(target, rel)
        if os.path.exists(dst):
            raise FileExistsError(dst)
    for rel in list_examples(folder):
        dst = os.path.join(target, rel)
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.copyfile(os.path.join(folder, rel), dst)
        written.append(dst)
    return written


def find_examples() -> str | None:
    """The examples/ folder holding the torso model and trajectory, or None."""
    candidates = []
    if os.environ.get("SEAPKM_EXAMPLES"):
        candidates.append(os.environ["SEAPKM_EXAMPLES"])
    candidates += [os.path.join(p, "examples") for p in _parents(os.getcwd())]
    candidates += [os.path.join(p, "examples") for p in _parents(os.path.dirname(__file__))]
    # last, the copy installed with the package (CMakeLists.txt installs examples/ into it)
    candidates.append(packaged_examples())
    for c in candidates:
        if os.path.isfile(os.path.join(c, MODEL)) and os.path.isfile(os.path.join(c, TRAJECTORY)):
            return c
    return None


# the demo's controller comparison: a short horizon (the feed-forward laws alone are open-loop
# unstable), the feedback laws against a 5 % mass error and an initial offset
COMPARISON_SECONDS = 1.5
MASS_SCALE = 1.05
OFFSET = (0.002, -0.001, 0.001, 0.01, -0.01, 0.005)


def controller_comparison(model, traj, png_path: str):
    """Simulate the four controllers and plot their tracking errors (png_path); returns the
    report card of interactive plots of the same runs (seapkm.report.tracking_card)."""
    from seapkm.report import tracking_card
    from seapkm.simulate import plot_tracking, scaled_model, simulate

    plant = scaled_model(model, MASS_SCALE)
    offset = [OFFSET["xyzabc".index(n)] for n in model.task]
    runs = {
        "sea-feedforward (exact model)": simulate(model, traj, "sea-feedforward", duration=COMPARISON_SECONDS,
                                                  rate=100),
        "rigid-feedforward (exact model)": simulate(model, traj, "rigid-feedforward", duration=COMPARISON_SECONDS,
                                                    rate=100),
        "pd (5 % mass error, offset)": simulate(model, traj, "pd", plant_model=plant, offset=offset,
                                                duration=COMPARISON_SECONDS, rate=100),
        "flatness (5 % mass error, offset)": simulate(model, traj, "flatness", plant_model=plant, offset=offset,
                                                      duration=COMPARISON_SECONDS, rate=100),
    }
    plot_tracking(runs, png_path, title=f"platform tracking error, first {COMPARISON_SECONDS:g} s")
    for label, sim in runs.items():
        # the peak includes the initial offset of the feedback runs; the last half shows what each
        # law settles to
        late = sim.pos_err[len(sim.pos_err) // 2:]
        print(f"  {label:<36} max position error {sim.pos_err.max():.3g} m (last half {late.max():.3g} m), "
              f"orientation {sim.rot_err.max():.3g} rad")
    caption = ("Closed-loop simulation of the SEA-driven platform (seapkm simulate), the first "
               f"{COMPARISON_SECONDS:g} s: the feed-forward laws alone are open-loop unstable, so a longer run "
               "only shows them drifting off. With the exact model and initial state, the SEA feed-forward tracks "
               "to integrator tolerance while the rigid feed-forward, which ignores the springs, lags and "
               "oscillates; the feedback laws recover from a 5 % mass error and an initial offset.")
    return tracking_card(runs, "Controllers: tracking error", caption, task=model.task)


def run_demo(out_dir: str, compare_controllers: bool = True, example: str = "torso") -> int:
    from seapkm.cli import EXIT_INPUT, EXIT_OK, EXIT_OUTPUT, UserError, _prepare_out_dir, print_summary
    from seapkm.cli import solve_with_progress
    from seapkm.io_utils import atomic_write_bytes, write_manifest
    from seapkm.pkm import load_model
    from seapkm.report import read_results, write_report
    from seapkm.solve import SolverOptions
    from seapkm.trajectory import load_trajectory

    examples = find_examples()
    if examples is None:
        raise UserError("cannot find the examples (examples/models/recupera_torso.yaml): they ship with the "
                        "package; set SEAPKM_EXAMPLES to an examples/ folder to use another", EXIT_INPUT)
    if example not in EXAMPLES:
        raise UserError(f"--example: unknown example {example!r} (choose from {', '.join(EXAMPLES)})", EXIT_INPUT)
    model_path = os.path.join(examples, EXAMPLES[example][0])
    traj_path = os.path.join(examples, EXAMPLES[example][1])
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
        with open(model_path, "rb") as f:
            atomic_write_bytes(os.path.join(out, "model.yaml"), f.read())
        write_manifest(out, ["results.csv", "model.yaml"])
        cards, extra_paths = [], []
        if compare_controllers:
            print("simulating the SEA-driven platform under four controllers ...", flush=True)
            png = os.path.join(out, "tracking.png")
            cards.append(controller_comparison(model, traj, png))
            extra_paths.append(png)
        print("writing the plots and report.html ...", flush=True)
        table = read_results(csv_path, model)
        table.seconds_per_sample = results.seconds_per_sample
        paths = write_report(out, table, model, note=f"{os.path.basename(traj_path)}", cards=cards)
        paths += extra_paths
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
