"""Contact-angle diagnostics for sessile drops (docs/theory.md §11.6).

The measured angle comes from a circle (2D) or sphere (3D) fitted to the
free-surface particles that lie more than ``2h`` above the wall surface
``y_s``; then ``cos(theta) = -(y_c - y_s) / R_c``.

Free-surface particles are found as the *outermost particle in each
direction* seen from the drop centroid: the directions are split into
equal-angle sectors (2D) or nearly equal solid-angle cells around a
Fibonacci sphere (3D), each about ``sector`` particle spacings wide at the
drop's mean radius, and the particle farthest from the centroid in each
sector is kept. A sessile cap (any angle) is a convex set, so every
direction meets the free surface exactly once and this picks one surface
particle per sector without any threshold on neighbour counts. A neighbour
count test (``method="neighbours"``) is also provided; it flags particles
whose fluid neighbour count within 2h is below ``fraction`` of the
interior median. It is more sensitive to the particle arrangement (lattice
rows at the surface) and also flags splash particles, so the sector method
is the default.

The fit runs through particle centres, which sit about half a spacing
inside the fluid boundary (the wall surface is likewise half a spacing
above the top wall layer), so ``dx/2`` is added to the fitted radius
(``surface_offset``) before the angle is formed. The circle fit is the
algebraic (Kasa) least-squares fit refined by Gauss-Newton iterations on the
geometric distances.

Functions
---------
* :func:`fit_contact_angle` ``(sim)``: theta in degrees.
* :func:`contact_angle_details` ``(sim)``: a dict with the fit, the
  cap-geometry check and the particles used.
* :func:`free_surface_particles` ``(...)``: indices of the fluid surface
  particles.
* :func:`fit_circle` ``(points)``: (centre, radius, rms residual).
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import numpy as np


def _fluid_positions(sim: Any) -> np.ndarray:
    fl = np.asarray(sim.kinds) == 0
    return np.array(np.asarray(sim.positions)[fl], dtype=float)


def _directions(dim: int, n: int) -> np.ndarray:
    """n unit vectors spread evenly over the circle (2D) or sphere (3D)."""
    if dim == 2:
        a = 2 * math.pi * (np.arange(n) + 0.5) / n
        return np.stack([np.cos(a), np.sin(a)], axis=1)
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    th = math.pi * (1 + 5**0.5) * i
    return np.stack([np.sin(phi) * np.cos(th), np.sin(phi) * np.sin(th), np.cos(phi)], axis=1)


def free_surface_particles(
    positions: np.ndarray,
    dx: float,
    method: str = "sectors",
    sector: float = 1.5,
    smoothing_length: Optional[float] = None,
    fraction: float = 0.7,
) -> np.ndarray:
    """Indices of the free-surface particles of one convex drop.

    Parameters
    ----------
    positions : array (N, dim)
        Fluid positions in m.
    dx : float
        Particle spacing in m.
    method : {"sectors", "neighbours"}
        ``"sectors"``: the outermost particle in each direction sector around
        the centroid (default, see the module notes). ``"neighbours"``: fluid
        neighbour count within 2h below ``fraction`` of the median.
    sector : float
        Sector width in particle spacings where the surface is closest to
        the centroid (wider elsewhere).
    smoothing_length : float, optional
        h for the neighbour method (default 1.3 dx).
    fraction : float
        Neighbour-count threshold of the neighbour method.
    """
    x = np.asarray(positions, dtype=float)
    n, dim = x.shape
    if n == 0:
        return np.zeros(0, dtype=int)
    if method == "neighbours":
        h = 1.3 * dx if smoothing_length is None else smoothing_length
        counts = np.empty(n, dtype=int)
        for a in range(0, n, 512):  # brute force in blocks (drops are small)
            d2 = ((x[a:a + 512, None, :] - x[None, :, :]) ** 2).sum(axis=2)
            counts[a:a + 512] = (d2 < (2 * h) ** 2).sum(axis=1)
        return np.flatnonzero(counts < fraction * np.median(counts))
    if method != "sectors":
        raise ValueError(f"method: must be 'sectors' or 'neighbours', got {method!r}")
    c = x.mean(axis=0)
    d = x - c
    r = np.linalg.norm(d, axis=1)
    u = d / np.maximum(r, 1e-300)[:, None]

    def outermost(n_sec: int) -> np.ndarray:
        if dim == 2:
            ang = np.arctan2(d[:, 1], d[:, 0])
            sec = np.floor((ang + math.pi) / (2 * math.pi) * n_sec).astype(int) % n_sec
        else:
            sec = np.argmax(u @ _directions(3, n_sec).T, axis=1)
        order = np.lexsort((-r, sec))  # by sector, farthest first
        s_sorted = sec[order]
        first = np.ones(len(order), dtype=bool)
        first[1:] = s_sorted[1:] != s_sorted[:-1]
        return np.sort(order[first])

    # coarse pass: the smallest distance from the centroid to the surface;
    # the fine sectors are ``sector`` spacings wide there (wider farther out),
    # so no fine sector can miss the surface layer and return a particle below it
    coarse = outermost(24 if dim == 2 else 60)
    r_ref = max(float(r[coarse].min()), dx)
    if dim == 2:
        n_sec = max(8, int(2 * math.pi * r_ref / (sector * dx)))
    else:
        n_sec = max(20, int(4 * math.pi * r_ref**2 / (sector * dx) ** 2))
    return outermost(n_sec)


def fit_circle(points: np.ndarray, iterations: int = 20) -> Tuple[np.ndarray, float, float]:
    """Least-squares circle (2D) or sphere (3D) through ``points``.

    Algebraic (Kasa) fit, then Gauss-Newton on the geometric residuals
    ``|x - c| - R``.

    Parameters
    ----------
    points : array (N, dim)
        Points in m.
    iterations : int
        Gauss-Newton iterations.

    Returns
    -------
    (numpy.ndarray, float, float)
        Centre (m), radius (m) and rms residual (m).
    """
    p = np.asarray(points, dtype=float)
    m, dim = p.shape
    if m < dim + 1:
        raise ValueError(f"fit_circle: needs at least {dim + 1} points, got {m}")
    A = np.hstack([2 * p, np.ones((m, 1))])
    b = (p * p).sum(axis=1)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    c = sol[:dim]
    R = math.sqrt(max(sol[dim] + c @ c, 0.0))
    for _ in range(iterations):
        d = p - c
        r = np.linalg.norm(d, axis=1)
        res = r - R
        J = np.hstack([-d / np.maximum(r, 1e-300)[:, None], -np.ones((m, 1))])
        step, *_ = np.linalg.lstsq(J, -res, rcond=None)
        c = c + step[:dim]
        R = R + step[dim]
        if np.linalg.norm(step) < 1e-12 * max(R, 1e-300):
            break
    res = np.linalg.norm(p - c, axis=1) - R
    return c, float(R), float(np.sqrt(np.mean(res**2)))


def contact_angle_details(
    sim: Any = None,
    positions: Optional[np.ndarray] = None,
    dx: Optional[float] = None,
    smoothing_length: Optional[float] = None,
    wall_surface: Optional[float] = None,
    clearance: float = 2.0,
    surface_offset: float = 0.5,
    method: str = "sectors",
    sector: float = 1.5,
) -> Dict[str, Any]:
    """Contact-angle fit of a sessile drop with all intermediate results.

    Parameters
    ----------
    sim : Simulation, optional
        Source of positions, dx, h and the wall surface (``scene.meta
        ["wall_surface"]``, default 0). Or give ``positions`` (fluid only),
        ``dx``, ``smoothing_length`` and ``wall_surface``.
    clearance : float
        Only surface particles more than ``clearance * h`` above the wall
        surface enter the fit (docs/theory.md §11.6: 2h).
    surface_offset : float
        Added to the fitted radius, in dx (particle centre to boundary).
    method, sector : see :func:`free_surface_particles`.

    Returns
    -------
    dict with ``theta`` (degrees, circle fit), ``theta_cap`` (degrees, the
    check tan(theta/2) = 2H/B), ``centre`` and ``radius`` of the fitted
    boundary circle, ``rms`` (fit residual in m), ``n_points``, ``surface``
    (indices into the fluid particles of the points fitted), ``height`` (cap
    height H: top particle + dx/2 above y_s) and ``base`` (contact width B:
    extent of the lowest fluid layer + dx).
    """
    if sim is not None:
        positions = _fluid_positions(sim)
        dx = sim.scene.dx if dx is None else dx
        smoothing_length = sim.smoothing_length if smoothing_length is None else smoothing_length
        if wall_surface is None:
            wall_surface = float(sim.scene.meta.get("wall_surface", 0.0))
    if positions is None or dx is None:
        raise ValueError("contact_angle_details needs a simulation, or positions and dx")
    x = np.asarray(positions, dtype=float)
    dim = x.shape[1]
    h = 1.3 * dx if smoothing_length is None else smoothing_length
    ys = 0.0 if wall_surface is None else float(wall_surface)
    surf = free_surface_particles(x, dx, method=method, sector=sector, smoothing_length=h)
    up = x[surf, -1] - ys > clearance * h
    pts = x[surf[up]]
    c, Rc, rms = fit_circle(pts)
    Rb = Rc + surface_offset * dx
    cos_t = float(np.clip(-(c[-1] - ys) / Rb, -1.0, 1.0))
    theta = math.degrees(math.acos(cos_t))
    # cap-geometry check: H = top of the fluid, B = width of the lowest layer
    height = float(x[:, -1].max() + 0.5 * dx - ys)
    low = x[x[:, -1] - ys < dx]
    if len(low):
        if dim == 2:
            base = float(low[:, 0].max() - low[:, 0].min() + dx)
        else:
            cen = low[:, :-1].mean(axis=0)
            base = float(2 * (np.linalg.norm(low[:, :-1] - cen, axis=1).max() + 0.5 * dx))
        theta_cap = math.degrees(2 * math.atan2(2 * height, base))
    else:
        base, theta_cap = 0.0, float("nan")
    return dict(theta=theta, theta_cap=theta_cap, centre=c, radius=Rb, rms=rms, n_points=int(len(pts)),
                surface=surf[up], height=height, base=base)


def fit_contact_angle(sim: Any = None, **kwargs: Any) -> float:
    """Equilibrium contact angle (degrees) of a sessile drop: circle fit to the
    free-surface particles more than 2h above the wall, cos(theta) =
    -(y_c - y_s)/R_c (docs/theory.md §11.6).

    Parameters
    ----------
    sim : Simulation, optional
        A :func:`dropsph.scenes.sessile_drop` run.
    **kwargs
        As :func:`contact_angle_details`.

    Returns
    -------
    float
        theta in degrees.
    """
    return float(contact_angle_details(sim, **kwargs)["theta"])
