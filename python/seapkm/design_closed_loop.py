"""Closed-loop evaluation of the best candidates of a design study (the `closed_loop` section of
the study file, docs/design.md).

The feed-forward figures say what the motors must deliver; whether the loop then tracks, and
stays stable, with a model error is a simulation (seapkm.simulate): the plant's masses scaled by
``mass_scale``, the controller designed on the nominal model with the candidate's springs and
motors. Each (candidate, motion) run is one Dask task; its row goes to
``OUT/closed_loop/part-*.parquet`` keyed by (task, design, settings) like the open-loop rows, so
reruns skip it. ``stable``: the run reached the end without losing track (platform error below
0.05 m and 0.5 rad, the simulator's threshold) and, when ``max_error`` is given, within it.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import uuid

import numpy as np

__all__ = ["ClosedLoop", "parse_closed_loop", "closed_loop_task", "candidates", "run_closed_loop",
           "read_closed_loop"]

_KEYS = {"controller", "gains", "mass_scale", "offset", "duration", "rate", "candidates", "motions", "max_error"}
_ERROR_KEYS = {"position", "orientation"}


class ClosedLoop:
    """Validated settings of the closed-loop section."""

    def __init__(self):
        self.controller = "flatness"
        self.gains = {}
        self.mass_scale = 1.05
        self.offset = None
        self.duration = 1.0
        self.rate = 100.0
        self.candidates = 3
        self.motions = None  # names; None: the motion that limits the recommended design the most
        self.max_error = None  # (m, rad)

    def settings(self) -> dict:
        return {"controller": self.controller, "gains": self.gains, "mass_scale": self.mass_scale,
                "offset": self.offset, "duration": self.duration, "rate": self.rate}


def parse_closed_loop(d, where, motion_names, number, whole, fail, mapping) -> ClosedLoop:
    """The study's ``closed_loop`` mapping (validators of seapkm.design_study passed in)."""
    from seapkm.controllers import CONTROLLERS

    d = mapping(d, where, _KEYS)
    c = ClosedLoop()
    if "controller" in d:
        if d["controller"] not in CONTROLLERS:
            fail(f"{where}.controller", f"expected one of {', '.join(CONTROLLERS)}, got {d['controller']!r:.40}")
        c.controller = d["controller"]
    allowed = [p for p in inspect.signature(CONTROLLERS[c.controller].__init__).parameters
               if p not in ("self", "reference")]
    gains = mapping(d.get("gains", {}), f"{where}.gains", set(allowed))
    for k, v in gains.items():
        if isinstance(v, bool):
            c.gains[k] = v
        elif isinstance(v, list):
            c.gains[k] = [number(x, f"{where}.gains.{k}[{i}]") for i, x in enumerate(v)]
        else:
            c.gains[k] = number(v, f"{where}.gains.{k}")
    if "mass_scale" in d:
        c.mass_scale = number(d["mass_scale"], f"{where}.mass_scale", positive=True)
    if "offset" in d:
        off = d["offset"]
        if not isinstance(off, list) or len(off) != 6:
            fail(f"{where}.offset", "expected 6 numbers (x y z in m, a b c in rad)")
        c.offset = [number(x, f"{where}.offset[{i}]") for i, x in enumerate(off)]
    if "duration" in d:
        c.duration = number(d["duration"], f"{where}.duration", positive=True)
        if c.duration > 3600:
            fail(f"{where}.duration", f"at most 3600 s, got {c.duration:g}")
    if "rate" in d:
        c.rate = number(d["rate"], f"{where}.rate", positive=True)
        if c.rate * c.duration > 1e6:
            fail(f"{where}.rate", "more than 10^6 output samples per run")
    if "candidates" in d:
        c.candidates = whole(d["candidates"], f"{where}.candidates", 1, 1000)
    if "motions" in d:
        m = d["motions"]
        if not isinstance(m, list) or not m:
            fail(f"{where}.motions", "expected a non-empty list of motion names")
        for i, name in enumerate(m):
            if name not in motion_names:
                fail(f"{where}.motions[{i}]", f"no motion named {name!r:.40} in the library")
        c.motions = list(dict.fromkeys(m))
    if "max_error" in d:
        e = mapping(d["max_error"], f"{where}.max_error", _ERROR_KEYS)
        c.max_error = tuple(number(e[k], f"{where}.max_error.{k}", positive=True) if k in e else float("inf")
                            for k in ("position", "orientation"))
    return c


def closed_loop_task(spec: dict, trajectory, settings: dict, K, M_m, D_m) -> dict:
    """One closed-loop run (on a worker): the model with the candidate's SEA parameters."""
    from seapkm.pkm import model_from_dict
    from seapkm.simulate import SimulationError, scaled_model, simulate

    spec = dict(spec)
    spec["actuators"] = {**spec.get("actuators", {}), "stiffness": [float(x) for x in K],
                         "motor_inertia": [float(x) for x in M_m], "motor_damping": [float(x) for x in D_m]}
    model = model_from_dict(spec)
    plant = scaled_model(model, settings["mass_scale"]) if settings["mass_scale"] != 1.0 else model
    duration = min(settings["duration"], trajectory.duration)
    try:
        sim = simulate(model, trajectory, settings["controller"], plant_model=plant, duration=duration,
                       offset=settings["offset"], rate=settings["rate"], gains=settings["gains"])
    except (SimulationError, ValueError) as e:
        nan = float("nan")
        return {"max_pos_err": nan, "max_rot_err": nan, "final_pos_err": nan, "final_rot_err": nan,
                "lost_at": nan, "simulated": 0.0, "error": str(e).splitlines()[0]}
    return {"max_pos_err": sim.max_pos_err, "max_rot_err": sim.max_rot_err, "final_pos_err": float(sim.pos_err[-1]),
            "final_rot_err": float(sim.rot_err[-1]), "lost_at": float(sim.info.get("lost_at", np.nan)),
            "simulated": float(sim.t[-1] - sim.t[0]), "error": ""}


def candidates(T, n) -> list:
    """The recommended design, then the Pareto designs by decreasing smallest margin."""
    if T.recommended is None:
        return []
    out = [T.recommended]
    rest = [d for d in np.flatnonzero(T.pareto) if d != T.recommended]
    rest.sort(key=lambda d: -np.nan_to_num(T.min_margin[d], nan=-np.inf))
    return (out + rest)[:n]


def _key(task, design, settings):
    h = hashlib.sha256(f"{task}{design}".encode())
    h.update(json.dumps(settings, sort_keys=True, default=float).encode())
    return h.hexdigest()[:32]


def _folder(out):
    return os.path.join(out, "closed_loop")


def read_closed_loop(out: str) -> dict:
    """key -> row dict of OUT/closed_loop/."""
    import pyarrow.parquet as pq

    rows = {}
    folder = _folder(out)
    if not os.path.isdir(folder):
        return rows
    for name in sorted(os.listdir(folder)):
        if name.startswith("part-") and name.endswith(".parquet"):
            t = pq.read_table(os.path.join(folder, name)).to_pylist()
            for r in t:
                rows.setdefault(r["key"], r)
    return rows


def run_closed_loop(study, out, T, get_client, progress=False) -> list:
    """Run the missing closed-loop tasks; returns the rows of this study's candidates (dicts)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from seapkm.design_engine import design_keys, study_tasks

    c = study.closed_loop
    cands = candidates(T, c.candidates)
    if not cands:
        return []
    tasks_all, dkeys, (K, M, D) = study_tasks(study)
    S = len(dkeys)
    by_gm = {(t.geometry, t.motion): t for t in tasks_all}
    names = [m.name for m in study.motions]
    settings = c.settings()
    jobs = []
    for rank, d in enumerate(cands):
        g, s = divmod(int(d), S)
        if c.motions is not None:
            motions = [names.index(n) for n in c.motions]
        else:  # the motion where the design is closest to a limit (else the first)
            m = int(T.limiting_motion[d]) if T.limiting_motion[d] >= 0 else -1
            if m < 0 and T.limit_names:
                j = int(np.nanargmax(T.utilisation[d]))
                m = int(T.worst_motion[T.limit_names[j]][d])
            motions = [max(m, 0)]
        for m in motions:
            t = by_gm[(g, m)]
            jobs.append((_key(t.key, dkeys[s], settings), rank, d, g, s, m, t))
    present = read_closed_loop(out)
    todo = [j for j in jobs if j[0] not in present]
    if todo:
        client = get_client()
        futs = {client.submit(closed_loop_task, j[6].spec, study.motions[j[5]].trajectory, settings, K[j[4]], M[j[4]],
                              D[j[4]], pure=False): j for j in todo}
        from dask.distributed import as_completed

        os.makedirs(_folder(out), exist_ok=True)
        for fut in as_completed(futs):
            j = futs[fut]
            try:
                r = fut.result()
            except Exception as e:  # noqa: BLE001 - a crashed run is reported as its row's error
                r = {"max_pos_err": np.nan, "max_rot_err": np.nan, "final_pos_err": np.nan, "final_rot_err": np.nan,
                     "lost_at": np.nan, "simulated": 0.0, "error": f"{type(e).__name__}: {str(e)[:200]}"}
            row = {"key": j[0], "task": j[6].key, "design": dkeys[j[4]], "motion": names[j[5]], **r}
            name = f"part-{j[0][:16]}-{uuid.uuid4().hex[:8]}.parquet"
            tmp = os.path.join(_folder(out), ".tmp-" + name)
            pq.write_table(pa.Table.from_pylist([row]), tmp)
            os.replace(tmp, os.path.join(_folder(out), name))
            present[j[0]] = row
    rows = []
    for key, rank, d, g, s, m, t in jobs:
        r = dict(present[key])
        stable = (r["error"] == "" and not np.isfinite(r["lost_at"]))
        if stable and c.max_error is not None:
            stable = r["max_pos_err"] <= c.max_error[0] and r["max_rot_err"] <= c.max_error[1]
        r.update({"rank": rank, "design_index": int(d), "stable": bool(stable)})
        rows.append(r)
    return rows
