"""Zero-copy, read-only, live numpy views of the core's particle buffers,
the validating velocity setter, and the pass pipeline's introspection."""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest

import dropsph
from dropsph import scenes

VIEWS = ("positions", "velocities", "densities", "pressures", "masses", "kinds", "ids", "energies")


def small_sim(**physics):
    """A coarse dam break (200 fluid particles): cheap and everything moves."""
    return dropsph.Simulation(scenes.dam_break(dx=0.05715 / 10, **physics))


def test_views_have_the_documented_shapes_and_dtypes():
    sim = small_sim(energy=True)
    n, d = sim.n_particles, sim.dim
    assert (d, sim.n_fluid) == (2, 200)
    for name in ("positions", "velocities"):
        v = getattr(sim, name)
        assert v.shape == (n, d) and v.dtype == np.float64, name
    for name in ("densities", "pressures", "masses"):
        v = getattr(sim, name)
        assert v.shape == (n,) and v.dtype == np.float64, name
    assert sim.kinds.dtype == np.uint8 and sim.kinds.shape == (n,)
    # fluid first (kind 0), then walls (kind 1)
    assert np.all(sim.kinds[: sim.n_fluid] == 0) and np.all(sim.kinds[sim.n_fluid :] == 1)
    assert sim.ids.shape == (n,) and np.array_equal(np.sort(sim.ids), np.arange(n))
    assert sim.energies.shape == (n,) and sim.energies.dtype == np.float64
    assert small_sim().energies is None, "no energy buffer unless Physics(energy=True)"


@pytest.mark.parametrize("name", VIEWS)
def test_two_reads_share_memory_and_a_view_shows_later_steps(name):
    sim = small_sim(energy=True)
    a = getattr(sim, name)
    b = getattr(sim, name)
    assert np.shares_memory(a, b), "each read must be a view of the same core buffer, not a copy"
    before = np.array(a)
    sim.step(20)
    now = np.array(getattr(sim, name))
    # the old view shows the new state without being read again
    assert np.array_equal(np.asarray(a), now)
    if name in ("positions", "velocities", "densities", "pressures", "energies"):
        assert not np.array_equal(before, now), f"{name} did not change in 20 steps of a dam break"


@pytest.mark.parametrize("name", VIEWS)
def test_views_are_read_only(name):
    sim = small_sim(energy=True)
    v = getattr(sim, name)
    assert v.flags.writeable is False
    with pytest.raises(ValueError):
        v[0] = 1
    with pytest.raises(ValueError):
        v += 1
    with pytest.raises(ValueError):
        v.flags.writeable = True  # the flag cannot be turned back on either


def test_a_view_outlives_the_simulation():
    sim = small_sim()
    sim.step(5)
    pos, rho = sim.positions, sim.densities
    want_pos, want_rho = np.array(pos), np.array(rho)
    del sim
    gc.collect()
    # the view keeps the core alive: same values, memory still valid
    assert np.array_equal(pos, want_pos) and np.array_equal(rho, want_rho)
    assert float(np.sum(pos)) == float(np.sum(want_pos))
    junk = [np.ones(10_000) for _ in range(50)]  # reuse freed memory, if any was freed
    assert np.array_equal(pos, want_pos)
    del junk


def test_ids_are_stable_across_steps():
    sim = small_sim()
    ids = np.array(sim.ids)
    sim.step(50)
    assert np.array_equal(np.asarray(sim.ids), ids)


def test_set_velocities_validates_and_writes_through():
    sim = small_sim()
    nf = sim.n_fluid
    view = sim.velocities
    new = np.tile([0.25, -0.5], (nf, 1))
    sim.set_velocities(new)
    assert np.array_equal(view[:nf], new), "the old view shows the new velocities"
    assert np.all(view[nf:] == 0.0), "walls are not touched"
    for bad in (np.zeros((nf + 1, 2)), np.zeros((nf, 3)), np.zeros(nf)):
        with pytest.raises(dropsph.SceneError, match="velocities"):
            sim.set_velocities(bad)
    nan = new.copy()
    nan[7, 1] = math.nan
    with pytest.raises(dropsph.SceneError, match="velocities"):
        sim.set_velocities(nan)
    with pytest.raises(dropsph.SceneError, match="velocities"):
        sim.set_velocities(new.astype(complex))
    assert np.array_equal(view[:nf], new), "a rejected write leaves the state alone"


def test_pipeline_contains_only_switched_on_passes_and_each_is_timed():
    base = dropsph.Simulation(scenes.dam_break(dx=0.05715 / 10))
    names = [n for n, _ in base.passes()]
    assert "gravity" in names and "wall_state" in names
    for off in ("gradient_correction", "xsph", "shepard", "surface_tension"):
        assert off not in names, f"{off} runs although the scene does not ask for it"
    # the midpoint integrator, whose evaluation count per step is fixed
    full = dropsph.Simulation(scenes.dam_break(dx=0.05715 / 10, gradient_correction=True, xsph=0.3,
                                               shepard_every=4, energy=True, viscosity=1e-3,
                                               integrator="midpoint"))
    names = [n for n, _ in full.passes()]
    for on in ("gradient_correction", "xsph", "shepard"):
        assert on in names, f"{on}: no separate pass in {names}"
    effects = {e for _, es in full.passes() for e in es}
    assert {"energy", "viscosity", "riemann"} <= effects
    full.step(8)
    t = full.timings()
    for n in names:
        assert n in t, f"pass {n} is not timed"
        seconds, calls = t[n]
        assert seconds >= 0.0 and calls > 0
    # two rate evaluations per midpoint step; Shepard after every 4th step
    assert t["fluid_rates"][1] == 16
    assert t["shepard"][1] == 2
    nogravity = dropsph.Simulation(scenes.water_hammer(dx=0.01))
    assert "gravity" not in [n for n, _ in nogravity.passes()], "a zero gravity vector switches the pass off"
