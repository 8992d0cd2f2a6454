"""Reference helpers for the serial-chain tests (not a test module).

- `random_chain`: seeded random chains (mixed revolute/prismatic joints, random axes and points,
  physical inertias, some massless bodies) as the plain dicts `seapkm.Chain` takes.
- `to_pinocchio`: the same chain as a Pinocchio model, built independently of seapkm, whose joint
  frames have world orientation at home and origin at the joint point (revolute) or at the previous
  origin (prismatic). Pinocchio orders twists [v; w] and forces [f; m]: `swap6` converts.
- `Trajectory`: q(t) = a sin(w t + phi) + b t^2 with all derivatives analytic.
- finite-difference stencils and small Lie-group helpers written from scratch in numpy.
"""

from __future__ import annotations

import numpy as np

import seapkm

G_EARTH = np.array([0.0, 0.0, -9.81])


# ----------------------------------------------------------------------------------------------
# random chains


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (QR of a Gaussian matrix, sign-fixed, det +1)."""
    Qm, Rm = np.linalg.qr(rng.normal(size=(3, 3)))
    Qm = Qm * np.sign(np.diag(Rm))
    if np.linalg.det(Qm) < 0:
        Qm[:, 0] = -Qm[:, 0]
    return Qm


def random_inertia(rng: np.random.Generator, lo: float = 0.005, hi: float = 0.2) -> np.ndarray:
    """A physical rotational inertia about the COM: R diag(y+z, x+z, x+y) R^T, x, y, z > 0.

    Principal moments of this form always satisfy the triangle inequality (it is the inertia of a
    positive mass distribution with second moments x, y, z along the principal axes)."""
    x, y, z = rng.uniform(lo, hi, size=3)
    R = random_rotation(rng)
    I = R @ np.diag([y + z, x + z, x + y]) @ R.T
    return 0.5 * (I + I.T)


def random_unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_chain_spec(
    rng: np.random.Generator,
    n: int | None = None,
    massless_fraction: float = 0.2,
    p_prismatic: float = 0.35,
    types: str | None = None,
    unnormalised_axes: bool = True,
):
    """Random (joints, bodies) dicts. `types` like "RRPR" forces the joint types.

    Axes are random directions; with `unnormalised_axes` they get a random length in [0.3, 3] (the
    library normalises them). Points and COMs lie within about a metre of the origin; masses in
    [0.2, 3] kg; each body is massless with probability `massless_fraction` (as {"mass": 0})."""
    if types is None:
        if n is None:
            n = int(rng.integers(1, 11))
        types = "".join("P" if rng.random() < p_prismatic else "R" for _ in range(n))
    joints, bodies = [], []
    for t in types:
        axis = random_unit(rng)
        if unnormalised_axes:
            axis = axis * rng.uniform(0.3, 3.0)
        if t == "R":
            joints.append({"type": "revolute", "axis": axis.tolist(), "point": rng.uniform(-0.6, 0.6, 3).tolist()})
        else:
            joints.append({"type": "prismatic", "axis": axis.tolist()})
        if rng.random() < massless_fraction:
            bodies.append({"mass": 0.0})
        else:
            bodies.append(
                {
                    "mass": float(rng.uniform(0.2, 3.0)),
                    "com": rng.uniform(-0.8, 0.8, 3).tolist(),
                    "inertia": random_inertia(rng).tolist(),
                }
            )
    return joints, bodies


def random_chain(rng, n=None, gravity=G_EARTH, tip=None, **kw):
    joints, bodies = random_chain_spec(rng, n, **kw)
    return seapkm.Chain(joints=joints, bodies=bodies, gravity=gravity, tip=tip)


def random_pose(rng: np.random.Generator, scale: float = 0.5) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng)
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T


def random_state(rng: np.random.Generator, chain, N: int | None = None, scale: float = 1.0):
    """Random q (revolute in [-pi, pi], prismatic in [-0.5, 0.5]) and Gaussian dq..d4q."""
    n = chain.n
    shape = (n,) if N is None else (N, n)
    is_rev = np.array([j["type"] == "revolute" for j in chain.joints])
    q = np.where(is_rev, rng.uniform(-np.pi, np.pi, shape), rng.uniform(-0.5, 0.5, shape))
    dqs = [scale * rng.normal(size=shape) for _ in range(4)]
    return (q, *dqs)


# ----------------------------------------------------------------------------------------------
# Pinocchio conversion (independent of seapkm's internals: uses the dicts only)


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def to_pinocchio(joints, bodies, gravity, tip=None):
    """A Pinocchio model of the chain; joint k is Pinocchio joint id k + 1.

    Returns (model, tip_frame_id or None). With `tip` (home pose, world), a Pinocchio frame is
    attached to the last joint at that pose."""
    import pinocchio as pin

    model = pin.Model()
    parent = 0
    prev_origin = np.zeros(3)
    origins = []
    for k, (j, b) in enumerate(zip(joints, bodies)):
        axis = unit(j["axis"])
        if j["type"] == "revolute":
            origin = np.asarray(j["point"], dtype=float)
            jm = pin.JointModelRevoluteUnaligned(axis)
        else:
            origin = prev_origin.copy()
            jm = pin.JointModelPrismaticUnaligned(axis)
        placement = pin.SE3(np.eye(3), origin - prev_origin)
        jid = model.addJoint(parent, jm, placement, f"joint{k}")
        mass = float(b["mass"])
        if mass > 0:
            com = np.asarray(b["com"], dtype=float) - origin
            I = np.asarray(b["inertia"], dtype=float)
            model.appendBodyToJoint(jid, pin.Inertia(mass, com, I), pin.SE3.Identity())
        parent = jid
        prev_origin = origin
        origins.append(origin)
    model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
    frame_id = None
    if tip is not None:
        tip = np.asarray(tip, dtype=float)
        # the last joint frame at home is (I, origin): placement of the tip relative to it
        jMf = pin.SE3(tip[:3, :3], tip[:3, 3] - origins[-1])
        frame_id = model.addFrame(pin.Frame("tip", parent, jMf, pin.FrameType.OP_FRAME))
    return model, frame_id


def chain_to_pinocchio(chain, tip=None):
    return to_pinocchio(chain.joints, chain.bodies, chain.gravity, tip)


def swap6(x: np.ndarray) -> np.ndarray:
    """Swap the 3-halves of 6-vectors along the first axis: [v; w] <-> [w; v]."""
    x = np.asarray(x)
    return np.concatenate([x[3:6], x[0:3]], axis=0)


# ----------------------------------------------------------------------------------------------
# trajectories


class Trajectory:
    """q(t) = a sin(w t + phi) + b t^2, per joint, with analytic derivatives of any order."""

    def __init__(self, rng: np.random.Generator, n: int, amp: float = 1.0, freq=(0.5, 2.0)):
        self.a = amp * rng.uniform(0.3, 1.0, n) * rng.choice([-1.0, 1.0], n)
        self.w = rng.uniform(*freq, n)
        self.phi = rng.uniform(0, 2 * np.pi, n)
        self.b = rng.uniform(-0.3, 0.3, n)

    def derivative(self, t, order: int) -> np.ndarray:
        """The order-th derivative at times t (scalar -> (n,), array (N,) -> (N, n))."""
        t = np.asarray(t, dtype=float)
        tt = t[..., None]
        arg = self.w * tt + self.phi
        # d^k/dt^k sin(x) = sin(x + k pi/2)
        s = self.a * self.w**order * np.sin(arg + order * np.pi / 2)
        if order == 0:
            s = s + self.b * tt**2
        elif order == 1:
            s = s + 2 * self.b * tt
        elif order == 2:
            s = s + 2 * self.b + 0 * tt
        return s

    def state(self, t, orders: int = 5):
        """(q, dq, ..., up to order orders-1) at times t."""
        return tuple(self.derivative(t, k) for k in range(orders))


# ----------------------------------------------------------------------------------------------
# finite differences

# central stencils for the first derivative: offsets (in steps h) and weights (divide by h)
STENCIL2 = (np.array([-1.0, 1.0]), np.array([-0.5, 0.5]))
STENCIL4 = (np.array([-2.0, -1.0, 1.0, 2.0]), np.array([1.0, -8.0, 8.0, -1.0]) / 12.0)


def stencil_times(t: np.ndarray, h: float, stencil) -> np.ndarray:
    """All evaluation times, shape (len(t) * len(offsets),), sample-major."""
    offsets, _ = stencil
    return (np.asarray(t)[:, None] + h * offsets[None, :]).reshape(-1)


def stencil_apply(values: np.ndarray, n_samples: int, h: float, stencil) -> np.ndarray:
    """Derivative from values at stencil_times (leading axis sample-major)."""
    offsets, weights = stencil
    v = np.asarray(values).reshape((n_samples, len(offsets)) + np.shape(values)[1:])
    return np.tensordot(weights, v, axes=([0], [1])) / h


# ----------------------------------------------------------------------------------------------
# Lie-group helpers (numpy, from the formulas in docs/theory.md section 1)


def skew(a) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def vee(S) -> np.ndarray:
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def pose_inverse(T: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out
