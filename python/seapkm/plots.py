"""PNG plots of a solved trajectory (matplotlib, Agg backend: no display needed).

Every figure uses one colour per actuator (:data:`ACTUATOR_COLORS`, the same colours as report.html;
a limb has the colour of its first actuator) and one legend per figure; units are SI, per actuator
kind (prismatic: m, N; revolute: rad, N m). Inputs are a :class:`seapkm.report.ResultsTable` (read from results.csv)
and, for leg lengths, the model.
"""

from __future__ import annotations

import io
import os

import numpy as np

from seapkm.io_utils import atomic_write_bytes

__all__ = ["ACTUATOR_COLORS", "UNITS", "actuator_color", "actuator_units", "kind_groups", "write_plots", "PLOT_FILES"]

# Okabe-Ito colour-blind safe palette (yellow left out: unreadable on white), then a few extras
ACTUATOR_COLORS = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9",
                   "#000000", "#7F7F7F", "#8C564B", "#BCBD22")

PLOT_FILES = ("ik.png", "forces.png", "deflection.png", "tau.png", "condition.png", "task.png")


def actuator_color(i: int) -> str:
    return ACTUATOR_COLORS[i % len(ACTUATOR_COLORS)]


# display units per actuator kind (SI): by the joint type of the actuator
UNITS = {
    "prismatic": {"pos": "m", "vel": "m/s", "force": "N", "stiffness": "N/m"},
    "revolute": {"pos": "rad", "vel": "rad/s", "force": "N m", "stiffness": "N m/rad"},
    None: {"pos": "m or rad", "vel": "m/s or rad/s", "force": "N or N m", "stiffness": "N/m or N m/rad"},
}


def kind_groups(actuated_types) -> list[tuple]:
    """[(kind, [actuator indices])]: one group per joint type of the actuators, prismatic first;
    a single group (all indices) when every actuator is of one kind or the kinds are unknown."""
    kinds = [k if k in ("prismatic", "revolute") else None for k in actuated_types]
    if None in kinds or len(set(kinds)) <= 1:
        return [(kinds[0] if kinds and None not in kinds else None, list(range(len(kinds))))]
    return [(k, [i for i, x in enumerate(kinds) if x == k]) for k in ("prismatic", "revolute") if k in kinds]


def actuator_units(actuated_types) -> dict:
    """Display units of the actuator quantities (SI, scale 1): m and N when every actuator is
    prismatic, rad and N m when every one is revolute, "m or rad" otherwise (kind_groups splits)."""
    kind = kind_groups(actuated_types)[0][0] if len(kind_groups(actuated_types)) == 1 else None
    U = UNITS[kind]
    return {"pos": (1.0, U["pos"]), "vel": (1.0, U["vel"]), "force": (1.0, U["force"])}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _style(plt):
    plt.rcParams.update({
        "figure.dpi": 100, "savefig.dpi": 110, "font.size": 10, "axes.titlesize": 11,
        "axes.titleweight": "bold", "axes.spines.top": False, "axes.spines.right": False,
        "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.4, "legend.frameon": False,
    })


def _figure(plt, rows, title, subtitle, height_per_row=2.3):
    fig, axes = plt.subplots(rows, 1, figsize=(9.5, 0.9 + height_per_row * rows), sharex=True, squeeze=False)
    axes = axes[:, 0]
    h = fig.get_figheight()
    fig.text(0.01, 1 - 0.08 / h, title, fontsize=13, fontweight="bold", ha="left", va="top")
    fig.text(0.01, 1 - 0.36 / h, subtitle, fontsize=9, color="#555555", ha="left", va="top")
    return fig, axes


def _legend(fig, names, extra=()):
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=actuator_color(i), lw=2.2) for i in range(len(names))]
    labels = list(names)
    for label, color, style in extra:
        handles.append(Line2D([], [], color=color, lw=2.2, ls=style))
        labels.append(label)
    h = fig.get_figheight()
    fig.legend(handles, labels, loc="upper left", ncol=len(labels), bbox_to_anchor=(0.005, 1 - 0.52 / h),
               fontsize=9, handlelength=1.6, columnspacing=1.2)


def _layout(fig, legend=True):
    top = 0.82 if legend else 0.55
    fig.tight_layout(rect=(0, 0, 1, 1 - top / fig.get_figheight()), h_pad=0.6)


def _save(fig, path):
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    atomic_write_bytes(path, buf.getvalue())


def _lines(ax, t, y, ylabel, title, idx=None, scale=1.0):
    for i in (range(y.shape[1]) if idx is None else idx):
        ax.plot(t, y[:, i] * scale, color=actuator_color(i))
    ax.set_ylabel(ylabel)
    ax.set_title(title, loc="left")
    ax.margins(x=0)


class _Decimated:
    """Every step-th sample (and the last) of a ResultsTable's arrays."""

    def __init__(self, table, step):
        idx = np.unique(np.concatenate([np.arange(0, len(table.t), step), [len(table.t) - 1]]))
        self._table, self._idx = table, idx
        self._n_total = len(table.t)

    def leg_lengths(self, model):
        return self._table.leg_lengths(model)[self._idx]

    def __getattr__(self, name):
        value = getattr(self._table, name)
        if isinstance(value, np.ndarray) and value.shape[:1] == (self._n_total,):
            return value[self._idx]
        return value


def _finish(plt, fig, axes, names, folder, filename, extra=None, legend=True):
    """Time axis label, the shared legend, layout; save to folder/filename and close."""
    axes[-1].set_xlabel("time t (s)")
    if legend:
        _legend(fig, names, extra=extra or ())
    _layout(fig, legend=legend)
    path = os.path.join(folder, filename)
    _save(fig, path)
    plt.close(fig)
    return path


def write_plots(table, model, folder: str) -> list[str]:
    """Write the PNG plots into folder; returns their paths (PLOT_FILES order).

    Units per actuator kind (prismatic: m, N; revolute: rad, N m); a model with both kinds gets
    one axis per kind for every actuator quantity. The task plot shows the model's task
    coordinates (x y z in m, a b c in rad)."""
    plt = _pyplot()
    _style(plt)
    names = table.names
    # at most ~2500 points per line: under half a pixel apart at this figure width
    step = max(1, len(table.t) // 2500)
    table = _Decimated(table, step)
    t = table.t
    groups = kind_groups(table.actuated_types)
    G = len(groups)
    sub = f"{table.model_name}: {table._n_total} samples over {t[-1] - t[0]:.3g} s"
    paths = []

    def tag(kind):
        return f" ({kind} joints)" if G > 1 else ""

    # inverse kinematics: leg lengths (UPS legs), actuated coordinates and their rates
    from seapkm.report import has_leg_lengths

    legs = has_leg_lengths(model)
    fig, axes = _figure(plt, 2 * G + legs, "Inverse kinematics of the actuated joints", sub)
    r = 0
    if legs:
        _lines(axes[0], t, table.leg_lengths(model), "length (m)", "leg length = home length + theta")
        r = 1
    for kind, idx in groups:
        U = UNITS[kind]
        _lines(axes[r], t, table.theta, f"theta ({U['pos']})", "actuated coordinate theta (from home)" + tag(kind), idx)
        _lines(axes[r + 1], t, table.dtheta, f"dtheta ({U['vel']})", "rate dtheta" + tag(kind), idx)
        r += 2
    paths.append(_finish(plt, fig, axes, names, folder, "ik.png"))

    # actuator forces and their first two time derivatives
    fig, axes = _figure(plt, 3 * G, "Actuator forces u and their time derivatives", sub)
    for g, (kind, idx) in enumerate(groups):
        fu = UNITS[kind]["force"]
        _lines(axes[3 * g], t, table.u, f"u ({fu})", "actuator force u" + tag(kind), idx)
        _lines(axes[3 * g + 1], t, table.du, f"du ({fu}/s)", "first derivative du" + tag(kind), idx)
        _lines(axes[3 * g + 2], t, table.d2u, f"d2u ({fu}/s²)", "second derivative d2u" + tag(kind), idx)
    paths.append(_finish(plt, fig, axes, names, folder, "forces.png"))

    # spring deflection
    fig, axes = _figure(plt, G, "Spring deflection of the series elastic actuators", sub, 3.2)
    for g, (kind, idx) in enumerate(groups):
        _lines(axes[g], t, table.deflection, f"q_m - theta ({UNITS[kind]['pos']})",
               "deflection q_m - theta = u / K" + tag(kind), idx)
    paths.append(_finish(plt, fig, axes, names, folder, "deflection.png"))

    # motor force (feed-forward) against the actuator force
    fig, axes = _figure(plt, 2 * G, "Motor force tau (SEA feed-forward)", sub, 2.6)
    for g, (kind, idx) in enumerate(groups):
        fu = UNITS[kind]["force"]
        _lines(axes[2 * g], t, table.tau, f"tau ({fu})",
               "motor force tau = M_m (d2theta + d2u / K) + D_m dq_m + u" + tag(kind), idx)
        _lines(axes[2 * g + 1], t, table.tau - table.u, f"tau - u ({fu})", "motor dynamics part tau - u" + tag(kind),
               idx)
    paths.append(_finish(plt, fig, axes, names, folder, "tau.png"))

    # condition numbers, log scale: one line per limb in the limb's colour
    from seapkm.report import limb_colors

    lcolors = limb_colors(model) if model is not None else [actuator_color(l) for l in range(table.n_limbs)]
    fig, axes = _figure(plt, 1, "Condition numbers (distance from singularities)", sub, 3.4)
    ax = axes[0]
    for l in range(table.limb_condition.shape[1]):
        ax.semilogy(t, table.limb_condition[:, l], color=lcolors[l])
    ax.semilogy(t, table.actuation_condition, color="#222222", ls="--", lw=2.0)
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 1.5, 2.0, 3.0, 5.0, 7.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_ylabel("condition number (-)")
    ax.set_title("limb Jacobians (solid) and actuation matrix (dashed)", loc="left")
    ax.margins(x=0)
    extra = []
    if model is not None:
        per_limb = [sum(1 for m, _ in model.actuators if m == l) for l in range(model.n_limbs)]
        extra = [(f"{model.limb_names[l]} (limb)", lcolors[l], "-") for l in range(model.n_limbs) if per_limb[l] != 1]
    paths.append(_finish(plt, fig, axes, names, folder, "condition.png",
                         extra=extra + [("actuation", "#222222", "--")]))

    # the task-space trajectory that was solved: the model's task coordinates
    task_names = list(getattr(table, "task_names", "xyzabc"))
    trans = [j for j, n in enumerate(task_names) if n in "xyz"]
    rot = [j for j, n in enumerate(task_names) if n in "abc"]
    panels = [p for p in ((trans, "position (m)", "translation {} (from home)", 1.0),
                          (rot, "angle (rad)", "rotation {}  (R = R_home Rx(a) Ry(b) Rz(c))", 1.0)) if p[0]]
    fig, axes = _figure(plt, len(panels), "Platform motion (task coordinates from home)", sub, 2.6)
    task_colors = {"x": "#4C72B0", "y": "#DD8452", "z": "#55A868", "a": "#4C72B0", "b": "#DD8452", "c": "#55A868"}
    for ax, (cols, ylabel, title, scale) in zip(axes, panels):
        for j in cols:
            ax.plot(t, table.task[:, j] * scale, color=task_colors[task_names[j]], label=task_names[j])
        ax.set_ylabel(ylabel)
        ax.set_title(title.format(", ".join(task_names[j] for j in cols)), loc="left")
        ax.margins(x=0)
        ax.legend(loc="upper right", ncol=3, fontsize=9)
    paths.append(_finish(plt, fig, axes, names, folder, "task.png", legend=False))
    return paths
