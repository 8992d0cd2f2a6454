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


# the demo's controller comparison (docs/simulation.md, "The demo's controller comparison"): the
# feedback laws against a 5 % mass error and an initial offset, with and without sensor noise (the
# values of tests/python/test_planar_control.py, seeded); the feed-forward laws on the exact model
# (open loop, so a longer run only shows them drifting off) and the rigid one also under the errors.
# Seconds per example: the planar 3-RRR 3 s (the horizon of its tests), the others 1.5 s.
COMPARISON_SECONDS = {"planar-3rrr": 3.0}
DEFAULT_COMPARISON_SECONDS = 1.5
COMPARISON_RATE = 200.0  # output samples per second of the runs (the control rate is 1 kHz)
MASS_SCALE = 1.05
OFFSET = (0.002, -0.001, 0.001, 0.01, -0.01, 0.005)
NOISE = 2e-6  # m and rad, on the task coordinates (the link side)
MOTOR_NOISE = 1e-5  # m or rad, on the motor coordinates
NOISE_SEED = 11
POLE = 30.0  # the flatness law's poles (1/s) and the PD law's bandwidth (rad/s), their defaults


def comparison_runs(model, traj, seconds: float = DEFAULT_COMPARISON_SECONDS):
    """The runs of the controller comparison: (runs label -> Simulation, styles label -> (colour,
    dashed)); labels "law (conditions)"."""
    from seapkm.controllers import Reference, make_controller
    from seapkm.hardware import HardwareController
    from seapkm.simulate import scaled_model, simulate

    plant = scaled_model(model, MASS_SCALE)
    offset = [OFFSET["xyzabc".index(n)] for n in model.task]
    kw = dict(duration=seconds, rate=COMPARISON_RATE)
    errors = dict(plant_model=plant, offset=offset, **kw)

    def noisy(law, **gains):
        hw = HardwareController(make_controller(law, Reference(model, traj), **gains), noise=NOISE,
                                motor_noise=MOTOR_NOISE, seed=NOISE_SEED)
        return simulate(model, traj, hw, hold=True, **errors)

    flat, pd = {"pole": POLE}, {"bandwidth": POLE}
    mass = f"{100 * (MASS_SCALE - 1):g} % mass error"
    # label -> (run, colour, dashed): a law's runs in its colour, lighter or dashed with more errors
    runs = {
        "sea-feedforward (exact model)": (simulate(model, traj, "sea-feedforward", **kw), "#444444", False),
        "rigid-feedforward (exact model)": (simulate(model, traj, "rigid-feedforward", **kw), "#d1495b", False),
        f"rigid-feedforward ({mass}, offset)": (simulate(model, traj, "rigid-feedforward", **errors), "#d1495b", True),
        "flatness (exact model, offset)": (simulate(model, traj, "flatness", offset=offset, gains=flat, **kw),
                                           "#7fb8ec", False),
        f"flatness ({mass}, offset)": (simulate(model, traj, "flatness", gains=flat, **errors), "#0b6bcb", False),
        f"flatness ({mass}, offset, noise)": (noisy("flatness", **flat), "#0b6bcb", True),
        f"pd ({mass}, offset)": (simulate(model, traj, "pd", gains=pd, **errors), "#2a9d8f", False),
        f"pd ({mass}, offset, noise)": (noisy("pd", **pd), "#2a9d8f", True),
    }
    return {k: v[0] for k, v in runs.items()}, {k: (v[1], v[2]) for k, v in runs.items()}


def controller_comparison(model, traj, png_path: str, example: str = "torso"):
    """Simulate the controllers (:func:`comparison_runs`), plot their tracking errors (png_path)
    and print their figures; returns the report card (seapkm.report.tracking_card: interactive
    plots and the table of peak, late error, decay rate and peak motor force per run)."""
    from seapkm.report import LATE_FRACTION, run_metrics, tracking_card
    from seapkm.simulate import plot_tracking

    seconds = COMPARISON_SECONDS.get(example, DEFAULT_COMPARISON_SECONDS)
    runs, styles = comparison_runs(model, traj, seconds)
    plot_tracking(runs, png_path, title=f"platform tracking error, {seconds:g} s")
    late = f"last {100 * LATE_FRACTION:g} %"
    for label, sim in runs.items():
        m = run_metrics(sim, model.actuated_types)
        rate = m["decay"]["rate"]
        lost = f", lost at {m['lost_at']:.3g} s" if m["lost_at"] is not None else ""
        print(f"  {label:<42} position error peak {m['peak_pos']:.3g} m, {late} {m['late_pos']:.3g} m"
              + (f", decay {rate:.3g} 1/s" if rate == rate else "")
              + ", peak |tau| " + ", ".join(f"{v:.3g}" for v in m["peak_tau"].values()) + lost)
    mass = f"{100 * (MASS_SCALE - 1):g} %"
    caption = (f"Closed-loop simulation of the SEA-driven platform (seapkm simulate, C++ RK4 at 1 kHz), {seconds:g} s. "
               "Feed-forward on the exact model from the exact start: the SEA feed-forward tracks to integrator "
               "tolerance, the rigid feed-forward (springs ignored) oscillates off the track, and with the errors "
               f"below it is lost sooner. Feedback (flatness with poles at −{POLE:g} 1/s and integral action, PD at "
               f"{POLE:g} rad/s): the plant's masses {mass} above the controllers' model, an initial offset, and "
               f"(dashed) seeded sensor noise of {NOISE * 1e6:g} µm or µrad on the task coordinates and "
               f"{MOTOR_NOISE * 1e6:g} µm or µrad on the motors. Peak and late error: the largest position error "
               f"|r − r_d| over the run and over its {late}; late angle error: the same for the orientation. "
               "Decay rate σ: the pole at which the flatness law's designed error response, (s + σ)^5 from the "
               "same offset, falls as this run's error envelope does, fitted while the envelope falls from the "
               "integral action's overshoot to twice the late error (on the exact model: the designed λ); "
               "— where the late error is too close to the start to fit a fall. Peak |τ|: the largest motor "
               f"force at the {COMPARISON_RATE:g} Hz output samples.")
    return tracking_card(runs, "Controllers: tracking error", caption, model=model, styles=styles,
                         designed_rate=POLE)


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
        results.seconds_per_sample_end_to_end = (time.perf_counter() - start) / max(len(results.t), 1)
        # the model file as it was solved, so that `seapkm report DIR` finds it
        with open(model_path, "rb") as f:
            atomic_write_bytes(os.path.join(out, "model.yaml"), f.read())
        write_manifest(out, ["results.csv", "model.yaml"])
        cards, extra_paths = [], []
        if compare_controllers:
            print("simulating the SEA-driven platform under the controllers ...", flush=True)
            png = os.path.join(out, "tracking.png")
            cards.append(controller_comparison(model, traj, png, example))
            extra_paths.append(png)
        print("writing the plots and report.html ...", flush=True)
        table = read_results(csv_path, model)
        table.seconds_per_sample = results.seconds_per_sample
        table.seconds_per_sample_end_to_end = results.seconds_per_sample_end_to_end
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
