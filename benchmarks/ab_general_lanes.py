"""Old against new seapkm_bench on the general models (docs/performance.md, "Limbs as SIMD lanes",
general models): writes each model's 10^4 samples of its example trajectory as benchmarks/run.py
does, runs the two binaries alternately for ROUNDS rounds (medians of seapkm_full and seapkm_u),
then compares the new binary's --dump of every SIMD path against SEAPKM_SIMD=scalar, and each
path's new dump against the old binary's on the same path (the accuracy against the previous
build). --rounds 0 skips the timing.

    python benchmarks/ab_general_lanes.py OLD_seapkm_bench NEW_seapkm_bench [--rounds 5] [--work DIR]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

import numpy as np

import seapkm

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "examples", "cpp"))
import export_text  # noqa: E402

MODELS = {"planar_3rrr": "planar_3rrr_circle", "delta_3ruu": "delta_pick", "five_bar": "five_bar_circle",
          "planar_4rrr_redundant": "planar_4rrr_circle", "recupera_torso": "torso_rehab",
          "tilted_torso": "torso_rehab"}


def tilted_torso():
    """The torso with every P axis turned 0.1 rad about its limb's first U axis: six-joint limbs
    without the closed form (Newton), the general lanes' six-joint case."""
    d = seapkm.load_model(os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")).to_dict()
    for limb in d["limbs"]:
        u = np.array(limb["joints"][0]["axis"], float)
        u /= np.linalg.norm(u)
        p = np.array(limb["joints"][2]["axis"], float)
        c, s = np.cos(0.1), np.sin(0.1)  # Rodrigues
        limb["joints"][2]["axis"] = (c * p + s * np.cross(u, p) + (1 - c) * u.dot(p) * u).tolist()
    return seapkm.model_from_dict(d)
N = 10000


def write_inputs(work):
    for m, t in MODELS.items():
        model = tilted_torso() if m == "tilted_torso" else seapkm.load_model(
            os.path.join(ROOT, "examples", "models", m + ".yaml"))
        traj = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", t + ".yaml"))
        tt = np.linspace(0.0, traj.times()[-1], N)
        d = os.path.join(work, m)
        os.makedirs(d, exist_ok=True)
        export_text.write_model_text(model, os.path.join(d, "model.txt"))
        export_text.write_task_samples(tt, traj.derivatives(tt), os.path.join(d, "samples.txt"))


def bench(exe, work, m, extra=(), env=None):
    out = subprocess.run([exe, os.path.join(work, m, "model.txt"), os.path.join(work, m, "samples.txt"), *extra],
                         check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out) if out.strip() else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "ab_general_lanes"))
    a = ap.parse_args()
    write_inputs(a.work)
    t = {m: {k: [] for k in ("old_full", "old_u", "new_full", "new_u")} for m in MODELS}
    for r in range(a.rounds):
        for m in MODELS:
            order = (("old", a.old), ("new", a.new)) if r % 2 == 0 else (("new", a.new), ("old", a.old))
            for tag, exe in order:
                d = bench(exe, a.work, m, ("--min-seconds", "0.5"))
                t[m][tag + "_full"].append(d["seapkm_full_ns"] / 1e3)
                t[m][tag + "_u"].append(d["seapkm_u_ns"] / 1e3)
    if a.rounds > 0:
        print("| model | seapkm_full before | after | | seapkm_u before | after | |")
        print("|---|---|---|---|---|---|---|")
    for m in MODELS if a.rounds > 0 else ():
        f0, f1, u0, u1 = (statistics.median(t[m][k]) for k in ("old_full", "new_full", "old_u", "new_u"))
        print(f"| {m} | {f0:.2f} | {f1:.2f} | {f0 / f1:.2f}x | {u0:.2f} | {u1:.2f} | {u0 / u1:.2f}x |")
    paths = ("scalar", "generic", "avx2", "avx512")
    dumps = {}
    for m in MODELS:
        for tag, exe in (("old", a.old), ("new", a.new)):
            for path in paths:
                p = os.path.join(a.work, f"{m}_{tag}_{path}.bin")
                bench(exe, a.work, m, ("--min-seconds", "0.01", "--dump", p), dict(os.environ, SEAPKM_SIMD=path))
                dumps[m, tag, path] = np.fromfile(p).reshape(N, 4, -1)

    def relative(x, ref):
        return " / ".join(f"{np.abs(x[:, k] - ref[:, k]).max() / np.abs(ref[:, k]).max():.1e}" for k in range(4))

    print("\nmax |path - scalar| / max |scalar| over all samples, u / du / d2u / tau (new binary)")
    for m in MODELS:
        print(m, "|", " | ".join(p + " " + relative(dumps[m, "new", p], dumps[m, "new", "scalar"]) for p in paths[1:]))
    print("\nmax |new - old| / max |old|, the same path, u / du / d2u / tau")
    for m in MODELS:
        print(m, "|", " | ".join(p + " " + relative(dumps[m, "new", p], dumps[m, "old", p]) for p in paths))


if __name__ == "__main__":
    main()
