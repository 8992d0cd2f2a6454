# Geometry and springs together: the torso hexapod rebuilt by the Gough-Stewart builder with its
# base and platform radii as design variables (each geometry costs one solve per motion; the
# springs and motors of every geometry follow in closed form). docs/design.md explains the fields.
# Run: seapkm design examples/studies/torso_geometry.yaml --out out/geometry
seapkm: 1
kind: design-study
name: torso-geometry
builder:
  type: gough-stewart
  parameters:                      # examples/models/make_recupera_torso.py, as builder parameters
    base_radius: 0.14              # m (a design variable below)
    platform_radius: 0.11          # m (a design variable below)
    base_half_angle: 12.0          # deg
    platform_half_angle: 18.0      # deg
    rotation: 90.0                 # deg
    home_height: 0.28              # m
    platform_mass: 12.0
    platform_com: [-0.03, 0.0, 0.15]
    platform_inertia: [[0.2225, 0, 0], [0, 0.32, 0], [0, 0, 0.2225]]
    cylinder_mass: 0.6
    cylinder_radius: 0.022
    cylinder_length: 0.18
    cylinder_com_offset: 0.09
    rod_mass: 0.25
    rod_radius: 0.008
    rod_length: 0.16
    rod_com_offset: 0.08
    ucross_mass: 0.04
    ucross_inertia: 1.5e-5
    stiffness: 6.0e+4
    motor_inertia: 43.0
    motor_damping: 25.0
    stroke: [-0.045, 0.045]
    name: recupera-reha-torso
motions:                           # the fastest and largest of the library
  - torso_motions/rehab_a125_t040_r00.yaml
  - torso_motions/rehab_a125_t040_r60.yaml
  - torso_motions/sine_a120_f160_r000.yaml
  - torso_motions/sine_a120_f160_r090.yaml
  - torso_motions/sine_a120_f160_r180.yaml
  - torso_motions/mocap.yaml
variables:
  - name: base_radius
    parameter: base_radius
    values: [0.12, 0.14, 0.16]
  - name: platform_radius
    parameter: platform_radius
    values: [0.09, 0.11, 0.13]
  - name: K
    parameter: stiffness
    range: {min: 1.0e+4, max: 1.0e+5, count: 7, scale: log}
  - name: M_m
    parameter: motor_inertia
    values: [20, 43]
limits:
  peak_tau: 90
  peak_deflection: 0.004
  peak_motor_speed: 0.2
objectives: {peak_tau: min, peak_deflection: min}
