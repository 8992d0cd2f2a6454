"""Time derivatives of the serial-chain algorithms against finite differences in time.

Along smooth analytic trajectories q(t) = a sin(w t + phi) + b t^2 (derivatives analytic to any
order) every returned derivative must equal the central difference of the quantity one order
lower: dQ ~ D Q, d2Q ~ D dQ, dV ~ D V, ..., d3J ~ D d2J. All stencil samples of one chain are
evaluated in a single batch call (N, n); the batch result is also checked against per-sample calls.

Error model (f = compared quantity, scale s = 1 + max |f| over the samples):
- 3-point central difference, step H2: truncation H2^2/6 |f'''| + roundoff ~eps |f| / H2. With
  H2 = 5e-6 roundoff (~2e-11 s) and truncation (~4e-12 |f'''|, f''' up to ~1e2 s on the 10-joint
  chains) balance; measured worst 2.0e-10 relative. Tolerance TOL2 = 2e-8 relative (100x margin).
- 5-point stencil (4th order), step H4: truncation H4^4/30 |f^(5)| + roundoff ~eps |f| / H4. With
  H4 = 2e-4: truncation ~5e-17 |f^(5)| is negligible, roundoff ~1e-12 s; measured worst 4.9e-12.
  Tolerance TOL4 = 2e-10 relative (40x margin): 100x tighter than the 3-point test.
A missing term in a derivative recursion (e.g. one of the ad-products) gives errors of order 1e-2 s
or more, far above both tolerances (see the guard test at the end).
"""

from __future__ import annotations

import numpy as np
import pytest

import seapkm
from chain_references import (
    G_EARTH,
    STENCIL2,
    STENCIL4,
    Trajectory,
    random_chain,
    random_pose,
    stencil_apply,
    stencil_times,
)

H2, TOL2 = 5e-6, 2e-8
H4, TOL4 = 2e-4, 2e-10
STENCILS = {"3-point": (STENCIL2, H2, TOL2), "5-point": (STENCIL4, H4, TOL4)}
N_SAMPLES = 4

# (seed, n, with_tip, random gravity)
CASES = [(s, 1 + (3 * s) % 10, s % 3 == 2, s % 2 == 1) for s in range(14)]
CASES.append((100, 10, False, False))
CASES.append((101, 10, True, True))


class TipLoad:
    """W(t) = W0 + W1 sin(w t) + W2 t with analytic W, dW, d2W: (N, 3, 6)."""

    def __init__(self, rng):
        self.W0, self.W1, self.W2 = (rng.normal(size=6) * 3 for _ in range(3))
        self.w = rng.uniform(0.5, 2.0)

    def __call__(self, t):
        t = np.asarray(t, dtype=float)[:, None]
        W = self.W0 + self.W1 * np.sin(self.w * t) + self.W2 * t
        dW = self.W1 * self.w * np.cos(self.w * t) + self.W2
        d2W = -self.W1 * self.w**2 * np.sin(self.w * t)
        return np.stack([W, dW, d2W], axis=1)


def evaluate(chain, traj, load, t):
    """All library outputs at times t, from batch calls."""
    q, dq, d2q, d3q, d4q = traj.state(t)
    out = {}
    out["Q"], out["dQ"], out["d2Q"] = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
    out["QW"], out["dQW"], out["d2QW"] = seapkm.chain_inverse_dynamics_dt(
        chain, q, dq, d2q, d3q, d4q, tip_wrench=load(t)
    )
    out["V"], out["dV"], out["d2V"], out["d3V"] = seapkm.chain_twist_derivatives(chain, q, dq, d2q, d3q, d4q)
    _, out["dVg"], out["d2Vg"], out["d3Vg"] = seapkm.chain_twist_derivatives(
        chain, q, dq, d2q, d3q, d4q, include_gravity=True
    )
    out["J"], out["dJ"], out["d2J"], out["d3J"] = seapkm.chain_jacobian_derivatives(chain, q, dq, d2q, d3q)
    out["C"] = seapkm.chain_forward_kinematics(chain, q)
    return out


# (quantity, its derivative): the derivative must equal the time difference of the quantity
PAIRS = [
    ("Q", "dQ"),
    ("dQ", "d2Q"),
    ("QW", "dQW"),
    ("dQW", "d2QW"),
    ("V", "dV"),
    ("dV", "d2V"),
    ("d2V", "d3V"),
    ("J", "dJ"),
    ("dJ", "d2J"),
    ("d2J", "d3J"),
]


def build(case):
    seed, n, with_tip, random_g = case
    rng = np.random.default_rng(2000 + seed)
    gravity = rng.normal(size=3) * 6.0 if random_g else G_EARTH
    tip = random_pose(rng) if with_tip else None
    chain = random_chain(rng, n=n, gravity=gravity, tip=tip)
    traj = Trajectory(rng, chain.n)
    load = TipLoad(rng)
    t = rng.uniform(-2.0, 2.0, N_SAMPLES)
    return chain, traj, load, t


@pytest.fixture(scope="module")
def evaluated():
    """Per case: chain, traj, load, centre times, values at the centres, values at each stencil."""
    out = []
    for case in CASES:
        chain, traj, load, t = build(case)
        centre = evaluate(chain, traj, load, t)
        stencil_vals = {name: evaluate(chain, traj, load, stencil_times(t, h, st)) for name, (st, h, _) in STENCILS.items()}
        out.append((case, chain, traj, load, t, centre, stencil_vals))
    return out


WORST: dict = {}


@pytest.mark.parametrize("stencil", list(STENCILS))
@pytest.mark.parametrize("f,df", PAIRS, ids=[f"{b}=D{a}" for a, b in PAIRS])
def test_derivative_equals_central_difference(evaluated, stencil, f, df):
    st, h, tol = STENCILS[stencil]
    worst = 0.0
    for case, chain, _, _, t, centre, vals in evaluated:
        fd = stencil_apply(vals[stencil][f], len(t), h, st)
        ref = centre[df]
        scale = 1.0 + np.max(np.abs(ref))
        e = float(np.max(np.abs(fd - ref)) / scale)
        assert e < tol, f"case {case} {chain!r}: {df} vs {stencil} difference of {f}: rel err {e:.2e}"
        worst = max(worst, e)
    WORST[(stencil, df)] = worst
    print(f"\nworst rel err {df} vs {stencil} D{f}: {worst:.2e}")


def test_batch_equals_per_sample_calls(evaluated):
    # the batch loop runs the same code per row: results must be bitwise identical
    for case, chain, traj, load, t, centre, _ in evaluated[:8]:
        for i, ti in enumerate(t):
            q, dq, d2q, d3q, d4q = traj.state(float(ti))
            Q, dQ, d2Q = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
            QW, dQW, d2QW = seapkm.chain_inverse_dynamics_dt(
                chain, q, dq, d2q, d3q, d4q, tip_wrench=load(np.array([ti]))[0]
            )
            V, dV, d2V, d3V = seapkm.chain_twist_derivatives(chain, q, dq, d2q, d3q, d4q)
            J, dJ, d2J, d3J = seapkm.chain_jacobian_derivatives(chain, q, dq, d2q, d3q)
            C = seapkm.chain_forward_kinematics(chain, q)
            single = dict(Q=Q, dQ=dQ, d2Q=d2Q, QW=QW, dQW=dQW, d2QW=d2QW, V=V, dV=dV, d2V=d2V, d3V=d3V,
                          J=J, dJ=dJ, d2J=d2J, d3J=d3J, C=C)
            for key, val in single.items():
                np.testing.assert_array_equal(centre[key][i], val, err_msg=f"case {case} sample {i} {key}")


def test_fd_check_detects_a_wrong_derivative(evaluated):
    # guard: dV without its velocity-product terms (the recursion run with dq = 0, i.e. only the
    # X_i d2q_i terms transported outwards) must be rejected by the same comparison
    case, chain, traj, load, t, centre, vals = evaluated[-1]
    q, dq, d2q, d3q, d4q = traj.state(t)
    _, dV_naive, _, _ = seapkm.chain_twist_derivatives(chain, q, 0 * dq, d2q, d3q, d4q)
    st, h, _ = STENCILS["5-point"]
    fd = stencil_apply(vals["5-point"]["V"], len(t), h, st)
    e = np.max(np.abs(fd - dV_naive)) / (1 + np.max(np.abs(dV_naive)))
    assert e > 1e-3


def test_twists_consistent_with_pose_differences(evaluated):
    # V_i^ = C_i^-1 dC_i/dt: the twists themselves against 5-point differences of the FK poses
    st, h, _ = STENCILS["5-point"]
    for case, chain, _, _, t, centre, vals in evaluated:
        dC = stencil_apply(vals["5-point"]["C"], len(t), h, st)  # (N, n, 4, 4)
        Cinv = np.linalg.inv(centre["C"])
        Vhat = Cinv @ dC
        w = np.stack([Vhat[..., 2, 1], Vhat[..., 0, 2], Vhat[..., 1, 0]], axis=-1)
        v = Vhat[..., :3, 3]
        V_fd = np.concatenate([w, v], axis=-1)
        ref = centre["V"]
        e = np.max(np.abs(V_fd - ref)) / (1 + np.max(np.abs(ref)))
        assert e < TOL4, f"case {case}: V vs pose differences rel err {e:.2e}"


def test_jacobian_maps_joint_rates_to_terminal_twist(evaluated):
    # J dq = V_n, and its derivatives: dJ dq + J d2q = dV_n (exact identities, roundoff only:
    # 1e-12 relative to the O(10) magnitudes)
    for case, chain, traj, _, t, centre, _ in evaluated:
        q, dq, d2q, d3q, d4q = traj.state(t)
        Vn = np.einsum("nij,nj->ni", centre["J"], dq)
        dVn = np.einsum("nij,nj->ni", centre["dJ"], dq) + np.einsum("nij,nj->ni", centre["J"], d2q)
        d2Vn = (np.einsum("nij,nj->ni", centre["d2J"], dq) + 2 * np.einsum("nij,nj->ni", centre["dJ"], d2q)
                + np.einsum("nij,nj->ni", centre["J"], d3q))
        d3Vn = (np.einsum("nij,nj->ni", centre["d3J"], dq) + 3 * np.einsum("nij,nj->ni", centre["d2J"], d2q)
                + 3 * np.einsum("nij,nj->ni", centre["dJ"], d3q) + np.einsum("nij,nj->ni", centre["J"], d4q))
        for got, key in ((Vn, "V"), (dVn, "dV"), (d2Vn, "d2V"), (d3Vn, "d3V")):
            ref = centre[key][:, -1]
            e = np.max(np.abs(got - ref)) / (1 + np.max(np.abs(ref)))
            assert e < 1e-12, f"case {case}: {key} of terminal body from J-derivatives, rel err {e:.2e}"


def accelerated_base_chain(chain):
    """The chain behind three massless prismatic joints x, y, z at the base, without gravity."""
    joints = [{"type": "prismatic", "axis": list(e)} for e in np.eye(3)] + chain.joints
    bodies = [{"mass": 0.0}] * 3 + chain.bodies
    tip = seapkm.chain_forward_kinematics(chain, np.zeros(chain.n))[-1]  # keep the terminal frame
    return seapkm.Chain(joints, bodies, gravity=[0.0, 0.0, 0.0], tip=tip)


def test_gravity_equals_a_base_accelerating_against_it(evaluated):
    # Equivalence principle: with the base at rest at t0 but accelerating with -g (base joints
    # p = -g (t - t0)^2 / 2: p = dp = 0, d2p = -g, d3p = d4p = 0) and no gravity, the twists and their
    # derivatives equal include_gravity=True outputs, and Q, dQ, d2Q equal the gravity results (forces
    # are invariant under the base's velocity). Exact identity: roundoff only, 1e-12 relative.
    for case, chain, traj, load, t, centre, _ in evaluated:
        aug = accelerated_base_chain(chain)
        N = len(t)
        q, dq, d2q, d3q, d4q = traj.state(t)
        z = np.zeros((N, 3))
        g = np.tile(-np.asarray(chain.gravity), (N, 1))
        args = (np.hstack([z, q]), np.hstack([z, dq]), np.hstack([g, d2q]), np.hstack([z, d3q]), np.hstack([z, d4q]))
        Q, dQ, d2Q = seapkm.chain_inverse_dynamics_dt(aug, *args)
        V, dV, d2V, d3V = seapkm.chain_twist_derivatives(aug, *args)
        pairs = [(Q[:, 3:], "Q"), (dQ[:, 3:], "dQ"), (d2Q[:, 3:], "d2Q"), (V[:, 3:], "V"),
                 (dV[:, 3:], "dVg"), (d2V[:, 3:], "d2Vg"), (d3V[:, 3:], "d3Vg")]
        for got, key in pairs:
            ref = centre[key]
            e = np.max(np.abs(got - ref)) / (1 + np.max(np.abs(ref)))
            assert e < 1e-12, f"case {case}: {key} vs accelerated base, rel err {e:.2e}"


def test_gravity_adds_body_frame_gravity_to_dV(evaluated):
    # dV with gravity = dV + (0; R^T (-g)), R the body orientation from forward kinematics
    for case, chain, _, _, t, centre, _ in evaluated:
        R = centre["C"][..., :3, :3]
        shift = np.concatenate([np.zeros(R.shape[:-2] + (3,)), -np.einsum("nkji,j->nki", R, chain.gravity)], axis=-1)
        np.testing.assert_allclose(centre["dVg"] - centre["dV"], shift, rtol=0, atol=1e-12, err_msg=f"case {case}")
