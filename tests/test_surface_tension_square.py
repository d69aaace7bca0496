"""A square drop relaxes to the circle of the same area.

Shape: the free-surface particles (outermost in each direction around the
centroid, ``dropsph.wetting.free_surface_particles``) plus half a spacing
must lie within 2 dx of the area-equivalent radius R = side / sqrt(pi).

Pressure: the IIF bulk offset (docs/theory.md §7.3) makes the absolute interior
pressure meaningless, so "interior pressure within 10% of sigma/R" is
checked as: the relaxed square has the interior pressure of a static
circular drop of the same R and dx (to 10% of sigma/R), whose own pressure
jump is sigma/R by the Laplace tests (test_surface_tension_laplace.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph import analysis, scenes
from dropsph.wetting import free_surface_particles

SIGMA = 0.0728


def boundary_radii(sim):
    x = np.asarray(sim.positions)[np.asarray(sim.kinds) == 0]
    dx = sim.scene.dx
    surf = free_surface_particles(x, dx)
    return np.linalg.norm(x[surf] - x.mean(axis=0), axis=1) + 0.5 * dx


def run_square(n, t_end):
    side = 2e-3
    dx = side / n
    sim = dropsph.Simulation(scenes.square_drop(2, side, dx, surface_tension=SIGMA, surface_tension_model="iif_paper",
                                                kernel="cubic", smoothing_ratio=1.3))
    tc = sim.scene.meta["capillary_time"]
    sim.run(t_end * tc)
    return sim


def run_circle(radius, dx, t_end):
    sim = dropsph.Simulation(scenes.static_drop(2, radius, dx, surface_tension=SIGMA, surface_tension_model="iif_paper",
                                                kernel="cubic", smoothing_ratio=1.3))
    sim.run(t_end * sim.scene.meta["capillary_time"])
    return sim


def check_square(n, t_end):
    sim = run_square(n, t_end)
    meta, dx = sim.scene.meta, sim.scene.dx
    R = meta["radius"]
    assert R == pytest.approx(2e-3 / math.sqrt(math.pi))
    nf = sim.n_fluid
    assert np.all(np.isfinite(np.asarray(sim.positions)[:nf]))
    rb = boundary_radii(sim)
    dev = np.abs(rb - R).max() / dx
    assert dev <= 2.0, (
        f"boundary radius {rb.min() / R:.3f} R .. {rb.max() / R:.3f} R, worst {dev:.2f} dx from R "
        f"after {t_end} tau_cap (a square has 0.886 R .. 1.25 R)"
    )
    circle = run_circle(R, dx, t_end)
    p_sq = analysis.mean_interior_pressure(sim)
    p_c = analysis.mean_interior_pressure(circle)
    assert abs(p_sq - p_c) <= 0.1 * SIGMA / R, (
        f"interior pressure {p_sq:.2f} Pa vs static circle {p_c:.2f} Pa, sigma/R = {SIGMA / R:.2f} Pa"
    )


@pytest.mark.xfail(strict=True, reason="measured (iif_paper, h = 1.3 dx): the IIF square freezes as a crystal instead of becoming a circle; docs/calibration.md (the CSF case passes in test_surface_tension_csf.py)")
def test_square_drop_relaxes_to_a_circle_coarse():
    """Default suite: side = 20 dx (R = 11.3 dx), 4 capillary times."""
    check_square(20, 4.0)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (iif_paper, h = 1.3 dx): the IIF square freezes as a crystal instead of becoming a circle; docs/calibration.md (the CSF case passes in test_surface_tension_csf.py)")
def test_square_drop_relaxes_to_a_circle():
    """side = 40 dx (R = 22.6 dx), 6 capillary times."""
    check_square(40, 6.0)
