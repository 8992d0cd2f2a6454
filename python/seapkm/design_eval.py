"""Closed-form SEA evaluation: every spring/motor design from one solve of a (geometry, motion).

The actuated joint coordinates theta and the actuator forces u with their derivatives do not
depend on the series elastic actuators' K, M_m, D_m (the springs sit between motor and joint, the
mechanism sees only u). For any design, per actuator and sample:

    q_m   = theta   + u   / K           dq_m = dtheta + du / K         d2q_m = d2theta + d2u / K
    tau   = M_m d2q_m + D_m dq_m + u    (the same expressions, in the same order, as the C++ core)

and the figures of merit of docs/design.md (``METRICS``) follow. Each actuator's figures depend
only on its own (K, M_m, D_m), so they are computed once per distinct triple of each actuator and
scattered to the designs: a grid of 6 stiffnesses per actuator group x 5 inertias costs 30
evaluations per actuator, not one per combination of groups.
"""

from __future__ import annotations

import numpy as np

from seapkm.design_study import METRICS

__all__ = ["sea_signals", "actuator_metrics", "design_metrics", "SIGNALS"]

SIGNALS = ("theta", "dtheta", "d2theta", "u", "du", "d2u")
# elements of one (triples x samples) block: 4 MB per array, near the cache (measured faster than 32 MB)
CHUNK_ELEMENTS = 500_000


def sea_signals(res, K, M_m, D_m) -> dict:
    """q_m, dq_m, d2q_m, tau, deflection (N, L) of one design from solved signals.

    res: anything with ``theta, dtheta, d2theta, u, du, d2u`` (N, L) (a seapkm.Results);
    K, M_m, D_m: scalars or (L,) arrays.
    """
    L = np.asarray(res.u).shape[1]
    c = 1.0 / np.broadcast_to(np.asarray(K, float), (L,))
    M = np.broadcast_to(np.asarray(M_m, float), (L,))
    D = np.broadcast_to(np.asarray(D_m, float), (L,))
    deflection = c * res.u
    qm = res.theta + deflection
    dqm = res.dtheta + c * res.du
    d2qm = res.d2theta + c * res.d2u
    tau = M * d2qm + D * dqm + res.u
    return {"qm": qm, "dqm": dqm, "d2qm": d2qm, "tau": tau, "deflection": deflection}


def actuator_metrics(theta, dtheta, d2theta, u, du, d2u, K, M_m, D_m) -> dict:
    """Figures of one actuator for many (K, M_m, D_m) triples.

    Signals: (N,) arrays of the actuator; K, M_m, D_m: (T,) arrays. Returns metric -> (T,).
    """
    K, M_m, D_m = (np.asarray(a, float) for a in (K, M_m, D_m))
    T, N = K.shape[0], u.shape[0]
    out = {m: np.empty(T) for m in METRICS}
    out["peak_deflection"] = np.abs(u).max() * (1.0 / K)
    step = max(1, CHUNK_ELEMENTS // max(N, 1))
    for lo in range(0, T, step):
        sl = slice(lo, min(lo + step, T))
        c = (1.0 / K[sl])[:, None]
        dqm = c * du[None, :]
        dqm += dtheta[None, :]
        tau = c * d2u[None, :]
        tau += d2theta[None, :]                      # d2q_m
        tau *= M_m[sl, None]
        tau += D_m[sl, None] * dqm
        tau += u[None, :]
        out["peak_tau"][sl] = np.maximum(tau.max(axis=1), -tau.min(axis=1))
        out["rms_tau"][sl] = np.sqrt(np.einsum("ij,ij->i", tau, tau) / N)
        out["peak_motor_speed"][sl] = np.maximum(dqm.max(axis=1), -dqm.min(axis=1))
        tau *= dqm
        out["peak_power"][sl] = np.maximum(tau.max(axis=1), -tau.min(axis=1))
    return out


def design_metrics(res, K, M_m, D_m) -> dict:
    """Figures of every design: K, M_m, D_m (S, L) -> metric -> (S, L).

    res: solved signals (N, L) (a seapkm.Results or a dict of SIGNALS). Per actuator, the
    distinct (K, M_m, D_m) triples are evaluated once (see the module docstring).
    """
    get = res.__getitem__ if isinstance(res, dict) else (lambda k: getattr(res, k))
    sig = {k: np.asarray(get(k), float) for k in SIGNALS}
    K, M_m, D_m = (np.atleast_2d(np.asarray(a, float)) for a in (K, M_m, D_m))
    S, L = K.shape
    if sig["u"].ndim != 2 or sig["u"].shape[1] != L:
        raise ValueError(f"design_metrics: {L} actuators in the designs, signals of shape {sig['u'].shape}")
    out = {m: np.empty((S, L)) for m in METRICS}
    for i in range(L):
        triples = np.column_stack([K[:, i], M_m[:, i], D_m[:, i]])
        unique, inverse = np.unique(triples, axis=0, return_inverse=True)
        m = actuator_metrics(*(sig[k][:, i] for k in SIGNALS), unique[:, 0], unique[:, 1], unique[:, 2])
        inverse = np.asarray(inverse).reshape(-1)
        for name in METRICS:
            out[name][:, i] = m[name][inverse]
    return out
