"""The C++ fixed-step RK4 simulator (seapkm._core.SeaSimulator, simulate(integrator="rk4")) against
the adaptive Python route (integrator="adaptive", DOP853 at rtol 1e-10 / atol 1e-12, the reference)
on the torso hexapod and the planar 3-RRR over 2 s (docs/simulation.md, "C++ integrator"); the C++
plant derivative against the Python one on every example model; a Python controller through the
callback; the held (digital) law; the CLI's --integrator. Runtime: about 40 s on one loaded core
(the adaptive references cost ~2-4 s of Python per simulated second; the C++ runs ~0.1 s each).
"""

import os

import numpy as np
import pytest

from seapkm import _core, load_model, load_trajectory
from seapkm.controllers import Controller, MotorPD, Reference, SeaFeedforward
from seapkm.simulate import SeaPkmPlant, initial_state, scaled_model, simulate
from seapkm.task_dynamics import rotation_error, simulation_options

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
EX = os.path.join(ROOT, "examples")
TORSO = (os.path.join(EX, "models", "recupera_torso.yaml"), os.path.join(EX, "trajectories", "torso_rehab.yaml"),
         [0.002, -0.001, 0.001, 0.01, -0.01, 0.005])
PLANAR = (os.path.join(EX, "models", "planar_3rrr.yaml"), os.path.join(EX, "trajectories", "planar_3rrr_circle.yaml"),
          [0.002, -0.001, 0.01])
ALL = {
    "recupera_torso": "torso_sinusoid",
    "planar_3rrr": "planar_3rrr_circle",
    "five_bar": "five_bar_circle",
    "delta_3ruu": "delta_pick",
    "planar_4rrr_redundant": "planar_4rrr_circle",
}
HORIZON = 2.0  # s, the horizon
TOL = 1e-6     # m and rad, the bound (measured: 1e-10 .. 1e-8, docs/simulation.md)


def differences(a, b):
    """(max position difference in m, max orientation difference in rad) of two runs' platform poses."""
    assert a.t.shape == b.t.shape and np.allclose(a.t, b.t, atol=1e-12)
    dp = np.linalg.norm(a.pose[:, :3, 3] - b.pose[:, :3, 3], axis=1).max()
    dr = max(rotation_error(P[:3, :3], Q[:3, :3]) for P, Q in zip(a.pose, b.pose))
    return float(dp), float(dr)


@pytest.fixture(scope="module", params=["torso", "planar_3rrr"])
def case(request):
    m, t, off = TORSO if request.param == "torso" else PLANAR
    return request.param, load_model(m), load_trajectory(t), off


@pytest.mark.parametrize("controller", ["flatness", "sea-feedforward"])
def test_rk4_matches_adaptive_over_2s(case, controller):
    """Flatness from an offset with 5 % heavier plant masses (the closed loop's own dynamics, a
    plant model that differs from the controller's), and the open-loop SEA feed-forward from the
    exact start (unstable plant: differences grow x13 per 0.5 s on the torso): RK4 at 1 kHz agrees
    with the adaptive reference to <= 1e-6 m and rad over 2 s."""
    name, model, traj, off = case
    kw = dict(duration=HORIZON, rate=100)
    if controller == "flatness":
        kw.update(plant_model=scaled_model(model, 1.05), offset=off)
    a = simulate(model, traj, controller, integrator="rk4", control_rate=1000, **kw)
    b = simulate(model, traj, controller, integrator="adaptive", rtol=1e-10, atol=1e-12, **kw)
    assert "lost_at" not in a.info and "lost_at" not in b.info
    dp, dr = differences(a, b)
    print(f"\n{name} {controller}, {HORIZON:g} s: RK4 1 kHz vs adaptive {dp:.2e} m, {dr:.2e} rad; "
          f"C++ {a.seconds:.3f} s, Python {b.seconds:.2f} s")
    assert dp <= TOL and dr <= TOL
    assert np.abs(a.tau - b.tau).max() <= 1e-6 * (1 + np.abs(b.tau).max())
    assert a.info["integrator"] == "rk4" and b.info["integrator"] == "adaptive"


@pytest.mark.parametrize("name", list(ALL))
def test_plant_derivative_matches_python(name):
    """The C++ plant derivative (composite-inertia M_t) equals SeaPkmPlant.derivative (delta + 2
    inverse-dynamics samples per call) at perturbed states along each example's trajectory."""
    model = load_model(os.path.join(EX, "models", f"{name}.yaml"))
    traj = load_trajectory(os.path.join(EX, "trajectories", f"{ALL[name]}.yaml"))
    ref = Reference(model, traj, simulation_options())
    plant = SeaPkmPlant(model, simulation_options())
    table = traj.derivatives([0.0])
    sim = _core.SeaSimulator(model._model, model._model, "zero", 0.0, 1.0, np.ascontiguousarray(table),
                             options=simulation_options())
    rng = np.random.default_rng(5)
    d, n = model.task_dof, model.n_actuators
    for t in np.linspace(0, min(traj.duration, 2.0), 6):
        y = initial_state(ref, t)
        y = y + rng.normal(scale=1e-4, size=y.shape) * np.r_[np.ones(2 * d), np.ones(2 * n)]
        tau = rng.normal(scale=1.0, size=n) * (1 + np.abs(ref.at(t)["tau"]))
        a = sim.plant_derivative(y, tau)
        b = plant.derivative(y, tau)
        assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max()), (name, t, np.abs(a - b).max())


class Wrapped(Controller):
    """A custom Python controller (not one of the built-in classes): the SEA feed-forward plus a PD."""

    name = "wrapped"

    def __init__(self, reference):
        super().__init__(reference)
        self.pd = MotorPD(reference, bandwidth=20.0)

    def __call__(self, t, x, dx, qm, dqm):
        return self.pd(t, x, dx, qm, dqm)


def test_python_controller_through_the_callback():
    """A Controller subclass runs in the C++ RK4 through the Python callback and gives the same run
    as the built-in C++ law it reproduces."""
    name, model, traj, off = "planar_3rrr", load_model(PLANAR[0]), load_trajectory(PLANAR[1]), PLANAR[2]
    reference = Reference(model, traj, simulation_options())
    a = simulate(model, traj, Wrapped(reference), offset=off, duration=0.1)
    b = simulate(model, traj, "pd", gains={"bandwidth": 20.0}, offset=off, duration=0.1)
    assert np.abs(a.x - b.x).max() < 1e-13
    assert np.abs(a.tau - b.tau).max() < 1e-9 * (1 + np.abs(b.tau).max())


def test_held_controller_and_options():
    """hold=True (zero-order hold per control period): close to the continuous law (first order in
    the period), substeps change the integration only; an output rate that does not divide the
    control rate, an unknown integrator and a non-positive control rate are errors."""
    model, traj, off = load_model(PLANAR[0]), load_trajectory(PLANAR[1]), PLANAR[2]
    kw = dict(offset=off, duration=0.3, rate=100)
    cont = simulate(model, traj, "flatness", **kw)
    held = simulate(model, traj, "flatness", hold=True, **kw)
    held2 = simulate(model, traj, "flatness", hold=True, control_rate=2000, **kw)
    sub = simulate(model, traj, "flatness", substeps=4, **kw)
    # measured: 3.1e-4 (1 kHz) and 1.6e-4 (2 kHz), in the x y c coordinates (m, rad)
    e1, e2 = np.abs(held.x - cont.x).max(), np.abs(held2.x - cont.x).max()
    assert 1.6 < e1 / e2 < 2.5 and e1 < 1e-3
    assert np.abs(sub.x - cont.x).max() < 1e-8
    # the recorded forces are those at the output instants, whatever the substeps
    assert np.abs(sub.tau - cont.tau).max() < 1e-6 * (1 + np.abs(cont.tau).max())
    assert held.info["hold"] and sub.info["substeps"] == 4
    with pytest.raises(ValueError, match="must divide"):
        simulate(model, traj, "flatness", offset=off, duration=0.1, rate=300)
    # a trajectory rate that does not divide 1 kHz: the nearest rate that does (120 Hz -> 125 Hz)
    odd = load_trajectory(PLANAR[1])
    odd.rate = 120.0
    s = simulate(model, odd, "flatness", duration=0.1)
    assert len(s.t) == 13 and np.allclose(np.diff(s.t), 0.008)
    with pytest.raises(ValueError, match="integrator"):
        simulate(model, traj, "flatness", duration=0.1, integrator="euler")
    with pytest.raises(ValueError, match="control_rate"):
        simulate(model, traj, "flatness", duration=0.1, control_rate=0)


def test_lost_tracking_is_reported_per_tick():
    """The open-loop feed-forward on the torso from an offset with a mass error loses track (as the
    adaptive route does, docs/simulation.md: at 0.67 s); the RK4 route stops at the same control
    tick to within a few ms."""
    m, t, off = TORSO
    model, traj = load_model(m), load_trajectory(t)
    kw = dict(plant_model=scaled_model(model, 1.05), offset=off, duration=1.0, rate=100)
    a = simulate(model, traj, "sea-feedforward", **kw)
    b = simulate(model, traj, "sea-feedforward", integrator="adaptive", **kw)
    assert "lost_at" in a.info and "lost_at" in b.info
    assert abs(a.info["lost_at"] - b.info["lost_at"]) <= 2e-3
    assert a.t[-1] < a.info["lost_at"]


def test_cli_integrator(tmp_path):
    """seapkm simulate --integrator rk4 (default) and adaptive agree on a short run."""
    from seapkm.cli import main

    out = {}
    for integ in ("rk4", "adaptive"):
        d = tmp_path / integ
        rc = main(["simulate", PLANAR[0], PLANAR[1], "--controller", "flatness", "--duration", "0.2",
                   "--offset", *map(str, PLANAR[2]), "--integrator", integ, "--rtol", "1e-10", "--atol", "1e-12",
                   "--out", str(d), "--quiet"])
        assert rc == 0
        out[integ] = np.genfromtxt(d / "tracking.csv", delimiter=",", names=True)
    assert np.abs(out["rk4"]["x"] - out["adaptive"]["x"]).max() < 1e-8


def test_failure_names_time_and_pose():
    """The passive 3-RRR falls out of its workspace: the RK4 route raises SimulationError naming
    the time, the limb and the task coordinates, as the adaptive route does."""
    from seapkm.simulate import SimulationError

    model, traj = load_model(PLANAR[0]), load_trajectory(PLANAR[1])
    with pytest.raises(SimulationError, match=r"workspace at t = .* s: plant: limb .* at task coordinates \["):
        simulate(model, traj, "zero", duration=1.0, stop_error=None)
