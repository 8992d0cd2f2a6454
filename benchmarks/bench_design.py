"""Benchmark of `seapkm design` (docs/design.md): the closed-form part and the Dask solves.

    python benchmarks/bench_design.py [--quick]

Figures (main() prints them and returns them as a dict):
  design_closed_form_per_s        SEA designs x motions evaluated per second in closed form from
      one solve of the torso along torso_rehab.yaml (6701 samples, 6 actuators), every design with
      its own K, M_m, D_m on every actuator (no two alike: the de-duplication cannot help)
  design_closed_form_ns_per_sample_actuator   the same per sample and actuator
  design_grid_per_s               the same for the grid of examples/studies/torso_springs.yaml
      (405 designs whose actuators share few distinct triples: the de-duplicated rate)
  design_solves_per_s_1_worker, design_solves_per_s_2_workers   (geometry, motion) tasks per
      second (solve + the example's 405 designs in closed form) on a LocalCluster of 1 and 2
      worker processes, after a warm-up round; design_scaling_2_over_1 their ratio
  design_cores                    os.cpu_count()
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _closed_form(quick):
    import seapkm
    from seapkm.design_eval import design_metrics
    from seapkm.design_study import load_study

    model = seapkm.load_model(os.path.join(ROOT, "examples", "models", "recupera_torso.yaml"))
    traj = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml"))
    res = seapkm.solve(model, traj)
    N, L = res.u.shape
    rng = np.random.default_rng(1)
    S = 50 if quick else 200
    K = 10 ** rng.uniform(4, 5, (S, L))
    M = rng.uniform(20, 80, (S, L))
    D = rng.uniform(0, 50, (S, L))
    design_metrics(res, K[:5], M[:5], D[:5])
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        design_metrics(res, K, M, D)
        best = min(best, time.perf_counter() - t0)
    study = load_study(os.path.join(ROOT, "examples", "studies", "torso_springs.yaml"))
    Kg, Mg, Dg = study.sea_parameters()
    grid = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        design_metrics(res, Kg, Mg, Dg)
        grid = min(grid, time.perf_counter() - t0)
    return {"design_closed_form_per_s": S / best, "design_closed_form_ns_per_sample_actuator": best / (S * N * L) * 1e9,
            "design_grid_per_s": len(Kg) / grid, "design_grid_designs": len(Kg)}, (study, Kg, Mg, Dg)


def _solves_per_s(study, sea, workers, n_tasks):
    import logging

    from dask.distributed import Client, LocalCluster, wait

    from seapkm.design_engine import solve_task

    K, M, D = sea
    spec = study.model_spec()
    motions = [study.motions[k % len(study.motions)].trajectory for k in range(n_tasks)]
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        warm = [client.submit(solve_task, spec, motions[k], study.solver, K, M, D, pure=False)
                for k in range(workers * 2)]
        wait(warm)
        t0 = time.perf_counter()
        futs = [client.submit(solve_task, spec, m, study.solver, K, M, D, pure=False) for m in motions]
        wait(futs)
        elapsed = time.perf_counter() - t0
        assert all(f.status == "finished" for f in futs)
    return n_tasks / elapsed


def main(argv=None) -> dict:
    argv = sys.argv[1:] if argv is None else argv
    quick = "--quick" in argv
    figures, (study, K, M, D) = _closed_form(quick)
    n_tasks = 16 if quick else 62
    one = _solves_per_s(study, (K, M, D), 1, n_tasks)
    two = _solves_per_s(study, (K, M, D), 2, n_tasks)
    figures.update({"design_solves_per_s_1_worker": one, "design_solves_per_s_2_workers": two,
                    "design_scaling_2_over_1": two / one, "design_cores": os.cpu_count()})
    width = max(map(len, figures))
    for k, v in figures.items():
        print(f"  {k:<{width}}  {v:12.5g}")
    return figures


if __name__ == "__main__":
    main()
