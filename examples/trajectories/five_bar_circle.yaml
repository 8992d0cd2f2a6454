# Five-bar (examples/models/five_bar.yaml): the end pin on a 50 mm circle around its home position
# in the vertical plane, period 2 s, twice round. The elbows stay outward and bent, the distal links
# far from aligned (tests/python/test_mechanism_geometry.py solves the inverse kinematics along it).
seapkm: 1
kind: sinusoid
coordinates: [x, y]
duration: 4.0                        # s
rate: 1000                           # samples per second
offset:    [0, 0]                    # x, y (m)
amplitude: [0.05, 0.05]
omega:     [3.141592653589793, 3.141592653589793]   # rad/s
phase:     [0, 1.5707963267948966]                  # rad: a circle
