# Symmetric planar 3-RRR in a vertical plane (world xy, gravity -y in the plane of motion), built by
# examples/models/make_mechanisms.py (seapkm.mechanisms.planar_3rrr). Task [x, y, c]: the platform
# translates in the plane and turns about z. Three limbs base revolute (actuated, SEA) - elbow -
# platform pin, all axes along z; base joints on a 0.25 m circle at 90/210/330 deg, platform pins
# on a 0.06 m circle, links 0.14 m + 0.14 m (elbows bent ~85 deg at home). Masses: proximal links
# 0.25 kg, distal links 0.15 kg (rods), triangular platform plate 0.5 kg.
seapkm: 1
name: planar-3rrr
gravity: [0.0, -9.81, 0.0]
platform:
  position: [0.0, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
  task: [x, y, c]
  mass: 0.5
  com: [0.0, 0.0, 0.0]
  inertia:
  - [0.0002291666666666667, 0.0, 0.0]
  - [0.0, 0.0002291666666666667, 0.0]
  - [0.0, 0.0, 0.00045000000000000004]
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
  attach: [-0.05196152422706631, -0.030000000000000006, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.21650635094610965, -0.12500000000000003, 0.0]
    name: base2
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.18565134708959583, 0.011557565652784374, 0.0]
    name: elbow2
    limits: [-1.3416320331358842, 1.499960620453909]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [-0.05196152422706631, -0.030000000000000006, 0.0]
    name: pin2
  bodies:
  - name: proximal2
    mass: 0.25
    com: [-0.20107884901785272, -0.05672121717360783, 0.0]
    inertia:
    - [0.0003950529300854382, -8.643733561507131e-05, 0.0]
    - [-8.643733561507131e-05, 3.203040324789519e-05, 0.0]
    - [0.0, 0.0, 0.0004145833333333334]
  - name: distal2
    mass: 0.15
    com: [-0.11880643565833107, -0.009221217173607816, 0.0]
    inertia:
    - [2.875746388751271e-05, 6.838481843167768e-05, 0.0]
    - [6.838481843167768e-05, 0.00022749253611248742, 0.0]
    - [0.0, 0.0, 0.00024875000000000006]
  - {mass: 0}
- name: limb3
  attach: [0.0519615242270663, -0.030000000000000027, 0.0]
  joints:
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.2165063509461096, -0.1250000000000001, 0.0]
    name: base3
    actuated: true
    limits: [-1.5707963267948966, 1.5707963267948966]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.08281652808358009, -0.1665575656527844, 0.0]
    name: elbow3
    limits: [-1.3416320331358846, 1.4999606204539087]
  - type: revolute
    axis: [0.0, 0.0, 1.0]
    point: [0.0519615242270663, -0.030000000000000027, 0.0]
    name: pin3
  bodies:
  - name: proximal3
    mass: 0.25
    com: [0.14966143951484484, -0.14577878282639226, 0.0]
    inertia:
    - [4.792910647918766e-05, -0.00011397469738612924, 0.0]
    - [-0.00011397469738612924, 0.00037915422685414564, 0.0]
    - [0.0, 0.0, 0.00041458333333333326]
  - name: distal3
    mass: 0.15
    com: [0.06738902615532319, -0.09827878282639221, 0.0]
    inertia:
    - [0.00023703175805126284, 5.186240136904272e-05, 0.0]
    - [5.186240136904272e-05, 1.921824194873711e-05, 0.0]
    - [0.0, 0.0, 0.00024874999999999995]
  - {mass: 0}
actuators:
  stiffness: [200.0, 200.0, 200.0]
  motor_inertia: [0.02, 0.02, 0.02]
  motor_damping: [0.05, 0.05, 0.05]
