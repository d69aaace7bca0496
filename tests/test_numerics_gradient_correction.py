"""Kernel-gradient correction guard at system level (docs/theory.md §6.2 and 12).

The exactness of L_i on linear fields and the guard's matrices are Rust
unit tests (src/numerics/corrections.rs); here the guard is checked through what a
user sees: the number of blended particles per step in
``sim.diagnostics()["gradient_correction_blended"]``, and finite, correct
motion for near-singular configurations (an isolated particle, a pair, a
collinear line, corners).
"""

from __future__ import annotations

import numpy as np
import pytest

import dropsph
from dropsph.scenes import lattice_block

DX = 1e-3
G = np.array([0.0, -9.81])


def scene(points, **physics):
    ph = dict(gradient_correction=True, sound_speed=5.0)
    ph.update(physics)
    return dropsph.Scene(2, DX, np.asarray(points, dtype=float), physics=dropsph.Physics(**ph))


def blended(sim):
    return sim.diagnostics()["gradient_correction_blended"]


def test_isolated_particle_moves_ballistically_with_identity_correction():
    """No neighbours (docs/theory.md §12): L = I (blended), Shepard returns its own
    density (self term), XSPH adds nothing, and the particle falls under g
    exactly as the midpoint rule integrates a constant acceleration."""
    sim = dropsph.Simulation(scene([[0.0, 0.0]], shepard_every=1, xsph=0.3, energy=True))
    rho0 = float(sim.densities[0])
    sim.step(50)
    t = sim.time
    assert blended(sim) == 1
    assert np.allclose(sim.velocities[0], G * t, rtol=1e-12, atol=0)
    assert np.allclose(sim.positions[0], 0.5 * G * t * t, rtol=1e-10, atol=0)
    assert float(sim.densities[0]) == pytest.approx(rho0, rel=1e-14)
    assert np.all(np.isfinite(sim.pressures)) and np.all(np.isfinite(sim.energies))


@pytest.mark.parametrize("name, points", [
    ("pair", [[0.0, 0.0], [DX, 0.0]]),
    ("collinear line", [[k * DX, 0.0] for k in range(6)]),
    ("diagonal line", [[k * DX, k * DX] for k in range(6)]),
])
def test_degenerate_clouds_blend_every_particle_to_identity(name, points):
    # fewer than N_min = 6 neighbours, or det M = 0 for a line: L = I for all
    sim = dropsph.Simulation(scene(points, gravity=(0.0, 0.0)))
    sim.step(20)
    assert blended(sim) == len(points), f"{name}: {blended(sim)} of {len(points)} blended"
    for v in (sim.positions, sim.velocities, sim.densities, sim.pressures):
        assert np.all(np.isfinite(v))


def test_square_patch_blends_its_free_surface_not_its_interior():
    """A 12 x 12 lattice patch: the free-surface layer (d_hat = 0.63 on the
    flat edges, less at the corners) is blended to L = I, because the
    momentum sum has no zeroth-order consistency there and a full correction
    pairs negative-pressure surface particles; the layer below (d_hat = 0.95)
    and the interior keep the full correction (6.2). So exactly the 44
    perimeter particles are blended."""
    pts = lattice_block([0.0, 0.0], [12 * DX, 12 * DX], DX)
    sim = dropsph.Simulation(scene(pts, gravity=(0.0, 0.0)))
    sim.step(1)
    n = blended(sim)
    assert n == 4 * 12 - 4, f"{n} blended particles"


def test_periodic_lattice_blends_nothing():
    # a perfect periodic lattice has M = I everywhere: no particle is blended
    pts = lattice_block([0.0, 0.0], [16 * DX, 16 * DX], DX)
    sc = dropsph.Scene(2, DX, pts, physics=dropsph.Physics(gradient_correction=True, sound_speed=5.0,
                                                           gravity=(0.0, 0.0)),
                       domain=([0.0, 0.0], [16 * DX, 16 * DX]), periodic=[True, True])
    sim = dropsph.Simulation(sc)
    sim.step(1)
    assert blended(sim) == 0
    # and the state of rest with uniform density stays at rest
    assert np.abs(np.asarray(sim.velocities)).max() < 1e-12


def test_total_blended_counter_accumulates():
    sim = dropsph.Simulation(scene([[0.0, 0.0], [DX, 0.0]], gravity=(0.0, 0.0)))
    sim.step(10)
    d = sim.diagnostics()
    # counted on every rate evaluation (2 per step) or every step: at least
    # one count per step for each of the two particles
    assert d["gradient_correction_blended_total"] >= 2 * 10
