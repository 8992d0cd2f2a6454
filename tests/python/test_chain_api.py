"""The Python API of the serial-chain part: shapes, dtypes, input conversion and validation.

Error messages must name the offending argument or field path ('d2q', 'joints[2].axis',
'bodies[1].inertia', ...), so that a user can find the mistake in a large model description.
"""

from __future__ import annotations

import copy
import re

import numpy as np
import pytest

import seapkm
from chain_references import random_chain_spec, random_inertia, random_pose, random_state

N_JOINTS = 4


@pytest.fixture(scope="module")
def spec():
    rng = np.random.default_rng(6000)
    joints, bodies = random_chain_spec(rng, types="RPRR", massless_fraction=0.0)
    return joints, bodies


@pytest.fixture(scope="module")
def chain(spec):
    return seapkm.Chain(*spec, gravity=[0.3, -0.2, -9.81])


@pytest.fixture(scope="module")
def batch(chain):
    return random_state(np.random.default_rng(6001), chain, N=7)


ALGOS = {
    # name: (function, number of joint-value inputs, per-sample output shapes for n joints)
    "inverse_dynamics": (seapkm.chain_inverse_dynamics_dt, 5, lambda n: [(n,)] * 3),
    "twists": (seapkm.chain_twist_derivatives, 5, lambda n: [(n, 6)] * 4),
    "jacobians": (seapkm.chain_jacobian_derivatives, 4, lambda n: [(6, n)] * 4),
    "forward_kinematics": (seapkm.chain_forward_kinematics, 1, lambda n: [(n, 4, 4)]),
}
ARG_NAMES = ["q", "dq", "d2q", "d3q", "d4q"]


def field(path: str, allow_index: bool = False) -> str:
    """Regex: the message starts with exactly this field path (not a longer path); with
    `allow_index` an element index may follow ('bodies[1].inertia[0]' names a row)."""
    return "^" + re.escape(path) + (r"(\[\d+\])*" if allow_index else "") + r"(?![\w\[.])"


def as_tuple(out):
    return out if isinstance(out, tuple) else (out,)


# ----------------------------------------------------------------------------------------------
# shapes, dtypes, batch semantics


def test_chain_properties(chain, spec):
    assert chain.n == N_JOINTS
    assert repr(chain) == "Chain(n=4, joints=RPRR)"
    Y = np.asarray(chain.screws)
    assert Y.shape == (4, 6)
    # screws are (e; p x e) for revolute, (0; e) for prismatic, with unit e
    joints = spec[0]
    for k, j in enumerate(joints):
        e = np.asarray(j["axis"]) / np.linalg.norm(j["axis"])
        ref = np.concatenate([e, np.cross(j["point"], e)]) if j["type"] == "revolute" else np.concatenate([np.zeros(3), e])
        np.testing.assert_allclose(Y[k], ref, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(chain.gravity, [0.3, -0.2, -9.81])


def test_chain_home_frames_and_inertias_are_readable(chain):
    A = np.asarray(chain.body_frames_home)
    M = np.asarray(chain.spatial_inertias)
    assert A.shape == (4, 4, 4) and A.dtype == np.float64
    assert M.shape == (4, 6, 6) and M.dtype == np.float64
    # home frames are the forward kinematics at q = 0; inertias symmetric
    np.testing.assert_allclose(A, seapkm.chain_forward_kinematics(chain, np.zeros(4)), rtol=0, atol=1e-15)
    np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), rtol=0, atol=1e-14)


@pytest.mark.parametrize("algo", list(ALGOS))
def test_single_sample_shapes_and_dtype(chain, batch, algo):
    fn, k, shapes = ALGOS[algo]
    out = as_tuple(fn(chain, *(x[0] for x in batch[:k])))
    assert [o.shape for o in out] == shapes(chain.n)
    assert all(o.dtype == np.float64 for o in out)


@pytest.mark.parametrize("algo", list(ALGOS))
def test_batch_shapes_and_equality_with_per_sample_calls(chain, batch, algo):
    fn, k, shapes = ALGOS[algo]
    N = batch[0].shape[0]
    out = as_tuple(fn(chain, *batch[:k]))
    assert [o.shape for o in out] == [(N,) + s for s in shapes(chain.n)]
    assert all(o.dtype == np.float64 for o in out)
    for i in range(N):
        single = as_tuple(fn(chain, *(x[i] for x in batch[:k])))
        for a, b in zip(out, single):
            np.testing.assert_array_equal(a[i], b)  # same code per row: bitwise equal


@pytest.mark.parametrize("algo", list(ALGOS))
def test_empty_batch_gives_empty_outputs(chain, algo):
    fn, k, shapes = ALGOS[algo]
    out = as_tuple(fn(chain, *[np.zeros((0, chain.n))] * k))
    assert [o.shape for o in out] == [(0,) + s for s in shapes(chain.n)]


def test_integer_and_list_inputs_are_accepted_and_equal_float_inputs(spec):
    joints, bodies = spec
    # a model given with integers only
    int_joints = [{"type": "revolute", "axis": [0, 0, 1], "point": [0, 0, 0]},
                  {"type": "prismatic", "axis": [1, 0, 0]}]
    int_bodies = [{"mass": 2, "com": [1, 0, 0], "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
                  {"mass": 1, "com": [2, 0, 0], "inertia": [[1, 0, 0], [0, 2, 0], [0, 0, 2]]}]
    c_int = seapkm.Chain(int_joints, int_bodies, gravity=[0, 0, -10])
    flt = lambda x: np.asarray(x, dtype=float).tolist()  # noqa: E731
    c_flt = seapkm.Chain([{k: (flt(v) if k != "type" else v) for k, v in j.items()} for j in int_joints],
                         [{k: flt(v) for k, v in b.items()} for b in int_bodies], gravity=[0.0, 0.0, -10.0])
    qi = [[1, 2], [0, -1]]
    out_int = seapkm.chain_inverse_dynamics_dt(c_int, qi, qi, qi, qi, qi)
    out_flt = seapkm.chain_inverse_dynamics_dt(c_flt, *[np.asarray(qi, dtype=float)] * 5)
    for a, b in zip(out_int, out_flt):
        assert a.dtype == np.float64
        np.testing.assert_array_equal(a, b)
    # numpy integer arrays, float32 arrays and plain lists for a random chain
    chain = seapkm.Chain(joints, bodies)
    q = np.array([1, -2, 0, 3])
    ref = seapkm.chain_inverse_dynamics_dt(chain, *[q.astype(float)] * 5)
    for variant in (q.tolist(), q.astype(np.int32), q.astype(np.float32)):
        for a, b in zip(seapkm.chain_inverse_dynamics_dt(chain, *[variant] * 5), ref):
            assert a.dtype == np.float64
            np.testing.assert_array_equal(a, b)


def test_non_contiguous_inputs_equal_contiguous(chain, batch):
    q = batch[0]
    wide = np.zeros((q.shape[0], 2 * chain.n))
    wide[:, ::2] = q
    strided = wide[:, ::2]
    fortran = np.asfortranarray(q)
    assert not strided.flags.c_contiguous and not fortran.flags.c_contiguous
    ref = seapkm.chain_forward_kinematics(chain, q)
    np.testing.assert_array_equal(seapkm.chain_forward_kinematics(chain, strided), ref)
    np.testing.assert_array_equal(seapkm.chain_forward_kinematics(chain, fortran), ref)
    Q = seapkm.chain_inverse_dynamics_dt(chain, fortran, *batch[1:])[0]
    np.testing.assert_array_equal(Q, seapkm.chain_inverse_dynamics_dt(chain, *batch)[0])


def test_inputs_are_not_modified(spec, chain, batch):
    joints, bodies = spec
    before = copy.deepcopy((joints, bodies))
    seapkm.Chain(joints, bodies)
    assert (joints, bodies) == before  # axes are normalised internally, not in the caller's dicts
    arrays = [x.copy() for x in batch]
    seapkm.chain_inverse_dynamics_dt(chain, *batch)
    for a, b in zip(arrays, batch):
        np.testing.assert_array_equal(a, b)


def test_tip_wrench_shapes(chain, batch):
    N = batch[0].shape[0]
    W = np.random.default_rng(6002).normal(size=(3, 6))
    single = seapkm.chain_inverse_dynamics_dt(chain, *(x[0] for x in batch), tip_wrench=W)
    broadcast = seapkm.chain_inverse_dynamics_dt(chain, *batch, tip_wrench=W)
    per_sample = seapkm.chain_inverse_dynamics_dt(chain, *batch, tip_wrench=np.broadcast_to(W, (N, 3, 6)))
    for a, b, c in zip(single, broadcast, per_sample):
        assert a.shape == (chain.n,) and b.shape == c.shape == (N, chain.n)
        np.testing.assert_array_equal(a, b[0])
        np.testing.assert_array_equal(b, c)
    # a zero tip wrench equals none
    for a, b in zip(seapkm.chain_inverse_dynamics_dt(chain, *batch, tip_wrench=np.zeros((3, 6))),
                    seapkm.chain_inverse_dynamics_dt(chain, *batch)):
        np.testing.assert_array_equal(a, b)


# ----------------------------------------------------------------------------------------------
# argument errors


@pytest.mark.parametrize("algo", list(ALGOS))
@pytest.mark.parametrize("bad", ["short", "long", "3d", "scalar"])
def test_wrong_shape_raises_value_error_naming_the_argument(chain, batch, algo, bad):
    fn, k, _ = ALGOS[algo]
    for i in range(k):
        args = [x[0] for x in batch[:k]]
        good = args[i]
        args[i] = {"short": good[:-1], "long": np.append(good, 0.0), "3d": good[None, None, :],
                   "scalar": 1.0}[bad]
        with pytest.raises(ValueError, match=rf"^{ARG_NAMES[i]}\b"):
            fn(chain, *args)


@pytest.mark.parametrize("algo", list(ALGOS))
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_input_raises_value_error_naming_the_argument(chain, batch, algo, value):
    fn, k, _ = ALGOS[algo]
    for i in range(k):
        args = [x.copy() for x in batch[:k]]
        args[i][3, 2] = value
        with pytest.raises(ValueError, match=rf"^{ARG_NAMES[i]}\b.*(finite|nan|inf)"):
            fn(chain, *args)


@pytest.mark.parametrize("algo", [a for a in ALGOS if ALGOS[a][1] > 1])
def test_mismatched_batch_sizes_raise(chain, batch, algo):
    fn, k, _ = ALGOS[algo]
    for i in range(1, k):
        args = list(batch[:k])
        args[i] = args[i][:-1]  # N - 1 rows
        with pytest.raises(ValueError, match=rf"^{ARG_NAMES[i]}\b"):
            fn(chain, *args)
        args = list(batch[:k])
        args[i] = args[i][0]  # one sample mixed with a batch
        with pytest.raises(ValueError, match=rf"^{ARG_NAMES[i]}\b"):
            fn(chain, *args)


@pytest.mark.parametrize("W", [np.zeros(6), np.zeros((6, 3)), np.zeros((2, 6)), np.zeros((5, 3, 6))])
def test_tip_wrench_wrong_shape_raises(chain, batch, W):
    with pytest.raises(ValueError, match=r"^tip_wrench\b"):
        seapkm.chain_inverse_dynamics_dt(chain, *batch, tip_wrench=W)


def test_tip_wrench_non_finite_raises(chain, batch):
    W = np.zeros((3, 6))
    W[2, 4] = np.nan
    with pytest.raises(ValueError, match=r"^tip_wrench\b"):
        seapkm.chain_inverse_dynamics_dt(chain, *batch, tip_wrench=W)


# ----------------------------------------------------------------------------------------------
# model description errors


def edited(spec, part, k, **changes):
    """A deep copy of (joints, bodies) with entry k of `part` updated; None deletes a key."""
    joints, bodies = copy.deepcopy(spec)
    target = (joints if part == "joints" else bodies)[k]
    for key, value in changes.items():
        if value is None:
            target.pop(key, None)
        else:
            target[key] = value
    return joints, bodies


JOINT_ERRORS = [
    # (joint index, changes, expected field path)
    (2, {"type": "helical"}, "joints[2].type"),
    (2, {"type": None}, "joints[2].type"),
    (0, {"point": None}, "joints[0].point"),  # revolute without a point
    (2, {"axis": [1.0, 0.0]}, "joints[2].axis"),
    (2, {"axis": [1.0, 0.0, 0.0, 0.0]}, "joints[2].axis"),
    (3, {"axis": [0.0, 0.0, 0.0]}, "joints[3].axis"),
    (1, {"axis": [0.0, 0.0, 0.0]}, "joints[1].axis"),  # prismatic too
    (2, {"axis": None}, "joints[2].axis"),
    (2, {"axis": [np.nan, 1.0, 0.0]}, "joints[2].axis"),
    (2, {"axis": "x"}, "joints[2].axis"),
    (0, {"point": [0.0, np.inf, 0.0]}, "joints[0].point"),
    (0, {"point": [0.0, 1.0]}, "joints[0].point"),
    (3, {"colour": "red"}, "joints[3].colour"),
    (0, {"limits": [1.0, -1.0]}, "joints[0].limits"),
    (0, {"limits": [0.5, 1.0]}, "joints[0].limits"),  # home configuration outside
    (0, {"limits": [0.0]}, "joints[0].limits"),
]


@pytest.mark.parametrize("k,changes,path", JOINT_ERRORS, ids=[f"{p}-{list(c)[0]}" for _, c, p in JOINT_ERRORS])
def test_bad_joint_raises_value_error_with_field_path(spec, k, changes, path):
    joints, bodies = edited(spec, "joints", k, **changes)
    with pytest.raises(ValueError, match=field(path)):
        seapkm.Chain(joints, bodies)


def _non_physical_inertias():
    rng = np.random.default_rng(6003)
    I = random_inertia(rng)
    asym = I.copy()
    asym[0, 1] += 0.05
    return {
        "triangle": np.diag([0.1, 0.1, 0.3]),  # 0.3 > 0.1 + 0.1: no mass distribution has it
        "negative": np.diag([-0.1, 0.2, 0.2]),
        "asymmetric": asym,
        "nan": np.diag([np.nan, 0.1, 0.1]),
        "2x3": np.zeros((2, 3)),
        "3x2": np.zeros((3, 2)),
    }


BODY_ERRORS = [
    (1, {"inertia": v.tolist()}, "bodies[1].inertia", f"inertia-{k}") for k, v in _non_physical_inertias().items()
] + [
    (1, {"mass": -1.0}, "bodies[1].mass", "mass-negative"),
    (1, {"mass": np.nan}, "bodies[1].mass", "mass-nan"),
    (1, {"mass": None}, "bodies[1].mass", "mass-missing"),
    (1, {"mass": "heavy"}, "bodies[1].mass", "mass-string"),
    (2, {"com": None}, "bodies[2].com", "com-missing"),
    (2, {"com": [0.0, 0.0]}, "bodies[2].com", "com-length"),
    (2, {"com": [0.0, np.nan, 0.0]}, "bodies[2].com", "com-nan"),
    (3, {"inertia": None}, "bodies[3].inertia", "inertia-missing"),
    (3, {"density": 1.0}, "bodies[3].density", "unknown-field"),
    (0, {"mass": 0.0, "com": [0.0, 0.0, 0.0]}, "bodies[0].inertia", "massless-with-inertia"),
]


@pytest.mark.parametrize("k,changes,path,name", BODY_ERRORS, ids=[b[3] for b in BODY_ERRORS])
def test_bad_body_raises_value_error_with_field_path(spec, k, changes, path, name):
    joints, bodies = edited(spec, "bodies", k, **changes)
    with pytest.raises(ValueError, match=field(path, allow_index=True)):
        seapkm.Chain(joints, bodies)


def test_physical_inertia_on_the_triangle_boundary_is_accepted(spec):
    # a thin rod (x = y = 0 in diag(y+z, x+z, x+y)): moments (z, z, 0) satisfy the inequality with
    # equality, and a point mass has zero inertia: both are physical
    for I in (np.diag([0.2, 0.2, 0.0]), np.zeros((3, 3))):
        joints, bodies = edited(spec, "bodies", 1, inertia=I.tolist())
        seapkm.Chain(joints, bodies)


@pytest.mark.parametrize(
    "kwargs,path",
    [
        ({"joints": []}, "joints"),
        ({"joints": "RRR"}, "joints"),
        ({"bodies": {"mass": 1}}, "bodies"),
        ({"drop_body": True}, "bodies"),
        ({"joints_entry": 5}, "joints[1]"),
        ({"bodies_entry": [1.0]}, "bodies[1]"),
        ({"gravity": [0.0, -9.81]}, "gravity"),
        ({"gravity": [0.0, 0.0, np.nan]}, "gravity"),
        ({"tip": np.eye(3)}, "tip"),
        ({"tip": np.diag([1.0, 1.0, -1.0, 1.0])}, "tip"),  # a reflection
        ({"tip": np.diag([2.0, 1.0, 1.0, 1.0])}, "tip"),  # not orthonormal
        ({"tip": np.full((4, 4), np.nan)}, "tip"),
    ],
)
def test_bad_chain_arguments_raise_value_error_naming_them(spec, kwargs, path):
    joints, bodies = copy.deepcopy(spec)
    gravity, tip = [0.0, 0.0, -9.81], None
    if "joints" in kwargs:
        joints = kwargs["joints"]
    if "bodies" in kwargs:
        bodies = kwargs["bodies"]
    if kwargs.get("drop_body"):
        bodies = bodies[:-1]
    if "joints_entry" in kwargs:
        joints[1] = kwargs["joints_entry"]
    if "bodies_entry" in kwargs:
        bodies[1] = kwargs["bodies_entry"]
    gravity = kwargs.get("gravity", gravity)
    tip = kwargs.get("tip", tip)
    with pytest.raises(ValueError, match=field(path)):
        seapkm.Chain(joints, bodies, gravity=gravity, tip=tip)


# ----------------------------------------------------------------------------------------------
# axis normalisation


def test_scaled_axes_give_identical_results(spec, batch):
    joints, bodies = spec
    rng = np.random.default_rng(6004)
    tip = random_pose(rng)
    unit_joints = copy.deepcopy(joints)
    for j in unit_joints:
        j["axis"] = (np.asarray(j["axis"]) / np.linalg.norm(j["axis"])).tolist()
    scaled_joints = copy.deepcopy(unit_joints)
    for j, s in zip(scaled_joints, [0.01, 7.0, 123.0, 0.5]):
        j["axis"] = (s * np.asarray(j["axis"])).tolist()
    a = seapkm.Chain(unit_joints, bodies, tip=tip)
    b = seapkm.Chain(scaled_joints, bodies, tip=tip)
    np.testing.assert_allclose(a.screws, b.screws, rtol=0, atol=1e-15)
    W = rng.normal(size=(3, 6))
    pairs = [
        (seapkm.chain_inverse_dynamics_dt(a, *batch, tip_wrench=W), seapkm.chain_inverse_dynamics_dt(b, *batch, tip_wrench=W)),
        (seapkm.chain_twist_derivatives(a, *batch), seapkm.chain_twist_derivatives(b, *batch)),
        (seapkm.chain_jacobian_derivatives(a, *batch[:4]), seapkm.chain_jacobian_derivatives(b, *batch[:4])),
        ((seapkm.chain_forward_kinematics(a, batch[0]),), (seapkm.chain_forward_kinematics(b, batch[0]),)),
    ]
    for outs_a, outs_b in pairs:
        for x, y in zip(outs_a, outs_b):
            # normalising a scaled axis may differ from the unit axis in the last bit: 1e-13
            # relative to the output magnitude is roundoff; an unnormalised axis would scale
            # the joint rate and change results at O(1)
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-13 * (1 + np.max(np.abs(x))))


def test_scaling_an_axis_does_not_scale_the_joint_motion(spec):
    # the prismatic joint (index 1) moves by q along the unit axis whatever the axis length
    joints, bodies = copy.deepcopy(spec)
    joints[1]["axis"] = (10.0 * np.asarray(joints[1]["axis"])).tolist()
    chain = seapkm.Chain(joints, bodies)
    q = np.array([0.0, 0.7, 0.0, 0.0])
    C = seapkm.chain_forward_kinematics(chain, q)
    C0 = seapkm.chain_forward_kinematics(chain, np.zeros(4))
    np.testing.assert_allclose(np.linalg.norm(C[1, :3, 3] - C0[1, :3, 3]), 0.7, rtol=1e-14)
