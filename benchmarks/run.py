"""Benchmarks of seapkm against the routes a user would otherwise take, measured in one run.

    python benchmarks/run.py [--quick] [--out benchmarks/results.json]

Per model (the Recupera torso 6-UPS, a seeded random 6-UPS and the planar 3-RRR of examples/models),
on 10^4 samples of a trajectory (the Pinocchio route for the two hexapods only):
  seapkm_u_ns, seapkm_full_ns, finite_difference_full_ns   C++ (benchmarks/bench_seapkm.cpp),
      single thread, median over blocks of 64 samples after a warm-up pass (portable x86-64 build)
  seapkm_u_native_ns, seapkm_full_native_ns   the same, built with -DSEAPKM_NATIVE=ON
      (-march=native; skipped with --no-native or if that build fails)
  python_batch_ns_per_sample   seapkm.Solver.solve_task_batch over the 10^4 samples, median of 7
      (thread CPU time, so that other processes on a shared machine do not inflate it)
  pinocchio_full_ns            each limb a Pinocchio model fed with seapkm's limb IK (q..d3q):
      u by rnea and the projection A u = b; du by the chain rule through computeRNEADerivatives
      and the frame-Jacobian time variation; d2u by central differences of du along the
      trajectory (one du per sample). Pinocchio's Python bindings (C++ underneath).
  *_du_rel_err, *_d2u_rel_err  max |route - seapkm| / max |seapkm| over the samples.
Writes the JSON (a list, one entry per model) and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np

import seapkm

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "examples", "cpp"))
import export_text  # noqa: E402

N_SAMPLES = 10_000


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


# ------------------------------------------------------------------------------------------------
# models and trajectories

def torso():
    model = seapkm.load_model(os.path.join(ROOT, "examples", "models", "recupera_torso.yaml"))
    traj = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml"))
    return "recupera_torso", model, traj


def planar_3rrr():
    """The planar 3-RRR of examples/models (task x, y, c; limbs of three revolutes, left inverses)."""
    model = seapkm.load_model(os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"))
    traj = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_circle.yaml"))
    return "planar_3rrr", model, traj


def random_ups(seed: int = 7):
    """A 6-UPS with anchors, masses and SEA parameters drawn from a seeded generator."""
    rng = np.random.default_rng(seed)
    base = seapkm.anchors_on_circle(rng.uniform(0.25, 0.35),
                                    np.array([0, 60, 120, 180, 240, 300]) + rng.uniform(-20, 20, 6))
    plat = seapkm.anchors_on_circle(rng.uniform(0.12, 0.2),
                                    np.array([30, 90, 150, 210, 270, 330]) + rng.uniform(-20, 20, 6))
    model = seapkm.gough_stewart(base, plat, home_height=rng.uniform(0.4, 0.6),
                                 platform_mass=rng.uniform(5, 15), platform_com=rng.uniform(-0.03, 0.03, 3),
                                 cylinder_mass=rng.uniform(0.5, 1.5), rod_mass=rng.uniform(0.2, 0.6),
                                 stiffness=rng.uniform(2e4, 8e4, 6), motor_inertia=rng.uniform(20, 60, 6),
                                 motor_damping=rng.uniform(0, 30, 6), stroke=(-0.15, 0.15),
                                 name=f"random-6ups-seed{seed}")
    traj = seapkm.Sinusoid(offset=[0] * 6, amplitude=rng.uniform(0.3, 1.0, 6) * [0.02, 0.02, 0.02, 0.1, 0.1, 0.1],
                           omega=rng.uniform(1.0, 3.0, 6), phase=rng.uniform(-np.pi, np.pi, 6), duration=10.0,
                           rate=1000.0)
    return f"random_6ups_seed{seed}", model, traj


def samples(traj):
    T = traj.times()[-1]
    t = np.linspace(0.0, T, N_SAMPLES)
    return t, traj.derivatives(t)


# ------------------------------------------------------------------------------------------------
# the C++ benchmark

def build_cpp(build_dir: str, native: bool = False) -> str:
    cfg = ["cmake", "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release", "-DSEAPKM_BUILD_BENCHMARKS=ON",
           f"-DPython_EXECUTABLE={sys.executable}", f"-DSEAPKM_NATIVE={'ON' if native else 'OFF'}"]
    subprocess.run(cfg, check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", build_dir, "-j2", "--target", "seapkm_bench"], check=True,
                   stdout=subprocess.DEVNULL)
    return os.path.join(build_dir, "benchmarks", "seapkm_bench")


def run_cpp(exe, model, t, x, work, min_seconds):
    mpath, spath = os.path.join(work, "model.txt"), os.path.join(work, "samples.txt")
    export_text.write_model_text(model, mpath)
    export_text.write_task_samples(t, x, spath)
    out = subprocess.run([exe, mpath, spath, "--min-seconds", str(min_seconds)], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


# ------------------------------------------------------------------------------------------------
# Pinocchio route

def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def limb_to_pinocchio(limb: dict, gravity, platform_home, platform=None):
    """Pinocchio model of one limb (joint k = Pinocchio joint k + 1, joint frames at home with world
    orientation), a frame at the platform pose; with `platform` (its model dict) the platform body is
    lumped onto the last joint, so rnea of this limb includes the platform's Newton-Euler wrench."""
    import pinocchio as pin

    m = pin.Model()
    parent, prev = 0, np.zeros(3)
    for k, (j, b) in enumerate(zip(limb["joints"], limb["bodies"])):
        if j["type"] == "revolute":
            origin = np.asarray(j["point"], float)
            jm = pin.JointModelRevoluteUnaligned(_unit(j["axis"]))
        else:
            origin = prev.copy()
            jm = pin.JointModelPrismaticUnaligned(_unit(j["axis"]))
        parent = m.addJoint(parent, jm, pin.SE3(np.eye(3), origin - prev), f"j{k}")
        if float(b["mass"]) > 0:
            m.appendBodyToJoint(parent, pin.Inertia(float(b["mass"]), np.asarray(b["com"], float) - origin,
                                                    np.asarray(b["inertia"], float)), pin.SE3.Identity())
        prev = origin
    jMp = pin.SE3(platform_home[:3, :3], platform_home[:3, 3] - prev)  # platform frame on the last joint
    fid = m.addFrame(pin.Frame("platform", parent, jMp, pin.FrameType.OP_FRAME))
    if platform is not None:
        # platform inertia: com and inertia about it in the platform frame
        I_p = pin.Inertia(float(platform["mass"]), np.asarray(platform.get("com", [0, 0, 0]), float),
                          np.asarray(platform.get("inertia", np.zeros((3, 3))), float))
        m.appendBodyToJoint(parent, I_p, jMp)
    m.gravity = pin.Motion(np.asarray(gravity, float), np.zeros(3))
    return m, fid


class PinocchioRoute:
    def __init__(self, model: seapkm.Pkm):
        import pinocchio as pin

        self.pin = pin
        spec = model.spec
        self.limbs = []
        for l, limb in enumerate(spec["limbs"]):
            m, fid = limb_to_pinocchio(limb, model.gravity, model.platform_home,
                                       spec["platform"] if l == 0 else None)
            self.limbs.append((m, m.createData(), fid))
        self.actuated = model.actuated

    def u_du(self, q, dq, d2q, d3q):
        """u, du of one sample from the limb joint values (L, 6) .. d3q."""
        pin = self.pin
        L = len(self.limbs)
        A, dA = np.empty((6, L)), np.empty((6, L))
        b, db = np.zeros(6), np.zeros(6)
        sw = [3, 4, 5, 0, 1, 2]  # Pinocchio rows (v; w) -> seapkm (w; v)
        for l, (m, d, fid) in enumerate(self.limbs):
            Q = pin.rnea(m, d, q[l], dq[l], d2q[l])
            dtau_dq, dtau_dv, M = pin.computeRNEADerivatives(m, d, q[l], dq[l], d2q[l])
            M = np.triu(M) + np.triu(M, 1).T
            dQ = dtau_dq @ dq[l] + dtau_dv @ d2q[l] + M @ d3q[l]
            pin.computeJointJacobiansTimeVariation(m, d, q[l], dq[l])
            pin.updateFramePlacements(m, d)
            J = pin.getFrameJacobian(m, d, fid, pin.ReferenceFrame.LOCAL)[sw]
            dJ = pin.getFrameJacobianTimeVariation(m, d, fid, pin.ReferenceFrame.LOCAL)[sw]
            JinvT = np.linalg.inv(J).T
            w = JinvT @ Q
            a = JinvT[:, self.actuated[l]]
            A[:, l] = a
            dA[:, l] = -JinvT @ (dJ.T @ a)
            b += w
            db += JinvT @ (dQ - dJ.T @ w)
        u = np.linalg.solve(A, b)
        du = np.linalg.solve(A, db - dA @ u)
        return u, du


def pinocchio_full(model, out, t, idx):
    """Time per sample and du, d2u of the Pinocchio route at the samples idx (interior ones)."""
    route = PinocchioRoute(model)
    q, dq, d2q, d3q = out["q"], out["dq"], out["d2q"], out["d3q"]
    lo, hi = idx[0] - 1, idx[-1] + 1
    du = {}
    for i in range(lo, hi + 1):  # warm-up on a few samples
        route.u_du(q[i], dq[i], d2q[i], d3q[i])
        if i > lo + 3:
            break
    start = time.thread_time()
    for i in range(lo, hi + 1):
        du[i] = route.u_du(q[i], dq[i], d2q[i], d3q[i])[1]
    elapsed = time.thread_time() - start
    h = t[1] - t[0]
    du_p = np.array([du[i] for i in idx])
    d2u_p = np.array([(du[i + 1] - du[i - 1]) / (2 * h) for i in idx])
    # one du per sample along a trajectory (each du serves its neighbours' d2u)
    return elapsed / (hi - lo + 1) * 1e9, du_p, d2u_p


def finite_difference_accuracy(out, t):
    u = out["u"]
    h = t[1] - t[0]
    du = (u[:-4] - 8 * u[1:-3] + 8 * u[3:-1] - u[4:]) / (12 * h)
    d2u = (-u[:-4] + 16 * u[1:-3] - 30 * u[2:-2] + 16 * u[3:-1] - u[4:]) / (12 * h * h)
    return rel(du, out["du"][2:-2]), rel(d2u, out["d2u"][2:-2])


def rel(a, ref):
    return float(np.max(np.abs(a - ref)) / np.max(np.abs(ref)))


# ------------------------------------------------------------------------------------------------

def bench_model(name, model, traj, exe, work, quick, exe_native=None):
    t, x = samples(traj)
    entry = {"cpu": cpu_model(), "model": name, "samples": len(t), "sample_step_s": float(t[1] - t[0])}
    cpp = run_cpp(exe, model, t, x, work, 0.3 if quick else 2.0)
    entry.update({k: cpp[k] for k in ("seapkm_u_ns", "seapkm_full_ns", "finite_difference_full_ns")})
    entry["seapkm_full_single_p99_ns"] = cpp["seapkm_full_single_p99_ns"]
    if exe_native:
        # the same C++ benchmark built with -DSEAPKM_NATIVE=ON (-march=native: AVX2/FMA here)
        nat = run_cpp(exe_native, model, t, x, work, 0.3 if quick else 2.0)
        entry["seapkm_u_native_ns"] = nat["seapkm_u_ns"]
        entry["seapkm_full_native_ns"] = nat["seapkm_full_ns"]

    solver = seapkm.Solver(model)
    times = []
    for _ in range(3 if quick else 7):
        solver.reset()
        t0 = time.thread_time()  # CPU time of this thread (the batch runs in it): robust to preemption
        out = solver.solve_task_batch(x)
        times.append(time.thread_time() - t0)
    entry["python_batch_ns_per_sample"] = statistics.median(times) / len(t) * 1e9
    entry["python_batch_overhead"] = entry["python_batch_ns_per_sample"] / entry["seapkm_full_ns"] - 1.0

    fd_du, fd_d2u = finite_difference_accuracy(out, t)
    entry["finite_difference_du_rel_err"] = fd_du
    entry["finite_difference_d2u_rel_err"] = fd_d2u
    if model.task_dof != 6 or model.n_actuators != 6:
        # the Pinocchio route below is written for the hexapod's A u = b
        return entry
    n_pin = 100 if quick else 600
    # a contiguous window: the central difference of du needs the neighbours
    start = len(t) // 3
    idx = np.arange(start, start + n_pin)
    pin_ns, du_p, d2u_p = pinocchio_full(model, out, t, idx)
    entry["pinocchio_full_ns"] = pin_ns
    entry["pinocchio_du_rel_err"] = rel(du_p, out["du"][idx])
    entry["pinocchio_d2u_rel_err"] = rel(d2u_p, out["d2u"][idx])
    entry["speedup_vs_pinocchio"] = pin_ns / entry["seapkm_full_ns"]
    return entry


def print_table(results):
    cols = [("model", "model", "{}"), ("seapkm_u_ns", "u [us]", "{:.2f}"), ("seapkm_full_ns", "full [us]", "{:.2f}"),
            ("seapkm_full_native_ns", "full native [us]", "{:.2f}"),
            ("python_batch_ns_per_sample", "py batch [us]", "{:.2f}"),
            ("finite_difference_full_ns", "FD [us]", "{:.2f}"), ("pinocchio_full_ns", "pinocchio [us]", "{:.1f}"),
            ("speedup_vs_pinocchio", "x pin", "{:.1f}"), ("pinocchio_du_rel_err", "pin du err", "{:.1e}"),
            ("pinocchio_d2u_rel_err", "pin d2u err", "{:.1e}"),
            ("finite_difference_du_rel_err", "FD du err", "{:.1e}"),
            ("finite_difference_d2u_rel_err", "FD d2u err", "{:.1e}")]
    rows = []
    for r in results:
        row = []
        for key, _, fmt in cols:
            v = r.get(key)
            if v is None:
                row.append("-")
                continue
            row.append(fmt.format(v / 1000.0 if key.endswith("_ns") or key.endswith("per_sample") else v))
        rows.append(row)
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, (_, h, _) in enumerate(cols)]
    print("  ".join(h.rjust(w) for (_, h, _), w in zip(cols, widths)))
    for row in rows:
        print("  ".join(c.rjust(w) for c, w in zip(row, widths)))
    print(f"cpu: {results[0]['cpu']}; times per sample, single thread")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "benchmarks", "results.json"))
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build", "bench"))
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    ap.add_argument("--no-native", action="store_true",
                    help="skip the second C++ build with -DSEAPKM_NATIVE=ON (-march=native)")
    args = ap.parse_args(argv)
    exe = build_cpp(args.build_dir)
    exe_native = None
    if not args.no_native:
        try:
            exe_native = build_cpp(args.build_dir + "-native", native=True)
        except subprocess.CalledProcessError as e:  # e.g. a compiler without -march=native
            print(f"native build failed ({e}); portable figures only", file=sys.stderr)
    work = os.path.join(args.build_dir, "data")
    os.makedirs(work, exist_ok=True)
    results = [bench_model(*make(), exe, work, args.quick, exe_native) for make in (torso, random_ups, planar_3rrr)]
    with open(args.out, "w", encoding="utf-8") as f:
        json.dump(results, f, indent=2)
        f.write("\n")
    print_table(results)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
