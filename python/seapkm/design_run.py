"""`seapkm design STUDY [TRAJ ...] --out DIR` and :func:`design`: run a design study end to end.

Load and validate the study (seapkm.design_study), run its missing (geometry, motion) tasks on
Dask (seapkm.design_engine), aggregate the designs (seapkm.design_analysis), write
``DIR/designs.csv``, the PNGs and ``DIR/report.html`` (seapkm.design_report) and print a summary.
docs/design.md describes the study file and the outputs.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

__all__ = ["design", "DesignRun", "add_design_parser", "print_design_summary"]


class DesignRun:
    """The outcome of :func:`design`: ``study``, ``table`` (seapkm.design_analysis.DesignTable),
    ``stats`` (seapkm.design_engine.EngineStats), ``paths`` written."""

    def __init__(self, study, table, stats, paths):
        self.study, self.table, self.stats, self.paths = study, table, stats, paths

    @property
    def recommended(self):
        """The recommended design as {variable: value}, or None when no design is feasible."""
        d = self.table.recommended
        return None if d is None else self.table.design(d)


def design(study, out: str, *, motions=(), model=None, scheduler: str | None = None, workers: int | None = None,
           report: bool = True, png: bool = True, progress: bool | None = None) -> DesignRun:
    """Run a design study: ``study`` a study file path (or a seapkm.design_study.Study).

    motions: more trajectory files or folders; model: a model file replacing the study's;
    scheduler: a Dask scheduler address (default: a LocalCluster on this machine with ``workers``
    processes, default the number of cores). Results accumulate in OUT/results/ (Parquet): a
    rerun computes only what is missing.
    """
    from seapkm.design_analysis import analyse
    from seapkm.design_engine import run_tasks
    from seapkm.design_study import Study, load_study

    if not isinstance(study, Study):
        study = load_study(study, extra_motions=motions, model_path=model)
    from seapkm.design_engine import LazyClient

    os.makedirs(out, exist_ok=True)
    client = LazyClient(scheduler, workers)
    try:
        stats = run_tasks(study, out, progress=progress, client=client)
        table = analyse(study, out)
        table.closed_loop = []
        if study.closed_loop is not None:
            from seapkm.design_closed_loop import run_closed_loop

            table.closed_loop = run_closed_loop(study, out, table, client)
        stats.workers = stats.workers or client.n_workers()
    finally:
        client.close()
    paths = []
    if report:
        from seapkm.design_report import write_design_report

        paths = write_design_report(out, study, table, stats, png=png)
    else:
        from seapkm.design_report import write_designs_csv

        paths = [write_designs_csv(os.path.join(out, "designs.csv"), study, table)]
    return DesignRun(study, table, stats, paths)


def recommend_rule(study, T) -> str:
    """How the recommended design was chosen, in words."""
    if study.recommend == "margin" and T.limit_names:
        return "largest smallest margin on the Pareto front"
    name = study.recommend if study.recommend != "margin" else T.objective_names[0]
    return f"best {name}" + (" (no limits, so no margins)" if not T.limit_names else "")


def _fmt(x, unit=""):
    return f"{x:.4g}{(' ' + unit) if unit else ''}"


def print_design_summary(run: DesignRun, file=None) -> None:
    from seapkm.design_report import metric_unit

    file = file or sys.stdout
    s, T, st = run.study, run.table, run.stats
    n = len(T)
    print(f"study {s.name!r}: {n} designs x {len(s.motions)} motions; {st.tasks_run} of {st.tasks_total} solves "
          f"run ({st.tasks_skipped} already in the results) in {st.seconds:.1f} s"
          + (f" on {st.workers} worker{'s' if st.workers > 1 else ''}" if st.workers else ""), file=file)
    objectives = ", ".join(f"{o} {x}" for o, x in s.objectives)
    print(f"  feasible designs: {int(T.feasible.sum())} of {n}; Pareto front ({objectives}): "
          f"{int(T.pareto.sum())} designs", file=file)
    lim = T.limiting[~T.feasible]
    if len(lim):
        names, counts = np.unique(lim.astype(str), return_counts=True)
        order = np.argsort(-counts)
        print("  infeasible designs by limiting figure: " + ", ".join(f"{names[k]} {counts[k]}" for k in order),
              file=file)
    d = T.recommended
    if d is None:
        print("  no feasible design: relax a limit or widen the ranges (report.html shows what limits each design)",
              file=file)
        return
    print(f"  recommended design ({recommend_rule(s, T)}):", file=file)
    for name, value in T.design(d).items():
        print(f"    {name:<20} {_fmt(value)}", file=file)
    for name, (margin, value, limit, motion, act) in T.margins(d).items():
        unit = metric_unit(name, s.actuated_types[act] if act >= 0 else "prismatic")
        print(f"    {name:<20} {_fmt(value, unit):>14} of {_fmt(limit, unit):<12} margin {100 * margin:5.1f} %"
              f"  ({motion}, actuator {act + 1})", file=file)
    if not T.limit_names:  # no limits, no margins: the worst figures over the library
        from seapkm.design_study import METRICS

        for name in METRICS:
            m, a = int(T.worst_motion[name][d]), int(T.worst_actuator[name][d])
            unit = metric_unit(name, s.actuated_types[a] if a >= 0 else "prismatic")
            print(f"    {name:<20} {_fmt(T.worst[name][d], unit):>14}  ({T.motion_names[m] if m >= 0 else ''}, "
                  f"actuator {a + 1})", file=file)
    for r in getattr(T, "closed_loop", []):
        vals = ", ".join(f"{k} {_fmt(v)}" for k, v in T.design(r["design_index"]).items())
        state = "stable" if r["stable"] else ("failed: " + r["error"] if r["error"] else
                                              (f"lost at t = {r['lost_at']:.3g} s" if np.isfinite(r["lost_at"])
                                               else "above max_error"))
        print(f"  closed loop ({s.closed_loop.controller}, masses x{s.closed_loop.mass_scale:g}) {vals} on "
              f"{r['motion']}: max error {1e3 * r['max_pos_err']:.3g} mm, {1e3 * r['max_rot_err']:.3g} mrad, {state}",
              file=file)


def _cmd_design(args) -> int:
    from seapkm.cli import EXIT_FAILED, EXIT_INPUT, EXIT_OK, EXIT_OUTPUT, UserError
    from seapkm.design_engine import DesignError
    from seapkm.design_study import StudyError

    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers: expected a positive number, got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise UserError("--workers: applies to the local cluster; an existing cluster (--scheduler) has its own workers")
    try:
        run = design(args.study, args.out, motions=args.trajectories, model=args.model, scheduler=args.scheduler,
                     workers=args.workers, report=not args.no_report)
    except StudyError as e:
        raise UserError(str(e), EXIT_INPUT) from None
    except DesignError as e:
        raise UserError(str(e), EXIT_FAILED) from None
    except OSError as e:
        raise UserError(f"--out {args.out}: cannot write ({e.strerror or e})", EXIT_OUTPUT) from None
    for p in run.paths:
        print(f"wrote {p}")
    print_design_summary(run)
    return EXIT_OK


def add_design_parser(sub) -> None:
    """Register `seapkm design` on the CLI's subparsers."""
    p = sub.add_parser("design", help="SEA design study: springs and motors over a motion library, on Dask",
                       description="Evaluate every spring/motor (and geometry) design of STUDY over its motion "
                       "library: each (geometry, motion) is solved once, every SEA design follows in closed form. "
                       "Writes DIR/results/ (Parquet, resumable), DIR/designs.csv, PNGs and DIR/report.html "
                       "(docs/design.md).",
                       epilog="examples:\n"
                              "  seapkm design examples/studies/torso_springs.yaml --out out/design\n"
                              "  seapkm design STUDY --out DIR --workers 4          # local cluster, 4 processes\n"
                              "  seapkm design STUDY --out DIR --scheduler tcp://127.0.0.1:8786   # a dask scheduler\n"
                              "  seapkm design STUDY more_motions/ extra.yaml --out DIR   # more motions\n"
                              "rerun the same command after an interruption: only what is missing is computed.",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", metavar="STUDY", help="study file (YAML, docs/design.md)")
    p.add_argument("trajectories", nargs="*", metavar="TRAJ", help="more motions: trajectory files or folders")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--model", help="model file replacing the study's model")
    p.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler "
                   "(default: a local cluster on this machine)")
    p.add_argument("--workers", type=int, metavar="N", help="local cluster: worker processes (default: cores)")
    p.add_argument("--no-report", action="store_true", help="only results/ and designs.csv")
    p.set_defaults(func=_cmd_design)
