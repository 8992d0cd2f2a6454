"""Speed of the C++ fixed-step RK4 simulator against the Python (adaptive) simulator, in one run.

    python benchmarks/bench_simulator.py [--quick] [--out FILE.json]

The torso (examples/models/recupera_torso.yaml) on the rehab exercise
(examples/trajectories/torso_rehab.yaml), per controller: flatness from an offset with 5 % heavier
plant masses (the controller keeps the nominal model, so it cannot share the plant's terms: the
realistic and the costlier case); sea-feedforward from the exact start on the exact model (open
loop: with a model error it loses track within a second):

  rk4_*        seapkm.simulate(integrator="rk4"): 1 kHz control rate, one RK4 step per period, the
               controller in C++ at every RK4 stage; median of 3 runs of `horizon_rk4` s
  python_*     seapkm.simulate(integrator="adaptive") with its defaults (DOP853, rtol 1e-8,
               atol 1e-10): today's Python simulator; one run of `horizon_python` s
  realtime_*   simulated time / wall time (> 1: faster than real time); *_cpu the same over the
               thread's CPU time (what one free core gives; the wall time includes other processes
               on a shared machine)
  speedup      realtime_rk4 / realtime_python (cpu: the same from CPU times)
  agreement_m / _rad   max |r_rk4 - r_adaptive| and rotation angle against the adaptive route at
               rtol 1e-10 / atol 1e-12 over `horizon_python` s
  "flatness (held)"    the flatness law as a digital controller: once per control period, tau held
               over it (hold=True); the plant still RK4 (its agreement with the continuous-time law
               of the adaptive route is first order in the period, not an integration error)

main(argv=None, quick=None) returns {"model", "trajectory", "control_rate", "horizon_rk4", "horizon_python",
"controllers": {name: {...}}, "target": {...}} and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODEL = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
TRAJ = os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml")
OFFSET = [0.002, -0.001, 0.001, 0.01, -0.01, 0.005]


def _timed(fn):
    """(result, wall s, thread CPU s)."""
    w0, c0 = time.perf_counter(), time.thread_time()
    r = fn()
    return r, time.perf_counter() - w0, time.thread_time() - c0


def measure(controller: str, horizon_rk4: float, horizon_python: float, rounds: int = 3,
            control_rate: float = 1000.0, hold: bool = False) -> dict:
    from seapkm import load_model, load_trajectory
    from seapkm.simulate import scaled_model, simulate
    from seapkm.task_dynamics import rotation_error

    model, traj = load_model(MODEL), load_trajectory(TRAJ)
    if controller == "sea-feedforward":
        kw = dict(rate=100)
    else:
        kw = dict(plant_model=scaled_model(model, 1.05), offset=OFFSET, rate=100)
    rk = dict(integrator="rk4", control_rate=control_rate, hold=hold)
    simulate(model, traj, controller, duration=0.05, **rk, **kw)  # warm-up
    walls, cpus, steps = [], [], 0
    for _ in range(rounds):
        sim = simulate(model, traj, controller, duration=horizon_rk4, **rk, **kw)
        walls.append(sim.seconds)
        cpus.append(sim.info["cpu_seconds"])
        steps = sim.info["steps"]
        lost = "lost_at" in sim.info
        if lost:
            raise RuntimeError(f"{controller}: tracking lost at {sim.info['lost_at']:.3g} s")
    wall, cpu = statistics.median(walls), statistics.median(cpus)
    py, py_wall, py_cpu = _timed(lambda: simulate(model, traj, controller, duration=horizon_python,
                                                  integrator="adaptive", **kw))
    # agreement with the adaptive reference at tight tolerances
    a = simulate(model, traj, controller, duration=horizon_python, **rk, **kw)
    b = simulate(model, traj, controller, duration=horizon_python, integrator="adaptive", rtol=1e-10, atol=1e-12, **kw)
    n = min(len(a.t), len(b.t))
    dp = float(np.linalg.norm(a.pose[:n, :3, 3] - b.pose[:n, :3, 3], axis=1).max())
    dr = float(max(rotation_error(P[:3, :3], Q[:3, :3]) for P, Q in zip(a.pose[:n], b.pose[:n])))
    rt, rt_cpu = horizon_rk4 / wall, horizon_rk4 / cpu
    pt, pt_cpu = horizon_python / py_wall, horizon_python / py_cpu
    return {
        "rk4_wall_s": wall, "rk4_cpu_s": cpu, "rk4_steps": steps, "rk4_lost": lost,
        "rk4_us_per_step_cpu": 1e6 * cpu / max(steps, 1),
        "python_wall_s": py_wall, "python_cpu_s": py_cpu, "python_evaluations": int(py.nfev),
        "python_evaluations_per_s": py.nfev / horizon_python, "rk4_evaluations_per_s": 4 * steps / horizon_rk4,
        "realtime_rk4": rt, "realtime_rk4_cpu": rt_cpu, "realtime_python": pt, "realtime_python_cpu": pt_cpu,
        "speedup": rt / pt, "speedup_cpu": rt_cpu / pt_cpu, "agreement_m": dp, "agreement_rad": dr,
    }


def main(argv=None, quick: bool | None = None) -> dict:
    """The figures as a dict. argv: command-line arguments (None: none, so that a caller's own
    sys.argv is not read); quick overrides --quick."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="shorter horizons (1 s C++, 0.2 s Python)")
    p.add_argument("--out", help="write the JSON here")
    args = p.parse_args([] if argv is None else list(argv))
    if quick is not None:
        args.quick = bool(quick)
    h_rk4, h_py = (1.0, 0.2) if args.quick else (2.0, 0.5)
    result = {"model": os.path.relpath(MODEL, ROOT), "trajectory": os.path.relpath(TRAJ, ROOT),
              "case": "flatness: masses x1.05, offset " + " ".join(f"{v:g}" for v in OFFSET)
                      + "; sea-feedforward: exact model and start",
              "control_rate": 1000.0, "horizon_rk4": h_rk4, "horizon_python": h_py,
              "target": {"realtime_rk4": 5.0, "speedup": 20.0, "agreement_m": 1e-6}, "controllers": {}}
    for name in ("flatness", "sea-feedforward"):
        result["controllers"][name] = measure(name, h_rk4, h_py)
    # the digital controller: evaluated once per 1 ms period and held (its agreement is then
    # with the continuous-time law of the adaptive route only to first order in the period)
    result["controllers"]["flatness (held)"] = measure("flatness", h_rk4, h_py, hold=True)
    print(f"C++ RK4 simulator, torso, 1 kHz control ({result['case']}); wall (thread CPU) figures")
    print(f"{'controller':<16} {'us/step':>8} {'RK4 x real time':>16} {'Python x real time':>19} "
          f"{'speed-up':>14} {'agreement':>10} {'RHS/s RK4, Python':>18}")
    for name, r in result["controllers"].items():
        print(f"{name:<16} {r['rk4_us_per_step_cpu']:8.1f} {r['realtime_rk4']:7.2f} ({r['realtime_rk4_cpu']:5.2f})  "
              f"{r['realtime_python']:9.3f} ({r['realtime_python_cpu']:6.3f}) "
              f"{r['speedup']:6.1f} ({r['speedup_cpu']:5.1f}) {r['agreement_m']:10.1e} "
              f"{r['rk4_evaluations_per_s']:8.0f} {r['python_evaluations_per_s']:8.0f}")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1)
    return result


if __name__ == "__main__":
    main(sys.argv[1:])
