"""The batch split over threads gives bitwise the single-threaded results (every model kind), keeps
the solver's warm state as the single-threaded run does, and reports the first failing sample."""

from __future__ import annotations

import os

import numpy as np
import pytest

import seapkm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CASES = [("recupera_torso", "torso_rehab"), ("planar_3rrr", "planar_3rrr_circle"), ("delta_3ruu", "delta_pick"),
         ("planar_4rrr_redundant", "planar_4rrr_circle")]


def load(m, t):
    return (seapkm.load_model(os.path.join(ROOT, "examples", "models", m + ".yaml")),
            seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", t + ".yaml")))


@pytest.mark.parametrize("m,t", CASES, ids=[c[0] for c in CASES])
def test_threads_give_bitwise_identical_results(m, t):
    model, traj = load(m, t)
    x = traj.derivatives(np.linspace(0.0, traj.duration, 1500))
    ref = seapkm.Solver(model).solve_task_batch(x, threads=1)
    for threads in (2, 3):
        out = seapkm.Solver(model).solve_task_batch(x, threads=threads)
        for key, value in ref.items():
            if isinstance(value, np.ndarray):
                assert np.array_equal(value, out[key]), f"{threads} threads: {key} differs"


def test_warm_state_after_a_threaded_batch_is_the_single_threaded_one():
    model, traj = load("planar_3rrr", "planar_3rrr_circle")
    x = traj.derivatives(np.linspace(0.0, 2.0, 1200))
    s1, s2 = seapkm.Solver(model), seapkm.Solver(model)
    s1.solve_task_batch(x, threads=1)
    s2.solve_task_batch(x, threads=2)
    assert np.array_equal(s1.limb_body_poses(), s2.limb_body_poses())
    nxt = traj.derivatives([2.001])[0]
    a, b = s1.solve_task(nxt), s2.solve_task(nxt)
    assert all(np.array_equal(a[k], b[k]) for k in a if isinstance(a[k], np.ndarray))


def test_threaded_batch_reports_the_first_failing_sample():
    model, traj = load("recupera_torso", "torso_rehab")
    x = traj.derivatives(np.linspace(0.0, traj.duration, 1200))
    x[700:, 0, 2] += 0.5  # z 0.5 m up from sample 700 on: beyond the legs' stroke
    x[1100, 0, 2] += 1.0
    msgs = []
    for threads in (1, 2, 4):
        with pytest.raises(seapkm.SolveError) as info:
            seapkm.Solver(model).solve_task_batch(x, threads=threads)
        assert info.value.index == 700
        msgs.append(str(info.value))
    assert len(set(msgs)) == 1, msgs


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_thread_count_is_validated(bad):
    model, traj = load("planar_3rrr", "planar_3rrr_circle")
    with pytest.raises(ValueError, match="threads"):
        seapkm.Solver(model).solve_task_batch(traj.derivatives([0.0, 0.1]), threads=bad)


def test_one_solver_refuses_a_concurrent_call_from_another_thread():
    import threading

    model, traj = load("recupera_torso", "torso_rehab")
    solver = seapkm.Solver(model)
    x = traj.derivatives(np.linspace(0.0, traj.duration, 20000))
    errors, started = [], threading.Event()

    def long_batch():
        started.set()
        solver.solve_task_batch(x, threads=1)

    worker = threading.Thread(target=long_batch)
    worker.start()
    started.wait()
    while worker.is_alive():  # until the batch is running (the GIL is released inside it)
        try:
            solver.solve_task(x[0])
        except RuntimeError as e:
            errors.append(str(e))
            break
    worker.join()
    assert errors and "one Solver per thread" in errors[0]
    solver.solve_task(x[0])  # free again


@pytest.mark.parametrize("kw", [{"max_condition": float("nan")}, {"max_condition": -5}, {"newton_tolerance": 0},
                                {"newton_max_iterations": 0}, {"consistency_tolerance": 2.0}])
def test_solver_options_are_validated(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        seapkm.SolverOptions(**kw)
