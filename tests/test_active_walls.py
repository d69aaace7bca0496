"""The active wall set: only wall particles within reach of the fluid (the
kernel support plus the Verlet skin at the last neighbour-list build) are
extrapolated, packed and checked. Every other wall particle holds the state
the full-wall extrapolation gives a wall without fluid support, so the run
must be bitwise the same as the full-wall computation, walls included."""

from __future__ import annotations

import numpy as np
import pytest

import dropsph
from dropsph import Physics, Scene, scenes

pytestmark = pytest.mark.filterwarnings("ignore::dropsph.StabilityWarning")

A = 0.05715


def _retried_slab():
    """A slab hitting the floor of a tall tank at Mach 0.26 with cfl 1: its
    first contact fails the compression guard and is retried at smaller dt
    (the roll-back restores the walls); the upper side walls are out of
    reach. The slab of tests/test_step_retry.py in a taller tank."""
    dx = 1e-3
    x = scenes.lattice_block([4 * dx, 0.0], [20 * dx, 6 * dx], dx)
    v = np.zeros_like(x)
    v[:, 1] = -10.5
    w = scenes.tank_walls(2, [0.0, 0.0], [24 * dx, 20 * dx], dx, scenes.wall_layers(1.3))
    # cfl 1 is beyond the pec integrator's stable range (about half the
    # midpoint's): the midpoint makes this a retried step, not a failure
    ph = Physics.preset("default", sound_speed=40.0, cfl=1.0, gravity=(0.0, 0.0), integrator="midpoint")
    return Scene(2, dx, x, fluid_velocities=v, wall_positions=w, physics=ph)

CASES = {
    # the wall patch is 8 D wide: most of it is out of reach until the drop spreads
    "drop_impact_2d": (lambda: scenes.drop_impact(dim=2, resolution=16, relax=False), 600),
    # the collapsing column leaves the top of the left wall: walls leave the set
    "dam_break_2d": (lambda: scenes.dam_break(dx=A / 16, xsph=0.3, shepard_every=7, viscosity=1e-3), 300),
    # 3D: no-slip viscosity (the wall velocity), gradient correction, IIF
    "drop_impact_3d": (lambda: scenes.drop_impact(dim=3, resolution=8, relax=False), 200),
    "retried_slab": (_retried_slab, 300),
}

FIELDS = ("positions", "velocities", "densities", "pressures")


def _run(make, steps, active):
    sim = dropsph.Simulation(make())
    if not active:
        sim._engine.set_active_wall_set(False)
    n_active = []
    for _ in range(steps // 10):
        sim.step(10)
        n_active.append(sim.diagnostics()["active_walls"])
    state = {name: np.array(getattr(sim, name)) for name in FIELDS}
    diag = sim.diagnostics()
    return sim, state, diag, n_active


@pytest.mark.parametrize("case", list(CASES))
def test_active_wall_set_is_bitwise_the_full_wall(case):
    make, steps = CASES[case]
    sim, active, d_active, n_active = _run(make, steps, True)
    _, full, d_full, n_full = _run(make, steps, False)
    n_wall = sim.n_particles - sim.n_fluid
    # the case has walls out of reach, and walls in reach
    assert 0 < max(n_active) < n_wall
    assert set(n_full) == {n_wall}
    for name in FIELDS:
        assert active[name].tobytes() == full[name].tobytes(), (
            f"{name} differs from the full wall: max |diff| = {np.max(np.abs(active[name] - full[name])):.3e}")
    if case == "retried_slab":
        assert d_active["step_retries"] >= 1
    for key in ("step_retries", "eos_clamps", "coincident_pairs", "fluid_wall_pairs", "max_compression", "min_pair_distance_dx"):
        assert d_active[key] == d_full[key], key
    # the run reached the wall, or the comparison proves little
    fluid = sim.kinds == 0
    assert np.any(np.array(sim.pressures)[~fluid] != 0.0)


def test_unreached_walls_hold_the_state_of_a_wall_without_fluid():
    sim = dropsph.Simulation(scenes.drop_impact(dim=2, resolution=16, relax=False))
    sim.step(5)
    wall = np.asarray(sim.kinds) == 1
    far = wall & (np.abs(np.asarray(sim.positions)[:, 0]) > 2 * sim.scene.meta["diameter"])
    assert far.any()
    assert np.all(np.asarray(sim.pressures)[far] == 0.0)
    assert np.all(np.asarray(sim.densities)[far] == sim.scene.rest_density)
