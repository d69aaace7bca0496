"""Free drops without gravity or walls: the static drop (Laplace pressure),
the square drop that rounds up, and the mode-2 oscillating drop
(docs/theory.md §7.4, §11.3); also the ring (shell) packing of a drop
that :func:`~dropsph.scenes.drop_impact` uses.
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from ..analysis.drops import viscous_drop_mode
from ..scene import Physics, Scene
from ._geometry import _check_dim, _check_positive, _physics, lattice_block


# ------------------------------------------------------------------- drops
def drop_particles(dim: int, radius: float, dx: float) -> np.ndarray:
    """Concentric rings (2D) or shells (3D) of spacing dx (docs/theory.md §10.2),
    centred at the origin.

    Parameters
    ----------
    dim : int
        2 or 3.
    radius : float
        Drop radius R in m.
    dx : float
        Ring (shell) spacing in m.

    Returns
    -------
    numpy.ndarray, shape (N, dim)
        Positions in m.
    """
    n_rings = int(round(radius / dx))
    # The trigonometry goes through the math module, point by point: numpy's
    # vectorised sin, cos and arccos take CPU-specific SIMD paths whose last
    # bits differ between machines (AVX-512 or not), and the same scene must
    # give the same numbers everywhere.
    cos, sin = np.vectorize(math.cos, otypes=[float]), np.vectorize(math.sin, otypes=[float])
    pts = []
    for k in range(n_rings):
        r = (k + 0.5) * dx
        if dim == 2:
            n = max(1, int(round(2 * math.pi * r / dx)))
            off = math.pi / n if k % 2 else 0.0
            a = off + 2 * math.pi * np.arange(n) / n
            pts.append(np.stack([r * cos(a), r * sin(a)], axis=1))
        else:
            n = max(1, int(round(4 * math.pi * r * r / (dx * dx))))
            # Fibonacci sphere: near-uniform points on a shell
            i = np.arange(n) + 0.5
            phi = np.vectorize(math.acos, otypes=[float])(1 - 2 * i / n)
            theta = math.pi * (1 + 5**0.5) * i + k
            pts.append(np.stack([r * sin(phi) * cos(theta), r * sin(phi) * sin(theta), r * cos(phi)], axis=1))
    return np.concatenate(pts)


def _drop_masses(dim: int, radius: float, n: int, rho0: float) -> np.ndarray:
    vol = math.pi * radius**2 if dim == 2 else 4.0 / 3.0 * math.pi * radius**3
    return np.full(n, rho0 * vol / n)


def static_drop(
    dim: int = 2,
    radius: float = 1e-3,
    dx: Optional[float] = None,
    surface_tension: float = 0.0728,
    viscosity: float = 0.01,
    rest_density: float = 1000.0,
    physics: Optional[Physics] = None,
    kernel: str = "wendland",
    smoothing_ratio: float = 1.6,
    **overrides: Any,
) -> Scene:
    """A free drop without gravity (docs/theory.md §7.4): Laplace pressure sigma/R (2D)
    or 2 sigma/R (3D) inside.

    Parameters
    ----------
    dim : int
        2 or 3.
    radius : float
        R in m.
    dx : float, optional
        Particle spacing in m (default R / 20).
    surface_tension : float
        sigma in N/m.
    viscosity : float
        mu in Pa s.
    rest_density : float
        rho0 in kg/m^3.
    physics : Physics, optional
        Replaces the builder's default physics.
    kernel : {"cubic", "wendland"}
        SPH kernel (support 2h). Default Wendland C2 with h = 1.6 dx: the
        CSF surface force needs the wider support (at the cubic spline's
        h = 1.3 dx a mode-2 drop gains energy and 3D drops pair;
        docs/calibration.md §7).
    smoothing_ratio : float
        h / dx.
    **overrides
        Physics options changed on top of the defaults (e.g. ``cfl=0.2``).

    Returns
    -------
    Scene
    """
    _check_dim(dim)
    dx = radius / 20 if dx is None else dx
    _check_positive(radius=radius, dx=dx, surface_tension=surface_tension, rest_density=rest_density)
    phys = _physics(
        physics,
        dict(formulation="riemann", surface_tension=surface_tension, viscosity=viscosity,
             gravity=(0.0,) * dim),
        overrides,
    )
    pts = drop_particles(dim, radius, dx)
    meta = dict(radius=radius, centre=np.zeros(dim), sigma=surface_tension,
                laplace=(1 if dim == 2 else 2) * surface_tension / radius,
                capillary_time=math.sqrt(rest_density * radius**3 / surface_tension))
    return Scene(dim, dx, pts, fluid_masses=_drop_masses(dim, radius, len(pts), rest_density), kernel=kernel,
                 smoothing_ratio=smoothing_ratio, rest_density=rest_density, physics=phys,
                 name=f"static_drop_{dim}d", meta=meta)


def square_drop(
    dim: int = 2,
    side: float = 2e-3,
    dx: Optional[float] = None,
    surface_tension: float = 0.0728,
    viscosity: float = 0.01,
    rest_density: float = 1000.0,
    physics: Optional[Physics] = None,
    kernel: str = "wendland",
    smoothing_ratio: float = 1.6,
    **overrides: Any,
) -> Scene:
    """A square (cube) of fluid without gravity; surface tension pulls it into a
    circle (sphere) of the same area (volume).

    Parameters
    ----------
    dim : int
        2 or 3.
    side : float
        Side length in m.
    dx : float, optional
        Particle spacing in m (default side / 40).
    surface_tension : float
        sigma in N/m.
    viscosity : float
        mu in Pa s.
    rest_density : float
        rho0 in kg/m^3.
    physics : Physics, optional
        Replaces the builder's default physics.
    kernel : {"cubic", "wendland"}
        SPH kernel (support 2h). Default Wendland C2 with h = 1.6 dx: the
        CSF surface force needs the wider support (at the cubic spline's
        h = 1.3 dx a mode-2 drop gains energy and 3D drops pair;
        docs/calibration.md §7).
    smoothing_ratio : float
        h / dx.
    **overrides
        Physics options changed on top of the defaults (e.g. ``cfl=0.2``).

    Returns
    -------
    Scene
    """
    _check_dim(dim)
    dx = side / 40 if dx is None else dx
    _check_positive(side=side, dx=dx, surface_tension=surface_tension, rest_density=rest_density)
    phys = _physics(physics, dict(formulation="riemann", surface_tension=surface_tension, viscosity=viscosity,
                                  gravity=(0.0,) * dim), overrides)
    pts = lattice_block([-0.5 * side] * dim, [0.5 * side] * dim, dx)
    radius = side / math.sqrt(math.pi) if dim == 2 else side * (3 / (4 * math.pi)) ** (1 / 3)
    meta = dict(side=side, radius=radius, centre=np.zeros(dim), sigma=surface_tension,
                laplace=(1 if dim == 2 else 2) * surface_tension / radius,
                capillary_time=math.sqrt(rest_density * radius**3 / surface_tension))
    return Scene(dim, dx, pts, kernel=kernel, smoothing_ratio=smoothing_ratio, rest_density=rest_density,
                 physics=phys, name=f"square_drop_{dim}d", meta=meta)


def oscillating_drop(
    dim: int = 2,
    radius: float = 1e-3,
    dx: Optional[float] = None,
    amplitude: Optional[float] = None,
    surface_tension: float = 0.0728,
    viscosity: float = 0.01,
    rest_density: float = 1000.0,
    physics: Optional[Physics] = None,
    kernel: str = "wendland",
    smoothing_ratio: float = 1.6,
    **overrides: Any,
) -> Scene:
    """A drop given the mode-2 potential flow u = V0 x/R, v = -V0 y/R
    (docs/theory.md §11.3).
    Theory (2D): omega^2 = 6 sigma/(rho R^3), decay rate 4 nu/R^2;
    (3D): omega^2 = 8 sigma/(rho R^3), decay rate 5 nu/R^2, in ``meta`` as
    ``omega`` and ``decay_rate``. These are the limits nu -> 0; the linear
    mode at the drop's own viscosity (:func:`dropsph.analysis.viscous_drop_mode`,
    36.2 instead of 40 1/s at the defaults in 2D) is ``viscous_omega`` and
    ``viscous_decay_rate``. The viscous operator defaults to Monaghan-Cleary
    unless ``physics`` is given.

    Parameters
    ----------
    dim : int
        2 or 3.
    radius : float
        R in m.
    dx : float, optional
        Particle spacing in m (default R / 20).
    amplitude : float, optional
        V0 in m/s (default 0.05 R omega_2).
    surface_tension : float
        sigma in N/m.
    viscosity : float
        mu in Pa s.
    rest_density : float
        rho0 in kg/m^3.
    physics : Physics, optional
        Replaces the builder's default physics.
    kernel : {"cubic", "wendland"}
        SPH kernel (support 2h). Default Wendland C2 with h = 1.6 dx: the
        CSF surface force needs the wider support (at the cubic spline's
        h = 1.3 dx a mode-2 drop gains energy and 3D drops pair;
        docs/calibration.md §7).
    smoothing_ratio : float
        h / dx.
    **overrides
        Physics options changed on top of the defaults (e.g. ``cfl=0.2``).

    Returns
    -------
    Scene
    """
    _check_dim(dim)
    dx = radius / 20 if dx is None else dx
    _check_positive(radius=radius, dx=dx, surface_tension=surface_tension, rest_density=rest_density)
    n = 2
    if dim == 2:
        omega = math.sqrt((n**3 - n) * surface_tension / (rest_density * radius**3))
        decay = 2 * n * (n - 1) * (viscosity / rest_density) / radius**2
    else:
        omega = math.sqrt(n * (n - 1) * (n + 2) * surface_tension / (rest_density * radius**3))
        decay = (n - 1) * (2 * n + 1) * (viscosity / rest_density) / radius**2
    V0 = 0.05 * radius * omega if amplitude is None else amplitude
    if physics is None:
        # Morris's Laplacian dissipates half of 2 mu e:e in a strain at a free
        # surface (docs/theory.md §11.3), and the decay is this case's measure
        overrides.setdefault("viscosity_model", "monaghan_cleary")
    scene = static_drop(dim, radius, dx, surface_tension, viscosity, rest_density, physics, kernel, smoothing_ratio,
                        **overrides)
    omega_mode, decay_mode = viscous_drop_mode(dim, radius, rest_density, surface_tension, viscosity, n)
    x = scene.fluid_positions
    vel = np.zeros_like(x)
    vel[:, 0] = V0 * x[:, 0] / radius
    vel[:, 1] = -V0 * x[:, 1] / radius
    scene.fluid_velocities = vel
    scene.name = f"oscillating_drop_{dim}d"
    scene.meta.update(omega=omega, period=2 * math.pi / omega, decay_rate=decay, amplitude=V0,
                      viscous_omega=omega_mode, viscous_decay_rate=decay_mode)
    return scene
