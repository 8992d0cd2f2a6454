"""PNG plots of a solved trajectory (matplotlib, Agg backend: no display needed).

Every figure uses one colour per actuator (:data:`ACTUATOR_COLORS`, the same colours as report.html)
and one legend per figure. Inputs are a :class:`seapkm.report.ResultsTable` (read from results.csv)
and, for leg lengths, the model.
"""

from __future__ import annotations

import io
import os

import numpy as np

from seapkm.io_utils import atomic_write_bytes

__all__ = ["ACTUATOR_COLORS", "actuator_color", "actuator_units", "write_plots", "PLOT_FILES"]

# Okabe-Ito colour-blind safe palette (yellow left out: unreadable on white), then a few extras
ACTUATOR_COLORS = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9",
                   "#000000", "#7F7F7F", "#8C564B", "#BCBD22")

PLOT_FILES = ("ik.png", "forces.png", "deflection.png", "tau.png", "condition.png", "task.png")


def actuator_color(i: int) -> str:
    return ACTUATOR_COLORS[i % len(ACTUATOR_COLORS)]


def actuator_units(actuated_types) -> dict:
    """Display units of the actuator quantities: mm and N when every actuator is prismatic,
    SI (m or rad, N or N m) otherwise. Returns scale factors and unit strings."""
    if all(t == "prismatic" for t in actuated_types):
        return {"pos": (1e3, "mm"), "vel": (1e3, "mm/s"), "force": (1.0, "N")}
    if all(t == "revolute" for t in actuated_types):
        return {"pos": (1.0, "rad"), "vel": (1.0, "rad/s"), "force": (1.0, "N m")}
    return {"pos": (1.0, "m or rad"), "vel": (1.0, "m/s or rad/s"), "force": (1.0, "N or N m")}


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


def _lines(ax, t, y, ylabel, title, scale=1.0):
    for i in range(y.shape[1]):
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
    """Write the PNG plots into folder; returns their paths (PLOT_FILES order)."""
    plt = _pyplot()
    _style(plt)
    names = table.names
    # at most ~2500 points per line: under half a pixel apart at this figure width
    step = max(1, len(table.t) // 2500)
    table = _Decimated(table, step)
    t = table.t
    units = actuator_units(table.actuated_types)
    ps, pu = units["pos"]
    vs, vu = units["vel"]
    fu = units["force"][1]
    sub = f"{table.model_name}: {table._n_total} samples over {t[-1] - t[0]:.3g} s"
    paths = []

    # inverse kinematics: leg lengths (prismatic legs), actuated coordinates and their rates
    from seapkm.report import has_leg_lengths

    rows = 3 if has_leg_lengths(model) else 2
    fig, axes = _figure(plt, rows, "Inverse kinematics of the actuated joints", sub)
    k = 0
    if rows == 3:
        lengths = table.leg_lengths(model)
        _lines(axes[0], t, lengths, "length (mm)", "leg length = home length + theta", 1e3)
        k = 1
    _lines(axes[k], t, table.theta, f"theta ({pu})", "actuated coordinate theta (from home)", ps)
    _lines(axes[k + 1], t, table.dtheta, f"dtheta ({vu})", "rate dtheta", vs)
    paths.append(_finish(plt, fig, axes, names, folder, "ik.png"))

    # actuator forces and their first two time derivatives
    fig, axes = _figure(plt, 3, "Actuator forces u and their time derivatives", sub)
    _lines(axes[0], t, table.u, f"u ({fu})", "actuator force u")
    _lines(axes[1], t, table.du, f"du ({fu}/s)", "first derivative du")
    _lines(axes[2], t, table.d2u, f"d2u ({fu}/s²)", "second derivative d2u")
    paths.append(_finish(plt, fig, axes, names, folder, "forces.png"))

    # spring deflection
    fig, axes = _figure(plt, 1, "Spring deflection of the series elastic actuators", sub, 3.2)
    _lines(axes[0], t, table.deflection, f"q_m - theta ({pu})", "deflection q_m - theta = u / K", ps)
    paths.append(_finish(plt, fig, axes, names, folder, "deflection.png"))

    # motor force (feed-forward) against the actuator force
    fig, axes = _figure(plt, 2, "Motor force tau (SEA feed-forward)", sub, 2.6)
    _lines(axes[0], t, table.tau, f"tau ({fu})", "motor force tau = M_m (d2theta + d2u / K) + D_m dq_m + u")
    _lines(axes[1], t, table.tau - table.u, f"tau - u ({fu})", "motor dynamics part tau - u")
    paths.append(_finish(plt, fig, axes, names, folder, "tau.png"))

    # condition numbers, log scale
    fig, axes = _figure(plt, 1, "Condition numbers (distance from singularities)", sub, 3.4)
    ax = axes[0]
    for i in range(table.limb_condition.shape[1]):
        ax.semilogy(t, table.limb_condition[:, i], color=actuator_color(i))
    ax.semilogy(t, table.actuation_condition, color="#222222", ls="--", lw=2.0)
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 1.5, 2.0, 3.0, 5.0, 7.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_ylabel("condition number (-)")
    ax.set_title("limb Jacobians (solid) and actuation matrix (dashed)", loc="left")
    ax.margins(x=0)
    paths.append(_finish(plt, fig, axes, names, folder, "condition.png", extra=[("actuation", "#222222", "--")]))

    # the task-space trajectory that was solved
    fig, axes = _figure(plt, 2, "Platform motion (task coordinates from home)", sub, 2.6)
    task_colors = ("#4C72B0", "#DD8452", "#55A868")
    for j, name in enumerate("xyz"):
        axes[0].plot(t, table.task[:, j] * 1e3, color=task_colors[j], label=name)
    for j, name in enumerate("abc"):
        axes[1].plot(t, np.degrees(table.task[:, 3 + j]), color=task_colors[j], label=name)
    axes[0].set_ylabel("position (mm)")
    axes[0].set_title("translation x, y, z", loc="left")
    axes[1].set_ylabel("angle (deg)")
    axes[1].set_title("rotation a, b, c  (R = R_home Rx(a) Ry(b) Rz(c))", loc="left")
    for ax in axes:
        ax.margins(x=0)
        ax.legend(loc="upper right", ncol=3, fontsize=9)
    paths.append(_finish(plt, fig, axes, names, folder, "task.png", legend=False))
    return paths
