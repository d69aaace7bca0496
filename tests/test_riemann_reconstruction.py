"""The reconstructed Riemann states (``riemann_reconstruction``, docs/theory.md §4).

The limiter of the default Riemann flux dissipates eta (U_L - U_R)/c of a
compressive jump: quadratically little for small motion. Still water on its
square lattice then develops a particle-scale motion from the side walls
(docs/validation.md §5). With the option each particle's velocity gradient
reconstructs the two states of a fluid pair at its midpoint, and the full
solver's dissipation acts, in compression, on the jump that the linear
reconstruction does not explain: a smooth flow keeps almost none of it, a
particle-scale mode all of it.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import dropsph
from dropsph import analysis, scenes

from test_numerics_taylor_green import decay

G = 9.81


def _still_water(**physics):
    depth = 0.1
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", dropsph.StabilityWarning)
        sim = dropsph.Simulation(scenes.hydrostatic_tank(dim=2, width=0.2, depth=depth, dx=depth / 20, **physics))
        sim.run(20 * math.sqrt(depth / G))
    pairs = [w for w in caught if issubclass(w.category, dropsph.StabilityWarning)]
    return sim, analysis.hydrostatic_error(sim), pairs


def test_still_water_stays_still_with_reconstructed_states():
    """H/20 tank to t = 20 sqrt(H/g): measured closest pair 0.964 dx and peak
    speed 5.4e-5 m/s (the limiter: 0.344 dx and 5.9e-3 m/s, a strict xfail in
    test_hydrostatic_tank.py); L2 0.27% (spec 2%)."""
    sim, err, pairs = _still_water(riemann_reconstruction=True)
    closest = sim.diagnostics()["min_pair_distance_dx"]
    report = f"closest pair {closest:.3f} dx, metrics {err}"
    assert closest > 0.9 and not pairs, report
    # a tenth of the spec's 1% of sqrt(gH): the water is still, not only slow
    assert err["max_speed"] < 1e-3 * math.sqrt(G * 0.1), report
    assert err["l2"] < 0.005, report


def test_the_velocity_gradient_pass_runs_only_when_asked():
    on = dropsph.Simulation(scenes.hydrostatic_tank(dx=0.01, riemann_reconstruction=True))
    off = dropsph.Simulation(scenes.hydrostatic_tank(dx=0.01))
    assert "velocity_gradient" in dict(on.passes())
    assert "velocity_gradient" not in dict(off.passes())
    assert "riemann_reconstruction" in dict(on.passes())["fluid_rates"]
    on.step(3)
    assert on.timings()["velocity_gradient"][1] == 3


def test_reconstruction_keeps_the_taylor_green_decay():
    """A smooth flow: the decay rate at L/dx = 50 within the 5% of docs/theory.md
    §11.4 (measured +1.9%; +15.7% at L/dx = 25, where the builder's shifted
    lattice leaves more of the jump unexplained; the full solver: +250%)."""
    rate, theory, ts, vmax = decay(50, riemann_reconstruction=True)
    assert abs(rate / theory - 1) <= 0.05, (rate, theory)


def test_the_classic_formulation_refuses_it():
    """The option belongs to the Riemann flux: with the classic formulation it
    is refused before the run."""
    with pytest.raises(dropsph.SceneError, match="riemann_reconstruction"):
        dropsph.Simulation(scenes.hydrostatic_tank(dx=0.01, formulation="classic", riemann_reconstruction=True))
