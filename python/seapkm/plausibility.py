"""Plausibility warnings (docs/reliability.md): results that are valid numbers but unlikely to be
what the user meant or what the hardware can do. Warnings, not errors (`seapkm solve --strict`
makes them errors):

- a spring deflection |q_m - theta| beyond the model's `actuators.stroke`;
- a motor force |tau| beyond `actuators.force_limit`;
- a limb or actuation condition number above WARN_CONDITION (1e4: forces then carry four digits
  less than the model; the hard threshold, SolverOptions.max_condition, defaults to 1e8);
- a model that looks like millimetres (the platform more than MM_HINT_M = 20 m from the origin).
"""

from __future__ import annotations

import numpy as np

__all__ = ["WARN_CONDITION", "model_warnings", "result_warnings"]

WARN_CONDITION = 1e4
MM_HINT_M = 20.0


def model_warnings(model) -> list[str]:
    """Warnings about the model alone."""
    out = []
    r = float(np.linalg.norm(model.platform_home[:3, 3]))
    if r > MM_HINT_M:
        out.append(f"platform.position: the platform is {r:g} m from the origin: is the model in millimetres? "
                   "seapkm models are in SI units (m, kg)")
    return out


def result_warnings(model, results) -> list[str]:
    """Warnings about a solve (Results or the streamed ResultsSummary: only extrema are read)."""
    out = []
    names = model.actuator_names
    for key, limit, what in (("deflection", model.stroke, "spring deflection |q_m - theta|"),
                             ("tau", model.force_limit, "motor force |tau|")):
        if limit is None:
            continue
        peak = np.abs(np.asarray(getattr(results, key))).max(axis=0)
        for i in np.flatnonzero(peak > limit):
            field = "stroke" if key == "deflection" else "force_limit"
            out.append(f"actuator {i + 1} ({names[i]}): peak {what} {peak[i]:.4g} beyond actuators.{field} "
                       f"{limit[i]:.4g}")
    cond_limb = float(np.max(results.limb_condition))
    cond_act = float(np.max(results.actuation_condition))
    for label, value in (("limb Jacobian", cond_limb), ("actuation matrix", cond_act)):
        if value > WARN_CONDITION:
            out.append(f"worst {label} condition number {value:.3g} above {WARN_CONDITION:g}: the forces lose about "
                       f"{np.log10(value):.0f} digits to it (near a singularity)")
    return out
