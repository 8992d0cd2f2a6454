"""Benchmarks of seapkm against the routes a user would otherwise take, measured in one run.

    python benchmarks/run.py [--quick] [--out benchmarks/results.json] [--no-native] [--no-pinocchio-cpp]

Per model (the Recupera torso 6-UPS, a seeded random 6-UPS and the planar 3-RRR of examples/models),
on 10^4 samples of a trajectory (the Pinocchio routes for the two hexapods only). The C++ programs
run in alternating rounds (seapkm, Pinocchio, seapkm, ...; within a program the routes alternate
pass by pass); every figure is a median, single thread, over blocks of 64 samples after warm-up:
  seapkm_u_ns, seapkm_full_ns          benchmarks/bench_seapkm.cpp (portable x86-64 build)
  finite_difference_full_ns            u-solve + 5-point central differences of u along the
      trajectory: lookahead 2 samples (non-causal), 1 u-solve per sample
  fd_causal_ns                         u-solve + 5-point backward differences over the past 4
      samples: lookahead 0, 1 u-solve per sample
  fd_local3_ns, fd_local5_ns           u at t and t +- k delta on the current sample's Taylor
      polynomial of the task motion: lookahead 0, 3 / 5 u-solves per sample
  seapkm_u_native_ns, seapkm_full_native_ns   the same, built with -DSEAPKM_NATIVE=ON
      (-march=native; skipped with --no-native or if that build fails)
  pinocchio_cpp_full_ns                benchmarks/pinocchio/bench_pinocchio.cpp, Pinocchio in C++
      (header-only, the pin wheel's headers, same compiler and flags): seapkm's limb IK to d3q, one
      computeRNEADerivatives per limb, u by A u = b, du by the chain rule, d2u by central differences
      of du (non-causal, lookahead 1 sample); _dyn_ns: the same without the IK (precomputed)
  pinocchio_cpp_exact_ns               the same with ComputeRNEASecondOrderDerivatives: exact d2u
      (IK to d4q included; _dyn_ns without it)
  seapkm_ik3_ns                        seapkm's IK alone (platform motion, limbs to d3q)
  python_batch_ns(_per_sample)         seapkm.Solver.solve_task_batch over the 10^4 samples (threads=1
      where the call has threads=), median of 7 (thread CPU time, so that other processes on a
      shared machine do not inflate it)
  python_batch_threads_ns              the same call with its default threads: wall time (median of
      7); python_batch_threads_cpu_ns: CPU time of all threads
  pinocchio_python_full_ns (= pinocchio_full_ns, the older key)   extra: the lean Pinocchio route
      written in Python (Pinocchio's bindings + numpy), thread CPU time over the whole trajectory
  *_rel_err   max over every sample of the trajectory where the route is defined of
      |route - seapkm| / max |seapkm| (whole trajectory, not a window)
  clock_ghz   core clock from a timed chain of dependent multiplies
Writes the JSON (a list, one entry per model) and prints the tables. The Pinocchio C++ build is
optional: if it cannot be configured or built, the reason is printed and the rest goes on.
"""

from __future__ import annotations

import argparse
import inspect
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
    for cmd in (cfg, ["cmake", "--build", build_dir, "-j2", "--target", "seapkm_bench"]):
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:  # the compiler's output only when it fails
            print("\n".join(r.stdout.strip().splitlines()[-30:]), file=sys.stderr)
            raise subprocess.CalledProcessError(r.returncode, cmd)
    return os.path.join(build_dir, "benchmarks", "seapkm_bench")


def cmeel_prefix():
    """The cmeel.prefix of the pin wheel (its headers and CMake configs), or None."""
    for p in sys.path:
        cand = os.path.join(p, "cmeel.prefix")
        if os.path.isdir(os.path.join(cand, "lib", "cmake", "pinocchio")):
            return cand
    return None


def build_pinocchio_cpp(build_dir: str):
    """Configure and build benchmarks/pinocchio (a separate CMake project); None with the reason
    printed if that fails (no pin wheel, a configuration or compile error)."""
    prefix = cmeel_prefix()
    if prefix is None:
        print("Pinocchio C++ baseline skipped: no cmeel.prefix with Pinocchio's CMake config on sys.path "
              "(pip install pin)", file=sys.stderr)
        return None
    cfg = ["cmake", "-S", os.path.join(ROOT, "benchmarks", "pinocchio"), "-B", build_dir,
           "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}", f"-DPython_EXECUTABLE={sys.executable}"]
    for step, cmd in (("configure", cfg),
                      ("build", ["cmake", "--build", build_dir, "-j2", "--target", "seapkm_bench_pinocchio"])):
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            tail = "\n".join(r.stdout.strip().splitlines()[-15:])
            print(f"Pinocchio C++ baseline skipped: cmake {step} failed:\n{tail}", file=sys.stderr)
            return None
    return os.path.join(build_dir, "seapkm_bench_pinocchio")


def write_inputs(model, t, x, work):
    mpath, spath = os.path.join(work, "model.txt"), os.path.join(work, "samples.txt")
    export_text.write_model_text(model, mpath)
    export_text.write_task_samples(t, x, spath)
    return mpath, spath


def run_cpp(exe, paths, min_seconds, extra=()):
    out = subprocess.run([exe, *paths, "--min-seconds", str(min_seconds), *extra], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def median_of_runs(runs):
    """Per key the median over the runs for times (*_ns), the first run's value otherwise."""
    res = dict(runs[0])
    for k in res:
        if k.endswith("_ns") or k == "clock_ghz":
            vals = [r[k] for r in runs]
            res[k] = statistics.median(vals) if k != "clock_ghz" else max(vals)
    return res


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


def pinocchio_python_full(model, out, t):
    """Time per sample and the errors of the Pinocchio route from Python over the whole trajectory:
    du at every sample, d2u by central differences of du (samples 1 .. N-2)."""
    route = PinocchioRoute(model)
    q, dq, d2q, d3q = out["q"], out["dq"], out["d2q"], out["d3q"]
    N = len(t)
    for i in range(5):  # warm-up
        route.u_du(q[i], dq[i], d2q[i], d3q[i])
    u = np.empty((N, 6))
    du = np.empty((N, 6))
    start = time.thread_time()
    for i in range(N):
        u[i], du[i] = route.u_du(q[i], dq[i], d2q[i], d3q[i])
    elapsed = time.thread_time() - start
    h = t[1] - t[0]
    d2u = (du[2:] - du[:-2]) / (2 * h)
    # one du per sample along a trajectory (each du serves its neighbours' d2u)
    return elapsed / N * 1e9, rel(u, out["u"]), rel(du, out["du"]), rel_ref(d2u, out["d2u"][1:-1], out["d2u"])


def rel_ref(a, ref_part, ref):
    """max |a - ref_part| / max |ref| (ref over the whole trajectory)."""
    return float(np.max(np.abs(a - ref_part)) / np.max(np.abs(ref)))


def rel(a, ref):
    return float(np.max(np.abs(a - ref)) / np.max(np.abs(ref)))


# ------------------------------------------------------------------------------------------------

SEAPKM_KEYS = ("seapkm_u_ns", "seapkm_full_ns", "finite_difference_full_ns", "fd_causal_ns", "fd_local3_ns",
               "fd_local5_ns", "finite_difference_full_du_rel_err", "finite_difference_full_d2u_rel_err",
               "fd_causal_du_rel_err", "fd_causal_d2u_rel_err", "fd_local3_du_rel_err", "fd_local3_d2u_rel_err",
               "fd_local5_du_rel_err", "fd_local5_d2u_rel_err", "fd_local_step_s", "clock_ghz",
               "seapkm_full_single_p99_ns")
PIN_KEYS = ("pinocchio_cpp_full_ns", "pinocchio_cpp_full_dyn_ns", "pinocchio_cpp_exact_ns",
            "pinocchio_cpp_exact_dyn_ns", "seapkm_ik3_ns", "pinocchio_cpp_full_u_rel_err",
            "pinocchio_cpp_full_du_rel_err", "pinocchio_cpp_full_d2u_rel_err", "pinocchio_cpp_full_d2u_err_at_s",
            "pinocchio_cpp_exact_u_rel_err", "pinocchio_cpp_exact_du_rel_err", "pinocchio_cpp_exact_d2u_rel_err",
            "pinocchio_version")


def bench_model(name, model, traj, exe, work, quick, exe_native=None, exe_pin=None):
    t, x = samples(traj)
    entry = {"cpu": cpu_model(), "model": name, "samples": len(t), "sample_step_s": float(t[1] - t[0])}
    paths = write_inputs(model, t, x, work)
    hexapod = model.task_dof == 6 and model.n_actuators == 6 and len(model.spec["limbs"]) == 6
    secs = 0.3 if quick else 2.0
    rounds = 1 if quick else 3
    runs, runs_nat, runs_pin = [], [], []
    for _ in range(rounds):  # the programs alternate, round by round
        runs.append(run_cpp(exe, paths, secs))
        if exe_pin and hexapod:
            try:
                runs_pin.append(run_cpp(exe_pin, paths, secs))
            except subprocess.CalledProcessError as e:
                print(f"Pinocchio C++ baseline failed on {name}: {e.stderr.strip()}", file=sys.stderr)
                exe_pin = None
        if exe_native:
            # the same C++ benchmark built with -DSEAPKM_NATIVE=ON (-march=native)
            runs_nat.append(run_cpp(exe_native, paths, secs))
    cpp = median_of_runs(runs)
    entry.update({k: cpp[k] for k in SEAPKM_KEYS})
    entry["finite_difference_du_rel_err"] = cpp["finite_difference_full_du_rel_err"]
    entry["finite_difference_d2u_rel_err"] = cpp["finite_difference_full_d2u_rel_err"]
    if runs_nat:
        nat = median_of_runs(runs_nat)
        entry["seapkm_u_native_ns"] = nat["seapkm_u_ns"]
        entry["seapkm_full_native_ns"] = nat["seapkm_full_ns"]
    if runs_pin:
        pin = median_of_runs(runs_pin)
        entry.update({k: pin[k] for k in PIN_KEYS})
        # seapkm's full sample timed inside the Pinocchio program, pass for pass with its routes
        entry["seapkm_full_in_pinocchio_run_ns"] = pin["seapkm_full_ns"]
        entry["speedup_vs_pinocchio_cpp_full"] = pin["pinocchio_cpp_full_ns"] / pin["seapkm_full_ns"]
        entry["speedup_vs_pinocchio_cpp_exact"] = pin["pinocchio_cpp_exact_ns"] / pin["seapkm_full_ns"]

    solver = seapkm.Solver(model)
    # single thread (threads=1 where the batch call can split over threads): CPU time of this
    # thread, which runs the batch, robust to preemption and comparable to the C++ figures
    threaded = "threads" in inspect.signature(solver.solve_task_batch).parameters
    times = []
    for _ in range(3 if quick else 7):
        solver.reset()
        t0 = time.thread_time()
        out = solver.solve_task_batch(x, **({"threads": 1} if threaded else {}))
        times.append(time.thread_time() - t0)
    entry["python_batch_ns_per_sample"] = statistics.median(times) / len(t) * 1e9
    entry["python_batch_ns"] = entry["python_batch_ns_per_sample"]
    entry["python_batch_overhead"] = entry["python_batch_ns_per_sample"] / entry["seapkm_full_ns"] - 1.0
    if threaded:
        # the default (all cores): wall time, and the CPU time of all threads of the process
        wall, cpu = [], []
        for _ in range(3 if quick else 7):
            solver.reset()
            w0, c0 = time.perf_counter(), time.process_time()
            solver.solve_task_batch(x)
            wall.append(time.perf_counter() - w0)
            cpu.append(time.process_time() - c0)
        entry["python_batch_threads_ns"] = statistics.median(wall) / len(t) * 1e9
        entry["python_batch_threads_cpu_ns"] = statistics.median(cpu) / len(t) * 1e9

    if not hexapod:
        # the Pinocchio routes are written for the hexapod's A u = b
        return entry
    # extra: the lean route from Python (bindings + numpy), whole trajectory
    try:
        import pinocchio  # noqa: F401
    except ImportError as e:
        print(f"Pinocchio Python route skipped: {e}", file=sys.stderr)
        return entry
    pin_ns, e_u, e_du, e_d2u = pinocchio_python_full(model, out, t)
    entry["pinocchio_python_full_ns"] = entry["pinocchio_full_ns"] = pin_ns
    entry["pinocchio_python_u_rel_err"] = e_u
    entry["pinocchio_du_rel_err"] = entry["pinocchio_python_du_rel_err"] = e_du
    entry["pinocchio_d2u_rel_err"] = entry["pinocchio_python_d2u_rel_err"] = e_d2u
    entry["speedup_vs_pinocchio"] = entry["speedup_vs_pinocchio_python"] = pin_ns / entry["seapkm_full_ns"]
    return entry


def _table(results, cols, note):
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
    print(note)


def print_table(results):
    f2, e1 = "{:.2f}", "{:.1e}"
    _table(results, [("model", "model", "{}"), ("seapkm_u_ns", "u", f2), ("seapkm_full_ns", "full", f2),
                     ("seapkm_full_native_ns", "full native", f2), ("python_batch_ns_per_sample", "py batch", f2),
                     ("python_batch_threads_ns", "py threads", f2),
                     ("finite_difference_full_ns", "FD central", f2), ("fd_causal_ns", "FD causal", f2),
                     ("fd_local3_ns", "FD local3", f2), ("fd_local5_ns", "FD local5", f2),
                     ("pinocchio_cpp_full_ns", "pin C++", f2), ("pinocchio_cpp_exact_ns", "pin C++ exact", f2),
                     ("pinocchio_python_full_ns", "pin Python", "{:.1f}"),
                     ("speedup_vs_pinocchio_cpp_full", "x pin C++", "{:.1f}"),
                     ("speedup_vs_pinocchio_cpp_exact", "x pin exact", "{:.1f}")],
           "times per sample [us], single thread; pin C++ includes seapkm's limb IK; "
           "x pin: seapkm_full timed in the Pinocchio program's run")
    _table(results, [("model", "model", "{}"),
                     ("pinocchio_cpp_full_du_rel_err", "pin du", e1), ("pinocchio_cpp_full_d2u_rel_err", "pin d2u", e1),
                     ("pinocchio_cpp_exact_du_rel_err", "exact du", e1),
                     ("pinocchio_cpp_exact_d2u_rel_err", "exact d2u", e1),
                     ("finite_difference_full_du_rel_err", "central du", e1),
                     ("finite_difference_full_d2u_rel_err", "central d2u", e1),
                     ("fd_causal_du_rel_err", "causal du", e1), ("fd_causal_d2u_rel_err", "causal d2u", e1),
                     ("fd_local3_du_rel_err", "local3 du", e1), ("fd_local3_d2u_rel_err", "local3 d2u", e1),
                     ("fd_local5_du_rel_err", "local5 du", e1), ("fd_local5_d2u_rel_err", "local5 d2u", e1)],
           "errors: max over the whole trajectory of |route - seapkm| / max |seapkm|")
    print(f"cpu: {results[0]['cpu']}, clock {results[0].get('clock_ghz', 0):.2f} GHz (dependent-multiply loop)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "benchmarks", "results.json"))
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build", "bench"))
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    ap.add_argument("--no-native", action="store_true",
                    help="skip the second C++ build with -DSEAPKM_NATIVE=ON (-march=native)")
    ap.add_argument("--no-pinocchio-cpp", action="store_true",
                    help="skip the Pinocchio C++ baseline (benchmarks/pinocchio, built in BUILD_DIR-pin)")
    args = ap.parse_args(argv)
    exe = build_cpp(args.build_dir)
    exe_native = None
    if not args.no_native:
        try:
            exe_native = build_cpp(args.build_dir + "-native", native=True)
        except subprocess.CalledProcessError as e:  # e.g. a compiler without -march=native
            print(f"native build failed ({e}); portable figures only", file=sys.stderr)
    exe_pin = None if args.no_pinocchio_cpp else build_pinocchio_cpp(args.build_dir + "-pin")
    work = os.path.join(args.build_dir, "data")
    os.makedirs(work, exist_ok=True)
    results = [bench_model(*make(), exe, work, args.quick, exe_native, exe_pin)
               for make in (torso, random_ups, planar_3rrr)]
    with open(args.out, "w", encoding="utf-8") as f:
        json.dump(results, f, indent=2)
        f.write("\n")
    print_table(results)
    print(f"wrote {args.out}")
    # the design-study engine (docs/design.md) and the C++ SEA simulator (docs/simulation.md):
    # their own figures, written beside results.json
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import bench_design
    import bench_simulator

    extra = {"design": bench_design.main(["--quick"] if args.quick else []),
             "simulator": bench_simulator.main(quick=args.quick)}
    path = os.path.join(os.path.dirname(os.path.abspath(args.out)), "results_design_simulator.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(extra, f, indent=2, default=float)
        f.write("\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
