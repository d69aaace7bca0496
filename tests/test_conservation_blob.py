"""Exact mass and symmetric momentum (docs/theory.md §5.3).

* Mass: m_i never changes, whatever the switches; the masses view is
  bitwise equal to the scene's masses before and after stepping.
* Momentum: a dam that is mirror-symmetric about the tank's centre line
  (a column in the middle of a closed tank collapsing both ways) has zero
  total horizontal momentum by symmetry, and the pair forces are
  antisymmetric and the wall forces mirror each other, so sum m v_x must
  stay at round-off level while sum m |v_x| grows to O(M sqrt(g a)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph.scenes import lattice_block, tank_walls, wall_layers

G = 9.81
A = 0.05715


def symmetric_dam(dx, **physics):
    """Column a x 2a centred in a tank 6a long with walls on both sides."""
    length = 6 * A
    fluid = lattice_block([2.5 * A, 0.0], [3.5 * A, 2 * A], dx)
    walls = tank_walls(2, [0.0, 0.0], [length, 2.5 * A], dx, wall_layers(1.3))
    c0 = 20 * math.sqrt(2 * G * A)
    b = 1000.0 * c0 * c0 / 7
    rho = 1000.0 * (1 + 1000.0 * G * (2 * A - fluid[:, 1]) / b) ** (1 / 7)
    ph = dropsph.Physics(sound_speed=c0, **physics)
    return dropsph.Scene(2, dx, fluid, fluid_densities=rho, wall_positions=walls, physics=ph, name="symmetric_dam")


def test_symmetric_dam_is_mirror_symmetric_as_built():
    """Precondition of the momentum test: the lattice is symmetric about
    x = 3a to round-off, so any momentum beyond round-off is the scheme's."""
    sc = symmetric_dam(A / 10)
    mirror = 6 * A
    for pts in (sc.fluid_positions, sc.wall_positions):
        a = np.array(sorted(map(tuple, pts)))
        b = np.array(sorted(map(tuple, np.c_[mirror - pts[:, 0], pts[:, 1]])))
        assert np.abs(a - b).max() < 1e-12


SWITCHES = {
    "riemann": dict(),
    "classic": dict(formulation="classic"),
    "riemann_all_corrections": dict(gradient_correction=True, shepard_every=20, xsph=0.3, viscosity=1e-3,
                                    energy=True),
}


@pytest.mark.parametrize("name", list(SWITCHES))
def test_symmetric_dam_keeps_zero_horizontal_momentum(name):
    # dx = a/10 (200 fluid particles), 500 steps = T of about 0.8: the two
    # surges are well developed (sum m|v_x| ~ 0.1 M sqrt(g a)) before the
    # fronts reach the side walls.
    sim = dropsph.Simulation(symmetric_dam(A / 10, **SWITCHES[name]))
    fl = np.asarray(sim.kinds) == 0
    m = np.asarray(sim.masses)[fl]
    worst = 0.0
    scale = 0.0
    for _ in range(10):
        sim.step(50)
        vx = np.asarray(sim.velocities)[fl, 0]
        scale = float(np.sum(m * np.abs(vx)))
        worst = max(worst, abs(float(np.sum(m * vx))) / scale)
    # Measured ~1e-16 to 1e-15 (pairwise antisymmetric terms summed in a
    # different order on each side); 1e-12 leaves three decades for
    # round-off while any one-sided force (e.g. an asymmetric wall term)
    # would show at 1e-3 or more.
    assert worst < 1e-12, f"|sum m v_x| / sum m |v_x| = {worst:.3e}"
    assert scale > 0.05 * m.sum() * math.sqrt(G * A), "the column has not started to collapse"


def test_mass_bitwise_constant_with_every_switch():
    sc = symmetric_dam(A / 10, gradient_correction=True, shepard_every=5, xsph=0.3, viscosity=1e-3, energy=True)
    sim = dropsph.Simulation(sc)
    view = sim.masses
    before = np.array(view)
    nf = sc.n_fluid
    # the fluid masses are the scene's and wall masses rho0 dx^D (section 8)
    assert before[:nf].tobytes() == sc.fluid_masses.tobytes()
    assert np.all(before[nf:] == sc.rest_density * sc.dx**2)
    sim.step(300)  # 60 Shepard re-initialisations
    assert before.tobytes() == np.asarray(sim.masses).tobytes() == np.asarray(view).tobytes()
    assert np.asarray(sim.densities)[:nf].tobytes() != sc.fluid_densities.tobytes(), "densities did evolve"
