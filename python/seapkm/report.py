"""The report of a solved trajectory: PNG plots and one self-contained ``report.html``.

``report.html`` embeds its script, style and data (no network request of any kind, works offline
from a file): a 3D animation of the mechanism along the trajectory (every limb drawn as the chain
of its joint points in its identity colour, the actuator force as a ring at each actuated joint
with its colour bar; planar models seen from above), interactive time plots linked to the
animation, the summary table and the model summary. The viewer is hand-written 2D-canvas
JavaScript (python/seapkm/assets/): no WebGL (so it also draws on machines and headless browsers
without a GPU), no third-party code.

Works for any model (docs/formats.md): the results file carries the model's task coordinates and
n_a actuator groups; the joint positions of the animation are rebuilt from the model (the
results folder holds model.yaml) by the limb inverse kinematics at the task coordinates of the
file and the product of exponentials of each limb.

A ``seapkm simulate`` folder (tracking.csv and model.yaml) gets the same page for the simulated
motion: tracking errors, the plant's task coordinates against the reference, spring forces, motor
forces and motor coordinates (:func:`write_simulation_report`).

Entry points: :func:`report_from_folder` (``seapkm report``), :func:`write_report` and
:func:`write_simulation_report`.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os

import numpy as np

from seapkm.io_utils import atomic_write_text
from seapkm.pkm import TASK_NAMES, rpy_matrix

__all__ = ["ResultsTable", "read_results", "report_from_folder", "write_report", "platform_poses",
           "animation_geometry", "limb_joint_values", "limb_chains", "TrackingTable", "read_tracking",
           "write_simulation_report", "tracking_card", "decay_rate", "run_metrics",
           "late_mask", "error_envelope", "designed_response"]

_ASSETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "assets")
_PER_ACTUATOR = ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau")

# the animation plays at this frame rate at most; the time plots keep at most this many points
ANIMATION_FPS = 30.0
PLOT_POINTS = 1500
# the 3D view's joint positions come from the limb IK on at most this many rows of the file
IK_ROWS = 20000
# colour of a limb without an actuator (a passive constraining limb)
PASSIVE_COLOR = "#A3A3A3"


class ResultsTable:
    """The columns of a results.csv as arrays: ``t`` (N,), ``task`` (N, delta) the task coordinates
    named ``task_names`` (the model's, in its order); per actuator (N, n_a): theta .. tau as in the
    file, ``deflection`` = qm - theta; ``limb_condition`` (N, L); ``actuation_condition`` (N,).
    ``names``, ``limb_names`` and ``actuated_types`` come from the model when one is given (else
    actuator 1..n_a, limb 1..L and unknown joint types)."""

    def __init__(self, columns: dict, model=None, path: str = "results.csv"):
        self.path = path
        missing = [c for c in ("t",) if c not in columns]
        task_names = [n for n in TASK_NAMES if n in columns]
        if model is not None:
            missing += [n for n in model.task if n not in columns]
            task_names = list(model.task)
        elif not task_names:
            missing.append("x")
        n_a = 0
        while f"theta_{n_a + 1}" in columns:
            n_a += 1
        if n_a == 0:
            missing.append("theta_1")
        for i in range(1, n_a + 1):
            missing += [f"{k}_{i}" for k in _PER_ACTUATOR if f"{k}_{i}" not in columns]
        n_limbs = 0
        while f"cond_J_{n_limbs + 1}" in columns:
            n_limbs += 1
        if n_limbs == 0:
            missing.append("cond_J_1")
        if "cond_A" not in columns:
            missing.append("cond_A")
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(missing[:6])}"
                             f"{' ...' if len(missing) > 6 else ''} (see docs/formats.md)")
        if model is not None:
            if model.n_actuators != n_a:
                raise ValueError(f"{path}: {n_a} actuators in the file but the model {model.name!r} has "
                                 f"{model.n_actuators}")
            if model.n_limbs != n_limbs:
                raise ValueError(f"{path}: {n_limbs} limbs (cond_J_1..cond_J_{n_limbs}) in the file but the model "
                                 f"{model.name!r} has {model.n_limbs}")
            extra = [n for n in TASK_NAMES if n in columns and n not in model.task]
            if extra:
                raise ValueError(f"{path}: task coordinate column(s) {', '.join(extra)} in the file but the model "
                                 f"{model.name!r} has the task coordinates [{', '.join(model.task)}]")
        self.n_actuators = n_a
        self.n_limbs = n_limbs
        self.t = columns["t"]
        self.task_names = task_names
        self.task = np.column_stack([columns[c] for c in task_names])
        for k in _PER_ACTUATOR:
            setattr(self, k, np.column_stack([columns[f"{k}_{i}"] for i in range(1, n_a + 1)]))
        self.deflection = self.qm - self.theta
        self.limb_condition = np.column_stack([columns[f"cond_J_{i}"] for i in range(1, n_limbs + 1)])
        self.actuation_condition = columns["cond_A"]
        self.model = model
        if model is not None:
            self.names = list(model.actuator_names)
            self.limb_names = list(model.limb_names)
            self.actuated_types = list(model.actuated_types)
            self.model_name = model.name
        else:
            self.names = [f"actuator {i}" for i in range(1, n_a + 1)]
            self.limb_names = [f"limb {l}" for l in range(1, n_limbs + 1)]
            self.actuated_types = [None] * n_a
            self.model_name = "results"
        self.seconds_per_sample = float("nan")

    def leg_lengths(self, model) -> np.ndarray:
        """(N, L) distance between base and platform anchor = home length + theta (UPS legs)."""
        home = platform_poses(model, np.zeros((1, model.task_dof)))[0]
        P = model.platform_points() @ home[:3, :3].T + home[:3, 3]
        home_length = np.linalg.norm(P - model.base_points(), axis=1)
        return home_length[None, :] + self.theta


def has_leg_lengths(model) -> bool:
    """Leg length = home length + theta holds for UPS legs (prismatic actuator between the two
    spherical/universal centres), i.e. when every limb is a UPS limb with its one actuator."""
    return (model is not None and all(model.limb_is_ups) and model.n_actuators == model.n_limbs
            and [l for l, _ in model.actuators] == list(range(model.n_limbs))
            and all(k == "prismatic" for k in model.actuated_types))


def read_results(path: str, model=None) -> ResultsTable:
    """Read a results.csv (header line of column names, then one line per sample) or a
    results.parquet (the same columns; needs pyarrow)."""
    if str(path).endswith(".parquet"):
        from seapkm.solve import read_results_columns

        try:
            columns = read_results_columns(path)
        except ImportError as e:
            raise ValueError(f"{path}: {e}") from None
        except Exception as e:  # pyarrow's errors of a damaged file
            raise ValueError(f"{path}: not a results table ({type(e).__name__}: {e})") from None
        n = min((len(v) for v in columns.values()), default=0)
        if n < 2:
            raise ValueError(f"{path}: expected at least 2 samples, got {n}")
        for k, v in enumerate(columns.values()):
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{path}: non-finite value in sample {int(np.argwhere(~np.isfinite(v))[0][0])}")
        return ResultsTable(columns, model, path)
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip()
            while header.startswith("#"):  # comment lines before the header (e.g. actuator names)
                header = f.readline().strip()
            data = np.loadtxt(f, delimiter=",", ndmin=2, comments="#")
    except OSError as e:
        raise ValueError(f"{path}: cannot read the results file ({e.strerror})") from None
    except ValueError as e:
        raise ValueError(f"{path}: not a results table of numbers ({e})") from None
    names = header.split(",")
    if data.shape[0] < 2:
        raise ValueError(f"{path}: expected at least 2 samples, got {data.shape[0]}")
    if data.shape[1] != len(names):
        raise ValueError(f"{path}: {len(names)} column names but {data.shape[1]} values per line")
    if not np.all(np.isfinite(data)):
        row = int(np.argwhere(~np.isfinite(data))[0][0])
        raise ValueError(f"{path}: non-finite value in sample {row}")
    return ResultsTable({n: data[:, k] for k, n in enumerate(names)}, model, path)


def full_task(model, task) -> np.ndarray:
    """(N, 6) x, y, z, a, b, c from the model's task coordinates (N, delta); the others 0 (home)."""
    task = np.atleast_2d(np.asarray(task, float))
    if task.shape[1] == 6 and model.task_dof != 6:
        return task
    if task.shape[1] != model.task_dof:
        raise ValueError(f"task: expected {model.task_dof} columns ({', '.join(model.task)}), got {task.shape[1]}")
    out = np.zeros((len(task), 6))
    out[:, [TASK_NAMES.index(n) for n in model.task]] = task
    return out


def platform_poses(model, task) -> np.ndarray:
    """(N, 4, 4) platform poses from the task coordinates (N, delta) of the model (or all six
    x, y, z, a, b, c): position = home + (x, y, z), R = R_home Rx(a) Ry(b) Rz(c)."""
    task = full_task(model, task)
    home = model.platform_home
    out = np.tile(np.eye(4), (len(task), 1, 1))
    for n, x in enumerate(task):
        out[n, :3, :3] = home[:3, :3] @ rpy_matrix(x[3:])
        out[n, :3, 3] = home[:3, 3] + x[:3]
    return out


def limb_joint_values(model, task) -> np.ndarray:
    """(N, L, 6) joint values of every limb at the task coordinates (N, delta), by the library's
    limb inverse kinematics (warm-started along the rows, no limit or conditioning checks: the
    rows come from a solved results file). Rows >= n_l of a shorter limb are zero."""
    from seapkm.solve import Solver, SolverOptions

    task = np.atleast_2d(np.asarray(task, float))
    if task.shape[1] == 6 and model.task_dof != 6:
        task = task[:, [TASK_NAMES.index(n) for n in model.task]]
    x = np.zeros((len(task), 5, model.task_dof))
    x[:, 0] = task
    solver = Solver(model, SolverOptions(max_condition=1e300, check_joint_limits=False))
    return np.asarray(solver.solve_task_batch(x)["q"])


def _rotation(e, angle):
    """Rotation matrices (N, 3, 3) about unit axis e by the angles (N,) (Rodrigues)."""
    K = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def limb_chains(model, q, poses=None) -> list[dict]:
    """The drawing of every limb: the world positions of its joint points along the motion.

    q (N, L, 6) joint values (limb_joint_values), poses (N, 4, 4) the platform poses (for the
    limb's platform point, ``attach``). Joint k's point (its ``point``, on the axis of a revolute)
    moves with the joints before it: p_k(q) = exp(Y_1 q_1) ... exp(Y_{k-1} q_{k-1}) p_k (product of
    exponentials, docs/conventions.md), so the segment after a prismatic joint stretches with it.
    A prismatic joint without a point is drawn on the segment it stretches. Points that coincide
    all along the motion (the axes of a universal or spherical joint) are drawn once.

    Returns per limb ``{"points": (N, K, 3), "joints": [{"type", "actuator", "at", "frac"}]}``:
    joint k drawn at points[at] + frac (points[at + 1] - points[at]); actuator = its index or -1.
    """
    q = np.asarray(q, float)
    N = q.shape[0]
    act_of = {(l, k): i for i, (l, k) in enumerate(model.actuators)}
    out = []
    for l, limb in enumerate(model.spec["limbs"]):
        joints = limb["joints"]
        R = np.tile(np.eye(3), (N, 1, 1))  # accumulated exp(Y_1 q_1) ... exp(Y_k q_k)
        t = np.zeros((N, 3))
        pts, owner = [], []  # raw points (N, 3) and the joint they belong to (-1: a base anchor)
        for k, j in enumerate(joints):
            e = np.asarray(j["axis"], float)
            e = e / np.linalg.norm(e)
            if "point" in j:
                p = np.asarray(j["point"], float)
                pts.append(np.einsum("nij,j->ni", R, p) + t)
                owner.append(k)
            elif k == 0:
                # a first prismatic joint without a point: its fixed end at the next point's home position
                nxt = next((np.asarray(jj["point"], float) for jj in joints[1:] if "point" in jj),
                           np.asarray(limb.get("attach", [0, 0, 0]), float) @ model.platform_home[:3, :3].T
                           + model.platform_home[:3, 3])
                pts.append(np.tile(nxt, (N, 1)))
                owner.append(-1)
            qk = q[:, l, k]
            if j["type"] == "revolute":
                p = np.asarray(j["point"], float)
                Rk = _rotation(e, qk)
                tk = p[None] - np.einsum("nij,j->ni", Rk, p)
            else:
                Rk = np.tile(np.eye(3), (N, 1, 1))
                tk = qk[:, None] * e[None]
            t = np.einsum("nij,nj->ni", R, tk) + t
            R = R @ Rk
        # the platform point of the limb: attach (platform frame) or, after a last prismatic
        # joint without a point, the platform origin
        if "attach" in limb or "point" not in joints[-1]:
            a = np.asarray(limb.get("attach", [0, 0, 0]), float)
            if poses is None:
                Tn = np.tile(np.eye(4), (N, 1, 1))
                Tn[:, :3, :3], Tn[:, :3, 3] = R @ model.platform_home[:3, :3], R @ model.platform_home[:3, 3] + t
            else:
                Tn = poses
            pts.append(np.einsum("nij,j->ni", Tn[:, :3, :3], a) + Tn[:, :3, 3])
            owner.append(len(joints))
        # merge points that coincide along the whole motion
        keep, index_of = [], {}
        for r, p in enumerate(pts):
            if keep and np.max(np.linalg.norm(p - pts[keep[-1]], axis=1)) < 1e-9:
                index_of[r] = len(keep) - 1
            else:
                keep.append(r)
                index_of[r] = len(keep) - 1
        points = np.stack([pts[r] for r in keep], axis=1)
        drawn = []
        for k, j in enumerate(joints):
            rows = [r for r, o in enumerate(owner) if o == k]
            if j["type"] == "revolute":
                at, frac = index_of[rows[0]], 0.0
            else:
                # the segment the slide stretches: from the last point at or before the joint
                before = [r for r, o in enumerate(owner) if o <= k and o >= -1]
                at = index_of[before[-1]] if before else 0
                frac = 0.4 if at + 1 < points.shape[1] else 0.0
            drawn.append({"type": "R" if j["type"] == "revolute" else "P", "actuator": act_of.get((l, k), -1),
                          "at": int(at), "frac": frac})
        out.append({"points": points, "joints": drawn})
    return out


def animation_geometry(model, task, q=None) -> dict:
    """World coordinates for the 3D view at the task coordinates (N, delta): ``chains`` (per limb
    the points (N, K_l, 3) and joints of :func:`limb_chains`), ``base`` (L, 3) the first point of
    each limb, ``platform`` (N, L, 3) the last point of each limb, ``origin`` (N, 3) and ``axes``
    (N, 3, 3) of the platform frame (rows: the frame's x, y, z axes). q (N, L, 6): the joint
    values when known (else by the limb inverse kinematics)."""
    T = platform_poses(model, task)
    if q is None:
        q = limb_joint_values(model, task)
    chains = limb_chains(model, q, T)
    return {"chains": chains, "base": np.array([c["points"][0, 0] for c in chains]),
            "platform": np.stack([c["points"][:, -1] for c in chains], axis=1), "origin": T[:, :3, 3],
            "axes": np.transpose(T[:, :3, :3], (0, 2, 1))}


def limb_colors(model) -> list[str]:
    """Identity colour of each limb: the colour of its first actuator (so a one-actuator-per-limb
    model has one colour per limb and actuator everywhere), grey for a passive limb."""
    from seapkm.plots import actuator_color

    first = {}
    for i, (l, _) in enumerate(model.actuators):
        first.setdefault(l, i)
    return [actuator_color(first[l]) if l in first else PASSIVE_COLOR for l in range(model.n_limbs)]


def _round(a, digits=5):
    """Nested lists with `digits` significant digits (keeps the embedded JSON small)."""
    a = np.asarray(a, float)
    flat = [float(f"{v:.{digits}g}") for v in a.ravel()]
    return np.array(flat).reshape(a.shape).tolist()


def _summary_rows(table):
    from seapkm.cli import summary_rows

    rows = summary_rows(table)
    return [(label, value, unit) for label, value, unit in rows if math.isfinite(value)]


_TASK_COLORS = {"x": "#4C72B0", "y": "#DD8452", "z": "#55A868", "a": "#4C72B0", "b": "#DD8452", "c": "#55A868"}
ROTATION_NOTE = "a, b, c: rotations about the platform's x, y, z axes, R = R_home Rx(a) Ry(b) Rz(c)"


def _animation(model, t, task, u, kinds):
    """The animation data (frames at most ANIMATION_FPS per second of motion) and the limbs'
    drawing specs: joint chains by the limb IK at the task coordinates, forces u per actuator on
    one colour scale per actuator kind."""
    from seapkm.plots import UNITS

    N, n_a = len(t), u.shape[1]
    duration = float(t[-1] - t[0])
    n_frames = int(min(N, max(2, round(duration * ANIMATION_FPS) + 1)))
    fi = np.unique(np.round(np.linspace(0, N - 1, n_frames)).astype(int))
    from seapkm.solve import SolveError

    # the IK on every row (at most IK_ROWS, always the frames): the warm start follows the motion
    stride = max(1, math.ceil(N / IK_ROWS))
    rows = np.union1d(np.arange(0, N, stride), fi)
    try:
        q = limb_joint_values(model, task[rows])[np.searchsorted(rows, fi)]
    except SolveError as e:
        raise SolveError(f"3D view: cannot rebuild the joint positions of the model {model.name!r} from the task "
                         f"coordinates of the file ({e}); is it the model the file was solved with?") from None
    geo = animation_geometry(model, task[fi], q)
    force_kinds = sorted(set(kinds), key=lambda k: (k is None, str(k)))
    ranges = {}
    for k in force_kinds:
        idx = [i for i in range(n_a) if kinds[i] == k]
        ranges[str(k)] = [float(u[:, idx].min()), float(u[:, idx].max())]
    anim = {
        "t": _round(t[fi], 6),
        "chains": [_round(c["points"], 6) for c in geo["chains"]],
        "platform": _round(geo["platform"], 6), "origin": _round(geo["origin"], 6),
        "axes": _round(geo["axes"], 4), "force": _round(u[fi], 4),
        "force_kind": [str(k) for k in kinds],
        "force_units": {str(k): UNITS[k]["force"] for k in force_kinds},
        "force_ranges": ranges,
        "view": "top" if model.is_planar else "3d",
    }
    lcolors = limb_colors(model)
    limbs = [{"name": model.limb_names[l], "color": lcolors[l], "joints": c["joints"]}
             for l, c in enumerate(geo["chains"])]
    return anim, limbs


# units of the actuator parameters per joint type
PARAMETER_UNITS = {
    "prismatic": {"limit": "m", "K": "N/m", "M_m": "kg", "D_m": "N s/m"},
    "revolute": {"limit": "rad", "K": "N m/rad", "M_m": "kg m²", "D_m": "N m s/rad"},
}


def _model_actuators(model) -> dict:
    """The model's actuator parameters, each with its unit (the Model card's table)."""
    from seapkm.plots import actuator_color

    rows = []
    for i, (l, k) in enumerate(model.actuators):
        kind = model.joint_types[l][k]
        U = PARAMETER_UNITS[kind]
        lo, hi = model.joint_limits(l)[k]
        rows.append({"name": model.actuator_names[i], "color": actuator_color(i),
                     "joint": f"{model.limb_names[l]} joint {k} ({kind})",
                     "cells": [[f"{lo:.4g} … {hi:.4g}", U["limit"]], [float(f"{model.stiffness[i]:.5g}"), U["K"]],
                               [float(f"{model.motor_inertia[i]:.5g}"), U["M_m"]],
                               [float(f"{model.motor_damping[i]:.5g}"), U["D_m"]]]})
    return {"columns": ["limits", "K", "M_m", "D_m"], "rows": rows}


def _report_data(table, model, trajectory_note=""):
    from seapkm.plots import UNITS, actuator_color, kind_groups

    t = table.t
    N, n_a = len(t), table.n_actuators
    colors = [actuator_color(i) for i in range(n_a)]
    lcolors = limb_colors(model)
    types = table.actuated_types
    kinds = [k if k in UNITS else None for k in types]
    groups = kind_groups(types)

    duration = float(t[-1] - t[0])
    anim, limbs = _animation(model, t, table.task, table.u, kinds)

    # time plots: every k-th sample plus the last one
    step = max(1, math.ceil(N / PLOT_POINTS))
    pi = np.unique(np.concatenate([np.arange(0, N, step), [N - 1]]))

    def series(y, idx, scale=1.0):
        return [{"name": table.names[i], "color": colors[i], "y": _round(y[pi, i] * scale)} for i in idx]

    def per_kind(pid, title, values, unit_key, suffix=""):
        out = []
        for kind, idx in groups:
            label = f" — {kind} joints" if len(groups) > 1 else ""
            out.append({"id": pid if len(groups) == 1 else f"{pid}_{kind}", "title": title + label,
                        "unit": UNITS[kind][unit_key] + suffix, "series": series(values, idx)})
        return out

    plots = []
    if has_leg_lengths(model):
        plots.append({"id": "length", "title": "Leg length (home length + θ)", "unit": "m",
                      "series": series(table.leg_lengths(model), range(n_a))})
    plots += per_kind("theta", "Actuated coordinate θ (from home)", table.theta, "pos")
    plots += per_kind("dtheta", "Rate dθ", table.dtheta, "vel")
    plots += per_kind("u", "Actuator force u", table.u, "force")
    plots += per_kind("du", "Force rate du", table.du, "force", "/s")
    plots += per_kind("d2u", "Second derivative d2u", table.d2u, "force", "/s²")
    plots += per_kind("tau", "Motor force τ (feed-forward)", table.tau, "force")
    plots += per_kind("deflection", "Spring deflection q_m − θ", table.deflection, "pos")
    cond = []
    for l in range(table.n_limbs):
        # a limb with one actuator shares its name and colour; others get their own key
        name = next((table.names[i] for i, (m, _) in enumerate(model.actuators) if m == l), None)
        one = sum(1 for m, _ in model.actuators if m == l) == 1
        cond.append({"name": name if one else f"{model.limb_names[l]} (limb)", "color": lcolors[l],
                     "y": _round(table.limb_condition[pi, l])})
    plots.append({"id": "condition", "title": "Condition numbers (log)", "unit": "–", "log": True,
                  "series": cond + [{"name": "actuation", "color": "#222222", "dash": True,
                                     "y": _round(table.actuation_condition[pi])}]})
    trans = [j for j, n in enumerate(table.task_names) if n in "xyz"]
    rot = [j for j, n in enumerate(table.task_names) if n in "abc"]

    def task_series(cols):
        return [{"name": table.task_names[j], "color": _TASK_COLORS[table.task_names[j]],
                 "y": _round(table.task[pi, j])} for j in cols]

    if trans:
        title = "Platform translation " + ", ".join(table.task_names[j] for j in trans)
        plots.append({"id": "task_pos", "title": title, "unit": "m", "series": task_series(trans)})
    if rot:
        plots.append({"id": "task_rot", "title": "Platform rotation " + ", ".join(table.task_names[j] for j in rot),
                      "unit": "rad", "note": ROTATION_NOTE, "series": task_series(rot)})
    rows = []
    for label, value, unit in _summary_rows(table):
        label = label.replace("|q_m - theta|", "|q_m\u00a0−\u00a0θ|")  # no break inside the formula
        unit = unit.replace("^2", "²").replace("us", "µs")
        rows.append((label, value, unit))
    per_actuator = []
    for i, (l, k) in enumerate(model.actuators):
        kind = kinds[i]
        U = UNITS[kind]
        th = table.theta[:, i]
        per_actuator.append({
            "name": table.names[i], "color": colors[i],
            "joint": f"{model.limb_names[l]} joint {k} ({kind or '?'})",
            "cells": [[f"{float(th.min()):.4g} … {float(th.max()):.4g}", U["pos"]],
                      [float(f"{np.abs(table.u[:, i]).max():.4g}"), U["force"]],
                      [float(f"{np.abs(table.du[:, i]).max():.4g}"), U["force"] + "/s"],
                      [float(f"{np.abs(table.d2u[:, i]).max():.4g}"), U["force"] + "/s²"],
                      [float(f"{np.abs(table.tau[:, i]).max():.4g}"), U["force"]],
                      [float(f"{np.abs(table.deflection[:, i]).max():.4g}"), U["pos"]]],
        })
    task_desc = ", ".join(f"{n} ({'m' if n in 'xyz' else 'rad'})" for n in table.task_names)
    return {
        "title": f"{table.model_name}",
        "meta": {"model": table.model_name, "samples": N, "duration": duration,
                 "rate": (N - 1) / duration if duration > 0 else 0.0, "actuators": n_a, "limbs": table.n_limbs,
                 "task": table.task_names, "task_note": f"task coordinates {task_desc}"
                 + (f"; {ROTATION_NOTE}" if rot else ""),
                 "generated": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"), "note": trajectory_note},
        "names": table.names, "colors": colors, "limbs": limbs, "anim": anim,
        "plot_t": _round(t[pi], 6), "plots": plots,
        "summary": [{"label": a, "value": float(f"{b:.5g}"), "unit": c} for a, b, c in rows],
        "per_actuator": {"columns": ["θ range", "peak |u|", "peak |du|", "peak |d2u|", "peak |τ|",
                                     "peak |q_m − θ|"], "rows": per_actuator},
        "model_summary": model.summary(), "model_actuators": _model_actuators(model),
    }


class TrackingTable:
    """The columns of a ``seapkm simulate`` tracking.csv (docs/simulation.md) as arrays: ``t``;
    ``pos_err`` (m), ``rot_err`` (rad); ``task``, ``task_rate``, ``task_ref`` (N, delta) the plant's
    task coordinates, their rates and the reference's (the model's names); per actuator (N, n_a)
    ``qm``, ``dqm``, ``tau``, ``u``."""

    def __init__(self, columns: dict, model, path: str = "tracking.csv"):
        n_a = model.n_actuators
        need = ["t", "pos_err", "rot_err", *model.task, *[f"{n}_ref" for n in model.task]]
        need += [f"{k}_{i}" for k in ("qm", "dqm", "tau", "u") for i in range(1, n_a + 1)]
        missing = [c for c in need if c not in columns]
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(missing[:6])}{' ...' if len(missing) > 6 else ''} "
                             f"for the model {model.name!r} (docs/simulation.md)")
        if f"qm_{n_a + 1}" in columns:
            raise ValueError(f"{path}: more actuators in the file than the {n_a} of the model {model.name!r}")
        self.path, self.model, self.model_name = path, model, model.name
        self.t = columns["t"]
        self.pos_err, self.rot_err = columns["pos_err"], columns["rot_err"]
        self.task_names = list(model.task)
        self.task = np.column_stack([columns[n] for n in model.task])
        self.task_ref = np.column_stack([columns[f"{n}_ref"] for n in model.task])
        for k in ("qm", "dqm", "tau", "u"):
            setattr(self, k, np.column_stack([columns[f"{k}_{i}"] for i in range(1, n_a + 1)]))
        self.n_actuators, self.n_limbs = n_a, model.n_limbs
        self.names, self.actuated_types = list(model.actuator_names), list(model.actuated_types)


def read_tracking(path: str, model) -> TrackingTable:
    """Read a tracking.csv written by ``seapkm simulate``."""
    try:
        with open(path, encoding="utf-8") as f:
            names = f.readline().strip().split(",")
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    except OSError as e:
        raise ValueError(f"{path}: cannot read the tracking file ({e.strerror})") from None
    except ValueError as e:
        raise ValueError(f"{path}: not a table of numbers ({e})") from None
    if data.shape[0] < 2:
        raise ValueError(f"{path}: expected at least 2 samples, got {data.shape[0]}")
    if data.shape[1] != len(names):
        raise ValueError(f"{path}: {len(names)} column names but {data.shape[1]} values per line")
    if not np.all(np.isfinite(data)):
        raise ValueError(f"{path}: non-finite value in sample {int(np.argwhere(~np.isfinite(data))[0][0])}")
    return TrackingTable({n: data[:, k] for k, n in enumerate(names)}, model, path)


def _simulation_data(sim, model, note="", saturation=None):
    """report.html data of a closed-loop simulation: the simulated mechanism, tracking errors,
    the plant's task coordinates against the reference, spring forces u, motor forces tau and
    motor coordinates q_m (same page as a solve report). saturation: (t, actuator, limit) arrays of
    the control ticks clipped at `--force-limit` (saturation.csv), or None."""
    from seapkm.plots import UNITS, actuator_color, kind_groups

    t, N, n_a = sim.t, len(sim.t), sim.n_actuators
    colors = [actuator_color(i) for i in range(n_a)]
    kinds = [k if k in UNITS else None for k in sim.actuated_types]
    groups = kind_groups(sim.actuated_types)
    duration = float(t[-1] - t[0])
    anim, limbs = _animation(model, t, sim.task, sim.u, kinds)
    step = max(1, math.ceil(N / PLOT_POINTS))
    pi = np.unique(np.concatenate([np.arange(0, N, step), [N - 1]]))

    def per_kind(pid, title, values, unit_key):
        out = []
        for kind, idx in groups:
            out.append({"id": pid if len(groups) == 1 else f"{pid}_{kind}",
                        "title": title + (f" — {kind} joints" if len(groups) > 1 else ""),
                        "unit": UNITS[kind][unit_key],
                        "series": [{"name": sim.names[i], "color": colors[i], "y": _round(values[pi, i])}
                                   for i in idx]})
        return out

    rot = any(n in "abc" for n in sim.task_names)  # else the orientation is fixed: no error to show
    plots = [{"id": "pos_err", "title": "Position error |r − r_d|", "unit": "m",
              "series": [{"name": "position error", "color": "#0b6bcb", "y": _round(sim.pos_err[pi])}]}]
    if rot:
        plots.append({"id": "rot_err", "title": "Orientation error (angle of R_dᵀ R)", "unit": "rad",
                      "series": [{"name": "orientation error", "color": "#b8336a", "y": _round(sim.rot_err[pi])}]})
    for j, n in enumerate(sim.task_names):
        c = _TASK_COLORS[n]
        plots.append({"id": f"task_{n}", "title": f"Task coordinate {n}: plant and reference",
                      "unit": "m" if n in "xyz" else "rad", "note": ROTATION_NOTE if n in "abc" else None,
                      "series": [{"name": n, "color": c, "y": _round(sim.task[pi, j])},
                                 {"name": f"{n} reference", "color": "#222222", "dash": True,
                                  "y": _round(sim.task_ref[pi, j])}]})
    plots += per_kind("u", "Spring force u = K (q_m − θ)", sim.u, "force")
    tau_plots = per_kind("tau", "Motor force τ (controller output)", sim.tau, "force")
    limit = getattr(model, "force_limit", None)
    limit = None if limit is None else np.asarray(limit, float)
    if limit is None and saturation is not None and len(saturation[0]):
        # the simulated hardware's limits (--force-limit), known for the actuators that hit them
        limit = np.full(n_a, np.inf)
        limit[saturation[1]] = saturation[2]
    if limit is not None:
        # the model's motor force limits (actuators.force_limit) dashed on the motor force plots
        for plot, (kind, idx) in zip(tau_plots, groups):
            for v in sorted({float(limit[i]) for i in idx if math.isfinite(limit[i])}):
                for sign in (1.0, -1.0):
                    plot["series"].append({"name": f"limit ±{v:g}", "color": "#7a1f1f", "dash": True,
                                           "y": _round(np.full(len(pi), sign * v))})
    plots += tau_plots
    plots += per_kind("qm", "Motor coordinate q_m (joint side)", sim.qm, "pos")
    plots += per_kind("dqm", "Motor rate dq_m", sim.dqm, "vel")
    for p in plots:
        if p.get("note") is None:
            p.pop("note", None)
    summary = [("max position error", float(sim.pos_err.max()), "m"),
               ("final position error", float(sim.pos_err[-1]), "m")]
    if rot:
        summary[1:1] = [("max orientation error", float(sim.rot_err.max()), "rad")]
        summary.append(("final orientation error", float(sim.rot_err[-1]), "rad"))
    for kind, idx in groups:
        tag = f" ({kind})" if len(groups) > 1 else ""
        summary += [(f"peak |u|{tag}", float(np.abs(sim.u[:, idx]).max()), UNITS[kind]["force"]),
                    (f"peak |τ|{tag}", float(np.abs(sim.tau[:, idx]).max()), UNITS[kind]["force"])]
    if saturation is not None:
        ticks = np.unique(saturation[0])
        hit = ", ".join(sim.names[i] for i in sorted(set(saturation[1].tolist())))
        summary.append(("control ticks clipped at the motor force limit (--force-limit)", float(len(ticks)),
                        f"first at t = {float(ticks[0]):.4g} s: {hit}" if len(ticks) else "never hit"))
    if limit is not None:
        # saturation: output samples with a motor force at its limit (to rounding)
        at_limit = np.any(np.abs(sim.tau) >= limit[None, :] * (1.0 - 1e-9), axis=1)
        first = f", first at t = {float(t[np.argmax(at_limit)]):.4g} s" if at_limit.any() else ""
        summary.append(("output samples at the motor force limit", float(at_limit.sum()), f"of {N}{first}"))
    rows = []
    for i, (l, k) in enumerate(model.actuators):
        U = UNITS[kinds[i]]
        rows.append({"name": sim.names[i], "color": colors[i],
                     "joint": f"{model.limb_names[l]} joint {k} ({kinds[i] or '?'})",
                     "cells": [[f"{float(sim.qm[:, i].min()):.4g} … {float(sim.qm[:, i].max()):.4g}", U["pos"]],
                               [float(f"{np.abs(sim.u[:, i]).max():.4g}"), U["force"]],
                               [float(f"{np.abs(sim.tau[:, i]).max():.4g}"), U["force"]],
                               [float(f"{np.abs(sim.dqm[:, i]).max():.4g}"), U["vel"]]]})
    task_desc = ", ".join(f"{n} ({'m' if n in 'xyz' else 'rad'})" for n in sim.task_names)
    return {
        "title": f"{model.name} · simulation",
        "meta": {"model": model.name, "samples": N, "duration": duration,
                 "rate": (N - 1) / duration if duration > 0 else 0.0, "actuators": n_a, "limbs": model.n_limbs,
                 "task": sim.task_names, "task_note": f"closed-loop simulation (seapkm simulate); task coordinates "
                 f"{task_desc}" + (f"; {ROTATION_NOTE}" if rot else ""),
                 "generated": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"), "note": note},
        "names": sim.names, "colors": colors, "limbs": limbs, "anim": anim,
        "plot_t": _round(t[pi], 6), "plots": plots,
        "summary": [{"label": a, "value": float(f"{b:.5g}"), "unit": c} for a, b, c in summary],
        "per_actuator": {"columns": ["q_m range", "peak |u|", "peak |τ|", "peak |dq_m|"], "rows": rows},
        "model_summary": model.summary(), "model_actuators": _model_actuators(model),
    }


def write_simulation_report(folder: str, sim: TrackingTable, model, note: str = "", saturation=None) -> list[str]:
    """report.html of a simulation folder (tracking.csv, and saturation.csv's events when given);
    returns the written path."""
    html_path = os.path.join(folder, "report.html")
    atomic_write_text(html_path, render_html(_simulation_data(sim, model, note, saturation)))
    return [html_path]


def _asset(name: str) -> str:
    with open(os.path.join(_ASSETS, name), encoding="utf-8") as f:
        return f.read()


def figure_section(title: str, png_path: str, caption: str = "") -> str:
    """An extra report card with a PNG embedded as a data URL (the report stays one offline file)."""
    import base64
    import html as html_lib

    with open(png_path, "rb") as f:
        encoded = base64.b64encode(f.read()).decode("ascii")
    return (f'<section class="card"><div class="card-head"><h2>{html_lib.escape(title)}</h2></div>'
            f'<img alt="{html_lib.escape(title)}" style="max-width:100%" src="data:image/png;base64,{encoded}">'
            f'<p class="hint">{html_lib.escape(caption)}</p></section>')


def render_html(data: dict, extra_sections: str = "") -> str:
    """report.html as one string: template with the style, the script and the data embedded."""
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False)
    # a "</" inside a <script> element would end it early
    payload = payload.replace("</", "<\\/")
    html = _asset("report.html")
    title = data["title"].replace("&", "&amp;").replace("<", "&lt;")
    return (html.replace("/*__STYLE__*/", _asset("report.css"))
                .replace("__TITLE__", title)
                .replace("<!--__EXTRA_SECTIONS__-->", extra_sections)
                .replace("/*__DATA__*/", payload)
                .replace("/*__SCRIPT__*/", _asset("report.js")))


# the controller comparison (docs/simulation.md, "The demo's controller comparison"): the late
# error is the maximum over the last LATE_FRACTION of a run's time; the decay rate is fitted while
# the error envelope falls to DECAY_FLOOR times the late error, over at least DECAY_MIN_FALL
LATE_FRACTION = 0.5
DECAY_FLOOR = 2.0
DECAY_MIN_FALL = 2.0


def late_mask(t) -> np.ndarray:
    """The samples of the last LATE_FRACTION of the run's time (t >= t_0 + (1 - f) (t_N - t_0))."""
    t = np.asarray(t, float)
    return t >= t[0] + (1.0 - LATE_FRACTION) * (t[-1] - t[0]) - 1e-12


def error_envelope(e) -> np.ndarray:
    """The running maximum from the right, max_{s >= t} e(s): the envelope an error stays under
    from each time on (oscillations and noise do not make it rise again)."""
    e = np.asarray(e, float)
    return np.maximum.accumulate(e[::-1])[::-1]


def designed_response(order: int = 5, integral: bool = True, s_max: float = 60.0, n: int = 6001):
    """The designed error response of the flatness law at unit pole, from a unit position offset:
    the solution of (d/ds + 1)^order w = 0 with, with integral action, w the integral of the error
    (w = 0, w' = 1, higher derivatives 0) and the error e = w'; without, w = e (e = 1, derivatives
    0). Returns (s (n,), |e(s)| (n,)) on 0 .. s_max; at a pole lambda the response is e(lambda t)."""
    from math import comb

    from scipy.linalg import expm

    A = np.zeros((order, order))
    A[:-1, 1:] = np.eye(order - 1)
    A[-1] = [-comb(order, j) for j in range(order)]  # the companion matrix of (s + 1)^order
    k = 1 if integral else 0
    s = np.linspace(0.0, s_max, n)
    step = expm(A * (s[1] - s[0]))
    x = np.zeros(order)
    x[k] = 1.0
    e = np.empty(n)
    for i in range(n):
        e[i] = x[k]
        x = step @ x
    return s, np.abs(e)


_DESIGNED = {}


def decay_rate(t, magnitude, order: int = 5, integral: bool = True, floor: float | None = None) -> dict:
    """The decay rate sigma (1/s) achieved by a tracking error, from its envelope, on the scale of
    the flatness law's designed poles (docs/simulation.md, "The demo's controller comparison").

    magnitude (N,): the error |r - r_d| at the times t. Its envelope E(t) (:func:`error_envelope`)
    is compared with the envelope H of the designed response (:func:`designed_response`: the
    closed loop (s + sigma)^order from the same offset, E(t) = E(t_0) H(sigma (t - t_0)) on the
    exact model). Every envelope value in the window, below 0.8 x H's last plateau (the integral
    action's overshoot) and above DECAY_FLOOR x floor (default floor: the error's maximum over the last
    LATE_FRACTION of the run), is mapped to the designed time s at which H has fallen as far;
    sigma is the least-squares slope of s against t. On the exact model this is the designed pole.

    Returns {"rate": sigma or nan, "samples": the window's samples, "fall": its envelope's first /
    last value, "reason": why there is no rate, else ""}: no rate with fewer than 5 samples or a
    fall of less than DECAY_MIN_FALL in the window (the late error too close to the start).
    """
    t = np.asarray(t, float)
    mag = np.asarray(magnitude, float)
    key = (int(order), bool(integral))
    if key not in _DESIGNED:
        S, h = designed_response(*key)
        H = error_envelope(h)
        plateau = np.flatnonzero(H > h * (1.0 + 1e-9))
        first = plateau[-1] + 1 if plateau.size else 0
        _DESIGNED[key] = (S[first:], H[first:])
    S, H = _DESIGNED[key]
    env = error_envelope(mag)
    start = env[0]
    if floor is None:
        floor = float(mag[late_mask(t)].max())
    out = {"rate": float("nan"), "samples": 0, "fall": 1.0, "reason": ""}
    if not start > 0:
        out["reason"] = "no error to decay"
        return out
    stop = max(DECAY_FLOOR * floor, 1e-6 * start)  # below: the integrator's rounding
    window = (env < 0.8 * H[0] * start) & (env > stop)  # clear of the plateau (sampled, its top is missed)
    n = int(window.sum())
    out["samples"] = n
    if n:
        out["fall"] = float(env[window].max() / env[window].min())
    if n < 5 or out["fall"] < DECAY_MIN_FALL:
        out["reason"] = ("the error does not fall" if floor >= start else
                         f"late error {100 * floor / start:.2g} % of the start")
        return out
    # the designed time at which H has fallen to each envelope value (H decreasing on its tail)
    s = np.interp(-np.log(env[window] / start), -np.log(H), S)
    out["rate"] = float(np.polyfit(t[window], s, 1)[0])
    return out


def run_metrics(sim, actuated_types, order: int = 5, integral: bool = True) -> dict:
    """The figures of one simulated run (a seapkm.simulate.Simulation) for the comparison table:
    peak and late (last LATE_FRACTION, see :func:`late_mask`) position and orientation error,
    the decay rate (:func:`decay_rate`), the peak motor force |tau| per actuator kind
    ({kind: value}) and the time tracking was lost (or None)."""
    from seapkm.plots import kind_groups

    late = late_mask(sim.t)
    metrics = {"peak_pos": float(sim.pos_err.max()), "peak_rot": float(sim.rot_err.max()),
               "late_pos": float(sim.pos_err[late].max()), "late_rot": float(sim.rot_err[late].max()),
               "lost_at": sim.info.get("lost_at"),
               "peak_tau": {str(kind): float(np.abs(sim.tau[:, idx]).max())
                            for kind, idx in kind_groups(actuated_types)}}
    metrics["decay"] = decay_rate(sim.t, sim.pos_err, order, integral)
    return metrics


def _decimated(n: int) -> np.ndarray:
    step = max(1, math.ceil(n / PLOT_POINTS))
    return np.unique(np.concatenate([np.arange(0, n, step), [n - 1]]))


def tracking_card(runs: dict, title: str, caption: str = "", task=None, model=None, styles=None,
                  designed_rate: float | None = None, order: int = 5) -> dict:
    """An extra report card of interactive plots comparing simulated runs (e.g. one per
    controller): position error and, when the task has rotations, orientation error, log scale,
    each run on its own times (at most PLOT_POINTS samples each). runs: label -> Simulation;
    styles: label -> (colour, dashed). With the model: also the table of :func:`run_metrics` per
    run ("table": rows of [value, unit] cells, as the per-actuator tables), the decay rates
    fitted with the given order and compared with designed_rate (1/s)."""
    from seapkm.plots import UNITS, kind_groups

    palette = ("#0b6bcb", "#d1495b", "#2a9d8f", "#7b4fa0", "#e9a23b", "#444444")
    runs = list(runs.items())
    styles = styles or {}
    t_end = max(float(sim.t[-1]) for _, sim in runs)
    t_start = min(float(sim.t[0]) for _, sim in runs)
    if task is None and model is not None:
        task = model.task
    rot = task is None or any(n in "abc" for n in task)

    def style(k, label):
        return styles.get(label, (palette[k % len(palette)], False))

    def plot(pid, ptitle, key, unit):
        series = []
        for k, (label, sim) in enumerate(runs):
            color, dash = style(k, label)
            i = _decimated(len(sim.t))
            s = {"name": label, "color": color, "t": _round(sim.t[i], 6),
                 "y": _round(np.maximum(getattr(sim, key)[i], 0.0), 4)}
            if dash:
                s["dash"] = True
            series.append(s)
        return {"id": pid, "title": ptitle, "unit": unit, "log": True, "t_range": [t_start, t_end],
                "series": series}

    plots = [plot("track_pos", "Position error |r − r_d|", "pos_err", "m")]
    if rot:
        plots.append(plot("track_rot", "Orientation error (angle of R_dᵀ R)", "rot_err", "rad"))
    card = {"title": title, "hint": "log scale · hover for values · a run that loses tracking ends early",
            "caption": caption, "plots": plots}
    if model is None:
        return card
    groups = kind_groups(model.actuated_types)
    # the unit of a column in its head (the same for all rows), the cells plain numbers
    columns = ["peak error (m)", "late error (m)"] + (["late angle error (rad)"] if rot else [])
    columns += ["decay rate σ (1/s)"] + [f"peak |τ|{f' {kind}' if len(groups) > 1 else ''} ({UNITS[kind]['force']})"
                                          for kind, _ in groups]
    rows = []
    for k, (label, sim) in enumerate(runs):
        m = run_metrics(sim, model.actuated_types, order)
        law, _, conditions = label.partition(" (")
        lost = f"lost at {m['lost_at']:.3g} s" if m["lost_at"] is not None else None
        cells = [[float(f"{m['peak_pos']:.4g}"), ""],
                 [lost, ""] if lost else [float(f"{m['late_pos']:.4g}"), ""]]
        if rot:
            cells.append([lost, ""] if lost else [float(f"{m['late_rot']:.4g}"), ""])
        d = m["decay"]
        if math.isfinite(d["rate"]):
            cells.append([float(f"{d['rate']:.4g}"), ""])
        else:  # with the reason below
            cells.append(["—", "", d["reason"]])
        cells += [[float(f"{m['peak_tau'][str(kind)]:.4g}"), ""] for kind, _ in groups]
        color, dash = style(k, label)
        rows.append({"name": law, "color": color, "dash": bool(dash), "joint": conditions.rstrip(")") or "—",
                     "cells": cells, "decay_note": d["reason"]})
    card["table"] = {"head": ["controller", "plant · start · sensors"], "columns": columns, "rows": rows}
    card["hint"] += (f" · late: the last {100 * LATE_FRACTION:g} % of a run"
                     + (f" · designed λ = {designed_rate:g} 1/s" if designed_rate else ""))
    return card


def write_report(folder: str, table: ResultsTable, model, png: bool = True, note: str = "",
                 figures=(), cards=()) -> list[str]:
    """Write the PNG plots and report.html into folder; returns the written paths.

    figures: extra (title, png_path, caption) cards with a PNG embedded; cards: extra cards of
    interactive plots (e.g. :func:`tracking_card`, the controller comparison of the demo).
    """
    from seapkm.plots import write_plots

    paths = write_plots(table, model, folder) if png else []
    html_path = os.path.join(folder, "report.html")
    extra = "".join(figure_section(*f) for f in figures)
    data = _report_data(table, model, note)
    data["cards"] = list(cards)
    atomic_write_text(html_path, render_html(data, extra))
    return paths + [html_path]


def report_from_folder(folder: str, model_path: str | None = None) -> int:
    """`seapkm report FOLDER [--model MODEL]`: plots and report.html from FOLDER/results.csv, or,
    in a folder of `seapkm simulate` (tracking.csv, no results.csv), report.html of the simulation.

    The model defaults to FOLDER/model.yaml. Returns the exit code; user mistakes are raised as
    seapkm.cli.UserError (one line, exit code 2 for bad input, 3 for unwritable output).
    """
    from seapkm.cli import EXIT_INPUT, EXIT_OK, EXIT_OUTPUT, UserError
    from seapkm.pkm import load_model

    if not os.path.isdir(folder):
        raise UserError(f"{folder}: no such results folder", EXIT_INPUT)
    csv_path = os.path.join(folder, "results.csv")
    if not os.path.isfile(csv_path) and os.path.isfile(os.path.join(folder, "results.parquet")):
        csv_path = os.path.join(folder, "results.parquet")  # seapkm solve --format parquet
    tracking_path = os.path.join(folder, "tracking.csv")
    simulation = not os.path.isfile(csv_path) and os.path.isfile(tracking_path)
    if not os.path.isfile(csv_path) and not simulation:
        raise UserError(f"{csv_path}: no results file (make one with 'seapkm solve MODEL TRAJ --out {folder}', "
                        f"or a tracking.csv with 'seapkm simulate')")
    if model_path is None:
        model_path = os.path.join(folder, "model.yaml")
        if not os.path.isfile(model_path):
            raise UserError(f"{folder}: no model.yaml in the results folder; pass the model with --model MODEL")
    if model_path == os.path.join(folder, "model.yaml"):
        from seapkm.io_utils import check_manifest

        files = ["tracking.csv" if simulation else os.path.basename(csv_path), "model.yaml"]
        if simulation and os.path.isfile(os.path.join(folder, "saturation.csv")):
            files.append("saturation.csv")
        problem = check_manifest(folder, files)
        if problem:
            raise UserError(f"{folder}: {problem}", EXIT_INPUT)
    model = load_model(model_path)  # ModelError: reported by the CLI as bad input
    try:
        saturation = None
        if simulation:
            sim = read_tracking(tracking_path, model)
            if os.path.isfile(os.path.join(folder, "saturation.csv")):
                from seapkm.hardware import read_saturation_events

                saturation = read_saturation_events(os.path.join(folder, "saturation.csv"), model.n_actuators)
        else:
            table = read_results(csv_path, model)
    except ValueError as e:
        raise UserError(str(e), EXIT_INPUT) from None
    try:
        if simulation:
            paths = write_simulation_report(folder, sim, model, note="tracking.csv", saturation=saturation)
        else:
            paths = write_report(folder, table, model)
    except OSError as e:
        raise UserError(f"{folder}: cannot write the report ({e.strerror})", EXIT_OUTPUT) from None
    for p in paths:
        print(f"wrote {p}")
    return EXIT_OK
