"""Physical consistency of the PKM solver: power balance, statics, loop closure, lumping the
platform into a limb, actuator lines, SEA relations.

Every reference below is computed independently of the solver's dynamics: energies from the body
poses and the model dict's mass properties, statics from the leg geometry, loop closure from the
serial-chain forward kinematics.
"""

from __future__ import annotations

import numpy as np
import pytest

import seapkm
from pkm_references import (
    general_limb_model,
    fd_derivative,
    fd_stencil_times,
    home_body_poses,
    lumped_platform_spec,
    mechanical_energy,
    potential_energy,
    random_point_to_point,
    random_sinusoid,
    random_ups_family,
    rel_error,
    sample_times_away_from,
    skew,
    solve_with_body_poses,
    torso_model,
    torso_point_to_point,
    torso_sinusoid,
    world_mass_points,
)

FAMILY_SEED = 20240611
FAMILY_SIZE = 12
_family = {}


def family():
    if "f" not in _family:
        _family["f"] = random_ups_family(FAMILY_SEED, FAMILY_SIZE)
    return _family["f"]


def model_and_trajectories(index):
    """index -1: the torso; otherwise the index-th random 6-UPS model. Returns (model, [traj])."""
    if index == -1:
        return torso_model(), [torso_sinusoid(), torso_point_to_point()]
    if index == -2:
        return general_limb_model(), [torso_sinusoid(), torso_point_to_point()]
    models, seeds, _ = family()
    rng = np.random.default_rng(seeds[index] + 2000)
    m = models[index]
    return m, [random_sinusoid(rng, m), random_point_to_point(rng, m)]


MODEL_INDICES = [-1, -2] + list(range(FAMILY_SIZE))
MODEL_IDS = ["torso", "general-limb"] + [f"random{i}" for i in range(FAMILY_SIZE)]


def traj_sample_times(traj, n):
    avoid = traj.starts if isinstance(traj, seapkm.PointToPoint) else ()
    return sample_times_away_from(0.0, traj.duration, n, avoid=avoid, margin=0.1)


# ----------------------------------------------------------------------------------------------
# power balance

# Energy by nested 5-point differences with step H_E: velocities from poses at t +- h, +- 2h, then
# dE/dt from E at the same offsets. Errors: truncation ~ h^4 |f^(5)| / 30 in both levels
# (~1e-10 relative for these trajectories at h = 1e-3, larger on the point-to-point blends) and
# roundoff ~ eps |E| / h ~ 1e-11 W for |E| ~ 100 J (potential energy relative to z = 0). The
# power scale is max_t sum_i |u_i dtheta_i| (~0.1-10 W). Measured worst ~2e-10 over the torso and
# the 13 other models. Tolerance 1e-8 relative to that scale: a missing velocity-product term or
# a wrong inertia (parallel axis, frame) changes the power by 1e-4..1 relative (a 10 % error in
# one 0.6 kg leg cylinder already gives 4e-4, see the guard); gravity errors by O(1).
H_E = 1e-3
TOL_POWER = 1e-8
N_POWER = 5
power_worst = [0.0]


@pytest.mark.parametrize("index", MODEL_INDICES, ids=MODEL_IDS)
def test_actuator_power_equals_rate_of_mechanical_energy(index):
    model, trajs = model_and_trajectories(index)
    for traj in trajs:
        t = traj_sample_times(traj, N_POWER)
        out = seapkm.Solver(model).solve_task_batch(traj.derivatives(t))
        power = np.sum(out["u"] * out["dtheta"], axis=1)
        scale = np.max(np.sum(np.abs(out["u"] * out["dtheta"]), axis=1))
        E = mechanical_energy(model, fd_stencil_times(t, H_E), H_E, traj.derivatives)
        dE = fd_derivative(E, len(t), H_E)
        err = float(np.max(np.abs(power - dE)) / scale)
        power_worst[0] = max(power_worst[0], err)
        assert err < TOL_POWER, f"{traj.kind}: |u.dtheta - dE/dt| / {scale:.3g} W = {err:.3g}"


def test_power_balance_detects_a_missing_body():
    """Guard: a 10 % error in one leg cylinder's mass (in the energy only) breaks the balance."""
    model, trajs = model_and_trajectories(-1)
    spec = model.to_dict()
    spec["limbs"][2]["bodies"][1]["mass"] *= 1.1  # 10 % heavier cylinder in the energy only
    other = seapkm.model_from_dict(spec)
    traj = trajs[0]
    t = traj_sample_times(traj, N_POWER)
    out = seapkm.Solver(model).solve_task_batch(traj.derivatives(t))
    power = np.sum(out["u"] * out["dtheta"], axis=1)
    scale = np.max(np.sum(np.abs(out["u"] * out["dtheta"]), axis=1))
    E = mechanical_energy(other, fd_stencil_times(t, H_E), H_E, traj.derivatives)
    dE = fd_derivative(E, len(t), H_E)
    assert np.max(np.abs(power - dE)) / scale > 30 * TOL_POWER


def test_report_power_balance():
    """Prints the worst power-balance error of the tests above (run with -s)."""
    print(f"\nworst power balance |u.dtheta - dE/dt| / max sum|u_i dtheta_i|: {power_worst[0]:.2e}")


# ----------------------------------------------------------------------------------------------
# statics


def rest(x0=None):
    x = np.zeros((5, 6))
    if x0 is not None:
        x[0] = x0
    return x


def symmetric_spec(massless_legs: bool, **kw) -> dict:
    """The usual 6-6 layout: 3-fold rotational symmetry and mirror symmetry about each pair's
    centre plane, so every leg is congruent to every other; platform COM on the z axis, platform
    home orientation level, gravity along -z. (Six legs equal under 60 degree rotations would
    make base and platform similar hexagons: an architecturally singular Stewart platform.)"""
    base, plat = seapkm.hexapod_anchor_angles(14.0, 21.0, rotation=30.0)
    legs = {}
    if massless_legs:
        legs = dict(cylinder_mass=0.0, rod_mass=0.0, ucross_mass=0.0, ucross_inertia=0.0)
    return seapkm.gough_stewart_spec(
        seapkm.anchors_on_circle(0.25, base), seapkm.anchors_on_circle(0.18, plat), 0.4,
        platform_mass=9.0, platform_com=(0.0, 0.0, 0.07),
        platform_inertia=((0.2, 0, 0), (0, 0.2, 0), (0, 0, 0.3)), **legs, **kw)


def leg_lines_world(model):
    """(6, 3) unit leg directions b -> s and (6, 3) S centres, world, at home."""
    B = model.base_points()
    H = model.platform_home
    S = model.platform_points() @ H[:3, :3].T + H[:3, 3]
    d = S - B
    return d / np.linalg.norm(d, axis=1)[:, None], S


def test_symmetric_design_at_rest_has_six_equal_leg_forces():
    """Relative spread of u below 1e-12: the geometry is exactly symmetric, so only roundoff."""
    for massless in (True, False):
        u = seapkm.Solver(seapkm.model_from_dict(symmetric_spec(massless))).solve_task(rest())["u"]
        spread = (u.max() - u.min()) / abs(u.mean())
        assert spread < 1e-12, f"massless legs {massless}: u = {u}"
        assert np.all(u > 0), "the weight compresses the legs: actuators push (u > 0)"


def test_massless_legs_at_rest_carry_the_platform_weight_along_the_legs():
    """With massless legs each leg is a two-force member: the forces u_l d_l on the platform
    (d_l unit, base to platform) balance its weight m_p g and its moment about the origin, so
    sum u_l d_l = -m_p g and sum u_l s_l x d_l = -c x m_p g (relative 1e-12: statics is exact)."""
    model = seapkm.model_from_dict(symmetric_spec(True))
    u = seapkm.Solver(model).solve_task(rest())["u"]
    d, S = leg_lines_world(model)
    mp = 9.0
    g = np.asarray(model.gravity)
    c = model.platform_home[:3, :3] @ np.array([0.0, 0.0, 0.07]) + model.platform_home[:3, 3]
    weight = np.linalg.norm(mp * g)
    force = (u[:, None] * d).sum(axis=0)
    moment = (u[:, None] * np.cross(S, d)).sum(axis=0)
    assert np.max(np.abs(force + mp * g)) < 1e-12 * weight
    assert np.max(np.abs(moment + np.cross(c, mp * g))) < 1e-12 * weight
    assert np.allclose(u, weight / (6 * d[:, 2]), rtol=1e-12, atol=0)


@pytest.mark.parametrize("index", MODEL_INDICES[:5], ids=MODEL_IDS[:5])
def test_static_leg_forces_satisfy_virtual_work(index):
    """At rest, for each task direction j: sum_l u_l dtheta_l/dx_j = dU/dx_j, with the potential
    energy U of all bodies (limb body poses from limb FK, masses from the model dict) differenced
    over x_j with the 5-point stencil, h = 1e-4 (U is smooth in x: truncation ~1e-15, roundoff
    eps |U| / h ~ 1e-10 N). dtheta/dx_j is the solver's dtheta at unit velocity along x_j.
    Tolerance 1e-8 relative to max |u|."""
    model, _ = model_and_trajectories(index)
    x0 = np.array([0.003, -0.002, 0.004, 0.02, -0.03, 0.04]) * (1 if index < 0 else 0.5)
    u = seapkm.Solver(model).solve_task(rest(x0))["u"]
    h = 1e-4
    home = home_body_poses(model)
    for j in range(6):
        xv = rest(x0)
        xv[1, j] = 1.0
        dtheta_dx = seapkm.Solver(model).solve_task(xv)["dtheta"]
        xs = np.array([rest(x0 + o * h * np.eye(6)[j]) for o in (-2, -1, 1, 2)])
        out, poses = solve_with_body_poses(model, xs)
        coms, _, masses, _ = world_mass_points(model, poses, out["platform_pose"], home)
        dU = fd_derivative(potential_energy(model, coms, masses), 1, h)[0]
        assert abs(u @ dtheta_dx - dU) < 1e-8 * np.max(np.abs(u)), f"direction {j}"


def test_at_rest_u_is_independent_of_sea_parameters_and_tau_equals_u():
    """At rest du = d2u = 0 and dtheta = d2theta = 0, so the SEA parameters cannot enter u and
    tau = M_m d2q_m + D_m dq_m + u = u (relative 1e-13, roundoff only)."""
    model = torso_model()
    x = rest([0.004, -0.003, 0.005, 0.05, -0.04, 0.06])
    a = seapkm.Solver(model).solve_task(x)
    spec = model.to_dict()
    spec["actuators"] = {"stiffness": [1e3, 2e4, 5e5, 7e3, 3e4, 9e4],
                         "motor_inertia": [1, 5, 20, 100, 300, 2],
                         "motor_damping": [0, 100, 3, 40, 7, 1000]}
    b = seapkm.Solver(seapkm.model_from_dict(spec)).solve_task(x)
    scale = np.max(np.abs(a["u"]))
    assert np.max(np.abs(a["u"] - b["u"])) < 1e-13 * scale
    for r in (a, b):
        assert np.max(np.abs(r["tau"] - r["u"])) < 1e-13 * scale
        assert np.max(np.abs(r["du"])) < 1e-13 * scale and np.max(np.abs(r["d2u"])) < 1e-13 * scale


# ----------------------------------------------------------------------------------------------
# loop closure, lumping, actuator lines, SEA


@pytest.mark.parametrize("index", MODEL_INDICES, ids=MODEL_IDS)
def test_each_limb_forward_kinematics_at_the_ik_solution_is_the_platform_pose(index):
    """seapkm.chain_forward_kinematics of every limb (a Chain from the limb dict, tip = platform
    home) at the solved q equals platform_pose to 1e-10 (IK is closed form: errors ~1e-15)."""
    model, trajs = model_and_trajectories(index)
    chains = [seapkm.Chain(limb["joints"], limb["bodies"], model.gravity, tip=model.platform_home)
              for limb in model.spec["limbs"]]
    for traj in trajs:
        t = traj.times()[::10]
        out = seapkm.Solver(model).solve_task_batch(traj.derivatives(t))
        for l, chain in enumerate(chains):
            tip = seapkm.chain_forward_kinematics(chain, out["q"][:, l])[:, -1]
            err = np.max(np.abs(tip - out["platform_pose"]))
            assert err < 1e-10, f"limb {l}: max |FK - platform pose| = {err:.3g}"


@pytest.mark.parametrize("index", MODEL_INDICES, ids=MODEL_IDS)
def test_platform_lumped_into_one_limb_gives_identical_forces(index):
    """Platform mass properties moved into limb 1's last body (massless S body, world coordinates
    at home), platform massless: u, du, d2u identical to relative 1e-10 (roundoff only, the
    recursions differ; scale = max |.| over the trajectory)."""
    model, trajs = model_and_trajectories(index)
    lumped = seapkm.model_from_dict(lumped_platform_spec(model.spec, 0, 5))
    for traj in trajs:
        x = traj.derivatives(traj.times()[::5])
        a = seapkm.Solver(model).solve_task_batch(x)
        b = seapkm.Solver(lumped).solve_task_batch(x)
        for key in ("u", "du", "d2u"):
            err = rel_error(b[key], a[key])
            assert err < 1e-10, f"{traj.kind} {key}: relative difference {err:.3g}"


@pytest.mark.parametrize("index", MODEL_INDICES, ids=MODEL_IDS)
def test_ups_actuator_columns_are_the_leg_pluecker_lines(index):
    """a_l = J_l^-T e_a with the unit prismatic screw (0; d): the wrench of a unit force along the
    leg, i.e. the Pluecker line (p_l x d_l; d_l) in platform coordinates, p_l the S centre and d_l
    the unit leg direction base -> platform, from the anchors and platform_pose only (1e-12)."""
    model, trajs = model_and_trajectories(index)
    B = model.base_points()
    P = model.platform_points()
    solver = seapkm._core.Solver(model._model)
    for traj in trajs:
        for x in traj.derivatives(traj.times()[::37]):
            out = solver.solve_task_batch(x[None])
            assert out["failed_index"] < 0
            A = solver.actuator_matrix()[0]
            C = out["platform_pose"][0]
            R, r = C[:3, :3], C[:3, 3]
            for l in range(6):
                if not model.limb_is_ups[l]:
                    continue
                d = R.T @ (R @ P[l] + r - B[l])
                d /= np.linalg.norm(d)
                line = np.concatenate([np.cross(P[l], d), d])
                assert np.max(np.abs(A[:, l] - line)) < 1e-12, f"limb {l}: {A[:, l]} vs {line}"


def test_actuator_matrix_derivatives_match_finite_differences():
    """dA, d2A returned with A (torso sinusoid) against 5-point differences, h = 5e-4, 1e-8
    relative (as in test_pkm_finite_differences)."""
    model = torso_model()
    traj = torso_sinusoid()
    solver = seapkm._core.Solver(model._model)
    h = 5e-4

    def mats(times):
        out = []
        for x in traj.derivatives(times):
            assert solver.solve_task_batch(x[None])["failed_index"] < 0
            out.append([np.array(m) for m in solver.actuator_matrix()])
        return np.array(out)  # (N, 3, 6, 6)

    t = np.array([0.3, 1.1, 2.2, 3.7])
    at, st = mats(t), mats(fd_stencil_times(t, h))
    assert rel_error(at[:, 1], fd_derivative(st[:, 0], len(t), h)) < 1e-8
    assert rel_error(at[:, 2], fd_derivative(st[:, 1], len(t), h)) < 1e-8


@pytest.mark.parametrize("index", MODEL_INDICES, ids=MODEL_IDS)
def test_sea_quantities_satisfy_the_sea_equations(index):
    """q_m = theta + u / K, dq_m = dtheta + du / K, d2q_m = d2theta + d2u / K, deflection = u / K,
    tau = M_m d2q_m + D_m dq_m + u, theta = the actuated joint's q (relative 1e-13, each relation
    is one or two flops). dqm, d2qm against differences of qm: test_pkm_finite_differences."""
    model, trajs = model_and_trajectories(index)
    K, Mm, Dm = model.stiffness, model.motor_inertia, model.motor_damping
    assert np.allclose(K, model.spec["actuators"]["stiffness"], rtol=0, atol=0)
    def actuated_rows(q):
        return np.stack([q[:, l, model.actuated[l]] for l in range(6)], axis=1)

    for traj in trajs:
        r = seapkm.solve(model, traj)
        checks = {
            "qm": (r.qm, r.theta + r.u / K),
            "dqm": (r.dqm, r.dtheta + r.du / K),
            "d2qm": (r.d2qm, r.d2theta + r.d2u / K),
            "tau": (r.tau, Mm * r.d2qm + Dm * r.dqm + r.u),
            "theta": (r.theta, actuated_rows(r.q)),
            "dtheta": (r.dtheta, actuated_rows(r.dq)),
            "d2theta": (r.d2theta, actuated_rows(r.d2q)),
        }
        for key, (a, b) in checks.items():
            err = rel_error(a, b)
            assert err < 1e-13, f"{traj.kind} {key}: {err:.3g}"
        assert rel_error(r.deflection, r.u / K) < 1e-13, "deflection is the spring extension u / K"


def test_skew_helper_is_the_cross_product():
    """Sanity of the reference helper used above."""
    a, b = np.array([0.3, -1.2, 2.0]), np.array([1.1, 0.4, -0.7])
    assert np.allclose(skew(a) @ b, np.cross(a, b), rtol=0, atol=1e-15)


@pytest.mark.parametrize("index", MODEL_INDICES[:5], ids=MODEL_IDS[:5])
def test_reported_condition_numbers_are_the_1_norm_condition_numbers(index):
    """actuation_condition and limb_condition against numpy's exact 1-norm condition numbers of
    the actuator matrix A and of each limb Jacobian (from seapkm.chain_jacobian_derivatives of a
    Chain built from the limb dict at the solved q). Both are exact, |M|_1 |M^-1|_1 from an
    inverse (numpy's from its own), so they agree to the rounding of the inverses, cond * eps
    relative (cond < 1e3 here): require 1e-9."""
    model, trajs = model_and_trajectories(index)
    chains = [seapkm.Chain(limb["joints"], limb["bodies"], model.gravity, tip=model.platform_home)
              for limb in model.spec["limbs"]]
    solver = seapkm._core.Solver(model._model)
    for traj in trajs:
        for x in traj.derivatives(traj.times()[::61]):
            out = solver.solve_task_batch(x[None])
            assert out["failed_index"] < 0
            ratio = np.linalg.cond(solver.actuator_matrix()[0], 1) / out["actuation_condition"][0]
            assert abs(ratio - 1) <= 1e-9, ratio
            for l, chain in enumerate(chains):
                q = out["q"][0, l]
                J = seapkm.chain_jacobian_derivatives(chain, q, 0 * q, 0 * q, 0 * q)[0]
                ratio = np.linalg.cond(J, 1) / out["limb_condition"][0, l]
                assert abs(ratio - 1) <= 1e-9, (l, ratio)
