# Delta 3-RUU (examples/models/delta_3ruu.yaml): a pick-and-place cycle, rest to rest and C^4 smooth.
# From home down 80 mm to the pick point, up, across 0.26 m to the place point, down, up, home.
# About 0.3 s per movement, as in a light-duty packaging cell.
seapkm: 1
kind: point-to-point
coordinates: [x, y, z]
rate: 1000                           # samples per second
waypoints:                           # x, y, z (m) from home
  - [0, 0, 0]                        # home
  - [-0.12, -0.05, -0.02]            # above the pick point
  - [-0.12, -0.05, -0.10]            # pick
  - [-0.12, -0.05, -0.02]            # lift
  - [0.12, 0.05, -0.02]              # above the place point
  - [0.12, 0.05, -0.10]              # place
  - [0.12, 0.05, -0.02]              # lift
  - [0, 0, 0]                        # home
durations: [0.35, 0.25, 0.25, 0.4, 0.25, 0.25, 0.35]   # s per movement
duration: 2.3                        # s: 0.2 s at rest at the end
