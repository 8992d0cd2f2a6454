"""Time derivatives of the PKM solver against central finite differences in time.

Along a sinusoid and a point-to-point trajectory, on the Recupera torso model, on the torso with one
general (Newton-solved) limb and on a seeded family of random 6-UPS platforms, every returned
derivative must equal the 5-point central difference of the quantity one order lower, evaluated by the same solver at t +- h, t +- 2h:
du ~ D u, d2u ~ D du, dq ~ D q, ..., d4q ~ D d3q, dtheta ~ D theta, d2theta ~ D dtheta,
V_p ~ vee(C^-1 D C), dV_p ~ D V_p, d2V_p ~ D dV_p, d3V_p ~ D d2V_p, dqm ~ D qm, d2qm ~ D dqm.

Step and tolerance. The 5-point stencil f' ~ (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / (12 h) has
truncation error h^4 |f^(5)| / 30 and roundoff ~ 1.5 eps_f / h, where eps_f is the absolute error of
the computed f (solver roundoff, amplified by the actuation condition number, up to ~1e2 here:
eps_f ~ 1e-14 |f|). The sinusoids have frequencies up to 3 rad/s, so their truncation term is
negligible and the roundoff term dominates (~1e-11 at h = 5e-4). The point-to-point blends have
large high derivatives (the 9th-order blend's 5th..9th derivatives are O(1e4-1e5) / T^k for
segments T ~ 1 s): there truncation dominates, measured 3e-8 / 2e-9 / 1.2e-10 at h = 2e-3 / 1e-3 /
5e-4 (the h^4 law). h = 5e-4 balances the two; measured worst over the closed-form (UPS) cases
~1.2e-10. The "general-limb" model (torso with one P-U-S limb solved by Newton's method, stopping
at a residual of 1e-12) adds IK noise ~1e-12 / h to the differences of q: measured worst 8.5e-10.
Tolerance TOL = 1e-8 relative to max |reference| over the samples: >10x above the measured errors
and far below what a wrong derivative term gives (O(1) relative; see the guard test).
Sample times stay >= 0.05 s away from waypoints: there x^(5) jumps and the difference quotient of
d2u (which needs x^(5)) would straddle a kink.
"""

from __future__ import annotations

import numpy as np
import pytest

import seapkm
from pkm_references import (
    general_limb_model,
    fd_derivative,
    fd_stencil_times,
    random_point_to_point,
    random_sinusoid,
    random_ups_family,
    rel_error,
    sample_times_away_from,
    torso_model,
    torso_point_to_point,
    torso_sinusoid,
    body_twist_from_poses,
)

H = 5e-4
TOL = 1e-8
N_SAMPLES = 8

FAMILY_SEED = 20240611
FAMILY_SIZE = 12

_family_cache = {}


def family():
    if "f" not in _family_cache:
        _family_cache["f"] = random_ups_family(FAMILY_SEED, FAMILY_SIZE)
    return _family_cache["f"]


def test_random_family_mostly_accepted():
    """At least 10 random geometries pass the home-condition filter, and most tries are accepted."""
    models, seeds, rejected = family()
    assert len(models) >= 10
    assert rejected <= len(models) // 2, f"{rejected} rejected for {len(models)} accepted"


def _cases():
    cases = [("torso-sinusoid", -1, "sinusoid"), ("torso-p2p", -1, "p2p"),
             ("general-limb-sinusoid", -2, "sinusoid"), ("general-limb-p2p", -2, "p2p")]
    for i in range(FAMILY_SIZE):
        cases.append((f"random{i}-sinusoid", i, "sinusoid"))
        cases.append((f"random{i}-p2p", i, "p2p"))
    return cases


def _setup(index: int, kind: str):
    if index < 0:
        model = torso_model() if index == -1 else general_limb_model()
        traj = torso_sinusoid() if kind == "sinusoid" else torso_point_to_point()
    else:
        models, seeds, _ = family()
        model = models[index]
        rng = np.random.default_rng(seeds[index] + 1000)
        make = random_sinusoid if kind == "sinusoid" else random_point_to_point
        traj = make(rng, model)
    if kind == "sinusoid":
        t = sample_times_away_from(0.0, traj.duration, N_SAMPLES)
    else:
        t = sample_times_away_from(0.0, traj.duration, N_SAMPLES, avoid=traj.starts)
    return model, traj, t


_solved = {}


def _solve(index, kind):
    """Solve at the samples and the stencil in one batch call: (model, t, at, stencil)."""
    key = (index, kind)
    if key not in _solved:
        model, traj, t = _setup(index, kind)
        tt = fd_stencil_times(t, H)
        x = traj.derivatives(np.concatenate([t, tt]))
        out = seapkm.Solver(model).solve_task_batch(x)
        N = len(t)
        at = {k: v[:N] for k, v in out.items() if isinstance(v, np.ndarray)}
        st = {k: v[N:] for k, v in out.items() if isinstance(v, np.ndarray)}
        _solved[key] = (model, t, at, st)
    return _solved[key]


CASES = _cases()
IDS = [c[0] for c in CASES]

# (derivative, quantity one order lower)
PAIRS = [
    ("du", "u"), ("d2u", "du"),
    ("dtheta", "theta"), ("d2theta", "dtheta"),
    ("dq", "q"), ("d2q", "dq"), ("d3q", "d2q"), ("d4q", "d3q"),
    ("dqm", "qm"), ("d2qm", "dqm"),
]

worst = {}


def _record(name, err):
    worst[name] = max(worst.get(name, 0.0), err)


@pytest.mark.parametrize("name,index,kind", CASES, ids=IDS)
def test_derivatives_match_finite_differences(name, index, kind):
    model, t, at, st = _solve(index, kind)
    N = len(t)
    errors = {}
    for d, f in PAIRS:
        fd = fd_derivative(st[f], N, H)
        errors[d] = rel_error(at[d], fd)
        _record(d, errors[d])
    bad = {k: v for k, v in errors.items() if not v < TOL}
    assert not bad, f"{name}: relative errors above {TOL}: {bad}"


@pytest.mark.parametrize("name,index,kind", CASES, ids=IDS)
def test_platform_twist_derivatives_match_finite_differences(name, index, kind):
    """V_p = vee(C^-1 dC/dt) (body-fixed), then dV_p, d2V_p, d3V_p as plain time derivatives."""
    model, t, at, st = _solve(index, kind)
    N = len(t)
    tw, tw_st = at["platform_twist"], st["platform_twist"]
    V_fd = body_twist_from_poses(at["platform_pose"], st["platform_pose"], H)
    errors = {"V_p": rel_error(tw[:, 0], V_fd)}
    for k, name_k in ((1, "dV_p"), (2, "d2V_p"), (3, "d3V_p")):
        errors[name_k] = rel_error(tw[:, k], fd_derivative(tw_st[:, k - 1], N, H))
    for k, v in errors.items():
        _record(k, v)
    bad = {k: v for k, v in errors.items() if not v < TOL}
    assert not bad, f"{name}: relative errors above {TOL}: {bad}"


@pytest.mark.parametrize("name,index,kind", CASES[:6], ids=IDS[:6])
def test_finite_difference_check_detects_a_wrong_derivative(name, index, kind):
    """Guard: the same comparison fails for d2u perturbed by 1e-6 of its scale (the comparison
    resolves errors 100x smaller than that, so a wrong term of any significance is caught)."""
    model, t, at, st = _solve(index, kind)
    N = len(t)
    fd = fd_derivative(st["du"], N, H)
    scale = np.max(np.abs(fd))
    assert rel_error(at["d2u"] + 1e-6 * scale, fd) > TOL
    assert rel_error(at["d2u"], fd) < TOL


def test_report_worst_errors():
    """Prints the worst relative errors found by the tests above (run with -s)."""
    if worst:
        print("\nworst relative FD errors (5-point, h = %g):" % H)
        for k in sorted(worst):
            print(f"  {k:8s} {worst[k]:.2e}")
