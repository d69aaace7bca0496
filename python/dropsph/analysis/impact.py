"""Drop-impact measures (docs/theory.md §10.3-10.4): the spread factor,
Rioboo's law, the dimensionless groups, the beta_max correlations and the
connected fluid clusters.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence

import numpy as np

def fluid_clusters(positions: np.ndarray, link: float) -> np.ndarray:
    """Connected components of the particles, two particles being linked
    when they are closer than ``link`` (e.g. the kernel support 2h).

    Parameters
    ----------
    positions : array (N, dim)
        Particle positions in m.
    link : float
        Linking distance in m.

    Returns
    -------
    array of int (N,)
        Cluster label of each particle, 0 for the largest cluster, 1 for
        the next, and so on (ties broken by the lowest particle index).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    x = np.asarray(positions, dtype=float)
    n = len(x)
    if n == 0:
        return np.zeros(0, dtype=int)
    if not (link > 0 and np.isfinite(link)):
        raise ValueError(f"link: must be a positive distance in m, got {link}")
    # query_pairs keeps distances <= r; the link is strict
    pairs = cKDTree(x).query_pairs(link * (1 - 1e-12), output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, roots = connected_components(graph, directed=False)
    uniq, first, counts = np.unique(roots, return_index=True, return_counts=True)
    order = np.lexsort((first, -counts))
    rank = np.empty(len(uniq), dtype=int)
    rank[order] = np.arange(len(uniq))
    return rank[np.searchsorted(uniq, roots)]


def spread_factor(sim: Any = None, *, positions: Optional[np.ndarray] = None, dx: Optional[float] = None,
                  diameter: Optional[float] = None, wall_surface: Optional[float] = None, band: float = 1.5,
                  max_gap: float = 2.0, centre: float = 0.0) -> float:
    """Spread factor D* = D_c / D of docs/theory.md §10.3.

    The contact set S is the fluid within ``band`` dx above the wall surface
    (y_i - y_s < band dx). 2D: S is sorted by x and, starting from the
    particle nearest x = ``centre``, extended left and right while
    consecutive gaps are at most ``max_gap`` dx, so detached droplets are
    excluded; D_c = x_right - x_left + dx. 3D: the same walk on the
    horizontal distance r from the impact axis, outwards from the particle
    nearest the axis; D_c = 2 r_max + dx. Returns 0 for an empty band.

    Parameters
    ----------
    sim : Simulation, optional
        Reads the fluid positions, dx, the diameter and the wall surface
        from the scene (``meta["diameter"]``, ``meta["wall_surface"]``).
    positions : array (N, dim), optional
        Fluid positions (instead of ``sim``); the last axis points up.
    dx, diameter : float, optional
        Particle spacing and drop diameter in m (required without ``sim``).
    wall_surface : float, optional
        Height y_s of the wall surface (default the scene's, or 0).
    band, max_gap : float
        Contact band height and largest contiguous gap, in dx.
    centre : float
        Horizontal position of the impact axis (x in 2D; in 3D x = y = centre).
    """
    if sim is not None:
        fl = np.asarray(sim.kinds) == 0
        positions = np.asarray(sim.positions)[fl] if positions is None else positions
        dx = sim.scene.dx if dx is None else dx
        meta = sim.scene.meta
        diameter = meta.get("diameter") if diameter is None else diameter
        if wall_surface is None:
            wall_surface = meta.get("wall_surface", 0.0)
    if wall_surface is None:
        wall_surface = 0.0
    if positions is None or dx is None or diameter is None:
        raise ValueError("spread_factor needs a simulation, or positions, dx and diameter")
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 2 or positions.shape[1] not in (2, 3):
        raise ValueError(f"positions: must have shape (N, 2) or (N, 3), got {positions.shape}")
    y = positions[:, -1]
    sel = positions[y - wall_surface < band * dx]
    if len(sel) == 0:
        return 0.0
    if positions.shape[1] == 2:
        xs = np.sort(sel[:, 0])
        i0 = int(np.argmin(np.abs(xs - centre)))
        gaps = np.diff(xs) > max_gap * dx * (1 + 1e-9)  # gaps[i]: break between xs[i] and xs[i + 1]
        left_breaks = np.flatnonzero(gaps[:i0])
        lo = int(left_breaks[-1]) + 1 if len(left_breaks) else 0
        right_breaks = np.flatnonzero(gaps[i0:])
        hi = i0 + int(right_breaks[0]) if len(right_breaks) else len(xs) - 1
        return float((xs[hi] - xs[lo] + dx) / diameter)
    r = np.sort(np.linalg.norm(sel[:, :2] - centre, axis=1))
    breaks = np.flatnonzero(np.diff(r) > max_gap * dx * (1 + 1e-9))
    hi = int(breaks[0]) if len(breaks) else len(r) - 1
    return float((2 * r[hi] + dx) / diameter)


#: t* window of the Rioboo comparison (docs/theory.md §10.4 acceptance).
RIOBOO_WINDOW = (0.05, 0.3)


def rioboo(t_star: np.ndarray) -> np.ndarray:
    """Rioboo et al. 2002 kinematic spreading law D* = 2.8 t*^0.5.

    Parameters
    ----------
    t_star : array_like
        Dimensionless time from contact, (t - t_imp) U / D.

    Returns
    -------
    numpy.ndarray
        D*.
    """
    return 2.8 * np.sqrt(np.asarray(t_star, dtype=float))


def rioboo_deviation(t_star: np.ndarray, d_star: np.ndarray,
                     window: Sequence[float] = RIOBOO_WINDOW) -> Dict[str, float]:
    """Relative deviation D*/(2.8 sqrt(t*)) - 1 over ``window`` of t*
    (docs/theory.md §10.4 acceptance: ``|.|`` <= 15% on [0.05, 0.3]).

    Parameters
    ----------
    t_star, d_star : array_like
        The spread-factor time series (dimensionless).
    window : (float, float)
        The t* interval compared.

    Returns
    -------
    dict
        ``max_abs``, ``mean`` (signed), ``rms`` and the number of samples
        ``n``; NaNs when no sample lies in the window.
    """
    t = np.asarray(t_star, dtype=float)
    d = np.asarray(d_star, dtype=float)
    sel = (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12) & np.isfinite(d) & (t > 0)
    if not np.any(sel):
        return dict(max_abs=math.nan, mean=math.nan, rms=math.nan, n=0)
    rel = d[sel] / rioboo(t[sel]) - 1.0
    return dict(max_abs=float(np.max(np.abs(rel))), mean=float(np.mean(rel)),
                rms=float(np.sqrt(np.mean(rel**2))), n=int(sel.sum()))


def weber_numbers(we: float, oh: float = 0.001808) -> Dict[str, float]:
    """Re = sqrt(We)/Oh for the paper's water drop (docs/theory.md §10.1).

    Parameters
    ----------
    we : float
        Weber number rho U^2 D / sigma.
    oh : float
        Ohnesorge number mu / sqrt(sigma rho D) (the paper's 0.001808).

    Returns
    -------
    dict
        ``we`` and ``re``.
    """
    return dict(we=float(we), re=math.sqrt(we) / oh)


def beta_max_correlations(we: float, re: Optional[float] = None, contact_angle: float = 90.0) -> Dict[str, float]:
    """3D maximum-spread correlations of docs/theory.md §10.1, for reference only
    (the paper's case is 2D planar):

    - Clanet et al. 2004: 0.9 We^(1/4);
    - Laan et al. 2014: Re^(1/5) P^(1/2) / (1.24 + P^(1/2)), P = We Re^(-2/5);
    - Pasandideh-Fard et al. 1996: sqrt((We + 12) / (3 (1 - cos theta) + 4 We / sqrt(Re))).

    Parameters
    ----------
    we : float
        Weber number.
    re : float, optional
        Reynolds number; defaults to sqrt(We)/Oh with the paper's
        Oh = 0.001808.
    contact_angle : float
        Equilibrium contact angle theta in degrees (Pasandideh-Fard only).

    Returns
    -------
    dict
        ``clanet``, ``laan``, ``pasandideh_fard`` (dimensionless beta_max).
    """
    re = weber_numbers(we)["re"] if re is None else float(re)
    p = we * re ** (-0.4)
    th = math.radians(contact_angle)
    return dict(
        clanet=0.9 * we**0.25,
        laan=re**0.2 * math.sqrt(p) / (1.24 + math.sqrt(p)),
        pasandideh_fard=math.sqrt((we + 12) / (3 * (1 - math.cos(th)) + 4 * we / math.sqrt(re))),
    )
