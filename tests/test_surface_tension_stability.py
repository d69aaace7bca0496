"""A static drop held for many capillary times: its area stays
within 1%, no particle leaves it and nothing turns NaN.

Area is the SPH volume sum_i m_i / rho_i (per unit depth in 2D). The drop
starts on concentric rings at rho0; within the first capillary time the IIF
bulk offset (docs/theory.md §7.3) sets its density about 1% (the c0 rule of
docs/theory.md §3 targets delta = 0.01) away from rho0, so the area is compared
both with the initial pi R^2 (within 1.5%) and, for drift, with its value
after that first capillary time (within 1%). "No particle leaves" means
every fluid particle stays in one cluster linked by distances below 2h.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph import scenes

SIGMA = 0.0728


def area(sim):
    fl = np.asarray(sim.kinds) == 0
    return float(np.sum(np.asarray(sim.masses)[fl] / np.asarray(sim.densities)[fl]))


def n_clusters(x, link):
    """Connected components of the graph 'closer than link' (small N)."""
    n = len(x)
    label = -np.ones(n, dtype=int)
    c = 0
    for s in range(n):
        if label[s] >= 0:
            continue
        label[s] = c
        stack = [s]
        while stack:
            i = stack.pop()
            nb = np.flatnonzero((np.sum((x - x[i]) ** 2, axis=1) < link * link) & (label < 0))
            label[nb] = c
            stack.extend(nb.tolist())
        c += 1
    return c


def hold(n, t_end):
    R = 1e-3
    sc = scenes.static_drop(2, R, R / n, surface_tension=SIGMA)
    sim = dropsph.Simulation(sc)
    tc = sc.meta["capillary_time"]
    a0 = math.pi * R * R
    assert area(sim) == pytest.approx(a0, rel=1e-12)
    sim.run(1.0 * tc)
    a1 = area(sim)
    areas = [a1]
    for k in range(2, int(t_end) + 1):
        sim.run(k * tc)
        areas.append(area(sim))
        nf = sim.n_fluid
        for arr in (sim.positions, sim.velocities, sim.densities, sim.pressures):
            assert np.all(np.isfinite(np.asarray(arr)[:nf])), f"non-finite state at t = {k} tau_cap"
    areas = np.array(areas)
    x = np.asarray(sim.positions)[: sim.n_fluid]
    h = sim.smoothing_length
    report = (f"area/pi R^2: after 1 tau {a1 / a0:.4f}, range {areas.min() / a0:.4f} .. {areas.max() / a0:.4f}; "
              f"max drift from 1 tau {np.abs(areas / a1 - 1).max():.2%}")
    assert np.abs(areas / a0 - 1).max() < 0.015, report
    assert np.abs(areas / a1 - 1).max() < 0.01, report
    assert n_clusters(x, 2 * h) == 1, "a particle or a cluster left the drop"
    r = np.linalg.norm(x - x.mean(axis=0), axis=1)
    assert r.max() < R + 3 * sim.scene.dx, f"outermost particle at {r.max() / R:.3f} R"
    diag = sim.diagnostics()
    assert diag.get("coincident_pairs", 0) == 0
    return report


def test_static_drop_holds_short():
    """Default suite: R/dx = 10 held for 6 capillary times."""
    hold(10, 6)


@pytest.mark.slow
def test_static_drop_holds_20_capillary_times():
    hold(15, 20)
