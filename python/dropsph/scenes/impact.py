"""The paper's case: a drop hitting a flat wall (docs/theory.md §10).
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from .._core import SceneError
from ..relaxation import relax_fluid
from ..scene import STANDARD_GRAVITY, Physics, Scene
from ._geometry import _check_dim, _check_positive, _physics, lattice_block, wall_layers
from .drops import _drop_masses, drop_particles


def drop_impact(
    dim: int = 2,
    diameter: float = 4.2e-3,
    we: float = 483.0,
    rest_density: float = 1000.0,
    viscosity: float = 1e-3,
    surface_tension: float = 0.0728,
    contact_angle: float = 90.0,
    resolution: int = 80,
    physics: Optional[Physics] = None,
    kernel: str = "cubic",
    smoothing_ratio: float = 1.3,
    relax: bool = True,
    relax_time: Optional[float] = None,
    relax_cache: bool = True,
    wall_half_width: Optional[float] = None,
    sound_speed: Optional[float] = None,
    **overrides: Any,
) -> Scene:
    """The paper's case: a drop of diameter D hitting a flat wall at speed
    U = sqrt(We sigma / (rho D)) (docs/theory.md §10).

    Parameters
    ----------
    dim : int
        2 (the paper's planar drop) or 3 (sphere on a square wall patch).
    diameter : float
        D in m.
    we : float
        Weber number rho U^2 D / sigma.
    rest_density, viscosity, surface_tension : float
        rho0 (kg/m^3), mu (Pa s), sigma (N/m).
    contact_angle : float
        Equilibrium contact angle in degrees.
    resolution : int
        Particle spacings across the diameter (D/dx).
    physics : Physics, optional
        Replaces the defaults (docs/theory.md §10.2: Riemann with limiter,
        Morris viscosity, XSPH 0.3, Shepard every 20 steps, gradient
        correction, IIF, c0 (see ``sound_speed``), no-slip wall) plus Monaghan's
        artificial pressure 0.2: without it, neighbouring surface particles
        pair up under the IIF tension within a few hundred steps at We >=
        2000 (measured), which the clumping guard rejects. Splash particles
        farther than 20 D from the impact point are frozen (docs/theory.md §10.2).
    relax : bool
        Relax the drop alone first (no gravity, no wall, damped) for
        ``relax_time`` (default 20 R / c0), with :func:`relax_fluid`.
    relax_time : float, optional
        Relaxation time in s.
    relax_cache : bool
        Reuse a relaxed drop from the disk cache, and store a new one
        (``$DROPSPH_CACHE_DIR``, else ``$XDG_CACHE_HOME/dropsph``, else
        ``~/.cache/dropsph``); a cached drop is bitwise the one a fresh
        relaxation gives (:mod:`dropsph.relaxation`).
    wall_half_width : float, optional
        Wall extends over ``|x|`` <= this. Default 4 D, and 9 D in 2D with
        ``wall_mirror="normal"``: there the lamella slides freely and reaches
        4 D by t* = 1.3 at We 483-760 (D/dx = 30); 9 D holds it to t* = 5.
    sound_speed : float, optional
        c0 in m/s. Default: the paper's 75 m/s, raised to 10 U when the
        impact is faster than 7.5 m/s, so that the Mach number stays below
        0.1 (docs/theory.md §3: c0 >= 10 U_max; a 10 m/s impact at 75 m/s clumps
        at contact).
    """
    _check_dim(dim)
    _check_positive(diameter=diameter, we=we, rest_density=rest_density, surface_tension=surface_tension)
    if sound_speed is not None:
        _check_positive(sound_speed=sound_speed)
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or resolution < 4:
        raise SceneError(f"resolution: must be an int >= 4 spacings across the diameter, got {resolution!r}")
    if not (0 < contact_angle < 180):
        raise SceneError(f"contact_angle: must lie in (0, 180) degrees, got {contact_angle}")
    if viscosity is not None and viscosity < 0:
        raise SceneError(f"viscosity: must be >= 0 Pa s, got {viscosity}")
    R = 0.5 * diameter
    dx = diameter / resolution
    h = smoothing_ratio * dx
    U = math.sqrt(we * surface_tension / (rest_density * diameter))
    if sound_speed is None:
        sound_speed = max(75.0, 10.0 * U)
    g = STANDARD_GRAVITY
    defaults = dict(
        formulation="riemann", riemann_limiter=True, viscosity=viscosity, xsph=0.3, shepard_every=20,
        gradient_correction=True, surface_tension=surface_tension, contact_angle=contact_angle,
        sound_speed=sound_speed, wall_slip="no-slip", tensile_correction=0.2,
        far_field_radius=20 * diameter, csf_band=False,
        # the paper's IIF until CSF passes the impact cases: CSF pairs the
        # lamella rim without particle shifting, and with shifting 2 its
        # lamella is lifted off the wall by the full wall mirror's friction,
        # which the IIF's wall adhesion resists (docs/validation.md §9)
        surface_tension_model="iif_paper",
    )
    phys = _physics(physics, defaults, overrides)
    pts = drop_particles(dim, R, dx)
    masses = _drop_masses(dim, R, len(pts), rest_density)
    rho = np.full(len(pts), rest_density)
    p_ref = 0.0
    if relax:
        t_relax = 20 * R / (phys.sound_speed or sound_speed) if relax_time is None else relax_time
        drop = Scene(dim, dx, pts, fluid_masses=masses, kernel=kernel, smoothing_ratio=smoothing_ratio,
                     rest_density=rest_density, physics=phys, name="drop_relaxation")
        settled = relax_fluid(drop, t_relax, damping=0.02, cache=relax_cache)
        pts, rho = settled.positions, settled.densities
        core = np.linalg.norm(pts, axis=1) < 0.5 * R
        p_ref = float(settled.pressures[core].mean())
        if phys.surface_tension is not None and phys.wall_pressure_floor is None:
            # the wall mirrors the relaxed drop's tension (the IIF bulk
            # offset) but no more: a receding or spreading contact line's
            # extra suction would pull the lamella tip into the wall
            # (measured: 10 m/s at D/dx = 40, unbounded, sinks at step 2105)
            phys = phys.replace(wall_pressure_floor=min(p_ref, 0.0))
    gap = 2 * h
    lowest = pts[:, -1].min()
    centre_height = gap - lowest  # lowest particle sits dx/2 + gap above the wall surface at 0
    centre_height += 0.5 * dx
    pts = pts.copy()
    pts[:, -1] += centre_height
    vel = np.zeros_like(pts)
    vel[:, -1] = -U
    if wall_half_width is None:
        sliding = dim == 2 and phys.wall_mirror == "normal"
        half = (9 if sliding else 4) * diameter
    else:
        half = wall_half_width
    layers = wall_layers(smoothing_ratio)
    n_half = int(math.ceil(half / dx))
    hor_lo = [-n_half * dx] * (dim - 1)
    hor_hi = [n_half * dx] * (dim - 1)
    walls = lattice_block(hor_lo + [-layers * dx], hor_hi + [0.0], dx)
    drop_gap = float(pts[:, -1].min() - 0.5 * dx)
    t_imp = (-U + math.sqrt(U * U + 2 * g * drop_gap)) / g if phys.gravity is None or any(phys.gravity) else drop_gap / U
    meta = dict(
        diameter=diameter, radius=R, we=we, speed=U, rest_density=rest_density, viscosity=viscosity,
        surface_tension=surface_tension, contact_angle=contact_angle, resolution=resolution,
        wall_surface=0.0, centre=pts.mean(axis=0), impact_time=t_imp, p_ref=p_ref,
        time_scale=diameter / U, reynolds=rest_density * U * diameter / viscosity if viscosity else math.inf,
    )
    return Scene(dim, dx, pts, fluid_velocities=vel, fluid_densities=rho, fluid_masses=masses,
                 wall_positions=walls, kernel=kernel, smoothing_ratio=smoothing_ratio, rest_density=rest_density,
                 physics=phys, name=f"drop_impact_{dim}d_we{we:g}", meta=meta)
