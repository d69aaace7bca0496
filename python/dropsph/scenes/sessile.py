"""A drop resting on a wall at a contact angle (docs/theory.md §11.6).
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from .._core import SceneError
from ..scene import Physics, Scene
from ._geometry import _check_dim, _check_positive, _physics, lattice_block, wall_layers


def sessile_drop(
    dim: int = 2,
    radius: float = 1e-3,
    dx: Optional[float] = None,
    contact_angle: float = 90.0,
    surface_tension: float = 0.0728,
    viscosity: float = 0.01,
    rest_density: float = 1000.0,
    physics: Optional[Physics] = None,
    kernel: str = "wendland",
    smoothing_ratio: float = 1.6,
    **overrides: Any,
) -> Scene:
    """A drop of area pi R^2 (2D) resting on a wall, no gravity (docs/theory.md §11.6).

    It starts as the lattice-filled circular cap of the requested angle and
    equal area. With the default CSF model the angle is imposed on the
    surface normal at the contact line; with ``"iif_paper"`` the wall
    strength follows from ``contact_angle``. Particle shifting is on
    (``shifting=2``): a contact line that moves along the wall disorders the
    rows beside it, and without shifting a drop spreading from 90 to 60 deg
    pairs two contact-line particles within 2 capillary times
    (docs/calibration.md §7).

    Parameters
    ----------
    dim : int
        2 or 3.
    radius : float
        Radius R in m of the free drop of the same area (volume).
    dx : float, optional
        Particle spacing in m (default R / 20).
    contact_angle : float
        Equilibrium contact angle theta in degrees.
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
    if not (0 < contact_angle < 180):
        raise SceneError(f"contact_angle: must lie in (0, 180) degrees, got {contact_angle}")
    th = math.radians(contact_angle)
    if dim == 2:
        # cap area = Rc^2 (th - sin th cos th) = pi R^2
        Rc = radius * math.sqrt(math.pi / (th - math.sin(th) * math.cos(th)))
    else:
        # cap volume = pi Rc^3 (2 + cos th)(1 - cos th)^2 / 3 = 4/3 pi R^3
        Rc = radius * (4.0 / ((2 + math.cos(th)) * (1 - math.cos(th)) ** 2)) ** (1 / 3)
    yc = -Rc * math.cos(th)
    half = Rc + 2 * dx
    lo = [-half] * (dim - 1) + [0.0]
    hi = [half] * (dim - 1) + [yc + Rc + dx]
    pts = lattice_block(lo, hi, dx)
    centre = np.zeros(dim)
    centre[-1] = yc
    pts = pts[np.linalg.norm(pts - centre, axis=1) <= Rc]
    # wall_pressure_floor = 0: the wall does not mirror the IIF drop's bulk
    # tension here (unfloored, a contact-line particle sinks into the wall
    # within 20 capillary times with gravity on, measured); adhesion comes
    # from s_fw alone. csf_band off: with the band force the contact-line
    # particles pair (0.12-0.30 dx within 10 tau_cap from a half disc,
    # docs/calibration.md §7.3)
    phys = _physics(physics, dict(formulation="riemann", surface_tension=surface_tension, viscosity=viscosity,
                                  contact_angle=contact_angle, gravity=(0.0,) * dim, wall_pressure_floor=0.0,
                                  shifting=2.0, csf_band=False),
                    overrides)
    layers = wall_layers(smoothing_ratio)
    wall_half = half + 4 * radius
    n_half = int(math.ceil(wall_half / dx))
    walls = lattice_block([-n_half * dx] * (dim - 1) + [-layers * dx], [n_half * dx] * (dim - 1) + [0.0], dx)
    meta = dict(radius=radius, contact_angle=contact_angle, wall_surface=0.0, sigma=surface_tension,
                capillary_time=math.sqrt(rest_density * radius**3 / surface_tension), cap_radius=Rc)
    return Scene(dim, dx, pts, wall_positions=walls, kernel=kernel, smoothing_ratio=smoothing_ratio,
                 rest_density=rest_density, physics=phys, name=f"sessile_drop_{dim}d", meta=meta)
