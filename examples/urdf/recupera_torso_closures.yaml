# Closures of recupera_torso.urdf (written by seapkm export-urdf; docs/formats.md, URDF import and export).
# seapkm import-urdf recupera_torso.urdf --closures recupera_torso_closures.yaml --out model.yaml
seapkm_closures: 1
name: recupera-reha-torso
gravity: [0.0, 0.0, -9.81]
platform: {link: platform}
limbs:
- {name: leg1, link: leg1_b6, meets: platform_leg1}
- {name: leg2, link: leg2_b6, meets: platform_leg2}
- {name: leg3, link: leg3_b6, meets: platform_leg3}
- {name: leg4, link: leg4_b6, meets: platform_leg4}
- {name: leg5, link: leg5_b6, meets: platform_leg5}
- {name: leg6, link: leg6_b6, meets: platform_leg6}
actuators:
  leg1_j3: {stiffness: 60000.0, motor_inertia: 43.0, motor_damping: 25.0}
  leg2_j3: {stiffness: 60000.0, motor_inertia: 43.0, motor_damping: 25.0}
  leg3_j3: {stiffness: 60000.0, motor_inertia: 43.0, motor_damping: 25.0}
  leg4_j3: {stiffness: 60000.0, motor_inertia: 43.0, motor_damping: 25.0}
  leg5_j3: {stiffness: 60000.0, motor_inertia: 43.0, motor_damping: 25.0}
  leg6_j3: {stiffness: 60000.0, motor_inertia: 43.0, motor_damping: 25.0}
