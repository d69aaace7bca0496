"""Post-processing: probes, spread factor, drop measures, error metrics.

All functions read a :class:`Simulation` (or plain arrays) and return
numbers in SI units; formulas follow docs/theory.md §10.3 and 11.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence, Tuple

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


def laplace_fit(radii: Sequence[float], pressures: Sequence[float], dim: int) -> Dict[str, float]:
    """Least-squares Laplace law p_in = p_inf + k sigma_num / R (docs/theory.md
    §7.4), k = 1 in 2D and 2 in 3D.

    Parameters
    ----------
    radii : sequence of float
        Drop radii R in m.
    pressures : sequence of float
        Interior pressures in Pa, one per radius.
    dim : int
        2 or 3.

    Returns
    -------
    dict
        ``p_inf`` (Pa, the bulk offset), ``sigma_num`` (N/m, the measured
        surface tension: the slope over k), ``r2`` (coefficient of
        determination) and ``max_residual`` (Pa).
    """
    R = np.asarray(radii, dtype=float)
    p = np.asarray(pressures, dtype=float)
    k = 1.0 if dim == 2 else 2.0
    A = np.stack([np.ones_like(R), k / R], axis=1)
    (p_inf, sigma_num), *_ = np.linalg.lstsq(A, p, rcond=None)
    res = p - A @ np.array([p_inf, sigma_num])
    ss = float(np.sum((p - p.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / ss if ss > 0 else float("nan")
    return dict(p_inf=float(p_inf), sigma_num=float(sigma_num), r2=r2, max_residual=float(np.abs(res).max()))


def hydrostatic_error(sim: Any) -> Dict[str, float]:
    """Accuracy of a still-water tank (docs/theory.md §11.1).

    Parameters
    ----------
    sim : Simulation
        A :func:`dropsph.scenes.hydrostatic_tank` run.

    Returns
    -------
    dict
        ``l2``: relative L2 error of the pressure against rho0 g (H - y) for
        fluid more than 2h below the surface and above the wall; ``noise``:
        std of the error over rho0 g H; ``max_speed`` in m/s; ``below_wall``:
        fluid particles below the wall surface.
    """
    meta = sim.scene.meta
    H, g = meta["depth"], meta["gravity"]
    rho0 = sim.scene.rest_density
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    p = np.asarray(sim.pressures)[fl]
    y = x[:, -1]
    h = sim.smoothing_length
    sel = (y < H - 2 * h) & (y > 2 * h)
    exact = rho0 * g * (H - y[sel])
    err = p[sel] - exact
    return dict(
        l2=float(np.linalg.norm(err) / np.linalg.norm(exact)),
        noise=float(np.std(err) / (rho0 * g * H)),
        max_speed=float(np.max(np.linalg.norm(np.asarray(sim.velocities)[fl], axis=1))),
        below_wall=int(np.sum(y < meta.get("wall_surface", 0.0))),
    )


def front_position(sim: Any) -> float:
    """Dam-break surge front: largest x of the fluid plus dx/2, in m.

    Parameters
    ----------
    sim : Simulation
        A :func:`dropsph.scenes.dam_break` run.
    """
    fl = np.asarray(sim.kinds) == 0
    return float(np.asarray(sim.positions)[fl][:, 0].max() + 0.5 * sim.scene.dx)


def mean_interior_pressure(sim: Any, centre: Optional[Sequence[float]] = None, radius: Optional[float] = None,
                           include_virial: bool = False) -> float:
    """Mean fluid pressure (Pa) within R/2 of the drop centre (docs/theory.md §7.4).

    Parameters
    ----------
    sim : Simulation
        A drop scene.
    centre : sequence of float, optional
        Centre in m (default: the fluid's centre of mass).
    radius : float, optional
        Drop radius R in m (default ``meta["radius"]``).
    include_virial : bool
        Add the pairwise surface-tension model's virial pressure
        (``sim.virial_pressures``, when present): such a force carries part
        of the stress itself, so Laplace's law holds for p_EOS + p_vir.
    """
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    p = np.asarray(sim.pressures)[fl]
    if include_virial and sim.virial_pressures is not None:
        p = p + np.asarray(sim.virial_pressures)
    c = x.mean(axis=0) if centre is None else np.asarray(centre, dtype=float)
    R = sim.scene.meta["radius"] if radius is None else radius
    sel = np.linalg.norm(x - c, axis=1) < 0.5 * R
    return float(p[sel].mean())


def mode2_deformation(sim: Any) -> float:
    """Mode-2 deformation q = <x^2> - <y^2> of the fluid about its centroid
    (mass-weighted), in m^2 (docs/theory.md §11.3).

    q is proportional to the mode-2 amplitude of a drop and, unlike the
    extents, does not jump by whole particle spacings as surface particles
    move, so it can be fitted by :func:`fit_damped_cosine`.

    Parameters
    ----------
    sim : Simulation
        A drop scene (2D or 3D; the x-y plane is used).
    """
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    m = np.asarray(sim.masses)[fl]
    d = x - (m[:, None] * x).sum(axis=0) / m.sum()
    return float((m * (d[:, 0] ** 2 - d[:, 1] ** 2)).sum() / m.sum())


def mode2_series(sim: Any, periods: float, samples_per_period: int = 40) -> Tuple[np.ndarray, np.ndarray]:
    """Step an oscillating drop and sample its mode-2 deformation.

    Parameters
    ----------
    sim : Simulation
        A drop whose ``scene.meta["period"]`` is the theoretical period T
        (``scenes.oscillating_drop``).
    periods : float
        How many periods T to run.
    samples_per_period : int
        Samples per period, taken at k T / samples_per_period.

    Returns
    -------
    (t, q) : arrays of float
        Times in s (the first sample is the starting state) and
        :func:`mode2_deformation` at each.
    """
    T = sim.scene.meta["period"]
    ts, qs = [sim.time], [mode2_deformation(sim)]
    for k in range(1, int(periods * samples_per_period) + 1):
        sim.run(k * T / samples_per_period)
        ts.append(sim.time)
        qs.append(mode2_deformation(sim))
    return np.array(ts), np.array(qs)


def fit_damped_cosine(t: Sequence[float], q: Sequence[float], omega0: float, gamma0: float,
                      iterations: int = 200) -> Tuple[float, float, float, float, float, float]:
    """Least-squares fit q = A exp(-g t) cos(w t + phi) + c (Levenberg-Marquardt).

    The fit starts from the theory's angular frequency and decay rate, with
    A, phi and c from the linear least-squares problem at those values, so
    it converges to the oscillation near the theory rather than to a
    harmonic of the sampling.

    Parameters
    ----------
    t : sequence of float
        Sample times in s.
    q : sequence of float
        Signal, e.g. :func:`mode2_deformation`.
    omega0 : float
        Starting angular frequency in rad/s.
    gamma0 : float
        Starting amplitude decay rate in 1/s.
    iterations : int
        Maximum Levenberg-Marquardt iterations.

    Returns
    -------
    tuple of float
        ``(w, g, A, phi, c, rms)``: fitted angular frequency (rad/s), decay
        rate (1/s), amplitude, phase, offset and the rms residual (units of
        q). An rms residual comparable to ``|A|`` means the signal is not a
        damped oscillation and ``w`` is not a period.
    """
    t = np.asarray(t, float)
    q = np.asarray(q, float)
    # linear start for A, phi, c at the theory's omega and gamma
    e = np.exp(-gamma0 * t)
    M = np.stack([e * np.cos(omega0 * t), -e * np.sin(omega0 * t), np.ones_like(t)], axis=1)
    (a, b, c), *_ = np.linalg.lstsq(M, q, rcond=None)
    p = np.array([math.hypot(a, b), gamma0, omega0, math.atan2(b, a), c])

    def model(p: np.ndarray) -> np.ndarray:
        A, g, w, phi, c = p
        return A * np.exp(-g * t) * np.cos(w * t + phi) + c

    lam = 1e-3
    r = q - model(p)
    for _ in range(iterations):
        A, g, w, phi, c = p
        ex = np.exp(-g * t)
        co, si = np.cos(w * t + phi), np.sin(w * t + phi)
        J = np.stack([ex * co, -t * A * ex * co, -t * A * ex * si, -A * ex * si, np.ones_like(t)], axis=1)
        H = J.T @ J
        step = np.linalg.solve(H + lam * np.diag(np.diag(H)), J.T @ r)
        p_new = p + step
        r_new = q - model(p_new)
        if r_new @ r_new < r @ r:
            p, r, lam = p_new, r_new, lam * 0.3
            if np.linalg.norm(step[1:3] / np.array([max(abs(p[1]), 1.0), p[2]])) < 1e-10:
                break
        else:
            lam *= 10
    A, g, w, phi, c = p
    return float(w), float(g), float(A), float(phi), float(c), float(np.sqrt(np.mean(r**2)))


def extents(sim: Any) -> np.ndarray:
    """Fluid extent (max - min + dx) along each axis, in m.

    Parameters
    ----------
    sim : Simulation
        Any simulation.
    """
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    return x.max(axis=0) - x.min(axis=0) + sim.scene.dx


def profile_table(sim: Any) -> str:
    """Per-pass profile as a Markdown table: pass, calls, seconds, share.

    Parameters
    ----------
    sim : Simulation
        The simulation whose :meth:`Simulation.timings` are shown.
    """
    t = sim.timings()
    total = sum(s for s, _ in t.values()) or 1.0
    rows = ["| pass | calls | seconds | share |", "|---|---:|---:|---:|"]
    for name, (s, c) in sorted(t.items(), key=lambda kv: -kv[1][0]):
        rows.append(f"| {name} | {c} | {s:.3f} | {100 * s / total:.1f}% |")
    return "\n".join(rows)
