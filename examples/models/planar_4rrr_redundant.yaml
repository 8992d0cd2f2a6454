# Redundantly actuated planar 4-RRR in a vertical plane (world xy, gravity -y), built by
# examples/models/make_mechanisms.py (seapkm.mechanisms.planar_4rrr_redundant): the 3-RRR's limbs
# (0.25 m base circle, 0.14 m + 0.14 m links, 0.06 m platform circle) four times, 90 deg apart, with a
# square platform plate (0.5 kg). Four actuated base revolutes (SEAs) for the three task coordinates
# [x, y, c]: the actuator forces are the minimum-norm solution (redundancy: minimum-norm, unit
# weights). Masses: proximal links 0.25 kg, distal links 0.15 kg.
seapkm: 1
name: planar-4rrr-redundant
gravity: [0.0, -9.81, 0.0]
platform:
  position: [0.0, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
  task: [x, y, c]
  mass: 0.5
  com: [0.0, 0.0, 0.0]
  inertia:
  - [0.0003041666666666666, 0.0, 0.0]
  - [0.0, 0.0003041666666666666, 0.0]
  - [0.0, 0.0, 0.0006]
limbs:
- name: limb1
  attach: [0.0, 0.06, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.0, 0.25, 0.0]
    name: base1
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.1028348190060157, 0.155, 0.0]
    name: elbow1
    limits: [-1.341632033135884, 1.4999606204539093]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.0, 0.06, 0.0]
    name: pin1
  bodies:
  - name: proximal1
    mass: 0.25
    com: [0.051417409503007855, 0.2025, 0.0]
    inertia:
    - [0.0001976429634353742, 0.00020041203300120083, 0.0]
    - [0.00020041203300120083, 0.0002294403698979593, 0.0]
    - [0.0, 0.0, 0.0004145833333333334]
  - name: distal1
    mass: 0.15
    com: [0.05141740950300785, 0.1075, 0.0]
    inertia:
    - [0.00011858577806122446, -0.00012024721980072051, 0.0]
    - [-0.00012024721980072051, 0.0001376642219387756, 0.0]
    - [0.0, 0.0, 0.00024875000000000006]
  - {mass: 0}
- name: limb2
  attach: [-0.06, 0.0, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.25, 0.0, 0.0]
    name: base2
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.155, 0.1028348190060157, 0.0]
    name: elbow2
    limits: [-1.3416320331358842, 1.499960620453909]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.06, 0.0, 0.0]
    name: pin2
  bodies:
  - name: proximal2
    mass: 0.25
    com: [-0.2025, 0.05141740950300786, 0.0]
    inertia:
    - [0.0002294403698979593, -0.00020041203300120083, 0.0]
    - [-0.00020041203300120083, 0.0001976429634353742, 0.0]
    - [0.0, 0.0, 0.0004145833333333334]
  - name: distal2
    mass: 0.15
    com: [-0.1075, 0.051417409503007855, 0.0]
    inertia:
    - [0.0001376642219387756, 0.00012024721980072049, 0.0]
    - [0.00012024721980072049, 0.00011858577806122452, 0.0]
    - [0.0, 0.0, 0.00024875000000000006]
  - {mass: 0}
- name: limb3
  attach: [0.0, -0.06, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.0, -0.25, 0.0]
    name: base3
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.10283481900601571, -0.15499999999999997, 0.0]
    name: elbow3
    limits: [-1.341632033135884, 1.4999606204539093]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.0, -0.06, 0.0]
    name: pin3
  bodies:
  - name: proximal3
    mass: 0.25
    com: [-0.051417409503007876, -0.20249999999999999, 0.0]
    inertia:
    - [0.0001976429634353742, 0.0002004120330012009, 0.0]
    - [0.0002004120330012009, 0.00022944036989795916, 0.0]
    - [0.0, 0.0, 0.0004145833333333334]
  - name: distal3
    mass: 0.15
    com: [-0.05141740950300786, -0.10749999999999998, 0.0]
    inertia:
    - [0.00011858577806122446, -0.00012024721980072046, 0.0]
    - [-0.00012024721980072046, 0.00013766422193877564, 0.0]
    - [0.0, 0.0, 0.00024875000000000006]
  - {mass: 0}
- name: limb4
  attach: [0.06, 0.0, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.25, 0.0, 0.0]
    name: base4
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.15499999999999997, -0.10283481900601572, 0.0]
    name: elbow4
    limits: [-1.341632033135884, 1.4999606204539093]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.06, 0.0, 0.0]
    name: pin4
  bodies:
  - name: proximal4
    mass: 0.25
    com: [0.20249999999999999, -0.05141740950300789, 0.0]
    inertia:
    - [0.00022944036989795916, -0.0002004120330012009, 0.0]
    - [-0.0002004120330012009, 0.0001976429634353742, 0.0]
    - [0.0, 0.0, 0.0004145833333333334]
  - name: distal4
    mass: 0.15
    com: [0.10749999999999998, -0.05141740950300787, 0.0]
    inertia:
    - [0.00013766422193877564, 0.00012024721980072049, 0.0]
    - [0.00012024721980072049, 0.00011858577806122443, 0.0]
    - [0.0, 0.0, 0.00024875000000000006]
  - {mass: 0}
actuators:
  stiffness: [200.0, 200.0, 200.0, 200.0]
  motor_inertia: [0.02, 0.02, 0.02, 0.02]
  motor_damping: [0.05, 0.05, 0.05, 0.05]
  redundancy: minimum-norm
