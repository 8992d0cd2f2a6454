"""The `seapkm` command line: parses, validates, calls the library, writes files.

User mistakes are reported in one line on stderr without a traceback. Exit codes:
0 success, 1 the computation failed (unreachable pose, limit, singularity), 2 bad input
(usage, malformed or invalid files), 3 output could not be written, 4 an internal error (a bug:
one line asking for a report; `seapkm --debug ...` shows the traceback), 130 interrupted
(Ctrl-C), 141 the output pipe was closed (`seapkm solve ... | head`).
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap

import numpy as np

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_OUTPUT, EXIT_INTERNAL = 0, 1, 2, 3, 4
EXIT_BROKEN_PIPE = 128 + 13  # the shell's code for a command ended by SIGPIPE

EPILOG = textwrap.dedent("""\
    examples:
      seapkm demo                                   # the Recupera-Reha torso example -> out/demo/
      seapkm check examples/models/recupera_torso.yaml examples/trajectories/torso_rehab.yaml
      seapkm solve examples/models/recupera_torso.yaml examples/trajectories/torso_rehab.yaml --out out/rehab
      seapkm report out/rehab --model examples/models/recupera_torso.yaml   # plots and report.html
      seapkm report out/demo                         # a folder holding model.yaml needs no --model
      seapkm solve examples/models/planar_3rrr.yaml examples/trajectories/planar_3rrr_circle.yaml --out out/3rrr
      seapkm report out/3rrr                         # any PKM: planar, Delta, redundant (examples/models)
      seapkm solve MODEL TRAJ --out DIR --max-condition 1e4   # fail on samples near a singularity
      seapkm solve MODEL TRAJ --out DIR --format parquet      # results.parquet (pip install 'seapkm[parquet]')
      seapkm solve MODEL TRAJ --out DIR --strict              # plausibility warnings are errors (exit 1)

    files: docs/formats.md describes the model, trajectory and results formats.
    exit codes: 0 done, 1 computation failed, 2 bad input, 3 output not written, 4 internal error
    (a bug: please report it with the command line; --debug shows the traceback).
    """)


class UserError(Exception):
    """A mistake the user can fix; printed as one line."""

    def __init__(self, message, code=EXIT_INPUT):
        super().__init__(message)
        self.code = code


def _load(model_path, traj_path=None):
    from seapkm.pkm import load_model
    from seapkm.trajectory import load_trajectory

    from seapkm.trajectory import TrajectoryError

    model = load_model(model_path)
    traj = load_trajectory(traj_path) if traj_path else None
    if traj is not None:
        try:
            traj.check_model(model.task)  # one entry per task coordinate of this model
        except ValueError as e:
            raise TrajectoryError(f"{traj_path}: {e}") from None
    return model, traj


def _options(args):
    from seapkm.solve import SolverOptions

    try:
        return SolverOptions(max_condition=args.max_condition, check_joint_limits=not args.no_limits)
    except ValueError as e:
        raise UserError(f"--{str(e).replace('_', '-')}") from None


def _prepare_out_dir(path: str) -> str:
    from seapkm.io_utils import MANIFEST, clean_stale_temporaries

    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise UserError(f"--out {path}: cannot create the results folder ({e.strerror})", EXIT_OUTPUT) from None
    if not os.access(path, os.W_OK):
        raise UserError(f"--out {path}: the results folder is not writable", EXIT_OUTPUT)
    clean_stale_temporaries(path)
    try:  # the old set is no longer one once its files start being replaced
        os.unlink(os.path.join(path, MANIFEST))
    except OSError:
        pass
    return path


def _check_out_parent(path: str) -> None:
    """Fail early (exit 3) when --out's parent folder cannot be made."""
    parent = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as e:
        raise UserError(f"--out {path}: cannot create the results folder ({e.strerror})", EXIT_OUTPUT) from None
    if os.path.lexists(path) and not os.path.isdir(path):
        raise UserError(f"--out {path}: exists and is not a folder", EXIT_OUTPUT)


def solve_with_progress(model, traj, options, label="solving", quiet=False):
    """Solve in chunks so a progress bar can be shown on a terminal (one C++ call per chunk)."""
    from seapkm.solve import Results, Solver

    import time

    t = traj.times()
    x = traj.derivatives(t)
    solver = Solver(model, options)
    show = not quiet and sys.stderr.isatty() and len(t) > 2000
    chunk = max(500, len(t) // 50) if show else len(t)
    parts = []
    start = time.perf_counter()
    for lo in range(0, len(t), chunk):
        hi = min(lo + chunk, len(t))
        out = solver.solve_task_batch(x[lo:hi], t[lo:hi])
        parts.append(out)
        if show:
            frac = hi / len(t)
            bar = "#" * int(30 * frac)
            sys.stderr.write(f"\r{label} [{bar:<30}] {hi}/{len(t)} samples")
            sys.stderr.flush()
    if show:
        sys.stderr.write("\n")
    elapsed = time.perf_counter() - start
    keys = [k for k in parts[0] if k not in ("failed_index", "message")]
    arrays = {k: np.concatenate([p[k] for p in parts]) for k in keys}
    return Results(model, t, x, arrays, elapsed / max(len(t), 1))


def _print_json(obj) -> None:
    import json

    print(json.dumps(obj, indent=2, allow_nan=False))


def _num(v) -> float | None:
    v = float(v)
    return v if np.isfinite(v) else None


def _rows_json(rows) -> list:
    return [{"label": label, "value": _num(value), "unit": unit} for label, value, unit in rows]


RESULT_FILES = {"csv": "results.csv", "parquet": "results.parquet"}
# the files of a solve folder: an old folder's copies are not carried into a new one
SOLVE_OUTPUTS = ("results.csv", "results.parquet", "model.yaml", "actuators.csv")
SIMULATE_OUTPUTS = ("tracking.csv", "model.yaml", "saturation.csv")


def _output_folder(path: str, outputs=()):
    """io_utils.output_folder with its OSError as the one-line exit-3 error."""
    import contextlib

    from seapkm.io_utils import output_folder

    @contextlib.contextmanager
    def folder():
        cm = output_folder(path, outputs)
        try:
            stage = cm.__enter__()
        except OSError as e:
            raise UserError(f"--out {path}: cannot create the results folder ({e.strerror})", EXIT_OUTPUT) from None
        try:
            yield stage
        except BaseException:
            if not cm.__exit__(*sys.exc_info()):
                raise
        else:
            try:
                cm.__exit__(None, None, None)
            except OSError as e:
                raise UserError(f"--out {path}: cannot put the results folder in place ({e.strerror})",
                                EXIT_OUTPUT) from None

    return folder()


def cmd_solve(args) -> int:
    from seapkm.io_utils import write_actuator_table, write_manifest

    import time

    from seapkm.solve import solve_to_file

    start = time.perf_counter()
    model, traj = _load(args.model, args.trajectory)
    if args.format == "parquet":
        from seapkm.solve import require_pyarrow

        try:
            require_pyarrow("--format parquet")
        except ImportError as e:
            raise UserError(str(e)) from None
    options = _options(args)
    name = RESULT_FILES[args.format]
    path = os.path.join(args.out, name)
    show = not (args.quiet or args.json) and sys.stderr.isatty()

    def progress(done, total):
        if show and total > 2000:
            sys.stderr.write(f"\rsolving [{'#' * int(30 * done / total):<30}] {done}/{total} samples")
            if done == total:
                sys.stderr.write("\n")
            sys.stderr.flush()

    # the whole folder is written under a temporary name and swapped into place at the end: a kill
    # at any point leaves the old complete folder or the new one (io_utils.output_folder)
    with _output_folder(args.out, SOLVE_OUTPUTS) as out:
        try:
            # streamed: one chunk in memory at a time
            results = solve_to_file(model, traj, os.path.join(out, name), options, progress=progress,
                                    format=args.format)
            model.save(os.path.join(out, "model.yaml"))  # so that `seapkm report DIR` needs nothing else
            write_actuator_table(model, os.path.join(out, "actuators.csv"))
            # last: the files are one set; results.csv was hashed as it was written
            write_manifest(out, [name, "model.yaml", "actuators.csv"], {name: results.sha256})
        except OSError as e:
            raise UserError(f"{path}: cannot write ({e.strerror})", EXIT_OUTPUT) from None
    # end to end: reading the files, evaluating the trajectory, solving, writing every file
    end_to_end = (time.perf_counter() - start) / max(results.n_samples, 1)
    results.seconds_per_sample_end_to_end = end_to_end
    from seapkm.plausibility import model_warnings, result_warnings, trajectory_warnings

    warnings_found = model_warnings(model) + trajectory_warnings(traj) + result_warnings(model, results)
    for w in warnings_found:
        print(f"seapkm solve: warning: {w}", file=sys.stderr)
    if args.json:
        _print_json({"command": "solve", "results": path, "model": os.path.join(args.out, "model.yaml"),
                     "format": args.format,
                     "samples": results.n_samples, "seconds_per_sample": results.seconds_per_sample,
                     "seconds_per_sample_end_to_end": end_to_end, "warnings": warnings_found,
                     "task": list(model.task), "summary": _rows_json(summary_rows(results)),
                     "actuators": _actuators_json(model, results)})
    elif not args.quiet:
        print(f"wrote {path}: {results.n_samples} samples, {results.seconds_per_sample * 1e6:.1f} us per sample "
              f"in the solver (all threads), {end_to_end * 1e6:.1f} us per sample end to end (files, trajectory, "
              f"solver, {name})")
        print_summary(results)
    if warnings_found and args.strict:
        print(f"seapkm solve: error: {len(warnings_found)} plausibility warning(s) and --strict", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _actuators_json(model, results) -> list:
    """Per actuator: name, limb, joint, kind, units, theta range, limit margin and peaks."""
    from seapkm.plots import UNITS

    out = []
    for i, (l, k) in enumerate(model.actuators):
        kind = model.joint_types[l][k]
        lo, hi = model.joint_limits(l)[k]
        th = results.theta[:, i]
        out.append({"name": model.actuator_names[i], "limb": model.limb_names[l], "joint": int(k), "type": kind,
                    "units": {"position": UNITS[kind]["pos"], "force": UNITS[kind]["force"]},
                    "theta_min": _num(th.min()), "theta_max": _num(th.max()),
                    "limit_margin": _num(min(th.min() - lo, hi - th.max())),
                    "peak_u": _num(np.abs(results.u[:, i]).max()), "peak_du": _num(np.abs(results.du[:, i]).max()),
                    "peak_d2u": _num(np.abs(results.d2u[:, i]).max()),
                    "peak_tau": _num(np.abs(results.tau[:, i]).max()),
                    "peak_deflection": _num(np.abs(results.deflection[:, i]).max())})
    return out


def summary_rows(results):
    """(label, value, unit) rows of the terminal summary: units per actuator kind (prismatic N, m;
    revolute N m, rad), one row per kind for a model with both."""
    from seapkm.plots import UNITS, kind_groups

    model = getattr(results, "model", None)
    types = model.actuated_types if model is not None else getattr(results, "actuated_types", [None])
    groups = kind_groups(types)
    rows = []
    for key, label, suffix in (("u", "peak |u|", ""), ("du", "peak |du|", "/s"), ("d2u", "peak |d2u|", "/s^2"),
                               ("tau", "peak |tau|", "")):
        for kind, idx in groups:
            tag = f" ({kind} actuators)" if len(groups) > 1 else ""
            rows.append((label + tag, np.abs(getattr(results, key)[:, idx]).max(), UNITS[kind]["force"] + suffix))
    for kind, idx in groups:
        tag = f" ({kind} actuators)" if len(groups) > 1 else ""
        rows.append(("peak spring deflection |q_m - theta|" + tag, np.abs(results.deflection[:, idx]).max(),
                     UNITS[kind]["pos"]))
    rows += [
        ("worst limb condition number", results.limb_condition.max(), ""),
        ("worst actuation condition number", results.actuation_condition.max(), ""),
        ("computation time per sample, solver (wall, all threads)", results.seconds_per_sample * 1e6, "us"),
    ]
    end_to_end = getattr(results, "seconds_per_sample_end_to_end", None)
    if end_to_end is not None:
        rows.append(("computation time per sample, end to end (files, trajectory, solver, results)",
                     end_to_end * 1e6, "us"))
    return rows


def print_summary(results, file=None):
    file = file or sys.stdout
    rows = summary_rows(results)
    width = max(len(r[0]) for r in rows)
    for label, value, unit in rows:
        print(f"  {label:<{width}}  {value:12.5g} {unit}", file=file)


def cmd_check(args) -> int:
    from seapkm.solve import SolveError, solve

    model, traj = _load(args.model, args.trajectory)
    lines = [model.summary()]
    info = {"command": "check", "model": {"name": model.name, "limbs": model.limb_names,
                                          "actuators": model.actuator_names, "task": list(model.task),
                                          "redundant": bool(model.redundant), "summary": model.summary()},
            "trajectory": None}
    code = EXIT_OK
    if traj is None:
        lines.append("model OK")
    else:
        t = traj.times()
        lines.append(f"trajectory: kind {traj.kind}, {len(t)} samples over {traj.duration:g} s at {traj.rate:g} Hz")
        info["trajectory"] = {"kind": traj.kind, "samples": len(t), "duration": traj.duration, "rate": traj.rate}
        try:
            results = solve(model, traj, _options(args))
        except SolveError as e:
            lines.append(f"trajectory NOT OK: {e}")
            info["trajectory"].update(ok=False, error=str(e), time=e.time)
            code = EXIT_FAILED
        else:
            from seapkm.plausibility import model_warnings, result_warnings, trajectory_warnings

            found = model_warnings(model) + trajectory_warnings(traj) + result_warnings(model, results)
            lines += _check_lines(model, results)
            lines += [f"  warning: {w}" for w in found]
            lines.append("trajectory OK: reachable, within limits, conditioning below the threshold"
                         + (f" ({len(found)} plausibility warning(s) above)" if found else ""))
            info["trajectory"]["warnings"] = found
            info["trajectory"].update(
                ok=True, actuators=_actuators_json(model, results),
                limbs=[{"name": n, "worst_condition": _num(results.limb_condition[:, l].max())}
                       for l, n in enumerate(model.limb_names)],
                worst_actuation_condition=_num(results.actuation_condition.max()))
    if args.json:
        _print_json(info)
    elif not args.quiet:
        print("\n".join(lines))
    return code


def _check_lines(model, results) -> list[str]:
    names = model.actuator_names
    width = max(len(n) for n in names + model.limb_names)
    lines = []
    for i, (l, k) in enumerate(model.actuators):
        lo, hi = model.joint_limits(l)[k]
        th = results.theta[:, i]
        margin = min(th.min() - lo, hi - th.max())
        unit = "m" if model.joint_types[l][k] == "prismatic" else "rad"
        one = sum(1 for m, _ in model.actuators if m == l) == 1
        cond = f", worst condition number {results.limb_condition[:, l].max():.4g}" if one else ""
        lines.append(f"  {names[i]:<{width}}: actuated coordinate in [{th.min():.5g}, {th.max():.5g}] {unit}, "
                     f"limit margin {margin:.4g} {unit}{cond}")
    for l, name in enumerate(model.limb_names):
        n_act = sum(1 for m, _ in model.actuators if m == l)
        if n_act != 1:
            lines.append(f"  {name:<{width}}: {'passive limb' if n_act == 0 else f'{n_act} actuators'}, worst "
                         f"condition number {results.limb_condition[:, l].max():.4g}")
    lines.append(f"  actuation condition number: worst {results.actuation_condition.max():.4g}")
    return lines


def cmd_report(args) -> int:
    from seapkm.report import report_from_folder

    return report_from_folder(args.folder, args.model)


def cmd_examples(args) -> int:
    from seapkm.demo import copy_examples, find_examples, list_examples

    folder = find_examples()
    if folder is None:
        raise UserError("cannot find the examples (they ship with the package; SEAPKM_EXAMPLES names another "
                        "folder)", EXIT_INPUT)
    if args.action == "list":
        print(f"examples in {folder} (seapkm examples copy DIR writes them out for editing):")
        for rel in list_examples(folder):
            print(f"  {rel}")
        return EXIT_OK
    try:
        written = copy_examples(folder, args.dir)
    except FileExistsError as e:
        raise UserError(f"{e}: exists already (copy into an empty folder)", EXIT_OUTPUT) from None
    except OSError as e:
        raise UserError(f"{args.dir}: cannot write the examples ({e.strerror})", EXIT_OUTPUT) from None
    print(f"copied {len(written)} example files into {args.dir}")
    return EXIT_OK


def cmd_demo(args) -> int:
    from seapkm.demo import run_demo

    return run_demo(args.out, example=args.example)


def cmd_simulate(args) -> int:
    from seapkm.io_utils import write_manifest
    from seapkm.simulate import SimulationError, scaled_model, simulate

    model, traj = _load(args.model, args.trajectory)
    for name, value in (("--mass-scale", args.mass_scale), ("--rtol", args.rtol), ("--atol", args.atol)):
        if not np.isfinite(value) or value <= 0:
            raise UserError(f"{name}: expected a positive number, got {value:g}")
    if args.duration is not None and not (np.isfinite(args.duration) and args.duration > 0):
        raise UserError(f"--duration: expected a positive number of seconds, got {args.duration:g}")
    if args.offset is not None and (len(args.offset) != model.task_dof or not np.all(np.isfinite(args.offset))):
        raise UserError(f"--offset: expected {model.task_dof} finite numbers, one per task coordinate of the model "
                        f"[{', '.join(model.task)}] (x y z in m, a b c in rad), got {len(args.offset)}")
    gains = {}
    if args.controller == "flatness":
        gains = {"pole": args.pole, "integral": not args.no_integral}
    elif args.controller == "pd":
        gains = {"bandwidth": args.pd_bandwidth}
    from seapkm.controllers import Reference, make_controller
    from seapkm.hardware import HardwareController, perturbed_model

    one = lambda v: None if v is None else (v[0] if len(v) == 1 else v)  # noqa: E731
    try:
        plant = perturbed_model(model, args.mass_scale, one(args.stiffness_scale))
        hardware = {k: one(getattr(args, k)) for k in ("force_limit", "resolution", "motor_resolution", "noise",
                                                        "motor_noise")}
        controller, hold = args.controller, False
        if any(v is not None for v in hardware.values()):
            if args.integrator != "rk4":
                raise ValueError("--force-limit, --resolution and --noise need --integrator rk4 (a sampled law)")
            law = make_controller(args.controller, Reference(model, traj), **gains)
            controller, hold = HardwareController(law, seed=args.seed, **hardware), True
    except ValueError as e:
        raise UserError(str(e)) from None
    _check_out_parent(args.out)  # before a long simulation
    try:
        sim = simulate(model, traj, controller, plant_model=plant, duration=args.duration, offset=args.offset,
                       rtol=args.rtol, atol=args.atol, rate=args.rate, gains=gains, integrator=args.integrator,
                       hold=hold)
    except SimulationError as e:
        print(f"seapkm simulate: error: {e}", file=sys.stderr)
        return EXIT_FAILED
    except ValueError as e:  # e.g. an output rate that does not divide the control rate (rk4)
        raise UserError(str(e)) from None
    path = os.path.join(args.out, "tracking.csv")
    from seapkm.hardware import write_saturation_events

    limit = getattr(controller, "force_limit", None)
    outputs = ["tracking.csv", "model.yaml"] + (["saturation.csv"] if limit is not None else [])
    with _output_folder(args.out, SIMULATE_OUTPUTS) as out:  # swapped into place whole
        try:
            sim.to_csv(os.path.join(out, "tracking.csv"))
            model.save(os.path.join(out, "model.yaml"))  # so that `seapkm report DIR` can draw the simulation
            if limit is not None:  # every control tick at --force-limit, for the report
                write_saturation_events(os.path.join(out, "saturation.csv"), controller.saturated, limit)
            write_manifest(out, outputs)
        except OSError as e:
            raise UserError(f"{path}: cannot write ({e.strerror})", EXIT_OUTPUT) from None
    if args.json:
        _print_json({"command": "simulate", "tracking": path, "model": os.path.join(out, "model.yaml"),
                     "samples": len(sim.t), "duration": _num(sim.t[-1] - sim.t[0]), "controller": sim.controller,
                     "mass_scale": args.mass_scale, "seconds": sim.seconds, "evaluations": int(sim.nfev),
                     "lost_at": _num(sim.info["lost_at"]) if "lost_at" in sim.info else None,
                     "max_position_error": _num(sim.max_pos_err), "max_orientation_error": _num(sim.max_rot_err),
                     "final_position_error": _num(sim.pos_err[-1]),
                     "saturated_ticks": len(getattr(controller, "saturated", []) or []),
                     "final_orientation_error": _num(sim.rot_err[-1])})
        return EXIT_OK
    if args.quiet:
        return EXIT_OK
    print(f"wrote {path}: {len(sim.t)} samples over {sim.t[-1] - sim.t[0]:.6g} s, controller {sim.controller}, "
          f"plant masses x{args.mass_scale:g}; {sim.seconds:.1f} s, {sim.nfev} evaluations")
    if "lost_at" in sim.info:
        print(f"  tracking lost at t = {sim.info['lost_at']:.6g} s (position error above 0.05 m or orientation "
              f"error above 0.5 rad): the run stopped there")
    print(f"  max position error     {sim.max_pos_err:12.5g} m")
    print(f"  max orientation error  {sim.max_rot_err:12.5g} rad")
    print(f"  final position error   {sim.pos_err[-1]:12.5g} m")
    print(f"  final orientation error{sim.rot_err[-1]:12.5g} rad")
    saturated = getattr(controller, "saturated", None)
    if saturated:
        names = sorted({model.actuator_names[i] for _, idx in saturated for i in idx})
        print(f"  motor force limit hit on {len(saturated)} control ticks (first at t = {saturated[0][0]:.6g} s): "
              f"{', '.join(names)}")
    elif saturated is not None and hardware.get("force_limit") is not None:
        print("  motor force limit never hit")
    return EXIT_OK


def cmd_export_mjcf(args) -> int:
    try:
        from seapkm.mjcf import export_mjcf
    except ImportError:
        raise UserError("the MJCF export (seapkm.mjcf) is not available in this installation", EXIT_FAILED) from None
    model, _ = _load(args.model)
    try:
        export_mjcf(model, args.out, sea=args.sea)
    except OSError as e:
        raise UserError(f"{args.out}: cannot write ({e.strerror})", EXIT_OUTPUT) from None
    print(f"wrote {args.out}: MJCF of {model.name!r}{' with SEA motors and springs' if args.sea else ''}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="seapkm",
        description="Feed-forward for series elastic actuators on parallel kinematic manipulators: limb inverse "
        "kinematics to 4th order, actuator forces u, du, d2u and motor forces tau along a trajectory.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--debug", action="store_true",
                   help="on an internal error (exit 4) show the Python traceback (also accepted after COMMAND)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    def solver_flags(sp):
        sp.add_argument("--max-condition", type=float, default=1e8, metavar="C",
                        help="fail on a sample whose limb or actuator condition number exceeds C (default 1e8)")
        sp.add_argument("--no-limits", action="store_true", help="do not check joint and stroke limits")

    def output_flags(sp):
        g = sp.add_mutually_exclusive_group()
        g.add_argument("--quiet", action="store_true", help="print nothing but errors (the exit code tells)")
        g.add_argument("--json", action="store_true", help="print a machine-readable JSON summary instead of text")

    s = sub.add_parser("solve", help="solve a model along a trajectory and write results.csv",
                       description="Solve MODEL along TRAJ; write DIR/results.csv or DIR/results.parquet, "
                       "model.yaml, actuators.csv and manifest.json (docs/formats.md).",
                       epilog="example: seapkm solve examples/models/recupera_torso.yaml "
                              "examples/trajectories/torso_rehab.yaml --out out/rehab")
    s.add_argument("model")
    s.add_argument("trajectory")
    s.add_argument("--out", required=True, metavar="DIR",
                   help="the results folder: written whole under a temporary name beside it, then swapped into "
                        "place (other files in it are kept)")
    s.add_argument("--format", choices=list(RESULT_FILES), default="csv",
                   help="results.csv (default) or results.parquet (the same columns, float64; needs pyarrow: "
                        "pip install 'seapkm[parquet]'); both streamed chunk by chunk")
    s.add_argument("--strict", action="store_true",
                   help="plausibility warnings (stroke, force limit, condition above 1e4, millimetre models, "
                        "motion near the Nyquist limit, jumping samples; docs/reliability.md) are errors (exit 1)")
    solver_flags(s)
    output_flags(s)
    s.set_defaults(func=cmd_solve)

    c = sub.add_parser("check", help="validate a model (and a trajectory) and print a summary",
                       description="Validate MODEL; with TRAJ also check reachability, stroke limits and conditioning.",
                       epilog="example: seapkm check examples/models/recupera_torso.yaml "
                              "examples/trajectories/torso_rehab.yaml")
    c.add_argument("model")
    c.add_argument("trajectory", nargs="?")
    solver_flags(c)
    output_flags(c)
    c.set_defaults(func=cmd_check)

    r = sub.add_parser("report", help="plots and report.html from a results folder",
                       description="Make PNG plots and a self-contained report.html from FOLDER/results.csv (a "
                       "'seapkm solve' folder), or report.html of a 'seapkm simulate' folder (tracking.csv).",
                       epilog="example: seapkm report out/rehab --model examples/models/recupera_torso.yaml")
    r.add_argument("folder")
    r.add_argument("--model", help="model file (default: FOLDER/model.yaml when present)")
    r.set_defaults(func=cmd_report)

    d = sub.add_parser("demo", help="run the Recupera-Reha torso example end to end",
                       description="Solve the shipped torso example, write results, plots and report.html.",
                       epilog="example: seapkm demo --out out/demo")
    d.add_argument("--out", default=os.path.join("out", "demo"), metavar="DIR")
    d.add_argument("--example", default="torso", choices=["torso", "planar-3rrr", "five-bar", "delta", "planar-4rrr"],
                   help="which example: the torso hexapod (default), the planar 3-RRR on a figure-eight, the "
                        "five-bar, the Delta pick-and-place, the redundant planar 4-RRR")
    d.set_defaults(func=cmd_demo)

    e = sub.add_parser("examples", help="list the shipped example models and trajectories, or copy them out",
                       description="The example models, trajectories and URDF files installed with the package.",
                       epilog="examples: seapkm examples; seapkm examples copy my_examples")
    e.add_argument("action", nargs="?", choices=["list", "copy"], default="list")
    e.add_argument("dir", nargs="?", default="seapkm_examples", metavar="DIR",
                   help="with copy: the folder to write into (default seapkm_examples)")
    e.set_defaults(func=cmd_examples)

    from seapkm.controllers import CONTROLLERS

    sm = sub.add_parser("simulate", help="closed-loop simulation of the SEA-driven PKM along a trajectory",
                        description="Simulate MODEL's SEA-driven mechanism tracking TRAJ with a controller; write "
                        "DIR/tracking.csv (t, pos_err in m, rot_err in rad, then the state) and print the maximum "
                        "errors (docs/simulation.md).",
                        epilog="example: seapkm simulate examples/models/recupera_torso.yaml "
                               "examples/trajectories/torso_rehab.yaml --controller flatness --mass-scale 1.05 "
                               "--offset 0.002 0 0 0 0.01 0 --duration 2 --out out/sim")
    sm.add_argument("model")
    sm.add_argument("trajectory")
    sm.add_argument("--controller", default="sea-feedforward", choices=list(CONTROLLERS))
    sm.add_argument("--out", required=True, metavar="DIR")
    sm.add_argument("--duration", type=float, metavar="T", help="simulated seconds (default: the trajectory's)")
    sm.add_argument("--mass-scale", type=float, default=1.0, metavar="S",
                    help="plant masses and inertias x S (the controller keeps the nominal model)")
    sm.add_argument("--offset", type=float, nargs="+", metavar="DX",
                    help="initial platform offset, one number per task coordinate of the model in its order "
                         "(x y z in m, a b c in rad)")
    sm.add_argument("--integrator", choices=["rk4", "adaptive"], default="rk4",
                    help="rk4 (default): the C++ fixed-step RK4 at a 1 kHz control rate, controllers in C++; "
                         "adaptive: scipy's DOP853 with --rtol/--atol, the reference")
    sm.add_argument("--rtol", type=float, default=1e-8, help="adaptive: relative tolerance (default 1e-8)")
    sm.add_argument("--atol", type=float, default=1e-10, help="adaptive: absolute tolerance (default 1e-10)")
    sm.add_argument("--rate", type=float, help="output samples per second (default: the trajectory's)")
    sm.add_argument("--pole", type=float, default=30.0, help="flatness: closed-loop poles at -POLE rad/s (default 30)")
    sm.add_argument("--no-integral", action="store_true", help="flatness: without integral action")
    sm.add_argument("--pd-bandwidth", type=float, default=30.0, help="pd: motor loop bandwidth in rad/s (default 30)")
    hw = sm.add_argument_group("hardware (seapkm.hardware): the law then runs once per 1 ms tick and is held")
    hw.add_argument("--force-limit", type=float, nargs="+", metavar="F",
                    help="motor force limit |tau| (N or N m), one value or one per actuator; saturation is reported")
    hw.add_argument("--resolution", type=float, nargs="+", metavar="Q",
                    help="quantisation step of the measured task coordinates (m, rad), one or one per coordinate")
    hw.add_argument("--motor-resolution", type=float, nargs="+", metavar="Q",
                    help="quantisation step of the motor encoders, one or one per actuator")
    hw.add_argument("--noise", type=float, nargs="+", metavar="SIGMA",
                    help="standard deviation of the task-coordinate measurement noise (rates: differenced)")
    hw.add_argument("--motor-noise", type=float, nargs="+", metavar="SIGMA", help="the same for the motor encoders")
    hw.add_argument("--seed", type=int, default=0, help="of the noise (default 0)")
    hw.add_argument("--stiffness-scale", type=float, nargs="+", metavar="S",
                    help="the plant's springs: K times S, one value or one per actuator (a stiffness error)")
    output_flags(sm)
    sm.set_defaults(func=cmd_simulate)

    mj = sub.add_parser("export-mjcf", help="write an MJCF (MuJoCo) model of the mechanism",
                        description="Write an MJCF of MODEL (seapkm.mjcf); with --sea each actuator becomes a motor "
                        "joint coupled to its leg by a spring.",
                        epilog="example: seapkm export-mjcf examples/models/recupera_torso.yaml --sea --out torso.xml")
    mj.add_argument("model")
    mj.add_argument("--sea", action="store_true", help="include the series elastic actuators (motors and springs)")
    mj.add_argument("--out", required=True, metavar="FILE")
    mj.set_defaults(func=cmd_export_mjcf)

    from seapkm.urdf import register_cli as add_urdf_parsers  # import-urdf / export-urdf (seapkm.urdf)

    add_urdf_parsers(sub)
    from seapkm.design_run import add_design_parser  # `seapkm design`: SEA design studies (docs/design.md)

    add_design_parser(sub)
    for sp in sub.choices.values():  # `seapkm solve ... --debug` as well as `seapkm --debug solve ...`
        sp.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="on an internal error (exit 4) show the Python traceback")
    return p


def main(argv=None) -> int:
    from seapkm.pkm import ModelError
    from seapkm.solve import SolveError
    from seapkm.trajectory import TrajectoryError

    import warnings

    # warnings (e.g. noisy sampled trajectories) as one line each, no source line
    warnings.formatwarning = lambda message, category, *rest, **kw: f"seapkm: warning: {message}\n"
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return EXIT_INPUT
    try:
        code = args.func(args)
        sys.stdout.flush()  # inside the try: a closed pipe shows up here, not at interpreter exit
        return code
    except UserError as e:
        print(f"seapkm {args.command}: error: {e}", file=sys.stderr)
        return e.code
    except (ModelError, TrajectoryError) as e:
        print(f"seapkm {args.command}: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except SolveError as e:
        print(f"seapkm {args.command}: error: {e}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"seapkm {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`seapkm solve ... | head`): stop quietly, as a SIGPIPE would
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except Exception as e:  # noqa: BLE001 - a bug: one line (the traceback with --debug), exit 4
        if getattr(args, "debug", False):
            import traceback

            traceback.print_exc(file=sys.stderr)
        line = internal_error_line(args.command, e, sys.argv[1:] if argv is None else argv)
        if getattr(args, "debug", False):
            line = line.replace("; --debug shows the traceback", "")
        print(line, file=sys.stderr)
        return EXIT_INTERNAL


def internal_error_line(command: str, error: BaseException, argv) -> str:
    """One line for an unexpected exception: what failed (the innermost seapkm function, else the
    innermost frame), a request for a bug report with the command line, the type and message."""
    import shlex
    import traceback

    frames = traceback.extract_tb(error.__traceback__)
    ours = [f for f in frames if f"{os.sep}seapkm{os.sep}" in f.filename] or frames
    where = ""
    if ours:
        f = ours[-1]
        where = f" in {os.path.basename(f.filename)}:{f.lineno} ({f.name})"
    message = " ".join(str(error).split())  # one line whatever the message
    if len(message) > 300:
        message = message[:297] + "..."
    cmd = " ".join(shlex.quote(str(a)) for a in ["seapkm", *argv])
    return (f"seapkm {command}: internal error{where}: {type(error).__name__}"
            f"{': ' + message if message else ''} -- please report this bug with the command line ({cmd}); "
            "--debug shows the traceback")


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
