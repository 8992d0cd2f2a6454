# Planar five-bar in a vertical plane (world xy, gravity -y), built by examples/models/make_mechanisms.py
# (seapkm.mechanisms.five_bar). Task [x, y]: the end pin's position. Two limbs base revolute
# (actuated, SEA) - elbow - end pin; base joints 0.15 m apart, links 0.16 m + 0.22 m, pin 0.26 m above
# the base, elbows outward. The platform is the end pin and is massless: it may turn freely about its
# axis (no task coordinate describes that rotation) because it carries no inertia. Masses: proximal
# links 0.25 kg, distal links 0.15 kg.
seapkm: 1
name: five-bar
gravity: [0.0, -9.81, 0.0]
platform:
  position: [0.0, 0.26, 0.0]
  rpy: [0.0, 0.0, 0.0]
  task: [x, y]
  mass: 0.0
  com: [0.0, 0.0, 0.0]
  inertia:
  - [0.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0]
limbs:
- name: limb1
  attach: [0.0, 0.0, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.075, 0.0, 0.0]
    name: base1
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.17415340292065995, 0.1255730969963442, 0.0]
    name: elbow1
    limits: [-1.4097875817061392, 1.4318050718836541]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.0, 0.26, 0.0]
    name: pin1
  bodies:
  - name: proximal1
    mass: 0.25
    com: [-0.12457670146032998, 0.0627865484981721, 0.0]
    inertia:
    - [0.0003371627995101787, 0.0002563560359916853, 0.0]
    - [0.0002563560359916853, 0.0002149205338231546, 0.0]
    - [0.0, 0.0, 0.0005395833333333334]
  - name: distal1
    mass: 0.15
    com: [-0.08707670146032997, 0.19278654849817212, 0.0]
    inertia:
    - [0.00023198230559930827, -0.0002908224212718182, 0.0]
    - [-0.0002908224212718182, 0.00038426769440069215, 0.0]
    - [0.0, 0.0, 0.0006087500000000003]
  - {mass: 0}
- name: limb2
  attach: [0.0, 0.0, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.075, 0.0, 0.0]
    name: base2
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.17415340292065995, 0.1255730969963442, 0.0]
    name: elbow2
    limits: [-1.4318050718836541, 1.4097875817061392]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.0, 0.26, 0.0]
    name: pin2
  bodies:
  - name: proximal2
    mass: 0.25
    com: [0.12457670146032998, 0.0627865484981721, 0.0]
    inertia:
    - [0.0003371627995101787, -0.0002563560359916853, 0.0]
    - [-0.0002563560359916853, 0.0002149205338231546, 0.0]
    - [0.0, 0.0, 0.0005395833333333334]
  - name: distal2
    mass: 0.15
    com: [0.08707670146032997, 0.19278654849817212, 0.0]
    inertia:
    - [0.00023198230559930827, 0.0002908224212718182, 0.0]
    - [0.0002908224212718182, 0.00038426769440069215, 0.0]
    - [0.0, 0.0, 0.0006087500000000003]
  - {mass: 0}
actuators:
  stiffness: [200.0, 200.0]
  motor_inertia: [0.02, 0.02]
  motor_damping: [0.05, 0.05]
