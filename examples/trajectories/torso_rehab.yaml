# A rehabilitation exercise for the trunk, rest to rest and C^4 smooth: forward flexion,
# extension, lateral bending left and right, axial rotation both ways, back to upright.
# Amplitudes (0.10-0.18 rad, 6-10 deg) and 1.5-2 s per movement are typical of assisted trunk
# exercises for stroke patients sitting or standing in the exoskeleton.
seapkm: 1
kind: point-to-point
rate: 500                                       # samples per second
waypoints:                                      # x, y, z (m), a, b, c (rad)
  - [0, 0, 0, 0, 0, 0]                          # upright
  - [0.01, 0, -0.005, 0, 0.18, 0]               # forward flexion
  - [-0.005, 0, 0, 0, -0.10, 0]                 # extension
  - [0, 0, 0, 0.12, 0, 0]                       # lateral bending
  - [0, 0, 0, -0.12, 0, 0]                      # lateral bending, other side
  - [0, 0, 0, 0, 0, 0.18]                       # axial rotation
  - [0, 0, 0, 0, 0, -0.18]                      # axial rotation, other side
  - [0, 0, 0, 0, 0, 0]                          # upright
durations: [2.0, 2.0, 1.8, 2.0, 1.8, 2.0, 1.8]  # s per movement
