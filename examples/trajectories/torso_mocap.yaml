# The torso exercise recorded by motion capture (synthetic: make_torso_mocap.py), fitted by a
# quintic least-squares spline with a 2 Hz cutoff: the noise (2e-5) is above the level at which
# an automatic smoothing spline would leave d2u dominated by noise (seapkm warns then).
seapkm: 1
kind: samples
file: torso_mocap.csv
rate: 500
duration: 3.9
cutoff: 2.0                    # Hz: the exercise is below 0.4 Hz; a low-pass regression spline
