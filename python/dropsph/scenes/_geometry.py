"""Geometry and checks shared by the scene builders: the dx lattice, the
dummy-particle walls (docs/theory.md §8), the inverse Tait EOS, and the
merging of a builder's default physics with the caller's.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional

import numpy as np

from .._core import SceneError
from ..scene import Physics


def _check_positive(**values: float) -> None:
    for name, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{name}: must be a number, got {type(v).__name__}")
        if not (math.isfinite(v) and v > 0):
            raise SceneError(f"{name}: must be positive and finite, got {v}")


def _check_dim(dim: int) -> None:
    if isinstance(dim, bool) or dim not in (2, 3):
        raise SceneError(f"dim: must be 2 or 3, got {dim!r}")


def tait_density(pressure: Any, rest_density: float, sound_speed: float) -> np.ndarray:
    """The density at which the engine's Tait EOS (docs/theory.md §3, gamma = 7,
    B = rho0 c0^2 / 7) gives the pressure: rho0 (1 + p / B)^(1/7).

    The scene builders start fluid at rest in a known pressure field (the
    hydrostatic tank, the dam-break column, the Taylor-Green vortex) with
    these densities, so the first step sees that field.

    Parameters
    ----------
    pressure : float or array
        Pressure in Pa (above -B).
    rest_density : float
        rho0 in kg/m^3.
    sound_speed : float
        c0 in m/s.

    Returns
    -------
    numpy.ndarray
        Densities in kg/m^3.
    """
    b = rest_density * sound_speed * sound_speed / 7
    return rest_density * (1 + np.asarray(pressure, dtype=float) / b) ** (1 / 7)


def lattice_block(lo, hi, dx: float) -> np.ndarray:
    """Particles at cell centres of the dx lattice filling the box [lo, hi].

    Parameters
    ----------
    lo, hi : sequence of float
        Opposite corners of the box in m (2 or 3 coordinates).
    dx : float
        Particle spacing in m.

    Returns
    -------
    numpy.ndarray, shape (N, dim)
        Positions in m.
    """
    axes = [np.arange(a + 0.5 * dx, b - 0.25 * dx, dx) for a, b in zip(lo, hi)]
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def wall_layers(smoothing_ratio: float) -> int:
    """Wall layers needed by the kernel support: ceil(2h/dx).

    Parameters
    ----------
    smoothing_ratio : float
        h / dx.

    Returns
    -------
    int
    """
    return int(math.ceil(2 * smoothing_ratio - 1e-9))


def tank_walls(dim: int, inner_lo, inner_hi, dx: float, layers: int, sides: bool = True) -> np.ndarray:
    """Dummy particles of an open-top box: floor below inner_lo[up] and, if
    ``sides``, side walls outside the horizontal extent. ``up`` is the last axis.

    Parameters
    ----------
    dim : int
        2 or 3.
    inner_lo, inner_hi : sequence of float
        Corners of the fluid region the walls enclose, in m.
    dx : float
        Particle spacing in m.
    layers : int
        Wall thickness in particle layers (at least :func:`wall_layers`).
    sides : bool
        Add side walls (False: floor only).

    Returns
    -------
    numpy.ndarray, shape (N, dim)
        Wall positions in m.
    """
    t = layers * dx
    lo = np.array(inner_lo, dtype=float)
    hi = np.array(inner_hi, dtype=float)
    # the inner box spans whole spacings (rounded up, so no fluid is cut):
    # otherwise the lattice laid from the outer corner ends a fraction of a
    # spacing short and the far wall comes out thinner than ``layers``
    hi = lo + np.ceil((hi - lo) / dx - 1e-9) * dx
    outer_lo = lo.copy()
    outer_hi = hi.copy()
    outer_lo[-1] = lo[-1] - t
    if sides:
        outer_lo[:-1] -= t
        outer_hi[:-1] += t
    pts = lattice_block(outer_lo, outer_hi, dx)
    inside = np.all((pts[:, :-1] > lo[:-1]) & (pts[:, :-1] < hi[:-1]), axis=1) & (pts[:, -1] > lo[-1])
    if not sides:
        inside = pts[:, -1] > lo[-1]
    return pts[~inside]


def _physics(physics: Optional[Physics], defaults: Dict[str, Any], overrides: Dict[str, Any]) -> Physics:
    """The builder's defaults, replaced by ``physics`` if given, then by overrides."""
    p = Physics(**defaults) if physics is None else physics.replace()
    for k, v in overrides.items():
        setattr(p, k, v)
    return p


def _split(overrides: Dict[str, Any], known: Dict[str, Any]) -> Dict[str, Any]:
    """Pop the builder's own parameters from overrides into ``known``."""
    out = dict(known)
    for k in list(overrides):
        if k in known:
            out[k] = overrides.pop(k)
    return out
