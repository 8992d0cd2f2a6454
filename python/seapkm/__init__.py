"""seapkm: inverse dynamics with time derivatives and SEA feed-forward for parallel kinematic manipulators."""

from seapkm import _core
from seapkm.chain import (
    Chain,
    chain_forward_kinematics,
    chain_inverse_dynamics_dt,
    chain_jacobian_derivatives,
    chain_twist_derivatives,
)

__all__ = [
    "_core",
    "Chain",
    "chain_forward_kinematics",
    "chain_inverse_dynamics_dt",
    "chain_jacobian_derivatives",
    "chain_twist_derivatives",
]
__version__ = "0.1.0"

from seapkm.gough_stewart import (  # noqa: E402
    anchors_on_circle,
    gough_stewart,
    gough_stewart_spec,
    hexapod_anchor_angles,
)
from seapkm.pkm import ModelError, Pkm, load_model, model_from_dict  # noqa: E402
from seapkm.solve import Results, SolveError, Solver, SolverOptions, solve  # noqa: E402
from seapkm.trajectory import (  # noqa: E402
    PointToPoint,
    Sinusoid,
    Trajectory,
    TrajectoryError,
    load_trajectory,
    trajectory_from_dict,
)

__all__ += [
    "Pkm", "ModelError", "load_model", "model_from_dict", "gough_stewart", "gough_stewart_spec",
    "anchors_on_circle", "hexapod_anchor_angles", "Solver", "SolverOptions", "Results", "SolveError", "solve", "Trajectory", "Sinusoid",
    "PointToPoint", "TrajectoryError", "load_trajectory", "trajectory_from_dict",
]

from seapkm.urdf import model_from_urdf, model_to_urdf  # noqa: E402  (needs yourdfpy only when called: [urdf] extra)

__all__ += ["model_from_urdf", "model_to_urdf"]

from seapkm.design_run import design  # noqa: E402  (Dask and pyarrow only when called: [design] extra)

__all__ += ["design"]
