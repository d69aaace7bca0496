"""Scene builders for the validation cases and the paper's drop impact.

Every builder takes ``physics=`` (a :class:`Physics` that replaces its
defaults) and keyword overrides of its physical parameters. Geometry follows
docs/theory.md (§8, §10.2): fluid on a dx lattice, walls as ceil(2h/dx) layers of dummy
particles whose surface lies half a spacing above their top layer.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional

import numpy as np

from .._core import SceneError
from ..relaxation import relax_fluid
from ..scene import STANDARD_GRAVITY, Physics, Scene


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
        artificial pressure scales with |p| and vanishes where p ~ 0, so
        without shifting free-surface particles of the surge sheet and of
        the column's top corner at the left wall pair up (0.2 dx at a/20
        at T = 3.3; below 0.1 dx at a/40 at T = 1.89, which stops the run;
        docs/validation.md). A ``physics`` given here replaces all of these,
        shifting included: with ``Physics.preset("classic")`` and no
        shifting the small dam break (column 0.1 x 0.2 m, dx = 0.005)
        clumps at T = 1.92, so pass ``shifting=2`` with a preset.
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
        rho eta |du| h per pair, is a numerical viscosity comparable to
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
    vel = np.stack([-U * np.cos(k * x) * np.sin(k * y), U * np.sin(k * x) * np.cos(k * y)], axis=1)
    # steady Euler balance of this velocity field: p = -(rho U^2/4)(cos 2kx + cos 2ky)
    p = -0.25 * rho0 * U * U * (np.cos(2 * k * x) + np.cos(2 * k * y))
    rho = tait_density(p, rho0, phys.sound_speed or 10.0)
    meta = dict(length=L, speed=U, nu=nu, decay_rate=8 * math.pi**2 * nu / L**2)
    return Scene(2, dx, pts, fluid_velocities=vel, fluid_densities=rho, kernel=kernel,
                 smoothing_ratio=smoothing_ratio, rest_density=rho0, physics=phys,
                 domain=([0.0, 0.0], [L, L]), periodic=[True, True], name="taylor_green", meta=meta)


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
    pts = []
    for k in range(n_rings):
        r = (k + 0.5) * dx
        if dim == 2:
            n = max(1, int(round(2 * math.pi * r / dx)))
            off = math.pi / n if k % 2 else 0.0
            a = off + 2 * math.pi * np.arange(n) / n
            pts.append(np.stack([r * np.cos(a), r * np.sin(a)], axis=1))
        else:
            n = max(1, int(round(4 * math.pi * r * r / (dx * dx))))
            # Fibonacci sphere: near-uniform points on a shell
            i = np.arange(n) + 0.5
            phi = np.arccos(1 - 2 * i / n)
            theta = math.pi * (1 + 5**0.5) * i + k
            pts.append(np.stack([r * np.sin(phi) * np.cos(theta), r * np.sin(phi) * np.sin(theta),
                                 r * np.cos(phi)], axis=1))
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
    density: float = 1000.0,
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
        Particle spacing in m (default R / 10).
    surface_tension : float
        sigma in N/m.
    viscosity : float
        mu in Pa s.
    density : float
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
    _check_positive(radius=radius, dx=dx, surface_tension=surface_tension, density=density)
    phys = _physics(
        physics,
        dict(formulation="riemann", surface_tension=surface_tension, viscosity=viscosity,
             gravity=(0.0,) * dim),
        overrides,
    )
    pts = drop_particles(dim, radius, dx)
    meta = dict(radius=radius, centre=np.zeros(dim), sigma=surface_tension,
                laplace=(1 if dim == 2 else 2) * surface_tension / radius,
                capillary_time=math.sqrt(density * radius**3 / surface_tension))
    return Scene(dim, dx, pts, fluid_masses=_drop_masses(dim, radius, len(pts), density), kernel=kernel,
                 smoothing_ratio=smoothing_ratio, rest_density=density, physics=phys,
                 name=f"static_drop_{dim}d", meta=meta)


def drop_impact(
    dim: int = 2,
    diameter: float = 4.2e-3,
    we: float = 483.0,
    density: float = 1000.0,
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
    density, viscosity, surface_tension : float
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
        Wall extends over |x| <= this (default 4 D).
    sound_speed : float, optional
        c0 in m/s. Default: the paper's 75 m/s, raised to 10 U when the
        impact is faster than 7.5 m/s, so that the Mach number stays below
        0.1 (docs/theory.md §3: c0 >= 10 U_max; a 10 m/s impact at 75 m/s clumps
        at contact).
    """
    _check_dim(dim)
    _check_positive(diameter=diameter, we=we, density=density, surface_tension=surface_tension)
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
    U = math.sqrt(we * surface_tension / (density * diameter))
    if sound_speed is None:
        sound_speed = max(75.0, 10.0 * U)
    g = STANDARD_GRAVITY
    defaults = dict(
        formulation="riemann", riemann_limiter=True, viscosity=viscosity, xsph=0.3, shepard_every=20,
        gradient_correction=True, surface_tension=surface_tension, contact_angle=contact_angle,
        sound_speed=sound_speed, wall_slip="no-slip", tensile_correction=0.2,
        far_field_radius=20 * diameter,
        # the paper's IIF until CSF passes the impact cases: CSF pairs the
        # lamella rim without particle shifting, and with shifting 2 it runs
        # but puts We 760 behind We 483 at t* = 1 (D/dx = 30) and does not
        # recoil on a 90 deg wall (docs/calibration.md §7)
        surface_tension_model="iif_paper",
    )
    phys = _physics(physics, defaults, overrides)
    pts = drop_particles(dim, R, dx)
    masses = _drop_masses(dim, R, len(pts), density)
    rho = np.full(len(pts), density)
    p_ref = 0.0
    if relax:
        t_relax = 20 * R / (phys.sound_speed or sound_speed) if relax_time is None else relax_time
        drop = Scene(dim, dx, pts, fluid_masses=masses, kernel=kernel, smoothing_ratio=smoothing_ratio,
                     rest_density=density, physics=phys, name="drop_relaxation")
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
    half = 4 * diameter if wall_half_width is None else wall_half_width
    layers = wall_layers(smoothing_ratio)
    n_half = int(math.ceil(half / dx))
    hor_lo = [-n_half * dx] * (dim - 1)
    hor_hi = [n_half * dx] * (dim - 1)
    walls = lattice_block(hor_lo + [-layers * dx], hor_hi + [0.0], dx)
    drop_gap = float(pts[:, -1].min() - 0.5 * dx)
    t_imp = (-U + math.sqrt(U * U + 2 * g * drop_gap)) / g if phys.gravity is None or any(phys.gravity) else drop_gap / U
    meta = dict(
        diameter=diameter, radius=R, we=we, speed=U, density=density, viscosity=viscosity,
        surface_tension=surface_tension, contact_angle=contact_angle, resolution=resolution,
        wall_surface=0.0, centre=pts.mean(axis=0), impact_time=t_imp, p_ref=p_ref,
        time_scale=diameter / U, reynolds=density * U * diameter / viscosity if viscosity else math.inf,
    )
    return Scene(dim, dx, pts, fluid_velocities=vel, fluid_densities=rho, fluid_masses=masses,
                 wall_positions=walls, kernel=kernel, smoothing_ratio=smoothing_ratio, rest_density=density,
                 physics=phys, name=f"drop_impact_{dim}d_we{we:g}", meta=meta)


def square_drop(
    dim: int = 2,
    side: float = 2e-3,
    dx: Optional[float] = None,
    surface_tension: float = 0.0728,
    viscosity: float = 0.01,
    density: float = 1000.0,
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
        Particle spacing in m (default side / 20).
    surface_tension : float
        sigma in N/m.
    viscosity : float
        mu in Pa s.
    density : float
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
    _check_positive(side=side, dx=dx, surface_tension=surface_tension, density=density)
    phys = _physics(physics, dict(formulation="riemann", surface_tension=surface_tension, viscosity=viscosity,
                                  gravity=(0.0,) * dim), overrides)
    pts = lattice_block([-0.5 * side] * dim, [0.5 * side] * dim, dx)
    radius = side / math.sqrt(math.pi) if dim == 2 else side * (3 / (4 * math.pi)) ** (1 / 3)
    meta = dict(side=side, radius=radius, centre=np.zeros(dim), sigma=surface_tension,
                laplace=(1 if dim == 2 else 2) * surface_tension / radius,
                capillary_time=math.sqrt(density * radius**3 / surface_tension))
    return Scene(dim, dx, pts, kernel=kernel, smoothing_ratio=smoothing_ratio, rest_density=density,
                 physics=phys, name=f"square_drop_{dim}d", meta=meta)


def oscillating_drop(
    dim: int = 2,
    radius: float = 1e-3,
    dx: Optional[float] = None,
    amplitude: Optional[float] = None,
    surface_tension: float = 0.0728,
    viscosity: float = 0.01,
    density: float = 1000.0,
    physics: Optional[Physics] = None,
    kernel: str = "wendland",
    smoothing_ratio: float = 1.6,
    **overrides: Any,
) -> Scene:
    """A drop given the mode-2 potential flow u = V0 x/R, v = -V0 y/R
    (docs/theory.md §11.3).
    Theory (2D): omega^2 = 6 sigma/(rho R^3), decay rate 4 nu/R^2;
    (3D): omega^2 = 8 sigma/(rho R^3), decay rate 5 nu/R^2.

    Parameters
    ----------
    dim : int
        2 or 3.
    radius : float
        R in m.
    dx : float, optional
        Particle spacing in m (default R / 10).
    amplitude : float, optional
        V0 in m/s (default 0.05 R omega_2).
    surface_tension : float
        sigma in N/m.
    viscosity : float
        mu in Pa s.
    density : float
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
    _check_positive(radius=radius, dx=dx, surface_tension=surface_tension, density=density)
    n = 2
    if dim == 2:
        omega = math.sqrt((n**3 - n) * surface_tension / (density * radius**3))
        decay = 2 * n * (n - 1) * (viscosity / density) / radius**2
    else:
        omega = math.sqrt(n * (n - 1) * (n + 2) * surface_tension / (density * radius**3))
        decay = (n - 1) * (2 * n + 1) * (viscosity / density) / radius**2
    V0 = 0.05 * radius * omega if amplitude is None else amplitude
    scene = static_drop(dim, radius, dx, surface_tension, viscosity, density, physics, kernel, smoothing_ratio,
                        **overrides)
    x = scene.fluid_positions
    vel = np.zeros_like(x)
    vel[:, 0] = V0 * x[:, 0] / radius
    vel[:, 1] = -V0 * x[:, 1] / radius
    scene.fluid_velocities = vel
    scene.name = f"oscillating_drop_{dim}d"
    scene.meta.update(omega=omega, period=2 * math.pi / omega, decay_rate=decay, amplitude=V0)
    return scene


def sessile_drop(
    dim: int = 2,
    radius: float = 1e-3,
    dx: Optional[float] = None,
    contact_angle: float = 90.0,
    surface_tension: float = 0.0728,
    viscosity: float = 0.01,
    density: float = 1000.0,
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
        Particle spacing in m (default R / 10).
    contact_angle : float
        Equilibrium contact angle theta in degrees.
    surface_tension : float
        sigma in N/m.
    viscosity : float
        mu in Pa s.
    density : float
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
    _check_positive(radius=radius, dx=dx, surface_tension=surface_tension, density=density)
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
    # from s_fw alone
    phys = _physics(physics, dict(formulation="riemann", surface_tension=surface_tension, viscosity=viscosity,
                                  contact_angle=contact_angle, gravity=(0.0,) * dim, wall_pressure_floor=0.0,
                                  shifting=2.0),
                    overrides)
    layers = wall_layers(smoothing_ratio)
    wall_half = half + 4 * radius
    n_half = int(math.ceil(wall_half / dx))
    walls = lattice_block([-n_half * dx] * (dim - 1) + [-layers * dx], [n_half * dx] * (dim - 1) + [0.0], dx)
    meta = dict(radius=radius, contact_angle=contact_angle, wall_surface=0.0, sigma=surface_tension,
                capillary_time=math.sqrt(density * radius**3 / surface_tension), cap_radius=Rc)
    return Scene(dim, dx, pts, wall_positions=walls, kernel=kernel, smoothing_ratio=smoothing_ratio,
                 rest_density=density, physics=phys, name=f"sessile_drop_{dim}d", meta=meta)
