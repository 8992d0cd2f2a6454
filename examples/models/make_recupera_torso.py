"""Generate examples/models/recupera_torso.yaml with the 6-UPS builder.

The Recupera-Reha torso hexapod's exact data is not public; every number below is a
representative value, with its source or the reason it is plausible (docs/recupera_torso.md has
the long form). Run: python examples/models/make_recupera_torso.py [OUT.yaml]
"""

import os
import sys

import numpy as np

import seapkm

# --- geometry ----------------------------------------------------------------------------------
# The torso module joins a pelvis frame (base) to a back plate carrying the upper-body
# exoskeleton (platform). It must fit behind an adult torso (~0.30-0.35 m wide at the waist):
BASE_RADIUS = 0.14        # m, U centres on the pelvis frame
PLATFORM_RADIUS = 0.11    # m, S centres on the back plate (a slightly smaller upper ring)
BASE_HALF_ANGLE = 12.0    # deg, half the angle between the two U joints of a pair
PLATFORM_HALF_ANGLE = 18.0  # deg
HOME_HEIGHT = 0.28        # m, lumbar segment length L1-T12 region plus joint housings
STROKE = (-0.045, 0.045)  # m, ball-screw travel around the home leg length (~0.29 m)

# --- masses ------------------------------------------------------------------------------------
# Platform: back plate, two arm-exoskeleton shoulder modules and electronics. Recupera-Reha's
# upper body (arms + backpack) is of the order of 10-15 kg; we take 12 kg with its COM 0.15 m above
# the plate and slightly behind the spine axis, inertia of a 0.40 x 0.25 x 0.40 m box.
PLATFORM_MASS = 12.0
PLATFORM_COM = [-0.03, 0.0, 0.15]
box = np.array([0.40, 0.25, 0.40])  # x (lateral... in platform axes), y, z extents, m
PLATFORM_INERTIA = np.diag([
    PLATFORM_MASS * (box[1] ** 2 + box[2] ** 2) / 12,
    PLATFORM_MASS * (box[0] ** 2 + box[2] ** 2) / 12,
    PLATFORM_MASS * (box[0] ** 2 + box[1] ** 2) / 12,
])
# Leg: motor + gearbox + ball-screw housing on the lower part (cylinder, ~0.6 kg for a 40 mm
# brushless motor with a compact screw), aluminium push rod with the spring cage (~0.25 kg).
CYLINDER = dict(cylinder_mass=0.6, cylinder_radius=0.022, cylinder_length=0.18, cylinder_com_offset=0.09)
ROD = dict(rod_mass=0.25, rod_radius=0.008, rod_length=0.16, rod_com_offset=0.08)
UCROSS = dict(ucross_mass=0.04, ucross_inertia=1.5e-5)

# --- series elastic actuators -------------------------------------------------------------------
# Spring: a compact die-spring stack of 60 kN/m gives ~1 mm deflection per 60 N (force sensing
# resolution) and a leg resonance sqrt(K / M_m) of ~ 6 Hz with the motor below.
STIFFNESS = 6.0e4         # N/m
# Motor inertia reflected through a 2 mm lead ball screw: J_rotor (2 pi / lead)^2. A rotor with
# gearless 4.4e-6 kg m^2 (40 mm brushless class) gives 4.4e-6 * (2 pi / 0.002)^2 = 43 kg.
MOTOR_INERTIA = 43.0      # kg
MOTOR_DAMPING = 25.0      # N s/m, screw and bearing viscous friction (small against the motor)


def build() -> dict:
    base_angles, platform_angles = seapkm.hexapod_anchor_angles(BASE_HALF_ANGLE, PLATFORM_HALF_ANGLE, rotation=90.0)
    return seapkm.gough_stewart_spec(
        seapkm.anchors_on_circle(BASE_RADIUS, base_angles),
        seapkm.anchors_on_circle(PLATFORM_RADIUS, platform_angles),
        HOME_HEIGHT,
        platform_mass=PLATFORM_MASS,
        platform_com=PLATFORM_COM,
        platform_inertia=PLATFORM_INERTIA,
        **CYLINDER,
        **ROD,
        **UCROSS,
        stiffness=STIFFNESS,
        motor_inertia=MOTOR_INERTIA,
        motor_damping=MOTOR_DAMPING,
        stroke=STROKE,
        name="recupera-reha-torso",
    )


def main(argv):
    out = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), "recupera_torso.yaml")
    model = seapkm.model_from_dict(build())
    model.save(out)
    print(f"wrote {out}")
    print(model.summary())


if __name__ == "__main__":
    main(sys.argv)
