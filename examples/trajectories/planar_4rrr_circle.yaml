# Redundant planar 4-RRR (examples/models/planar_4rrr_redundant.yaml): the platform centre on a
# 30 mm circle in the vertical plane (period 2 s) while it turns +-0.3 rad (17 deg) about z
# (period 4 s) -- the 3-RRR's motion, now with four actuators sharing the load.
seapkm: 1
kind: sinusoid
coordinates: [x, y, c]
duration: 4.0                        # s
rate: 1000                           # samples per second
offset:    [0, 0, 0]                 # x, y (m), c (rad)
amplitude: [0.03, 0.03, 0.3]
omega:     [3.141592653589793, 3.141592653589793, 1.5707963267948966]   # rad/s
phase:     [0, 1.5707963267948966, 0]                                   # rad
