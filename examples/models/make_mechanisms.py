"""Generate the example models of the general mechanisms with seapkm.mechanisms.

Writes examples/models/planar_3rrr.yaml, five_bar.yaml, delta_3ruu.yaml and
planar_4rrr_redundant.yaml (each with a header comment saying what it is). The numbers are the
builders' defaults (their docstrings say where the masses are); tests/python/test_mechanism_geometry.py
checks the geometry, the loop closures and the reach of the matching trajectories in
examples/trajectories/. Run: python examples/models/make_mechanisms.py [OUT_DIR]
"""

import importlib.util
import os
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))


def _mechanisms():
    """seapkm.mechanisms, from the source tree next to this file if there is one (it needs numpy only)."""
    path = os.path.join(HERE, "..", "..", "python", "seapkm", "mechanisms.py")
    if os.path.exists(path):
        spec = importlib.util.spec_from_file_location("_seapkm_mechanisms", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    from seapkm import mechanisms
    return mechanisms


M = _mechanisms()


def planar_3rrr() -> dict:
    return M.planar_3rrr()


def five_bar() -> dict:
    return M.five_bar()


def delta_3ruu() -> dict:
    return M.delta_3ruu()


def planar_4rrr_redundant() -> dict:
    return M.planar_4rrr_redundant()


HEADERS = {
    "planar_3rrr": """\
Symmetric planar 3-RRR in a vertical plane (world xy, gravity -y in the plane of motion), built by
examples/models/make_mechanisms.py (seapkm.mechanisms.planar_3rrr). Task [x, y, c]: the platform
translates in the plane and turns about z. Three limbs base revolute (actuated, SEA) - elbow -
platform pin, all axes along z; base joints on a 0.25 m circle at 90/210/330 deg, platform pins
on a 0.06 m circle, links 0.14 m + 0.14 m (elbows bent ~85 deg at home). Masses: proximal links
0.25 kg, distal links 0.15 kg (rods), triangular platform plate 0.5 kg.""",
    "five_bar": """\
Planar five-bar in a vertical plane (world xy, gravity -y), built by examples/models/make_mechanisms.py
(seapkm.mechanisms.five_bar). Task [x, y]: the end pin's position. Two limbs base revolute
(actuated, SEA) - elbow - end pin; base joints 0.15 m apart, links 0.16 m + 0.22 m, pin 0.26 m above
the base, elbows outward. The platform is the end pin and is massless: it may turn freely about its
axis (no task coordinate describes that rotation) because it carries no inertia. Masses: proximal
links 0.25 kg, distal links 0.15 kg.""",
    "delta_3ruu": """\
Delta-type translational robot modelled as 3-RUU limbs, built by examples/models/make_mechanisms.py
(seapkm.mechanisms.delta_3ruu). Task [x, y, z]; base above, platform below, gravity -z. Each limb:
actuated revolute (SEA) tangent to a 0.20 m base circle, a 0.25 m upper arm 25 deg below horizontal at
home, the elbow U (axis parallel to the actuated one, then normal to the forearm), a 0.55 m forearm
(the parallelogram), the platform U (the same normal axis, then parallel to the actuated one) on a
0.05 m platform circle; the U's parallel middle axes keep the platform orientation fixed. Masses:
upper arms 0.35 kg, forearm parallelograms 2 x 0.08 kg (lumped on the body after the elbow U's first
axis), platform disk 0.4 kg.""",
    "planar_4rrr_redundant": """\
Redundantly actuated planar 4-RRR in a vertical plane (world xy, gravity -y), built by
examples/models/make_mechanisms.py (seapkm.mechanisms.planar_4rrr_redundant): the 3-RRR's limbs
(0.25 m base circle, 0.14 m + 0.14 m links, 0.06 m platform circle) four times, 90 deg apart, with a
square platform plate (0.5 kg). Four actuated base revolutes (SEAs) for the three task coordinates
[x, y, c]: the actuator forces are the minimum-norm solution (redundancy: minimum-norm, unit
weights). Masses: proximal links 0.25 kg, distal links 0.15 kg.""",
}

# name -> (builder, file name, header)
MODELS = {
    "planar_3rrr": (planar_3rrr, "planar_3rrr.yaml", HEADERS["planar_3rrr"]),
    "five_bar": (five_bar, "five_bar.yaml", HEADERS["five_bar"]),
    "delta_3ruu": (delta_3ruu, "delta_3ruu.yaml", HEADERS["delta_3ruu"]),
    "planar_4rrr_redundant": (planar_4rrr_redundant, "planar_4rrr_redundant.yaml", HEADERS["planar_4rrr_redundant"]),
}


def model_text(name: str) -> str:
    build, _, header = MODELS[name]
    comment = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    return comment + yaml.safe_dump(build(), sort_keys=False, default_flow_style=None, width=120)


def main(argv):
    out_dir = argv[1] if len(argv) > 1 else HERE
    for name, (_, filename, _) in MODELS.items():
        path = os.path.join(out_dir, filename)
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            f.write(model_text(name))
        os.replace(tmp, path)
        print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv)
