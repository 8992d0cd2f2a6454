"""Generate torso_mocap.csv: a synthetic motion-capture recording of the torso exercise.

The combined torso motion of torso_sinusoid.yaml sampled at 200 Hz for 4 s with 20 micrometre /
20 microradian white measurement noise (a good optical tracker), seeded, so the `samples`
trajectory kind has a realistic input. Run: python examples/trajectories/make_torso_mocap.py
"""

import os

import numpy as np

import seapkm

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    reference = seapkm.load_trajectory(os.path.join(HERE, "torso_sinusoid.yaml"))
    t = np.arange(0, 4.0 + 1e-9, 1 / 200)
    x = reference.derivatives(t)[:, 0, :]
    rng = np.random.default_rng(2026)
    x = x + rng.normal(scale=2e-5, size=x.shape)
    path = os.path.join(HERE, "torso_mocap.csv")
    np.savetxt(path, np.column_stack([t, x]), delimiter=",", header="t,x,y,z,a,b,c", comments="", fmt="%.9g")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
