"""Periodic flows without walls: the Taylor-Green vortex (docs/theory.md §11.4).
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from .._core import SceneError
from ..scene import Physics, Scene
from ._geometry import _check_positive, _physics, lattice_block, tait_density


# --------------------------------------------------------------- Taylor-Green
def taylor_green(
    dim: int = 2,
    dx: float = 0.02,
    reynolds: float = 100.0,
    physics: Optional[Physics] = None,
    kernel: str = "cubic",
    smoothing_ratio: float = 1.3,
    **overrides: Any,
) -> Scene:
    """Periodic decaying vortex array, L = 1, U = 1, rho0 = 1, c0 = 10
    (docs/theory.md §11.4). In 3D the 2D field is extruded along z with
    periodic x and y and a thin slab in z bounded by nothing (2D is the
    validated case).

    Parameters
    ----------
    dim : int
        2 (validated) or 3.
    dx : float
        Particle spacing (units of L = 1 m).
    reynolds : float
        Re = U L / nu; sets the viscosity.
    physics : Physics, optional
        Replaces the builder's default physics: Riemann-SPH with the limiter
        at eta = 0.5, Morris viscosity nu = U L / Re, background pressure
        rho0 U^2, and particle shifting A = 15. Both departures from the
        global defaults are measured (docs/validation.md): the square lattice breaks up
        at the hyperbolic stagnation points without shifting (decay rate
        +140 % at L/dx = 25), and the limiter's dissipation, about
        rho eta ``|du|`` h per pair, is a numerical viscosity comparable to
        nu = 0.01 here because every pair is strained (eta = 3: +6 % at
        L/dx = 50 with shifting; eta = 0.5: +2.4 %).
    kernel : {"cubic", "wendland"}
        SPH kernel (support 2h).
    smoothing_ratio : float
        h / dx.
    **overrides
        Physics options changed on top of the defaults (e.g. ``cfl=0.2``).

    Returns
    -------
    Scene
    """
    if dim != 2:
        raise SceneError("dim: the Taylor-Green vortex is provided in 2D")
    _check_positive(dx=dx, reynolds=reynolds)
    L, U, rho0 = 1.0, 1.0, 1.0
    nu = U * L / reynolds
    phys = _physics(
        physics,
        dict(formulation="riemann", viscosity=nu * rho0, sound_speed=10.0, gravity=(0.0, 0.0),
             background_pressure=rho0 * U * U, limiter_eta=0.5, shifting=15.0),
        overrides,
    )
    pts = lattice_block([0, 0], [L, L], dx)
    k = 2 * math.pi / L
    x, y = pts[:, 0], pts[:, 1]
    # the math module's trigonometry, point by point: numpy's vectorised
    # sin and cos differ in the last bits between CPUs (as in drop_particles)
    cos, sin = np.vectorize(math.cos, otypes=[float]), np.vectorize(math.sin, otypes=[float])
    vel = np.stack([-U * cos(k * x) * sin(k * y), U * sin(k * x) * cos(k * y)], axis=1)
    # steady Euler balance of this velocity field: p = -(rho U^2/4)(cos 2kx + cos 2ky)
    p = -0.25 * rho0 * U * U * (cos(2 * k * x) + cos(2 * k * y))
    rho = tait_density(p, rho0, phys.sound_speed or 10.0)
    meta = dict(length=L, speed=U, nu=nu, decay_rate=8 * math.pi**2 * nu / L**2)
    return Scene(2, dx, pts, fluid_velocities=vel, fluid_densities=rho, kernel=kernel,
                 smoothing_ratio=smoothing_ratio, rest_density=rho0, physics=phys,
                 domain=([0.0, 0.0], [L, L]), periodic=[True, True], name="taylor_green", meta=meta)
