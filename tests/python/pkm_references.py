"""Reference helpers for the PKM tests (not a test module).

- `torso_model`, `torso_sinusoid`, `torso_point_to_point`: the shipped example and trajectories
  that stay inside its stroke limits.
- `random_ups_spec`, `random_ups_family`: a seeded family of random, non-singular 6-UPS platforms
  (radii, half angles, heights, per-body masses/COMs/inertias, platform COM and home orientation).
- `fd_stencil_times`, `fd_derivative`: central finite differences in time (3- or 5-point).
- `body_twist_from_poses`: V^ = C^-1 dC/dt from finite differences of poses.
- `mechanical_energy`: kinetic + potential energy of every limb body and the platform computed from
  body poses (limb FK of the solver) and the model dict only, velocities by finite differences.

Everything here is written from the definitions in docs/theory.md, not from the
library's code paths: the library is only asked for what the tests compare against.
"""

from __future__ import annotations

import copy
import os

import numpy as np

import seapkm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TORSO_MODEL = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
TRAJ_DIR = os.path.join(ROOT, "examples", "trajectories")

# home actuation condition numbers above this are rejected by the random family
MAX_HOME_CONDITION = 1e3


# ----------------------------------------------------------------------------------------------
# models and trajectories


_TORSO_SPEC = {}


def torso_model() -> seapkm.Pkm:
    """The shipped model file (parsed once per session; a fresh Pkm each call)."""
    if "spec" not in _TORSO_SPEC:
        _TORSO_SPEC["spec"] = seapkm.load_model(TORSO_MODEL).to_dict()
    return seapkm.model_from_dict(copy.deepcopy(_TORSO_SPEC["spec"]), source=TORSO_MODEL)


def general_limb_model() -> seapkm.Pkm:
    """The torso with limb 1 re-ordered P-U-S (prismatic first, fixed in the base, then the U and
    the S): not a U-P-S limb any more, so its IK runs Newton's method (and the higher orders are
    the general J^-1 solves); its reach is bounded because the U-S distance is rigid."""
    spec = torso_model().to_dict()
    limb = spec["limbs"][0]
    j, b = limb["joints"], limb["bodies"]
    limb["joints"] = [j[2], j[0], j[1], j[3], j[4], j[5]]
    limb["bodies"] = [b[2], b[0], b[1], b[3], b[4], b[5]]
    return seapkm.model_from_dict(spec)


def torso_sinusoid(duration: float = 4.0) -> seapkm.Sinusoid:
    """All six task coordinates moving at once, rehabilitation amplitudes (inside the stroke)."""
    return seapkm.Sinusoid(
        offset=[0.002, -0.001, 0.003, 0.0, 0.01, 0.0],
        amplitude=[0.01, 0.01, 0.01, 0.08, 0.1, 0.12],
        omega=[1.7, 2.3, 2.9, 1.3, 1.9, 1.1],
        phase=[0.0, 0.4, 1.1, 0.3, 2.0, 1.7],
        duration=duration,
        rate=100,
    )


def torso_point_to_point() -> seapkm.PointToPoint:
    """Rest to rest through three waypoints, segments of 1.0 and 1.5 s."""
    return seapkm.PointToPoint(
        waypoints=[[0, 0, 0, 0, 0, 0], [0.01, -0.005, 0.01, 0.08, -0.06, 0.1],
                   [-0.008, 0.006, -0.005, -0.05, 0.1, -0.08]],
        durations=[1.0, 1.5],
        rate=100,
    )


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    Qm, Rm = np.linalg.qr(rng.normal(size=(3, 3)))
    Qm = Qm * np.sign(np.diag(Rm))
    if np.linalg.det(Qm) < 0:
        Qm[:, 0] = -Qm[:, 0]
    return Qm


def random_inertia(rng: np.random.Generator, lo: float, hi: float) -> np.ndarray:
    """R diag(y+z, x+z, x+y) R^T with x, y, z > 0: always a physical inertia about the COM."""
    x, y, z = rng.uniform(lo, hi, size=3)
    R = random_rotation(rng)
    inertia = R @ np.diag([y + z, x + z, x + y]) @ R.T
    return 0.5 * (inertia + inertia.T)


def random_ups_spec(rng: np.random.Generator) -> dict:
    """A random 6-UPS model dict from the builder, then per-body random mass properties.

    Radii 0.1-0.4 m, half angles 5-25 deg, a random rotation of the layout, home height 0.6-2 times
    the larger radius, anchors perturbed by up to 1 cm (z too), a small random home orientation,
    random platform mass/COM/inertia, random SEA parameters, a tilted gravity for half of them; then every body of every limb gets its
    own random mass, COM (near the leg) and inertia, except that some S bodies stay massless.
    Body 5 of limb 0 is always massless (the lumping test puts the platform there).
    """
    rb, rp = rng.uniform(0.1, 0.4, size=2)
    hb, hp = rng.uniform(5.0, 25.0, size=2)
    rotation = rng.uniform(-60.0, 60.0)
    base_angles, platform_angles = seapkm.hexapod_anchor_angles(hb, hp, rotation=rotation)
    B = seapkm.anchors_on_circle(rb, base_angles) + rng.uniform(-0.01, 0.01, size=(6, 3))
    P = seapkm.anchors_on_circle(rp, platform_angles) + rng.uniform(-0.01, 0.01, size=(6, 3))
    height = rng.uniform(0.6, 2.0) * max(rb, rp)
    pm = rng.uniform(2.0, 30.0)
    # half of the models get a tilted gravity vector (|g| = 9.81, within 30 deg of -z)
    gravity = np.array([0.0, 0.0, -9.81])
    if rng.random() < 0.5:
        tilt = rng.normal(0.0, 0.3, 2)
        gravity = np.array([tilt[0], tilt[1], -1.0])
        gravity *= 9.81 / np.linalg.norm(gravity)
    spec = seapkm.gough_stewart_spec(
        B,
        P,
        height,
        platform_rpy=rng.normal(0.0, 0.08, size=3),
        platform_mass=pm,
        platform_com=rng.uniform(-0.1, 0.1, size=3) * max(rb, rp) / 0.2,
        platform_inertia=random_inertia(rng, 0.02, 0.3) * pm / 10.0,
        cylinder_mass=rng.uniform(0.3, 2.0),
        cylinder_radius=rng.uniform(0.01, 0.04),
        cylinder_length=rng.uniform(0.1, 0.3),
        cylinder_com_offset=rng.uniform(0.03, 0.15),
        rod_mass=rng.uniform(0.1, 1.0),
        rod_radius=rng.uniform(0.005, 0.02),
        rod_length=rng.uniform(0.1, 0.3),
        rod_com_offset=rng.uniform(0.03, 0.15),
        ucross_mass=rng.uniform(0.01, 0.2),
        ucross_inertia=rng.uniform(1e-6, 1e-4),
        stiffness=rng.uniform(1e4, 2e5, size=6),
        motor_inertia=rng.uniform(5.0, 100.0, size=6),
        motor_damping=rng.uniform(0.0, 50.0, size=6),
        stroke=(-0.45 * height, 0.45 * height),
        gravity=gravity,
    )
    for l, limb in enumerate(spec["limbs"]):
        for k, body in enumerate(limb["bodies"]):
            if k >= 3 and (rng.random() < 0.4 or (l == 0 and k == 5)):
                continue  # leave this S body massless
            j = limb["joints"][min(k, 5)]
            centre = np.asarray(j.get("point", limb["joints"][0]["point"]), float)
            m = rng.uniform(0.02, 1.5)
            body.clear()
            body.update({"mass": float(m), "com": (centre + rng.uniform(-0.05, 0.05, 3)).tolist(),
                         "inertia": random_inertia(rng, 1e-5, 5e-3 * max(m, 0.1)).tolist()})
    return spec


def home_actuation_condition(model: seapkm.Pkm) -> float:
    s = seapkm.Solver(model, seapkm.SolverOptions(max_condition=1e300))
    out = s.solve_task(np.zeros((5, 6)))
    return float(out["actuation_condition"])


def random_ups_family(seed: int = 20240611, n: int = 12, max_tries: int = 40):
    """(models, seeds, n_rejected): n accepted random 6-UPS models; geometries whose home
    actuation condition number exceeds MAX_HOME_CONDITION are regenerated with the next seed."""
    models, seeds, rejected = [], [], 0
    s = seed
    while len(models) < n and s < seed + max_tries:
        rng = np.random.default_rng(s)
        model = seapkm.model_from_dict(random_ups_spec(rng))
        if home_actuation_condition(model) <= MAX_HOME_CONDITION:
            models.append(model)
            seeds.append(s)
        else:
            rejected += 1
        s += 1
    return models, seeds, rejected


def random_sinusoid(rng: np.random.Generator, model: seapkm.Pkm, duration: float = 3.0):
    """Amplitudes scaled with the platform size so legs stay inside their (wide) strokes."""
    size = float(model.platform_home[2, 3])
    amp = np.concatenate([rng.uniform(0.01, 0.04, 3) * size, rng.uniform(0.03, 0.12, 3)])
    offset = np.concatenate([rng.uniform(-0.01, 0.01, 3) * size, rng.uniform(-0.03, 0.03, 3)])
    return seapkm.Sinusoid(offset=offset, amplitude=amp, omega=rng.uniform(0.8, 3.0, 6),
                           phase=rng.uniform(0, 2 * np.pi, 6), duration=duration, rate=100)


def random_point_to_point(rng: np.random.Generator, model: seapkm.Pkm) -> seapkm.PointToPoint:
    size = float(model.platform_home[2, 3])
    w = [np.zeros(6)]
    for _ in range(2):
        w.append(np.concatenate([rng.uniform(-0.04, 0.04, 3) * size, rng.uniform(-0.12, 0.12, 3)]))
    return seapkm.PointToPoint(waypoints=w, durations=rng.uniform(0.8, 1.6, 2).tolist(), rate=100)


# ----------------------------------------------------------------------------------------------
# finite differences

# central stencils for the first derivative: offsets (in steps h) and weights (divide by h)
STENCIL3 = (np.array([-1.0, 1.0]), np.array([-0.5, 0.5]))
STENCIL5 = (np.array([-2.0, -1.0, 1.0, 2.0]), np.array([1.0, -8.0, 8.0, -1.0]) / 12.0)


def fd_stencil_times(t, h: float, stencil=STENCIL5) -> np.ndarray:
    """All evaluation times (len(t) * len(offsets),), sample-major."""
    offsets, _ = stencil
    return (np.asarray(t, float)[:, None] + h * offsets[None, :]).reshape(-1)


def fd_derivative(values, n_samples: int, h: float, stencil=STENCIL5) -> np.ndarray:
    """Time derivative at the samples from values at fd_stencil_times (leading axis)."""
    offsets, weights = stencil
    v = np.asarray(values)
    v = v.reshape((n_samples, len(offsets)) + v.shape[1:])
    return np.tensordot(weights, v, axes=([0], [1])) / h


def rel_error(analytic, reference, scale=None) -> float:
    """max |a - r| / (max |r| over everything), or over the given scale."""
    a, r = np.asarray(analytic), np.asarray(reference)
    s = float(np.max(np.abs(r))) if scale is None else float(scale)
    return float(np.max(np.abs(a - r)) / max(s, 1e-300))


def sample_times_away_from(t_lo: float, t_hi: float, n: int, avoid=(), margin: float = 0.05):
    """n times in (t_lo, t_hi) at least `margin` from every time in `avoid` (waypoints: the 5th
    task derivative jumps there, so difference quotients of d2u would straddle a kink)."""
    t = np.linspace(t_lo, t_hi, 4 * n + 2)[1:-1]
    ok = np.all(np.abs(t[:, None] - np.asarray(list(avoid) or [np.inf])[None, :]) > margin, axis=1)
    t = t[ok]
    return t[np.linspace(0, len(t) - 1, n).round().astype(int)]


# ----------------------------------------------------------------------------------------------
# Lie-group helpers (numpy)


def skew(a) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def vee(S) -> np.ndarray:
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def pose_inverse(T) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out


def body_twist_from_poses(C_at_samples, C_stencil, h: float, stencil=STENCIL5) -> np.ndarray:
    """(N, 6) body twists (omega; v) from V^ = C^-1 dC/dt, dC/dt by finite differences."""
    N = len(C_at_samples)
    dC = fd_derivative(C_stencil, N, h, stencil)
    out = np.empty((N, 6))
    for i in range(N):
        Vh = pose_inverse(C_at_samples[i]) @ dC[i]
        out[i, :3] = vee(Vh[:3, :3])
        out[i, 3:] = Vh[:3, 3]
    return out


# ----------------------------------------------------------------------------------------------
# energy


def mass_properties_home(model: seapkm.Pkm):
    """Limb bodies from the model dict: per limb a list of (m, com_world, inertia_world)."""
    out = []
    for limb in model.spec["limbs"]:
        bodies = []
        for b in limb["bodies"]:
            m = float(b["mass"])
            c = np.asarray(b.get("com", [0, 0, 0]), float)
            inertia = np.asarray(b.get("inertia", np.zeros((3, 3))), float)
            bodies.append((m, c, inertia))
        out.append(bodies)
    return out


def solve_with_body_poses(model: seapkm.Pkm, x_all: np.ndarray, options=None):
    """Solve each sample on its own; return (outputs stacked, limb body poses (N, L, 6, 4, 4))."""
    s = seapkm.Solver(model, options)
    poses, outs = [], []
    for x in x_all:
        outs.append(s.solve_task(x))
        poses.append(np.array(s.limb_body_poses()))
    keys = [k for k, v in outs[0].items() if isinstance(v, np.ndarray)]
    return {k: np.stack([o[k] for o in outs]) for k in keys}, np.stack(poses)


def home_body_poses(model: seapkm.Pkm) -> np.ndarray:
    """(L, 6, 4, 4) limb body poses at home (task coordinates zero): C_k(0)."""
    s = seapkm.Solver(model)
    s.solve_task(np.zeros((5, model.task_dof)))
    return np.array(s.limb_body_poses())


def world_mass_points(model: seapkm.Pkm, body_poses, platform_poses, home_poses=None):
    """COM positions (N, B, 3), rotations relative to home (N, B, 3, 3), masses (B,), home
    world inertias (B, 3, 3) of every body with mass: limb bodies (pose relative to home
    C_k(q) C_k(0)^-1, since body frames are the library's choice) and the platform (last)."""
    if home_poses is None:
        home_poses = home_body_poses(model)
    props = mass_properties_home(model)
    N = body_poses.shape[0]
    coms, rots, masses, inertias = [], [], [], []
    for l, bodies in enumerate(props):
        for k, (m, c, inertia) in enumerate(bodies):
            if m == 0.0:
                continue
            rel = body_poses[:, l, k] @ pose_inverse(home_poses[l, k])  # (N, 4, 4)
            coms.append(rel[:, :3, :3] @ c + rel[:, :3, 3])
            rots.append(rel[:, :3, :3])
            masses.append(m)
            inertias.append(inertia)
    p = model.spec["platform"]
    Rh = model.platform_home[:3, :3]
    rel = platform_poses @ pose_inverse(model.platform_home)
    c_home = model.platform_home[:3, :3] @ np.asarray(p["com"], float) + model.platform_home[:3, 3]
    coms.append(rel[:, :3, :3] @ c_home + rel[:, :3, 3])
    rots.append(rel[:, :3, :3])
    masses.append(float(p["mass"]))
    inertias.append(Rh @ np.asarray(p["inertia"], float) @ Rh.T)
    coms = np.stack(coms, axis=1).reshape(N, -1, 3)
    return coms, np.stack(rots, axis=1), np.array(masses), np.stack(inertias)


def potential_energy(model: seapkm.Pkm, coms, masses) -> np.ndarray:
    """(N,) -sum m g . c."""
    g = np.asarray(model.gravity, float)
    return -np.einsum("b,nbi,i->n", masses, coms, g)


def mechanical_energy(model: seapkm.Pkm, times, h: float, x_of_t, stencil=STENCIL5):
    """Total energy E(t) = T + U of all bodies at the given times.

    Velocities by central differences of the COM positions (v) and rotations (omega_world from
    dR/dt R^T), with poses from the solver's limb FK (Solver.limb_body_poses) and platform_pose at
    the stencil around each time; masses, COMs and inertias from the model dict.
    """
    times = np.asarray(times, float)
    tt = fd_stencil_times(times, h, stencil)
    x_all = x_of_t(np.concatenate([times, tt]))
    out, poses = solve_with_body_poses(model, x_all)
    home = home_body_poses(model)
    coms, rots, masses, inertias = world_mass_points(model, poses, out["platform_pose"], home)
    N = len(times)
    c0, c_st = coms[:N], coms[N:]
    R0, R_st = rots[:N], rots[N:]
    v = fd_derivative(c_st, N, h, stencil)  # (N, B, 3)
    dR = fd_derivative(R_st, N, h, stencil)  # (N, B, 3, 3)
    kinetic = np.zeros(N)
    for i in range(N):
        for b in range(len(masses)):
            w = vee(dR[i, b] @ R0[i, b].T)
            I_w = R0[i, b] @ inertias[b] @ R0[i, b].T
            kinetic[i] += 0.5 * masses[b] * v[i, b] @ v[i, b] + 0.5 * w @ I_w @ w
    return kinetic + potential_energy(model, c0, masses)


def lumped_platform_spec(spec: dict, limb: int = 0, body: int = 5) -> dict:
    """The same mechanism with the platform massless and its mass properties moved into one limb
    body (world coordinates at home)."""
    s = copy.deepcopy(spec)
    p = s["platform"]
    from seapkm.pkm import rpy_matrix

    R = rpy_matrix(p.get("rpy", [0, 0, 0]))
    r = np.asarray(p["position"], float)
    s["limbs"][limb]["bodies"][body] = {
        "mass": float(p["mass"]),
        "com": (R @ np.asarray(p["com"], float) + r).tolist(),
        "inertia": (R @ np.asarray(p["inertia"], float) @ R.T).tolist(),
    }
    p["mass"] = 0.0
    p["com"] = [0.0, 0.0, 0.0]
    p["inertia"] = np.zeros((3, 3)).tolist()
    return s


# A 100 s torso recording at 1 kHz (10^5 samples), for the bounded-memory tests of `seapkm solve`.
LONG_RECORDING_YAML = ("seapkm: 1\nkind: sinusoid\nduration: 100.0\nrate: 1000\n"
                       "amplitude: [0.01, 0.01, 0.01, 0.10, 0.15, 0.15]\nomega: [1.2, 1.5, 2.0, 1.0, 1.3, 0.9]\n")


def solve_peak_rss_mb(tmp_path, *extra_args) -> float:
    """Peak RSS [MB] of the installed `seapkm solve TORSO LONG_RECORDING --out tmp_path/out --quiet
    EXTRA`, run by a fresh interpreter so that its children's peak is the command's alone; skips
    without the command next to the interpreter."""
    import subprocess
    import sys

    import pytest

    exe = os.path.join(os.path.dirname(sys.executable), "seapkm")
    if not os.path.exists(exe):
        pytest.skip(f"no seapkm command next to {sys.executable}")
    traj = tmp_path / "long.yaml"
    traj.write_text(LONG_RECORDING_YAML, encoding="utf-8")
    probe = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL);"
             " print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    run = subprocess.run([sys.executable, "-c", probe, exe, "solve", TORSO_MODEL, str(traj), "--out",
                          str(tmp_path / "out"), "--quiet", *extra_args], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    return int(run.stdout.split()[-1]) / 1024


def disk_full_on_call(monkeypatch, cls, method: str, n: int) -> None:
    """Make the n-th call of cls.method (counting from 1, over all instances) raise ENOSPC, as a
    full disk would; the other calls run as before (the sinks' writer-thread error tests)."""
    import errno

    calls = []
    original = getattr(cls, method)

    def failing(self, *args):
        calls.append(1)
        if len(calls) == n:
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(self, *args)

    monkeypatch.setattr(cls, method, failing)
