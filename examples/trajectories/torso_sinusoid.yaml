# Combined torso motion: small translations with flexion/extension (b, about y), lateral
# bending (a, about x) and axial rotation (c, about z) at rehabilitation speeds (periods 3-7 s).
seapkm: 1
kind: sinusoid
duration: 6.0                                   # s
rate: 1000                                      # samples per second
offset:    [0, 0, 0, 0, 0, 0]                   # x, y, z (m), a, b, c (rad)
amplitude: [0.01, 0.01, 0.01, 0.10, 0.15, 0.15]
omega:     [1.2, 1.5, 2.0, 1.0, 1.3, 0.9]       # rad/s
phase:     [0, 0.4, 1.1, 0.3, 2.0, 1.7]         # rad
