# A figure-eight of the planar 3-RRR's platform with rotation (docs/tutorial.md, seapkm demo
# --example planar-3rrr): x at 1.5 rad/s, y at twice that, the platform turning +-0.2 rad with x.
seapkm: 1
kind: sinusoid
coordinates: [x, y, c]
duration: 8.0                 # s
rate: 500                     # samples per second
offset:    [0.0, 0.0, 0.0]    # m, m, rad
amplitude: [0.03, 0.02, 0.2]
omega:     [1.5, 3.0, 1.5]    # rad/s
phase:     [0.0, 0.0, 1.5707963267948966]
