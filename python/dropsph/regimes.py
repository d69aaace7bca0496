"""What an impact did: maximum spread, recoil, rebound, splash and the
energy budget, measured from particle states and time series.

Every detector here is a pure function of arrays, so each is tested on
synthetic inputs with a known answer; :mod:`dropsph.impact_map` applies
them to a running impact. The regime of an impact follows from them:

- ``splash``: fluid fragments detached beyond 1.2 beta_max D/2 before t* = 3;
- ``rebound``: the main liquid leaves the wall;
- ``recoil``: D* falls below :data:`RECOIL_THRESHOLD` beta_max after the
  maximum spread;
- ``deposition``: none of these.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

#: D* below this share of beta_max after the maximum counts as recoil.
RECOIL_THRESHOLD = 0.85
#: Fragments farther than this many beta_max D/2 from the axis are splash.
SPLASH_RADIUS = 1.2
#: Splash is counted up to this t*.
SPLASH_T_STAR = 3.0
#: Smallest fragment counted as splash: a particle or two shed from the rim
#: resolve no droplet.
SPLASH_MIN_PARTICLES = 3
#: Clusters holding at least this share of the fluid are the main liquid.
MAIN_SHARE = 0.1


def main_liquid(labels: np.ndarray, share: float = MAIN_SHARE) -> np.ndarray:
    """Mask of the particles in clusters holding at least ``share`` of all
    particles: the drop, without satellites and particles left on the wall.

    Parameters
    ----------
    labels : array of int (N,)
        Cluster labels (:func:`dropsph.analysis.fluid_clusters`).
    share : float
        Smallest share of the particles a main cluster holds.
    """
    labels = np.asarray(labels)
    if labels.size == 0:
        return np.zeros(0, dtype=bool)
    counts = np.bincount(labels)
    return (counts >= share * labels.size)[labels]


def max_spread(t_star: Sequence[float], spread: Sequence[float], before: float = math.inf) -> Tuple[float, float]:
    """beta_max = max D* before t* = ``before``, and the t* at which it is
    first reached.

    Parameters
    ----------
    t_star, spread : sequence of float
        Sample times t* and the spread factor D* at each.
    before : float
        Only samples before this t* count: the contact time of a drop that
        rebounds, so that its spreading when it lands again does not.

    Returns
    -------
    (float, float)
        beta_max and its t* (NaN for an empty series).
    """
    t, d = np.asarray(t_star, float), np.asarray(spread, float)
    keep = t < before
    t, d = t[keep], d[keep]
    if d.size == 0 or not np.isfinite(d).any():
        return math.nan, math.nan
    k = int(np.nanargmax(d))
    return float(d[k]), float(t[k])


def recoil_ratio(t_star: Sequence[float], spread: Sequence[float], at: float = 10.0) -> float:
    """D*(t* = ``at``) / beta_max, interpolated; NaN if the series ends
    before ``at``. A drop that leaves the wall has D* = 0.

    Parameters
    ----------
    t_star, spread : sequence of float
        Sample times t* and D* at each.
    at : float
        t* of the ratio.
    """
    t, d = np.asarray(t_star, float), np.asarray(spread, float)
    beta, _ = max_spread(t, d)
    if not (t.size and t[-1] >= at - 1e-9) or not beta > 0:
        return math.nan
    return float(np.interp(at, t, d) / beta)


def recoils(t_star: Sequence[float], spread: Sequence[float], threshold: float = RECOIL_THRESHOLD,
            before: float = 10.0) -> bool:
    """Whether D* falls below ``threshold`` beta_max after the maximum and
    before t* = ``before``.

    Parameters
    ----------
    t_star, spread : sequence of float
        Sample times t* and D* at each.
    threshold : float
        Share of beta_max.
    before : float
        Latest t* considered.
    """
    t, d = np.asarray(t_star, float), np.asarray(spread, float)
    beta, t_max = max_spread(t, d)
    if not beta > 0:
        return False
    later = (t > t_max) & (t < before)
    return bool(later.any() and np.nanmin(d[later]) < threshold * beta)


def contact_time(t_star: Sequence[float], lowest: Sequence[float], lift: float) -> float:
    """t* at which the main liquid first leaves the wall: its lowest height
    above the wall surface exceeds ``lift`` after having been below it.
    NaN if it never leaves.

    Parameters
    ----------
    t_star : sequence
        Sample times in t* (from contact).
    lowest : sequence
        Lowest main-liquid height above the wall surface at each sample (m).
    lift : float
        Height beyond which no particle feels the wall (m), e.g. 2h - dx/2
        for a wall whose first row sits dx/2 below its surface.
    """
    t, z = np.asarray(t_star, float), np.asarray(lowest, float)
    touched = np.cumsum(z <= lift) > 0
    off = np.flatnonzero(touched & (z > lift))
    return float(t[off[0]]) if off.size else math.nan


def fragment_distances(positions: np.ndarray, labels: np.ndarray, centre: Optional[Sequence[float]] = None,
                       min_particles: int = 1) -> np.ndarray:
    """Horizontal distance from the impact axis of the centroid of every
    cluster other than the largest with at least ``min_particles``
    particles (m), in label order.

    Parameters
    ----------
    positions : array (N, dim)
        Fluid positions in m; the last axis points up.
    labels : array (N,)
        Cluster labels from :func:`dropsph.analysis.fluid_clusters` (0 = the drop).
    centre : sequence, optional
        Horizontal position of the axis (default the origin).
    """
    x = np.asarray(positions, float)
    labels = np.asarray(labels)
    if labels.size == 0:
        return np.zeros(0)
    hor = x[:, :-1] - (np.zeros(x.shape[1] - 1) if centre is None else np.asarray(centre, float))
    k = labels.max() + 1
    counts = np.bincount(labels, minlength=k)
    sums = np.stack([np.bincount(labels, weights=hor[:, a], minlength=k) for a in range(hor.shape[1])], axis=1)
    dist = np.linalg.norm(sums / counts[:, None], axis=1)
    return dist[1:][counts[1:] >= min_particles]


def splash_fragments(distances: Sequence[float], radius: float) -> int:
    """Number of fragments beyond ``radius``.

    Parameters
    ----------
    distances : sequence of float
        Fragment distances from the axis in m (:func:`fragment_distances`).
    radius : float
        Splash radius in m, e.g. SPLASH_RADIUS beta_max D/2.
    """
    return int(np.count_nonzero(np.asarray(distances, float) > radius))


def interface_areas(fluid: np.ndarray, wall: np.ndarray, dx: float, h: float, wall_surface: float = 0.0,
                    band: float = 1.0, fraction: float = 0.75) -> Tuple[float, float]:
    """Liquid-vapour and solid-liquid interface measures (m^2, or m in 2D).

    A fluid particle is on the free surface when it has fewer than
    ``fraction`` of a bulk particle's neighbours within 2h, counting both
    fluid and wall particles (so the wetted underside of a film is not
    free surface, while its top is); each carries dx^(dim-1) of area. The
    solid-liquid measure is that of the fluid in the contact band (within
    ``band`` dx of the wall surface): its particle count times dx^(dim-1).

    Parameters
    ----------
    fluid : array (N, dim)
        Fluid positions in m; the last axis points up.
    wall : array (M, dim) or None
        Wall positions in m (those within 2h of the fluid suffice).
    dx, h : float
        Particle spacing and smoothing length in m.
    wall_surface : float
        Height of the wall surface in m.
    band : float
        Contact band height in dx.
    fraction : float
        Neighbour share below which a particle is on the free surface.

    Returns
    -------
    (float, float)
        A_lv and A_sl in m^2 (m in 2D).
    """
    from scipy.spatial import cKDTree

    fluid = np.asarray(fluid, float)
    if fluid.size == 0:
        return 0.0, 0.0
    dim = fluid.shape[1]
    pts = fluid if wall is None or len(wall) == 0 else np.vstack([fluid, np.asarray(wall, float)])
    count = cKDTree(pts).query_ball_point(fluid, 2 * h, return_length=True)
    lattice = np.arange(-3, 4) * dx
    grid = np.stack(np.meshgrid(*[lattice] * dim, indexing="ij"), -1).reshape(-1, dim)
    bulk = int(np.count_nonzero(np.linalg.norm(grid, axis=1) < 2 * h))
    cell = dx ** (dim - 1)
    a_lv = float(np.count_nonzero(count < fraction * bulk)) * cell
    a_sl = float(np.count_nonzero(fluid[:, -1] - wall_surface < band * dx)) * cell
    return a_lv, a_sl


def energy_budget(kinetic0: float, kinetic: float, surface0: float, surface: float,
                  potential0: float = 0.0, potential: float = 0.0) -> Dict[str, float]:
    """The impact energy's shares at one instant: kinetic, surface (its gain
    since contact) and dissipated (what remains), with the gravitational
    work shown apart. All energies in J (J/m in 2D); shares of ``kinetic0``.

    Parameters
    ----------
    kinetic0, kinetic : float
        Kinetic energy at contact and now.
    surface0, surface : float
        Surface energy (:func:`surface_energy`) at contact and now.
    potential0, potential : float
        Gravitational potential energy at contact and now.

    Returns
    -------
    dict
        ``kinetic``, ``surface``, ``gravity`` and ``dissipated`` shares.
    """
    if not kinetic0 > 0:
        return dict(kinetic=math.nan, surface=math.nan, gravity=math.nan, dissipated=math.nan)
    k = kinetic / kinetic0
    s = (surface - surface0) / kinetic0
    g = (potential0 - potential) / kinetic0  # released by the fall
    return dict(kinetic=k, surface=s, gravity=g, dissipated=1.0 + g - k - s)


def surface_energy(a_lv: float, a_sl: float, sigma: float, contact_angle: float) -> float:
    """sigma A_lv - sigma cos(theta) A_sl: the surface energy relative to a
    dry wall (Young: sigma_sl - sigma_sv = -sigma cos theta).

    Parameters
    ----------
    a_lv, a_sl : float
        Liquid-vapour and solid-liquid areas in m^2 (m in 2D).
    sigma : float
        Surface tension in N/m.
    contact_angle : float
        Equilibrium contact angle in degrees.
    """
    return sigma * (a_lv - math.cos(math.radians(contact_angle)) * a_sl)


def regime(splashes: int, contact: float, recoiled: bool) -> str:
    """``splash``, ``rebound``, ``recoil`` or ``deposition`` (module notes).

    Parameters
    ----------
    splashes : int
        Splash fragments (:func:`splash_fragments`).
    contact : float
        Contact time in t*, NaN if the drop stays on the wall.
    recoiled : bool
        :func:`recoils` of the spread series.
    """
    if splashes > 0:
        return "splash"
    if math.isfinite(contact):
        return "rebound"
    return "recoil" if recoiled else "deposition"


def mundo_k(we: float, re: float) -> float:
    """Mundo et al. 1995 splash parameter K = We^(1/2) Re^(1/4); splash
    above about 57.7 on a dry smooth wall, in air.

    Parameters
    ----------
    we, re : float
        Weber and Reynolds numbers.
    """
    return math.sqrt(we) * re**0.25


#: Mundo et al. 1995 splash threshold of K.
MUNDO_THRESHOLD = 57.7


def richard_contact_time(density: float, radius: float, sigma: float) -> float:
    """Richard, Clanet & Quere 2002: contact time of a drop bouncing on a
    superhydrophobic wall, 2.6 sqrt(rho R^3 / sigma) in s, independent of
    the impact speed (3D).

    Parameters
    ----------
    density, radius, sigma : float
        rho (kg/m^3), drop radius R (m), surface tension (N/m).
    """
    return 2.6 * math.sqrt(density * radius**3 / sigma)
