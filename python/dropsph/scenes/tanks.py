"""Still and moving water in tanks: the hydrostatic tank, the dam break
(Martin & Moyce) and the water hammer (docs/theory.md §11.1, §11.5, §11.7).
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from ..scene import STANDARD_GRAVITY, Physics, Scene
from ._geometry import _check_dim, _check_positive, _physics, lattice_block, tait_density, tank_walls, wall_layers


# ---------------------------------------------------------------- hydrostatic
def hydrostatic_tank(
    dim: int = 2,
    width: float = 0.2,
    depth: float = 0.1,
    dx: Optional[float] = None,
    physics: Optional[Physics] = None,
    kernel: str = "cubic",
    smoothing_ratio: float = 1.3,
    rest_density: float = 1000.0,
    **overrides: Any,
) -> Scene:
    """Still water in an open tank (docs/theory.md §11.1).

    Parameters
    ----------
    dim : int
        2 or 3 (in 3D the tank is square, ``width`` on both horizontal axes).
    width, depth : float
        Tank width and water depth H in m (wall surface at height 0).
    dx : float, optional
        Particle spacing in m (default depth/40).
    physics : Physics, optional
        Replaces the defaults: Riemann (limited), c0 = 10 sqrt(2 g H),
        Morris viscosity with Re_gH = rho sqrt(gH) H / mu = 100.
    **overrides
        Physics options (e.g. ``viscosity=...``).
    """
    _check_dim(dim)
    dx = depth / 40 if dx is None else dx
    _check_positive(width=width, depth=depth, dx=dx)
    g = STANDARD_GRAVITY
    c0 = 10 * math.sqrt(2 * g * depth)
    mu = rest_density * math.sqrt(g * depth) * depth / 100.0
    phys = _physics(physics, dict(formulation="riemann", viscosity=mu, sound_speed=c0), overrides)
    hor = [width] * (dim - 1)
    fluid = lattice_block([0.0] * dim, hor + [depth], dx)
    walls = tank_walls(dim, [0.0] * dim, hor + [depth + 4 * dx], dx, wall_layers(smoothing_ratio))
    gy = g if phys.gravity is None else -float(phys.gravity[-1])
    rho = tait_density(rest_density * gy * (depth - fluid[:, -1]), rest_density, phys.sound_speed or c0)
    meta = dict(depth=depth, width=width, gravity=gy, wall_surface=0.0)
    return Scene(dim, dx, fluid, fluid_densities=rho, wall_positions=walls, kernel=kernel,
                 smoothing_ratio=smoothing_ratio, rest_density=rest_density, physics=phys,
                 name=f"hydrostatic_tank_{dim}d", meta=meta)


# ------------------------------------------------------------------ dam break
MARTIN_MOYCE = np.array([(0.832, 1.217), (1.219, 1.474), (1.997, 2.292), (2.547, 2.995), (3.345, 4.134)])
"""Martin & Moyce 1952 (n^2 = 2, a = 2.25 in): (T = t sqrt(2g/a), Z = x_front/a)."""


def dam_break(
    dim: int = 2,
    column_width: float = 0.05715,
    column_height: Optional[float] = None,
    tank_length: Optional[float] = None,
    dx: Optional[float] = None,
    physics: Optional[Physics] = None,
    kernel: str = "cubic",
    smoothing_ratio: float = 1.3,
    rest_density: float = 1000.0,
    **overrides: Any,
) -> Scene:
    """Collapse of a water column against the left wall (docs/theory.md §11.5).

    Parameters
    ----------
    column_width : float
        a in m (Martin & Moyce: 2.25 in = 0.05715 m).
    column_height : float, optional
        Default 2a.
    tank_length : float, optional
        Default 6a.
    dx : float, optional
        Default a/40.
    physics : Physics, optional
        Default: Riemann (limited), c0 = 20 sqrt(2 g a), Monaghan
        artificial pressure 0.2 (without it the thin surge toe clumps into
        pairs closer than 0.1 dx, which the stability guard rejects), and
        particle shifting A = 2 (``shifting=0`` turns it off): the
        artificial pressure scales with ``|p|`` and vanishes where p ~ 0, so
        without shifting free-surface particles of the surge sheet and of
        the column's top corner at the left wall pair up (0.2 dx at a/20
        at T = 3.3; below 0.1 dx at a/40 at T = 1.89, which stops the run;
        docs/validation.md). A ``physics`` given here replaces all of these,
        shifting included: ``Physics.preset("default")`` has no shifting
        without surface tension, and the small dam break (column 0.1 x
        0.2 m, dx = 0.005) then clumps, so pass ``shifting=2`` with it
        (``"classic"`` carries its own).
    """
    _check_dim(dim)
    a = column_width
    column_height = 2 * a if column_height is None else column_height
    tank_length = 6 * a if tank_length is None else tank_length
    dx = a / 40 if dx is None else dx
    _check_positive(column_width=a, column_height=column_height, tank_length=tank_length, dx=dx)
    g = STANDARD_GRAVITY
    c0 = 20 * math.sqrt(2 * g * a)
    phys = _physics(physics, dict(formulation="riemann", sound_speed=c0, tensile_correction=0.2, shifting=2.0),
                    overrides)
    if dim == 2:
        fluid = lattice_block([0, 0], [a, column_height], dx)
        walls = tank_walls(2, [0, 0], [tank_length, column_height + 0.5 * a], dx, wall_layers(smoothing_ratio))
    else:
        depth_z = 4 * dx * 3 if dim == 3 else 0
        fluid = lattice_block([0, 0, 0], [a, depth_z, column_height], dx)
        walls = tank_walls(3, [0, 0, 0], [tank_length, depth_z, column_height + 0.5 * a], dx, wall_layers(smoothing_ratio))
    rho = tait_density(rest_density * g * (column_height - fluid[:, -1]), rest_density, phys.sound_speed or c0)
    meta = dict(column_width=a, column_height=column_height, tank_length=tank_length, gravity=g,
                time_scale=math.sqrt(a / (2 * g)))
    return Scene(dim, dx, fluid, fluid_densities=rho, wall_positions=walls, kernel=kernel,
                 smoothing_ratio=smoothing_ratio, rest_density=rest_density, physics=phys,
                 name=f"dam_break_{dim}d", meta=meta)


# --------------------------------------------------------------- water hammer
def water_hammer(
    dim: int = 2,
    dx: float = 0.005,
    speed: float = 1.0,
    height: float = 0.1,
    width: Optional[float] = None,
    sound_speed: float = 20.0,
    physics: Optional[Physics] = None,
    kernel: str = "cubic",
    smoothing_ratio: float = 1.3,
    **overrides: Any,
) -> Scene:
    """A slab of height L_c, periodic in x, moving at ``speed`` onto the wall
    (docs/theory.md §11.7). Theory: wall pressure rho0 c0 U for t < 2 L_c / c0.

    Parameters
    ----------
    dim : int
        2 or 3.
    dx : float
        Particle spacing in m.
    speed : float
        Impact speed U in m/s.
    height : float
        Slab height L_c in m.
    width : float, optional
        Periodic width in m (default a few kernel supports).
    sound_speed : float
        c0 in m/s.
    physics : Physics, optional
        Replaces the builder's default physics.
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
    _check_dim(dim)
    _check_positive(dx=dx, speed=speed, height=height, sound_speed=sound_speed)
    width = 8 * smoothing_ratio * dx if width is None else width
    n_x = max(int(round(width / dx)), int(math.ceil(6 * smoothing_ratio)) + 1)
    width = n_x * dx
    phys = _physics(physics, dict(formulation="riemann", sound_speed=sound_speed, gravity=(0.0,) * dim), overrides)
    layers = wall_layers(smoothing_ratio)
    hor = [width] * (dim - 1)
    fluid = lattice_block([0.0] * dim, hor + [height], dx)
    fluid[:, -1] += 0.0
    walls = lattice_block([0.0] * (dim - 1) + [-layers * dx], hor + [0.0], dx)
    vel = np.zeros_like(fluid)
    vel[:, -1] = -speed
    lo = [0.0] * (dim - 1) + [-layers * dx - dx]
    hi = hor + [height + 10 * dx + speed * 4 * height / sound_speed]
    periodic = [True] * (dim - 1) + [False]
    meta = dict(height=height, speed=speed, plateau=1000.0 * sound_speed * speed, duration=2 * height / sound_speed)
    return Scene(dim, dx, fluid, fluid_velocities=vel, wall_positions=walls, kernel=kernel,
                 smoothing_ratio=smoothing_ratio, rest_density=1000.0, physics=phys,
                 domain=(lo, hi), periodic=periodic, name=f"water_hammer_{dim}d", meta=meta)
