"""Serial chains: the `Chain` model and batch algorithms computed in C++.

Joints and bodies are described in the home configuration (all joint values 0), world coordinates.
Twists are (omega; v), wrenches (moment; force): angular part first (docs/conventions.md).
"""

from __future__ import annotations

import numpy as np

from seapkm import _core
from seapkm._validate import as_matrix3, as_vector, check_finite, fail

__all__ = [
    "Chain",
    "chain_forward_kinematics",
    "chain_twist_derivatives",
    "chain_jacobian_derivatives",
    "chain_inverse_dynamics_dt",
]

_JOINT_KEYS = {"type", "axis", "point", "limits", "actuated", "name"}
_BODY_KEYS = {"mass", "com", "inertia", "name"}


def joint_spec(joint: dict, where: str) -> "_core.JointSpec":
    """Convert a joint dict to the C++ JointSpec; errors name the field path."""
    if not isinstance(joint, dict):
        fail(where, "expected a mapping with 'type' and 'axis'")
    unknown = set(joint) - _JOINT_KEYS
    if unknown:
        fail(f"{where}.{sorted(unknown, key=str)[0]}", "unknown field")
    spec = _core.JointSpec()
    kind = joint.get("type")
    if kind == "revolute":
        spec.type = _core.JointType.revolute
        if "point" not in joint:
            fail(f"{where}.point", "missing (a revolute joint needs a point on its axis)")
        spec.point = as_vector(joint["point"], 3, f"{where}.point")
    elif kind == "prismatic":
        spec.type = _core.JointType.prismatic
        if "point" in joint:
            as_vector(joint["point"], 3, f"{where}.point")
    else:
        fail(f"{where}.type", f"expected 'revolute' or 'prismatic', got {kind!r}")
    if "axis" not in joint:
        fail(f"{where}.axis", "missing")
    spec.axis = as_vector(joint["axis"], 3, f"{where}.axis")
    if "limits" in joint and joint["limits"] is not None:
        lo, hi = as_vector(joint["limits"], 2, f"{where}.limits", allow_inf=True)
        spec.lower, spec.upper = float(lo), float(hi)
    return spec


def body_spec(body: dict, where: str) -> "_core.BodySpec":
    """Convert a body dict to the C++ BodySpec; a massless body may omit com and inertia."""
    if not isinstance(body, dict):
        fail(where, "expected a mapping with 'mass'")
    unknown = set(body) - _BODY_KEYS
    if unknown:
        fail(f"{where}.{sorted(unknown, key=str)[0]}", "unknown field")
    if "mass" not in body:
        fail(f"{where}.mass", "missing")
    spec = _core.BodySpec()
    mass = as_vector([body["mass"]], 1, f"{where}.mass")[0]
    spec.mass = float(mass)
    if mass != 0.0 or "com" in body:
        if "com" not in body:
            fail(f"{where}.com", "missing")
        spec.com = as_vector(body["com"], 3, f"{where}.com")
    if mass != 0.0 or "inertia" in body:
        if "inertia" not in body:
            fail(f"{where}.inertia", "missing")
        spec.inertia = as_matrix3(body["inertia"], f"{where}.inertia")
    return spec


class Chain:
    """A serial chain of revolute and prismatic joints with rigid bodies.

    Parameters
    ----------
    joints : list of dict
        ``{"type": "revolute", "axis": [..], "point": [..]}`` or ``{"type": "prismatic", "axis": [..]}``,
        optional ``"limits": [lo, hi]``; world coordinates at home.
    bodies : list of dict
        ``{"mass": m, "com": [..], "inertia": [[..], [..], [..]]}`` (inertia about the COM, world axes
        at home) or ``{"mass": 0}``; body k moves with joint k.
    gravity : (3,) array, world.
    tip : (4, 4) array, optional
        Home pose of the terminal frame (world); defaults to the last body's frame.
    """

    def __init__(self, joints, bodies, gravity=(0.0, 0.0, -9.81), tip=None, _where: str = ""):
        if not isinstance(joints, (list, tuple)):
            fail(f"{_where}joints", "expected a list of joints")
        if not isinstance(bodies, (list, tuple)):
            fail(f"{_where}bodies", "expected a list of bodies")
        self.joints = [dict(j) if isinstance(j, dict) else j for j in joints]
        self.bodies = [dict(b) if isinstance(b, dict) else b for b in bodies]
        jspecs = [joint_spec(j, f"{_where}joints[{k}]") for k, j in enumerate(joints)]
        bspecs = [body_spec(b, f"{_where}bodies[{k}]") for k, b in enumerate(bodies)]
        g = as_vector(gravity, 3, "gravity")
        tip_matrix = None
        if tip is not None:
            tip_matrix = np.asarray(tip, dtype=float)
            if tip_matrix.shape != (4, 4):
                fail("tip", f"expected a (4, 4) homogeneous matrix, got shape {tip_matrix.shape}")
            check_finite(tip_matrix, "tip")
        try:
            self._model = _core.ChainModel(jspecs, bspecs, g, tip_matrix)
        except ValueError as e:
            raise ValueError(f"{_where}{e}") from None
        self.gravity = g

    @property
    def n(self) -> int:
        """Number of joints (= bodies)."""
        return self._model.n

    @property
    def screws(self) -> np.ndarray:
        """(n, 6) joint screws (e; p x e) or (0; e), world, at home."""
        return self._model.Y

    @property
    def body_frames_home(self) -> np.ndarray:
        """(n, 4, 4) home poses of the body frames the library chose (world)."""
        return self._model.body_frames_home

    @property
    def spatial_inertias(self) -> np.ndarray:
        """(n, 6, 6) body inertias in the body frames."""
        return self._model.spatial_inertias

    def __repr__(self) -> str:
        kinds = "".join("R" if j["type"] == "revolute" else "P" for j in self.joints)
        return f"Chain(n={self.n}, joints={kinds})"


def _batch(chain: Chain, arrays: dict[str, object]):
    """Validate (n,) or (N, n) float arrays; return them as (N, n) C-contiguous plus a squeeze flag."""
    n = chain.n
    out = {}
    single = None
    for name, value in arrays.items():
        a = np.asarray(value, dtype=float)
        if a.ndim == 1:
            a = a[None, :]
            is_single = True
        elif a.ndim == 2:
            is_single = False
        else:
            raise ValueError(f"{name}: expected shape ({n},) or (N, {n}), got {a.shape}")
        if a.shape[1] != n:
            raise ValueError(f"{name}: expected {n} joint values per sample, got shape {np.shape(value)}")
        if single is None:
            single, N = is_single, a.shape[0]
        elif is_single != single or a.shape[0] != N:
            raise ValueError(f"{name}: shape {np.shape(value)} does not match the other inputs")
        check_finite(a, name)
        out[name] = np.ascontiguousarray(a)
    return out, single


def chain_forward_kinematics(chain: Chain, q):
    """World poses of all bodies: q (n,) -> (n, 4, 4); q (N, n) -> (N, n, 4, 4)."""
    a, single = _batch(chain, {"q": q})
    C = _core._chain_forward_kinematics(chain._model, a["q"])
    return C[0] if single else C


def chain_twist_derivatives(chain: Chain, q, dq, d2q, d3q, d4q, include_gravity: bool = False):
    """Body-fixed twists of all bodies and their first three time derivatives.

    Returns ``(V, dV, d2V, d3V)``, each (n, 6) or (N, n, 6). With ``include_gravity`` the base has the
    apparent acceleration (0; -g), as in the inverse dynamics: dV, d2V, d3V are then the twist
    derivatives of a base accelerating upwards at g (not the time derivatives of the returned dV
    along a motion with a base at rest), which is what the inverse dynamics needs.
    """
    a, single = _batch(chain, {"q": q, "dq": dq, "d2q": d2q, "d3q": d3q, "d4q": d4q})
    out = _core._chain_twist_derivatives(chain._model, *a.values(), bool(include_gravity))
    return tuple(o[0] for o in out) if single else out


def chain_jacobian_derivatives(chain: Chain, q, dq, d2q, d3q):
    """Terminal-frame Jacobian J (V_tip = J dq) and dJ, d2J, d3J, each (6, n) or (N, 6, n)."""
    a, single = _batch(chain, {"q": q, "dq": dq, "d2q": d2q, "d3q": d3q})
    out = _core._chain_jacobian_derivatives(chain._model, *a.values())
    return tuple(o[0] for o in out) if single else out


def chain_inverse_dynamics_dt(chain: Chain, q, dq, d2q, d3q, d4q, tip_wrench=None):
    """Inverse dynamics Q and its first and second time derivatives dQ, d2Q.

    Inputs are (n,) or (N, n) (a leading time axis); outputs match. ``tip_wrench`` is optional,
    (3, 6) or (N, 3, 6): the wrench the terminal body exerts on its environment and its first two
    time derivatives, in the terminal frame, (moment; force).
    """
    a, single = _batch(chain, {"q": q, "dq": dq, "d2q": d2q, "d3q": d3q, "d4q": d4q})
    tip = None
    if tip_wrench is not None:
        N = a["q"].shape[0]
        tip = np.asarray(tip_wrench, dtype=float)
        if tip.shape == (3, 6):
            tip = np.broadcast_to(tip, (N, 3, 6))
        if tip.shape != (N, 3, 6):
            raise ValueError(f"tip_wrench: expected shape (3, 6) or ({N}, 3, 6), got {np.shape(tip_wrench)}")
        check_finite(tip, "tip_wrench")
        tip = np.ascontiguousarray(tip)
    Q, dQ, d2Q = _core._chain_inverse_dynamics_dt(chain._model, *a.values(), tip)
    if single:
        return Q[0], dQ[0], d2Q[0]
    return Q, dQ, d2Q
