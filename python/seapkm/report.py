"""The report of a solved trajectory: PNG plots and one self-contained ``report.html``.

``report.html`` embeds its script, style and data (no network request of any kind, works offline
from a file): a 3D animation of base, legs and platform along the trajectory (legs coloured by the
actuator force), interactive time plots linked to the animation, the summary table and the model
summary. The viewer is hand-written 2D-canvas JavaScript (python/seapkm/assets/): about 30 kB, no
WebGL (so it also draws on machines and headless browsers without a GPU), no third-party code.

Entry points: :func:`report_from_folder` (``seapkm report``) and :func:`write_report`.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os

import numpy as np

from seapkm.io_utils import atomic_write_text
from seapkm.pkm import rpy_matrix

__all__ = ["ResultsTable", "read_results", "report_from_folder", "write_report", "platform_poses",
           "animation_geometry"]

_ASSETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "assets")
_PER_ACTUATOR = ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau")

# the animation plays at this frame rate at most; the time plots keep at most this many points
ANIMATION_FPS = 30.0
PLOT_POINTS = 1500


class ResultsTable:
    """The columns of a results.csv as arrays: ``t`` (N,), ``task`` (N, 6) = x, y, z, a, b, c;
    per actuator (N, L): theta .. tau as in the file, ``deflection`` = qm - theta,
    ``limb_condition``; ``actuation_condition`` (N,). ``names``/``actuated_types`` come from the
    model when one is given (else actuator 1..L, prismatic)."""

    def __init__(self, columns: dict, model=None, path: str = "results.csv"):
        self.path = path
        need = ["t", "x", "y", "z", "a", "b", "c"]
        missing = [c for c in need if c not in columns]
        L = 0
        while f"theta_{L + 1}" in columns:
            L += 1
        if L == 0:
            missing.append("theta_1")
        for i in range(1, L + 1):
            missing += [f"{k}_{i}" for k in _PER_ACTUATOR if f"{k}_{i}" not in columns]
            if f"cond_J_{i}" not in columns:
                missing.append(f"cond_J_{i}")
        if "cond_A" not in columns:
            missing.append("cond_A")
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(missing[:6])}"
                             f"{' ...' if len(missing) > 6 else ''} (see docs/formats.md)")
        self.n_actuators = L
        self.t = columns["t"]
        self.task = np.column_stack([columns[c] for c in "xyzabc"])
        for k in _PER_ACTUATOR:
            setattr(self, k, np.column_stack([columns[f"{k}_{i}"] for i in range(1, L + 1)]))
        self.deflection = self.qm - self.theta
        self.limb_condition = np.column_stack([columns[f"cond_J_{i}"] for i in range(1, L + 1)])
        self.actuation_condition = columns["cond_A"]
        if model is not None and model.n_limbs != L:
            raise ValueError(f"{path}: {L} actuators in the file but the model {model.name!r} has {model.n_limbs} limbs")
        self.model = model
        self.names = list(model.limb_names) if model is not None else [f"actuator {i}" for i in range(1, L + 1)]
        self.actuated_types = model.actuated_types if model is not None else ["prismatic"] * L
        self.model_name = model.name if model is not None else "results"
        self.seconds_per_sample = float("nan")

    def leg_lengths(self, model) -> np.ndarray:
        """(N, L) distance between base and platform anchor = home length + theta (UPS legs)."""
        home = platform_poses(model, np.zeros((1, 6)))[0]
        P = model.platform_points() @ home[:3, :3].T + home[:3, 3]
        home_length = np.linalg.norm(P - model.base_points(), axis=1)
        return home_length[None, :] + self.theta


def has_leg_lengths(model) -> bool:
    """Leg length = home length + theta holds for UPS legs (prismatic actuator between the two
    spherical/universal centres), i.e. when every limb is a UPS limb."""
    return model is not None and all(model.limb_is_ups) and all(k == "prismatic" for k in model.actuated_types)


def read_results(path: str, model=None) -> ResultsTable:
    """Read a results.csv (header line of column names, then one line per sample)."""
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip()
            data = np.loadtxt(f, delimiter=",", ndmin=2)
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


def platform_poses(model, task) -> np.ndarray:
    """(N, 4, 4) platform poses from task coordinates (N, 6): position = home + (x, y, z),
    R = R_home Rx(a) Ry(b) Rz(c)."""
    task = np.atleast_2d(np.asarray(task, float))
    home = model.platform_home
    out = np.tile(np.eye(4), (len(task), 1, 1))
    for n, x in enumerate(task):
        out[n, :3, :3] = home[:3, :3] @ rpy_matrix(x[3:])
        out[n, :3, 3] = home[:3, 3] + x[:3]
    return out


def animation_geometry(model, task) -> dict:
    """World coordinates for the 3D view: base anchors (L, 3), platform anchors (N, L, 3),
    platform origin (N, 3) and platform axes (N, 3, 3) (rows: the frame's x, y, z axes)."""
    T = platform_poses(model, task)
    P = model.platform_points()
    plat = np.einsum("nij,lj->nli", T[:, :3, :3], P) + T[:, None, :3, 3]
    return {"base": model.base_points(), "platform": plat, "origin": T[:, :3, 3],
            "axes": np.transpose(T[:, :3, :3], (0, 2, 1))}


def _round(a, digits=5):
    """Nested lists with `digits` significant digits (keeps the embedded JSON small)."""
    a = np.asarray(a, float)
    flat = [float(f"{v:.{digits}g}") for v in a.ravel()]
    return np.array(flat).reshape(a.shape).tolist()


def _summary_rows(table):
    from seapkm.cli import summary_rows

    rows = summary_rows(table)
    return [(label, value, unit) for label, value, unit in rows if math.isfinite(value)]


def _report_data(table, model, trajectory_note=""):
    t = table.t
    N, L = len(t), table.n_actuators
    from seapkm.plots import actuator_color, actuator_units

    colors = [actuator_color(i) for i in range(L)]
    units = actuator_units(table.actuated_types)
    ps, pu = units["pos"]
    vs, vu = units["vel"]
    fu = units["force"][1]

    # animation frames: at most ANIMATION_FPS per second of trajectory
    duration = float(t[-1] - t[0])
    n_frames = int(min(N, max(2, round(duration * ANIMATION_FPS) + 1)))
    fi = np.unique(np.round(np.linspace(0, N - 1, n_frames)).astype(int))
    geo = animation_geometry(model, table.task[fi])
    u = table.u[fi]
    anim = {
        "t": _round(t[fi], 6), "base": _round(geo["base"], 6), "platform": _round(geo["platform"], 6),
        "origin": _round(geo["origin"], 6), "axes": _round(geo["axes"], 4), "force": _round(u, 4),
        "force_unit": fu, "force_range": [float(table.u.min()), float(table.u.max())],
    }

    # time plots: every k-th sample plus the last one
    step = max(1, math.ceil(N / PLOT_POINTS))
    pi = np.unique(np.concatenate([np.arange(0, N, step), [N - 1]]))

    def per_actuator(y, scale=1.0):
        return [{"name": table.names[i], "color": colors[i], "y": _round(y[pi, i] * scale)} for i in range(L)]

    plots = []
    if has_leg_lengths(model):
        plots.append({"id": "length", "title": "Leg length", "unit": "mm",
                      "series": per_actuator(table.leg_lengths(model), 1e3)})
    plots += [
        {"id": "theta", "title": "Actuated coordinate θ (from home)", "unit": pu,
         "series": per_actuator(table.theta, ps)},
        {"id": "dtheta", "title": "Rate dθ", "unit": vu, "series": per_actuator(table.dtheta, vs)},
        {"id": "u", "title": "Actuator force u", "unit": fu, "series": per_actuator(table.u)},
        {"id": "du", "title": "Force rate du", "unit": fu + "/s", "series": per_actuator(table.du)},
        {"id": "d2u", "title": "Second derivative d2u", "unit": fu + "/s²", "series": per_actuator(table.d2u)},
        {"id": "tau", "title": "Motor force τ (feed-forward)", "unit": fu, "series": per_actuator(table.tau)},
        {"id": "deflection", "title": "Spring deflection q_m − θ", "unit": pu,
         "series": per_actuator(table.deflection, ps)},
        {"id": "condition", "title": "Condition numbers (log)", "unit": "–", "log": True,
         "series": per_actuator(table.limb_condition)
         + [{"name": "actuation", "color": "#222222", "dash": True, "y": _round(table.actuation_condition[pi])}]},
        {"id": "task_pos", "title": "Platform translation", "unit": "mm",
         "series": [{"name": n, "color": c, "y": _round(table.task[pi, j] * 1e3)}
                    for j, (n, c) in enumerate(zip("xyz", ("#4C72B0", "#DD8452", "#55A868")))]},
        {"id": "task_rot", "title": "Platform rotation", "unit": "deg",
         "series": [{"name": n, "color": c, "y": _round(np.degrees(table.task[pi, 3 + j]))}
                    for j, (n, c) in enumerate(zip("abc", ("#4C72B0", "#DD8452", "#55A868")))]},
    ]
    rows = []
    for label, value, unit in _summary_rows(table):
        if label.startswith("peak spring deflection"):
            label, value, unit = "peak spring deflection |q_m − θ|", value * ps, pu
        unit = unit.replace("^2", "²").replace("us", "µs")
        rows.append((label, value, unit))
    return {
        "title": f"{table.model_name}",
        "meta": {"model": table.model_name, "samples": N, "duration": duration,
                 "rate": (N - 1) / duration if duration > 0 else 0.0, "actuators": L,
                 "generated": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"), "note": trajectory_note},
        "names": table.names, "colors": colors, "anim": anim,
        "plot_t": _round(t[pi], 6), "plots": plots,
        "summary": [{"label": a, "value": float(f"{b:.5g}"), "unit": c} for a, b, c in rows],
        "model_summary": model.summary(),
    }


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


def write_report(folder: str, table: ResultsTable, model, png: bool = True, note: str = "",
                 figures=()) -> list[str]:
    """Write the PNG plots and report.html into folder; returns the written paths.

    figures: extra (title, png_path, caption) cards embedded in the report (e.g. the controller
    comparison of the demo).
    """
    from seapkm.plots import write_plots

    paths = write_plots(table, model, folder) if png else []
    html_path = os.path.join(folder, "report.html")
    extra = "".join(figure_section(*f) for f in figures)
    atomic_write_text(html_path, render_html(_report_data(table, model, note), extra))
    return paths + [html_path]


def report_from_folder(folder: str, model_path: str | None = None) -> int:
    """`seapkm report FOLDER [--model MODEL]`: plots and report.html from FOLDER/results.csv.

    The model defaults to FOLDER/model.yaml. Returns the exit code; user mistakes are raised as
    seapkm.cli.UserError (one line, exit code 2 for bad input, 3 for unwritable output).
    """
    from seapkm.cli import EXIT_INPUT, EXIT_OK, EXIT_OUTPUT, UserError
    from seapkm.pkm import load_model

    if not os.path.isdir(folder):
        raise UserError(f"{folder}: no such results folder", EXIT_INPUT)
    csv_path = os.path.join(folder, "results.csv")
    if not os.path.isfile(csv_path):
        raise UserError(f"{csv_path}: no results file (make one with 'seapkm solve MODEL TRAJ --out {folder}')")
    if model_path is None:
        model_path = os.path.join(folder, "model.yaml")
        if not os.path.isfile(model_path):
            raise UserError(f"{folder}: no model.yaml in the results folder; pass the model with --model MODEL")
    model = load_model(model_path)  # ModelError: reported by the CLI as bad input
    try:
        table = read_results(csv_path, model)
    except ValueError as e:
        raise UserError(str(e), EXIT_INPUT) from None
    try:
        paths = write_report(folder, table, model)
    except OSError as e:
        raise UserError(f"{folder}: cannot write the report ({e.strerror})", EXIT_OUTPUT) from None
    for p in paths:
        print(f"wrote {p}")
    return EXIT_OK
