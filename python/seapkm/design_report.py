"""The report of a design study: ``designs.csv``, PNGs and one self-contained ``report.html``.

- ``feasible_<A>_<B>.png`` per pair of design variables: the share of feasible designs at each
  pair of values (over the other variables), the recommended design marked;
- ``pareto.png``: the objectives of every design, feasible ones coloured, the Pareto front joined;
- ``limiting.png``: what limits the infeasible designs (figure, motion, actuator);
- ``report.html``: the recommended design with its margins, the figures (embedded), the Pareto
  designs and the infeasible designs with their limiting motion and actuator in sortable tables.
  Style, script and data are embedded (python/seapkm/assets/design_report.*): no network request.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html as html_lib
import io
import json
import math
import os

import numpy as np

from seapkm.design_study import METRICS
from seapkm.io_utils import atomic_write_bytes, atomic_write_text

__all__ = ["write_design_report", "write_designs_csv", "write_closed_loop_csv", "metric_unit", "MAX_TABLE_ROWS"]

_ASSETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "assets")
MAX_TABLE_ROWS = 500  # rows of each table in report.html (designs.csv has them all)
MAX_PAIRS = 15


def metric_unit(name: str, actuated_type: str = "prismatic") -> str:
    lin = actuated_type == "prismatic"
    return {"peak_tau": "N" if lin else "N m", "rms_tau": "N" if lin else "N m", "peak_power": "W",
            "peak_deflection": "m" if lin else "rad", "peak_motor_speed": "m/s" if lin else "rad/s"}.get(name, "")


def _num(x):
    x = float(x)
    return float(f"{x:.6g}") if math.isfinite(x) else None


def write_designs_csv(path: str, study, T) -> str:
    """One row per design: variables, feasible, pareto, limiting figure/motion/actuator, smallest
    margin, worst value of every figure, utilisation of every limit."""
    cols = list(T.variable_names) + ["feasible", "pareto", "recommended", "limiting", "limiting_motion",
                                     "limiting_actuator", "min_margin"]
    cols += [f"worst_{m}" for m in METRICS] + [f"utilisation_{m}" for m in T.limit_names]
    lines = [",".join(cols)]
    for d in range(len(T)):
        m = int(T.limiting_motion[d])
        row = [repr(float(x)) for x in T.values[d]]
        row += [str(int(T.feasible[d])), str(int(T.pareto[d])), str(int(d == T.recommended)), str(T.limiting[d]),
                T.motion_names[m] if m >= 0 else "", str(int(T.limiting_actuator[d]) + 1) if T.limiting_actuator[d] >= 0
                else "", repr(float(T.min_margin[d]))]
        row += [repr(float(T.worst[k][d])) for k in METRICS]
        row += [repr(float(T.utilisation[d, j])) for j in range(len(T.limit_names))]
        lines.append(",".join(row))
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


def write_closed_loop_csv(path: str, study, T) -> str:
    """One row per closed-loop run: rank, variables, motion, errors, lost_at, stable, error."""
    cols = ["rank"] + list(T.variable_names) + ["motion", "max_pos_err", "max_rot_err", "final_pos_err",
                                                "final_rot_err", "lost_at", "stable", "error"]
    lines = [",".join(cols)]
    for r in T.closed_loop:
        row = [str(r["rank"] + 1)] + [repr(float(x)) for x in T.values[r["design_index"]]] + [r["motion"]]
        row += [repr(float(r[k])) for k in ("max_pos_err", "max_rot_err", "final_pos_err", "final_rot_err", "lost_at")]
        row += [str(int(r["stable"])), '"' + r["error"].replace('"', "'") + '"']
        lines.append(",".join(row))
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write_bytes(path, buf.getvalue())


def _axis_label(v):
    return v.name if v.name == v.parameter else f"{v.name} ({v.parameter})"


def _ticks(values):
    return [f"{v:.3g}" for v in values]


def _heatmaps(folder, study, T, plt) -> list:
    """One PNG per pair of variables: share of feasible designs per value pair."""
    out = []
    V = len(study.variables)
    pairs = [(i, j) for i in range(V) for j in range(i + 1, V)][:MAX_PAIRS]
    if V == 1:
        pairs = [(0, None)]
    rec = T.recommended
    for i, j in pairs:
        vi = study.variables[i]
        xi = np.searchsorted(vi.values, T.values[:, i]) if np.all(np.diff(vi.values) > 0) else \
            np.array([int(np.argmin(np.abs(vi.values - x))) for x in T.values[:, i]])
        fig, ax = plt.subplots(figsize=(5.6, 4.4))
        if j is None:
            share = np.bincount(xi, T.feasible, len(vi.values)) / np.maximum(np.bincount(xi, None, len(vi.values)), 1)
            ax.bar(range(len(vi.values)), share, color="#4C72B0")
            ax.set_xticks(range(len(vi.values)), _ticks(vi.values), rotation=45)
            ax.set_ylabel("share of feasible designs")
            ax.set_xlabel(_axis_label(vi))
            name = f"feasible_{vi.name}.png"
            title = f"Feasible designs over {vi.name}"
        else:
            vj = study.variables[j]
            xj = np.array([int(np.argmin(np.abs(vj.values - x))) for x in T.values[:, j]])
            ni, nj = len(vi.values), len(vj.values)
            cell = xi * nj + xj
            share = (np.bincount(cell, T.feasible, ni * nj) / np.maximum(np.bincount(cell, None, ni * nj), 1))
            im = ax.imshow(share.reshape(ni, nj).T, origin="lower", cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
            ax.set_xticks(range(ni), _ticks(vi.values), rotation=45)
            ax.set_yticks(range(nj), _ticks(vj.values))
            ax.set_xlabel(_axis_label(vi))
            ax.set_ylabel(_axis_label(vj))
            fig.colorbar(im, ax=ax, label="share feasible (over the other variables)")
            if rec is not None:
                ax.plot(xi[rec], xj[rec], marker="*", color="#1f3a93", markersize=16, markeredgecolor="white")
            name = f"feasible_{vi.name}_{vj.name}.png"
            title = f"Feasible region: {vi.name} x {vj.name}"
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        path = os.path.join(folder, name)
        _save(fig, path)
        plt.close(fig)
        out.append((title, path, "green: every design with these two values is feasible; red: none. "
                                 "The star is the recommended design." if j is not None else ""))
    return out


def _objective_label(T, k):
    name, sense = T.objective_names[k], T.objective_senses[k]
    unit = metric_unit(name, T.study.actuated_types[0]) if name in METRICS else ""
    return f"{name} ({sense}){' [' + unit + ']' if unit else ''}"


def _pareto_png(folder, study, T, plt):
    k = len(T.objective_names)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    F = T.objectives
    ok = np.all(np.isfinite(F), axis=1)
    if k == 1:
        x = np.arange(len(T))
        ax.scatter(x[ok & ~T.feasible], F[ok & ~T.feasible, 0], s=8, color="#bbbbbb", label="infeasible")
        ax.scatter(x[T.feasible], F[T.feasible, 0], s=10, color="#4C72B0", label="feasible")
        ax.set_xlabel("design number")
        ax.set_ylabel(_objective_label(T, 0))
        if T.recommended is not None:
            ax.scatter([x[T.recommended]], [F[T.recommended, 0]], marker="*", s=220, color="#C44E52",
                       label="recommended", zorder=5)
    else:
        ax.scatter(F[ok & ~T.feasible, 0], F[ok & ~T.feasible, 1], s=8, color="#cccccc", label="infeasible")
        ax.scatter(F[T.feasible, 0], F[T.feasible, 1], s=12, color="#4C72B0", label="feasible")
        P = np.flatnonzero(T.pareto)
        if len(P):
            P = P[np.argsort(F[P, 0])]
            ax.plot(F[P, 0], F[P, 1], "-o", color="#DD8452", markersize=4, label="Pareto front")
        if T.recommended is not None:
            ax.scatter([F[T.recommended, 0]], [F[T.recommended, 1]], marker="*", s=240, color="#C44E52",
                       label="recommended", zorder=5)
        ax.set_xlabel(_objective_label(T, 0))
        ax.set_ylabel(_objective_label(T, 1))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Objectives of every design" + (" (first two objectives)" if k > 2 else ""), fontsize=10)
    fig.tight_layout()
    path = os.path.join(folder, "pareto.png")
    _save(fig, path)
    plt.close(fig)
    return ("Pareto front", path, "every design's worst case over the motion library; the front joins the "
                                  "feasible designs no other feasible design beats in every objective")


def _limiting_png(folder, study, T, plt):
    bad = np.flatnonzero(~T.feasible)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    if len(bad) == 0:
        for ax in axes:
            ax.text(0.5, 0.5, "every design is feasible", ha="center", va="center")
            ax.axis("off")
    else:
        lim = T.limiting[bad].astype(str)
        mot = np.array([T.motion_names[m] if m >= 0 else "-" for m in T.limiting_motion[bad]])
        labels = np.char.add(np.char.add(lim, " / "), mot)
        names, counts = np.unique(labels, return_counts=True)
        order = np.argsort(-counts)[:12][::-1]
        axes[0].barh(range(len(order)), counts[order], color="#C44E52")
        axes[0].set_yticks(range(len(order)), names[order], fontsize=7)
        axes[0].set_xlabel("infeasible designs")
        axes[0].set_title("Limiting figure / motion", fontsize=10)
        act = T.limiting_actuator[bad]
        L = study.n_actuators
        c = np.bincount(act[act >= 0], minlength=L)
        axes[1].bar(range(1, L + 1), c, color="#8172B2")
        axes[1].set_xticks(range(1, L + 1), [f"{i + 1}\n{n}" for i, n in enumerate(study.actuator_names)],
                           fontsize=7)
        axes[1].set_ylabel("infeasible designs")
        axes[1].set_title("Limiting actuator", fontsize=10)
    fig.tight_layout()
    path = os.path.join(folder, "limiting.png")
    _save(fig, path)
    plt.close(fig)
    return ("What limits the infeasible designs", path,
            "for each infeasible design the figure with the largest utilisation (value / limit), the motion "
            "and the actuator where it occurs")


def _rule(study, T):
    from seapkm.design_run import recommend_rule

    return recommend_rule(study, T)


def _data_uri(path):
    with open(path, "rb") as f:
        return "data:image/png;base64," + base64.b64encode(f.read()).decode("ascii")


def _design_row(T, d):
    m = int(T.limiting_motion[d])
    a = int(T.limiting_actuator[d])
    return {"values": [_num(x) for x in T.values[d]], "objectives": [_num(x) for x in T.objectives[d]],
            "feasible": bool(T.feasible[d]), "limiting": str(T.limiting[d]),
            "motion": T.motion_names[m] if m >= 0 else "", "actuator": a + 1 if a >= 0 else None,
            "margin": _num(T.min_margin[d]), "id": int(d)}


def _report_data(study, T, stats, figures):
    rec = T.recommended
    margins = []
    if rec is not None:
        for name, (margin, value, limit, motion, act) in T.margins(rec).items():
            margins.append({"figure": name, "value": _num(value), "limit": _num(limit),
                            "unit": metric_unit(name, study.actuated_types[act] if act >= 0 else "prismatic"),
                            "margin": _num(margin), "motion": motion, "actuator": act + 1})
        worst = [{"figure": m, "value": _num(T.worst[m][rec]),
                  "unit": metric_unit(m, study.actuated_types[0]),
                  "motion": T.motion_names[int(T.worst_motion[m][rec])] if T.worst_motion[m][rec] >= 0 else "",
                  "actuator": int(T.worst_actuator[m][rec]) + 1} for m in METRICS]
    else:
        worst = []
    pareto = np.flatnonzero(T.pareto)
    pareto = pareto[np.argsort(T.objectives[pareto, 0])][:MAX_TABLE_ROWS]
    bad = np.flatnonzero(~T.feasible)
    # the worst offenders first (largest utilisation), unreachable geometries after them
    util = np.nan_to_num(np.max(T.utilisation[bad], axis=1), nan=np.inf) if T.limit_names and len(bad) else \
        np.zeros(len(bad))
    bad = bad[np.argsort(-util, kind="stable")][:MAX_TABLE_ROWS]
    limit_counts = {}
    for d in np.flatnonzero(~T.feasible):
        key = str(T.limiting[d])
        limit_counts[key] = limit_counts.get(key, 0) + 1
    return {
        "title": f"Design study {study.name}",
        "meta": {"study": study.name, "designs": len(T), "feasible": int(T.feasible.sum()),
                 "pareto": int(T.pareto.sum()), "motions": len(study.motions), "actuators": study.n_actuators,
                 "solves": stats.tasks_total, "solves_run": stats.tasks_run, "seconds": round(stats.seconds, 2),
                 "workers": stats.workers, "generated": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"),
                 "recommend_rule": _rule(study, T)},
        "variables": [{"name": v.name, "parameter": v.parameter,
                       "actuators": "geometry" if v.actuators is None else
                       ("all" if len(v.actuators) == study.n_actuators else
                        ", ".join(str(a + 1) for a in v.actuators)),
                       "min": _num(v.values.min()), "max": _num(v.values.max()), "count": len(v.values)}
                      for v in study.variables],
        "objectives": [{"name": n, "sense": s} for n, s in study.objectives],
        "limits": [{"figure": k, "values": [_num(x) for x in v], "unit": metric_unit(k, study.actuated_types[0])}
                   for k, v in study.limits.items()],
        "recommended": None if rec is None else {"values": [_num(x) for x in T.values[rec]], "margins": margins,
                                                  "worst": worst, "id": int(rec)},
        "limit_counts": limit_counts,
        "pareto": [_design_row(T, d) for d in pareto],
        "infeasible": [_design_row(T, d) for d in bad],
        "infeasible_total": int((~T.feasible).sum()),
        "motions": T.motion_names,
        "closed_loop": [{"values": [_num(x) for x in T.values[r["design_index"]]], "rank": r["rank"] + 1,
                         "motion": r["motion"], "max_pos_err": _num(r["max_pos_err"]),
                         "max_rot_err": _num(r["max_rot_err"]), "final_pos_err": _num(r["final_pos_err"]),
                         "lost_at": _num(r["lost_at"]), "stable": bool(r["stable"]), "error": r["error"]}
                        for r in getattr(T, "closed_loop", [])],
        "closed_loop_settings": None if study.closed_loop is None else {
            **study.closed_loop.settings(), "max_error": None if study.closed_loop.max_error is None else
            [_num(x) for x in study.closed_loop.max_error]},
        "figures": [{"title": t, "src": _data_uri(p), "caption": c, "file": os.path.basename(p)}
                    for t, p, c in figures],
    }


def _asset(name):
    with open(os.path.join(_ASSETS, name), encoding="utf-8") as f:
        return f.read()


def render_design_html(data: dict) -> str:
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    title = html_lib.escape(data["title"])
    return (_asset("design_report.html").replace("/*__STYLE__*/", _asset("design_report.css"))
            .replace("__TITLE__", title).replace("/*__DATA__*/", payload)
            .replace("/*__SCRIPT__*/", _asset("design_report.js")))


def write_design_report(folder: str, study, T, stats, png: bool = True) -> list:
    """designs.csv, the PNGs and report.html in folder; returns the written paths."""
    paths = [write_designs_csv(os.path.join(folder, "designs.csv"), study, T)]
    if getattr(T, "closed_loop", None):
        paths.append(write_closed_loop_csv(os.path.join(folder, "closed_loop.csv"), study, T))
    figures = []
    if png:
        plt = _pyplot()
        figures = _heatmaps(folder, study, T, plt) + [_pareto_png(folder, study, T, plt),
                                                      _limiting_png(folder, study, T, plt)]
        paths += [p for _, p, _ in figures]
    html_path = os.path.join(folder, "report.html")
    atomic_write_text(html_path, render_design_html(_report_data(study, T, stats, figures)))
    return paths + [html_path]
