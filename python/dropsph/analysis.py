"""Post-processing: probes, spread factor, drop measures, error metrics.

All functions read a :class:`Simulation` (or plain arrays) and return
numbers in SI units; formulas follow PHYSICS.md sections 10.3 and 11.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence

import numpy as np

# Kernel normalisations alpha_D * h^D (PHYSICS.md 2).
_ALPHA = {("cubic", 2): 10 / (7 * math.pi), ("cubic", 3): 1 / math.pi,
          ("wendland", 2): 7 / (4 * math.pi), ("wendland", 3): 21 / (16 * math.pi)}


def kernel_w(r: np.ndarray, h: float, dim: int, kernel: str = "cubic") -> np.ndarray:
    """W(r) of the scene's kernel (support 2h)."""
    q = np.asarray(r, dtype=float) / h
    a = _ALPHA[(kernel, dim)] / h**dim
    if kernel == "cubic":
        w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    else:
        w = np.where(q < 2, (1 - 0.5 * q) ** 4 * (2 * q + 1), 0.0)
    return a * w


def interpolate(sim: Any, point: Sequence[float], quantity: str = "pressure", particles: str = "fluid",
                min_support: float = 0.25) -> float:
    """Shepard interpolation sum p_j V_j W / sum V_j W at ``point`` over the chosen
    particles (PHYSICS.md 10.3). NaN when the fluid Shepard sum sum V_j W is below
    ``min_support`` (no fluid there); for ``particles="wall"`` NaN when the
    wall particles in range have no fluid support (zero wall pressure is then
    not a measurement)."""
    x = np.asarray(sim.positions)
    kinds = np.asarray(sim.kinds)
    h = sim.smoothing_length
    dim = sim.dim
    kernel = sim.scene.kernel
    d = np.linalg.norm(x - np.asarray(point, dtype=float), axis=1)
    near = d < 2 * h
    vol = np.asarray(sim.masses)[near] / np.asarray(sim.densities)[near]
    w = kernel_w(d[near], h, dim, kernel)
    k = kinds[near]
    fluid_support = float(np.sum((vol * w)[k == 0]))
    if particles == "fluid":
        sel = k == 0
        if fluid_support < min_support:
            return math.nan
    elif particles == "wall":
        sel = k == 1
        # wall particles get their pressure from fluid within 2h of them
        xf = x[kinds == 0]
        if not np.any(np.linalg.norm(xf - np.asarray(point, dtype=float), axis=1) < 4 * h):
            return math.nan
    else:
        sel = np.ones_like(k, dtype=bool)
        if fluid_support < min_support:
            return math.nan
    q = np.asarray(sim.pressures if quantity == "pressure" else sim.densities)[near][sel]
    den = float(np.sum(vol[sel] * w[sel]))
    if den <= 1e-12:
        return math.nan
    return float(np.sum(q * vol[sel] * w[sel]) / den)


def spread_factor(sim: Any = None, *, positions: Optional[np.ndarray] = None, dx: Optional[float] = None,
                  diameter: Optional[float] = None, wall_surface: float = 0.0, band: float = 1.5,
                  max_gap: float = 2.0) -> float:
    """Spread factor D* = D_c / D of PHYSICS.md 10.3.

    The contact set is the fluid within ``band`` dx above the wall surface;
    starting from the particle nearest x = 0 it is extended left and right
    while consecutive gaps (sorted by x) are at most ``max_gap`` dx, so
    detached droplets are excluded. D_c = x_right - x_left + dx. Returns 0
    for an empty band. Give a simulation, or ``positions`` (fluid only),
    ``dx`` and ``diameter``.
    """
    if sim is not None:
        fl = np.asarray(sim.kinds) == 0
        positions = np.asarray(sim.positions)[fl]
        dx = sim.scene.dx if dx is None else dx
        meta = sim.scene.meta
        diameter = meta.get("diameter") if diameter is None else diameter
        wall_surface = meta.get("wall_surface", wall_surface)
    if positions is None or dx is None or diameter is None:
        raise ValueError("spread_factor needs a simulation, or positions, dx and diameter")
    positions = np.asarray(positions, dtype=float)
    y = positions[:, -1]
    sel = positions[y - wall_surface < band * dx]
    if len(sel) == 0:
        return 0.0
    # in 3D the lamella radius along x through the centre line is used
    xs = np.sort(sel[:, 0])
    i0 = int(np.argmin(np.abs(xs)))
    lo = hi = i0
    while lo > 0 and xs[lo] - xs[lo - 1] <= max_gap * dx:
        lo -= 1
    while hi < len(xs) - 1 and xs[hi + 1] - xs[hi] <= max_gap * dx:
        hi += 1
    return float((xs[hi] - xs[lo] + dx) / diameter)


def rioboo(t_star: np.ndarray) -> np.ndarray:
    """Rioboo et al. 2002 kinematic spreading law D* = 2.8 t*^0.5."""
    return 2.8 * np.sqrt(np.asarray(t_star, dtype=float))


def hydrostatic_error(sim: Any) -> Dict[str, float]:
    """L2 pressure error against rho0 g (H - y) for fluid deeper than 2h and
    more than 2h above the wall (PHYSICS.md 11.1), the noise, the peak speed."""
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
    """Dam-break surge front: largest x of the fluid plus dx/2, in m."""
    fl = np.asarray(sim.kinds) == 0
    return float(np.asarray(sim.positions)[fl][:, 0].max() + 0.5 * sim.scene.dx)


def mean_interior_pressure(sim: Any, centre: Optional[Sequence[float]] = None, radius: Optional[float] = None) -> float:
    """Mean fluid pressure within R/2 of the drop centre (PHYSICS.md 7.4)."""
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    p = np.asarray(sim.pressures)[fl]
    c = x.mean(axis=0) if centre is None else np.asarray(centre, dtype=float)
    R = sim.scene.meta["radius"] if radius is None else radius
    sel = np.linalg.norm(x - c, axis=1) < 0.5 * R
    return float(p[sel].mean())


def extents(sim: Any) -> np.ndarray:
    """Fluid extent (max - min + dx) along each axis, in m."""
    fl = np.asarray(sim.kinds) == 0
    x = np.asarray(sim.positions)[fl]
    return x.max(axis=0) - x.min(axis=0) + sim.scene.dx


def profile_table(sim: Any) -> str:
    """Per-pass profile as a Markdown table: pass, calls, seconds, share."""
    t = sim.timings()
    total = sum(s for s, _ in t.values()) or 1.0
    rows = ["| pass | calls | seconds | share |", "|---|---:|---:|---:|"]
    for name, (s, c) in sorted(t.items(), key=lambda kv: -kv[1][0]):
        rows.append(f"| {name} | {c} | {s:.3f} | {100 * s / total:.1f}% |")
    return "\n".join(rows)
