"""An effect a scene leaves off is not in the pipeline at all, and
turning off an effect the scene does not exercise changes nothing."""

import numpy as np
import pytest

import dropsph
from dropsph import Physics, Scene, Simulation, scenes

EFFECTS = ["surface_tension", "viscosity", "gradient_correction", "shepard", "xsph", "energy", "gravity", "walls"]

# the switch that turns each effect on in a small 2D tank scene
ON = {
    "surface_tension": dict(surface_tension=0.0728),
    "viscosity": dict(viscosity=1e-3),
    "gradient_correction": dict(gradient_correction=True),
    "shepard": dict(shepard_every=5),
    "xsph": dict(xsph=0.3),
    "energy": dict(energy=True),
    "gravity": dict(gravity=(0.0, -9.81)),
}
BASE = dict(formulation="riemann", gravity=(0.0, 0.0), sound_speed=10.0)


def _block(walls: bool, **physics):
    dx = 0.01
    x = scenes.lattice_block([0, 0], [0.1, 0.06], dx)
    w = scenes.tank_walls(2, [0, 0], [0.1, 0.1], dx, 3) if walls else None
    return Scene(2, dx, x, wall_positions=w, physics=Physics(**{**BASE, **physics}))


def _named(sim, effect):
    in_passes = any(effect == name or effect in effs for name, effs in sim.passes())
    in_timings = any(effect in key for key in sim.timings())
    return in_passes or in_timings


@pytest.mark.parametrize("effect", list(ON))
def test_effect_is_named_only_when_on(effect):
    off = Simulation(_block(walls=False))
    on = Simulation(_block(walls=False, **ON[effect]))
    for s in (off, on):
        s.step(6)  # Shepard (every 5) has run once
    assert not _named(off, effect), off.passes()
    assert _named(on, effect), on.passes()
    if effect != "gravity":
        # the pass of the effect ran and was timed
        # the CSF's passes are surface_normal and surface_force
        prefix = "surface" if effect == "surface_tension" else effect
        assert any(prefix in key and calls > 0 for key, (sec, calls) in on.timings().items()) or effect in (
            "viscosity", "energy"), on.timings()


def test_walls_and_probes_are_named_only_when_present():
    off = Simulation(_block(walls=False))
    on = Simulation(_block(walls=True))
    assert not _named(off, "walls") and _named(on, "walls")
    assert not _named(off, "probes")
    off.add_probe("p", [0.05, 0.03])
    off.step(2)
    assert _named(off, "probes")


def test_off_effects_allocate_no_per_particle_memory():
    sim = Simulation(_block(walls=False))
    assert sim.energies is None  # no energy array without the energy equation
    d = sim.diagnostics()
    assert d["fluid_wall_pairs"] == 0


def test_unexercised_switches_give_bitwise_identical_results():
    # viscosity None vs 0.0, surface tension None vs 0.0, contact angle without
    # surface tension, xsph 0: the same pipeline, the same numbers
    a = Simulation(_block(walls=True, viscosity=None, surface_tension=None))
    b = Simulation(_block(walls=True, viscosity=0.0, surface_tension=0.0, contact_angle=30.0, xsph=0.0))
    a.step(40)
    b.step(40)
    assert a.passes() == b.passes()
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.pressures, b.pressures)
