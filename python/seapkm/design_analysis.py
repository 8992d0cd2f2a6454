"""From the rows of a design study to designs: feasibility, limiting motion and actuator, Pareto
front, recommended design and its margins (docs/design.md).

A design is one geometry with one SEA parameter set; it is *feasible* when every motion of the
library was solved (reachable, within the stroke limits, conditioning below the threshold) and
every limited figure stays within its limit on every motion and actuator. Its *utilisation* of a
limit is the worst value / limit over motions and actuators (1 = at the limit); its *margin* is
1 - utilisation. The *limiting* motion and actuator of a design are those of its largest
utilisation (or the first motion the geometry cannot perform).
"""

from __future__ import annotations

import numpy as np

from seapkm.design_engine import study_tasks
from seapkm.design_study import METRICS, Study

__all__ = ["DesignTable", "analyse", "pareto_mask"]


class DesignTable:
    """Per design (n = geometries x SEA designs, index g * S + s):

    ``values`` (n, V) variable values (study.variables order), ``complete`` (n,) all motions in the
    dataset, ``error`` (n,) object: first solver message ("" when every motion solved),
    ``worst[metric]`` (n,) worst value over motions and actuators, ``worst_motion[metric]``,
    ``worst_actuator[metric]`` (n,) int (-1 when unknown), ``utilisation`` (n, n_limits) in
    ``limit_names`` order, ``limiting`` (n,) object: limit name (or "unreachable"/"incomplete"/""),
    ``limiting_motion``, ``limiting_actuator`` (n,) int, ``feasible`` (n,), ``objectives`` (n, k),
    ``pareto`` (n,), ``recommended`` (int or None).
    """

    def __init__(self, study: Study):
        self.study = study
        self.variable_names = [v.name for v in study.variables]
        self.limit_names = list(study.limits)
        self.motion_names = [m.name for m in study.motions]
        self.objective_names = [o for o, _ in study.objectives]
        self.objective_senses = [s for _, s in study.objectives]

    def margins(self, d: int) -> dict:
        """limit -> (margin, worst value, limit at that actuator, motion, actuator) of design d."""
        out = {}
        for j, name in enumerate(self.limit_names):
            m, a = int(self.worst_motion[name][d]), int(self.worst_actuator[name][d])
            lim = float(self.study.limits[name][a]) if a >= 0 else float("nan")
            out[name] = (1.0 - float(self.utilisation[d, j]), float(self.worst_util_value[name][d]), lim,
                         self.motion_names[m] if m >= 0 else "", a)
        return out

    def design(self, d: int) -> dict:
        return {n: float(x) for n, x in zip(self.variable_names, self.values[d])}

    def __len__(self):
        return len(self.feasible)


def pareto_mask(F: np.ndarray) -> np.ndarray:
    """Non-dominated rows of F (n, k), all objectives minimised (ties are kept)."""
    F = np.asarray(F, float)
    n = len(F)
    if n == 0:
        return np.zeros(0, bool)
    order = np.lexsort(F.T[::-1])
    keep = np.ones(n, bool)
    Fs = F[order]
    if F.shape[1] == 2:
        best = np.inf
        for i in range(n):  # sorted by the first objective, then the second
            if Fs[i, 1] < best or (i > 0 and np.all(Fs[i] == Fs[i - 1]) and keep[i - 1]):
                best = min(best, Fs[i, 1])
            else:
                keep[i] = False
    else:
        # sorted lexicographically, a point can only be dominated by one before it, and if it is,
        # by a point of the front so far: O(n x front size)
        front = np.empty((0, F.shape[1]))
        for i in range(n):
            p = Fs[i]
            if len(front) and np.any(np.all(front <= p, axis=1) & np.any(front < p, axis=1)):
                keep[i] = False
            else:
                front = np.vstack([front, p])
    out = np.zeros(n, bool)
    out[order] = keep
    return out


def analyse(study: Study, out: str, data: dict | None = None) -> DesignTable:
    """Aggregate the dataset of OUT/results/ over motions and actuators for every design."""
    from seapkm.design_engine import read_dataset

    if data is None:
        data = read_dataset(out)
    tasks_all, dkeys, _ = study_tasks(study)
    T = DesignTable(study)
    G, S, M, L = len(study.geometry_grid()), len(study.sea_grid()), len(study.motions), study.n_actuators
    n = G * S
    geo, sea = study.geometry_grid(), study.sea_grid()
    # variable values in study order
    values = np.empty((n, len(study.variables)))
    gi, si = np.divmod(np.arange(n), S)
    kg = ks = 0
    for j, v in enumerate(study.variables):
        if v.is_geometry:
            values[:, j] = geo[gi, kg]
            kg += 1
        else:
            values[:, j] = sea[si, ks]
            ks += 1
    T.values = values

    # rows -> (design, motion)
    task_index = {t.key: (t.geometry, t.motion) for t in tasks_all}
    design_index = {k: s for s, k in enumerate(dkeys)}
    if data:
        tg = np.array([task_index.get(k, (-1, -1)) for k in data["task"]], int).reshape(-1, 2)
        ds = np.array([design_index.get(k, -1) for k in data["design"]], int)
        ok = (tg[:, 0] >= 0) & (ds >= 0)
        d_row = tg[ok, 0] * S + ds[ok]
        m_row = tg[ok, 1]
        err_row = data["error"][ok].astype(object)
        vals = {name: np.column_stack([data[f"{name}_{i + 1}"][ok].astype(float) for i in range(L)])
                for name in METRICS}
    else:
        d_row = m_row = np.zeros(0, int)
        err_row = np.zeros(0, object)
        vals = {name: np.zeros((0, L)) for name in METRICS}
    count = np.bincount(d_row, minlength=n)
    T.complete = count >= M
    T.rows = len(d_row)

    # first solver error per design (a geometry that cannot perform a motion)
    T.error = np.full(n, "", object)
    T.error_motion = np.full(n, -1)
    bad = np.flatnonzero(err_row != "")
    for r in bad[::-1]:  # reversed: the first bad row of a design wins
        T.error[d_row[r]] = err_row[r]
        T.error_motion[d_row[r]] = m_row[r]

    def worst_of(A):
        """A (R, L) -> per design worst value, its motion and actuator."""
        A = np.where(np.isnan(A), -np.inf, A)
        act = np.argmax(A, axis=1) if len(A) else np.zeros(0, int)
        rowmax = A[np.arange(len(A)), act] if len(A) else np.zeros(0)
        w = np.full(n, -np.inf)
        np.maximum.at(w, d_row, rowmax)
        mot, acti = np.full(n, -1), np.full(n, -1)
        hit = np.flatnonzero((rowmax == w[d_row]) & np.isfinite(rowmax))
        hit = hit[::-1]  # the first row of the worst value wins
        mot[d_row[hit]] = m_row[hit]
        acti[d_row[hit]] = act[hit]
        return np.where(np.isfinite(w), w, np.nan), mot, acti

    T.worst, T.worst_motion, T.worst_actuator = {}, {}, {}
    for name in METRICS:
        T.worst[name], T.worst_motion[name], T.worst_actuator[name] = worst_of(vals[name])
    # limits: utilisation = value / limit of that actuator (the worst utilisation need not be at
    # the worst value when limits differ per actuator)
    T.utilisation = np.full((n, len(T.limit_names)), np.nan)
    T.worst_util_value = {}
    for j, name in enumerate(T.limit_names):
        util, mot, act = worst_of(vals[name] / study.limits[name][None, :])
        T.utilisation[:, j] = util
        T.worst_motion[name], T.worst_actuator[name] = mot, act
        T.worst_util_value[name] = np.where(act >= 0, util * study.limits[name][np.maximum(act, 0)], np.nan)
    reachable = T.complete & (T.error == "")
    within = np.all(T.utilisation <= 1.0, axis=1) if T.limit_names else np.ones(n, bool)
    T.feasible = reachable & within
    T.limiting = np.full(n, "", object)
    T.limiting_motion = np.full(n, -1)
    T.limiting_actuator = np.full(n, -1)
    if T.limit_names:
        jmax = np.argmax(np.where(np.isnan(T.utilisation), -np.inf, T.utilisation), axis=1)
        over = reachable & ~within
        for d in np.flatnonzero(over):
            name = T.limit_names[jmax[d]]
            T.limiting[d] = name
            T.limiting_motion[d] = T.worst_motion[name][d]
            T.limiting_actuator[d] = T.worst_actuator[name][d]
    unreachable = T.complete & (T.error != "")
    T.limiting[unreachable] = "unreachable"
    T.limiting_motion[unreachable] = T.error_motion[unreachable]
    T.limiting[~T.complete] = "incomplete"
    T.min_margin = (1.0 - np.max(T.utilisation, axis=1)) if T.limit_names else np.full(n, np.nan)

    # objectives (minimised internally; 'max' objectives negated)
    F = np.empty((n, len(T.objective_names)))
    for k, (name, sense) in enumerate(study.objectives):
        col = T.worst[name] if name in METRICS else values[:, T.variable_names.index(name)]
        F[:, k] = col if sense == "min" else -col
    T.objectives = np.where(F == 0, 0.0, F) * np.array([1 if s == "min" else -1 for s in T.objective_senses])
    T.pareto = np.zeros(n, bool)
    feas = np.flatnonzero(T.feasible)
    if len(feas):
        T.pareto[feas[pareto_mask(F[feas])]] = True
    T.recommended = _recommend(study, T, F)
    return T


def _recommend(study, T, F):
    feas = np.flatnonzero(T.feasible)
    if not len(feas):
        return None
    if study.recommend == "margin" and T.limit_names:
        cand = np.flatnonzero(T.pareto)
        best = cand[np.argmax(T.min_margin[cand])]
        return int(best)
    k = T.objective_names.index(study.recommend) if study.recommend in T.objective_names else 0
    order = np.lexsort((-np.nan_to_num(T.min_margin[feas], nan=0.0), F[feas, k]))
    return int(feas[order[0]])
