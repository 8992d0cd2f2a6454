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
