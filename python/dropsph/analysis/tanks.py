"""Tank and whole-run measures (docs/theory.md §11.1, §11.5): the
hydrostatic error, the dam-break front, the fluid's extents and the
per-pass profile.
"""

from __future__ import annotations

from typing import Any, Dict

import numpy as np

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
