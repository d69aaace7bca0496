"""Field values at a point: the kernel and the Shepard interpolation of
the pressure monitors (docs/theory.md §10.3), from a simulation or from
plain arrays. The core samples the same probes while it runs
(:meth:`dropsph.Simulation.add_probe`); these are their numpy reference.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

# Kernel normalisations alpha_D * h^D (docs/theory.md §2).
_ALPHA = {("cubic", 2): 10 / (7 * math.pi), ("cubic", 3): 1 / math.pi,
          ("wendland", 2): 7 / (4 * math.pi), ("wendland", 3): 21 / (16 * math.pi)}


def kernel_w(r: np.ndarray, h: float, dim: int, kernel: str = "cubic") -> np.ndarray:
    """W(r) of the scene's kernel (support 2h), in 1/m^dim.

    Parameters
    ----------
    r : array_like
        Distances in m.
    h : float
        Smoothing length in m.
    dim : int
        2 or 3.
    kernel : {"cubic", "wendland"}
        Cubic B-spline or Wendland C2.

    Returns
    -------
    numpy.ndarray
    """
    q = np.asarray(r, dtype=float) / h
    a = _ALPHA[(kernel, dim)] / h**dim
    if kernel == "cubic":
        w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    else:
        w = np.where(q < 2, (1 - 0.5 * q) ** 4 * (2 * q + 1), 0.0)
    return a * w


def _kernel_w0(h: float, dim: int, kernel: str) -> float:
    return float(kernel_w(np.zeros(1), h, dim, kernel)[0])


def interpolate_arrays(positions: np.ndarray, values: np.ndarray, volumes: np.ndarray, kinds: np.ndarray,
                       point: Sequence[float], h: float, dim: int, kernel: str = "cubic",
                       particles: str = "fluid", min_support: float = 0.25) -> float:
    """Shepard interpolation of ``values`` at ``point`` from plain arrays
    (docs/theory.md §10.3); see :func:`interpolate` for the rules.

    Parameters
    ----------
    positions : array (N, dim)
        Positions of all particles in m.
    values : array (N,)
        The quantity to interpolate (any unit).
    volumes : array (N,)
        Particle volumes m/rho in m^dim.
    kinds : array (N,)
        0 fluid, 1 wall.
    point : sequence of float
        Sampling position in m.
    h : float
        Smoothing length in m.
    dim : int
        2 or 3.
    kernel : {"cubic", "wendland"}
        Kernel of the scene.
    particles : {"fluid", "wall", "all"}
        The particle set used.
    min_support : float
        NaN when the fluid Shepard sum is below this.

    Returns
    -------
    float
        The interpolated value, or NaN.
    """
    x = np.asarray(positions, dtype=float)
    kinds = np.asarray(kinds)
    pt = np.asarray(point, dtype=float)
    if particles not in ("fluid", "wall", "all"):
        raise ValueError(f"particles: must be 'fluid', 'wall' or 'all', got {particles!r}")
    d = np.linalg.norm(x - pt, axis=1)
    near = np.flatnonzero(d < 2 * h)
    vol = np.asarray(volumes, dtype=float)[near]
    w = kernel_w(d[near], h, dim, kernel)
    k = kinds[near]
    vw = vol * w
    fluid_support = float(np.sum(vw[k == 0]))
    if particles == "fluid":
        sel = k == 0
        if fluid_support < min_support:
            return math.nan
    elif particles == "all":
        sel = np.ones(len(near), dtype=bool)
        if fluid_support < min_support:
            return math.nan
    else:
        # A wall particle's pressure is a measurement only when it has fluid
        # within its kernel (Adami extrapolation, docs/theory.md §8); without it the
        # core sets p_w = 0, which is a convention, not a value. Interpolate
        # over the supported wall neighbours; NaN when there are none.
        sel = k == 1
        if np.any(sel):
            fl = np.flatnonzero(kinds == 0)
            xf = x[fl]
            xf = xf[np.linalg.norm(xf - pt, axis=1) < 4 * h]
            wall_pts = x[near[sel]]
            if len(xf):
                dwf = np.linalg.norm(wall_pts[:, None, :] - xf[None, :, :], axis=2)
                wsum = kernel_w(dwf, h, dim, kernel).sum(axis=1)
            else:
                wsum = np.zeros(len(wall_pts))
            supported = wsum > 1e-12 * _kernel_w0(h, dim, kernel)
            sel[np.flatnonzero(sel)[~supported]] = False
        if not np.any(sel):
            return math.nan
    den = float(np.sum(vw[sel]))
    if den <= 1e-300:
        return math.nan
    q = np.asarray(values, dtype=float)[near][sel]
    return float(np.sum(q * vw[sel]) / den)


def interpolate(sim: Any, point: Sequence[float], quantity: str = "pressure", particles: str = "fluid",
                min_support: float = 0.25) -> float:
    """Shepard interpolation sum q_j V_j W / sum V_j W at ``point`` (docs/theory.md §10.3).

    Parameters
    ----------
    sim : Simulation
        The running simulation.
    point : sequence of float
        Sampling position in m.
    quantity : {"pressure", "density"}
        What to interpolate.
    particles : {"fluid", "wall", "all"}
        The set J of particles used: fluid (P1), fluid and wall (P2), wall (P3).
    min_support : float
        For "fluid" and "all": NaN when the fluid Shepard sum
        sum_fluid V_j W is below this (no fluid there, yet or any more).

    For ``particles="wall"`` only wall particles with fluid in their kernel
    enter (the others carry p_w = 0 by convention); NaN when none has.
    Shepard interpolation reproduces constant fields exactly, and linear
    fields exactly where the particle arrangement is symmetric about the
    point (first moment zero).
    """
    if quantity not in ("pressure", "density"):
        raise ValueError(f"quantity: must be 'pressure' or 'density', got {quantity!r}")
    values = sim.pressures if quantity == "pressure" else sim.densities
    return interpolate_arrays(
        np.asarray(sim.positions), np.asarray(values), np.asarray(sim.masses) / np.asarray(sim.densities),
        np.asarray(sim.kinds), point, sim.smoothing_length, sim.dim, sim.scene.kernel, particles, min_support,
    )
