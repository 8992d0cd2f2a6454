"""Write task samples of a trajectory (and the model) in the plain-text formats read by the C++
library (cpp/include/seapkm/io/text_format.hpp).

    python examples/cpp/export_text.py MODEL.yaml TRAJECTORY.yaml OUT_DIR [--rate HZ]

writes OUT_DIR/samples.txt (the trajectory resampled at --rate, default 1000 Hz), the input of the
example consumer next to the model file itself (examples/cpp/main.cpp reads MODEL.yaml directly),
and OUT_DIR/model.txt, the model in the older plain-text format the benchmarks read.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import seapkm
from seapkm.chain import body_spec, joint_spec


def _nums(values) -> str:
    return " ".join(repr(float(v)) for v in np.ravel(values))


def model_text(model: seapkm.Pkm) -> str:
    """The model file text (version 2): the same numbers the Python package gives the C++ model."""
    d = model.spec
    home = model.platform_home
    p = d["platform"]
    task = [seapkm.pkm.TASK_NAMES.index(c) for c in model.task]
    lines = ["seapkm_model 2", f"gravity {_nums(model.gravity)}",
             f"platform_home {_nums(home[:3, :3])} {_nums(home[:3, 3])}",
             f"platform_body {float(p['mass'])!r} {_nums(p.get('com', [0, 0, 0]))} "
             f"{_nums(p.get('inertia', np.zeros((3, 3))))}",
             f"task {len(task)} {' '.join(str(k) for k in task)}",
             f"limbs {len(d['limbs'])}"]
    for l, limb in enumerate(d["limbs"]):
        attach = f"1 {_nums(limb['attach'])}" if "attach" in limb else "0"
        name = model.limb_names[l].replace(" ", "_")
        acts = [k for m, k in model.actuators if m == l]
        lines.append(f"limb {name} {len(acts)} {' '.join(str(k) for k in acts)} {len(limb['joints'])} {attach}")
        for k, j in enumerate(limb["joints"]):
            s = joint_spec(j, f"limbs[{l}].joints[{k}]")
            kind = "revolute" if j["type"] == "revolute" else "prismatic"
            lines.append(f"  joint {kind} {_nums(s.axis)} {_nums(s.point)} {float(s.lower)!r} {float(s.upper)!r}")
        for k, b in enumerate(limb["bodies"]):
            s = body_spec(b, f"limbs[{l}].bodies[{k}]")
            lines.append(f"  body {float(s.mass)!r} {_nums(s.com)} {_nums(s.inertia)}")
    lines.append(f"actuators {model.n_actuators}")
    for i in range(model.n_actuators):
        lines.append(f"actuator {_nums([model.stiffness[i], model.motor_inertia[i], model.motor_damping[i]])}")
    a = d["actuators"]
    if a.get("redundancy") == "minimum-norm":
        w = a.get("weights", [])
        lines.append(f"redundancy minimum-norm {len(w)} {_nums(w)}".rstrip())
    else:
        lines.append("redundancy none")
    return "\n".join(lines) + "\n"


def write_model_text(model: seapkm.Pkm, path: str) -> None:
    with open(path, "w", encoding="utf-8") as f:
        f.write(model_text(model))


def write_task_samples(t, x, path: str) -> None:
    """t (N,), x (N, 5, D) task coordinates and derivatives (version 2 of the format)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    D = x.shape[2]
    x = x.reshape(len(t), 5 * D)
    with open(path, "w", encoding="utf-8") as f:
        f.write(f"seapkm_task_samples 2\n{len(t)}\n{D}\n")
        np.savetxt(f, np.column_stack([t, x]), fmt="%.17g")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model")
    ap.add_argument("trajectory")
    ap.add_argument("out_dir")
    ap.add_argument("--rate", type=float, default=1000.0, help="samples per second (default 1000)")
    args = ap.parse_args(argv)
    model = seapkm.load_model(args.model)
    traj = seapkm.load_trajectory(args.trajectory)
    t0 = traj.times()
    t = np.arange(0.0, t0[-1] + 0.5 / args.rate, 1.0 / args.rate)
    t = t[t <= t0[-1]]
    os.makedirs(args.out_dir, exist_ok=True)
    write_model_text(model, os.path.join(args.out_dir, "model.txt"))
    write_task_samples(t, traj.derivatives(t), os.path.join(args.out_dir, "samples.txt"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
