"""Post-processing: probes, spread factor, drop measures, error metrics.

All functions read a :class:`Simulation` (or plain arrays) and return
numbers in SI units; formulas follow docs/theory.md §10.3 and 11.

One module per kind of case: :mod:`~dropsph.analysis.fields` (the kernel
and Shepard interpolation at a point), :mod:`~dropsph.analysis.impact`
(spread factor, Rioboo's law, dimensionless groups, beta_max
correlations, fluid clusters), :mod:`~dropsph.analysis.drops` (Laplace
fit, interior pressure, mode-2 oscillation) and
:mod:`~dropsph.analysis.tanks` (hydrostatic error, dam-break front,
extents, per-pass profile). Every name is re-exported here.
"""

from .drops import (
    fit_damped_cosine,
    laplace_fit,
    mean_interior_pressure,
    mode2_deformation,
    mode2_series,
    viscous_drop_mode,
)
from .fields import interpolate, interpolate_arrays, kernel_w
from .impact import (
    RIOBOO_WINDOW,
    beta_max_correlations,
    fluid_clusters,
    rioboo,
    rioboo_deviation,
    spread_factor,
    weber_numbers,
)
from .tanks import extents, front_position, hydrostatic_error, profile_table

# explicit, so that mypy --strict sees the names as re-exported
__all__ = [
    "RIOBOO_WINDOW",
    "beta_max_correlations",
    "extents",
    "fit_damped_cosine",
    "fluid_clusters",
    "front_position",
    "hydrostatic_error",
    "interpolate",
    "interpolate_arrays",
    "kernel_w",
    "laplace_fit",
    "mean_interior_pressure",
    "mode2_deformation",
    "mode2_series",
    "profile_table",
    "rioboo",
    "rioboo_deviation",
    "spread_factor",
    "viscous_drop_mode",
    "weber_numbers",
]
