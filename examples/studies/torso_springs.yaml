# Which springs and motors for the Recupera-Reha torso? A design study over 31 motions
# (docs/design.md walks through it). Run: seapkm design examples/studies/torso_springs.yaml --out out/design
seapkm: 1
kind: design-study
name: torso-springs
model: ../models/recupera_torso.yaml
motions:
  - torso_motions                  # every *.yaml in the folder (make_torso_motions.py generates them)
variables:
  - name: K_rear                   # legs 2 and 3 carry the platform's COM offset (x = -0.03 m)
    parameter: stiffness           # N/m
    actuators: [2, 3]
    range: {min: 1.0e+4, max: 1.0e+5, count: 9, scale: log}
  - name: K_other
    parameter: stiffness
    actuators: [1, 4, 5, 6]
    range: {min: 1.0e+4, max: 1.0e+5, count: 9, scale: log}
  - name: M_m                      # reflected motor inertia, all legs (kg): J_rotor (2 pi / lead)^2
    parameter: motor_inertia
    values: [20, 30, 43, 60, 80]
limits:                            # per leg; one number for all legs or a list of 6
  peak_tau: 72                     # N: the motor's peak force through the screw
  rms_tau: 45                      # N: its continuous (thermal) rating
  peak_power: 6.5                  # W
  peak_deflection: 0.004           # m: the spring cage's stroke
  peak_motor_speed: 0.14           # m/s: screw speed at the motor's rated speed
objectives:                        # the trade-off: low motor force against stiff springs (small
  peak_tau: min                    # deflections: a stiffer, better-damped position loop)
  peak_deflection: min
closed_loop:                       # the best candidates in simulation, with a model error
  controller: flatness             # seapkm simulate's flatness-based tracking law (docs/simulation.md)
  mass_scale: 1.05                 # the plant is 5 % heavier than the model the controller uses
  duration: 1.0                    # s simulated, on the motion that limits each candidate most
  rate: 100
  candidates: 3                    # the recommended design and the next two on the Pareto front
