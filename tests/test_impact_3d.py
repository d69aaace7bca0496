"""The 3D drop impact (sphere on a square wall patch) runs."""

import numpy as np

import dropsph
from dropsph import analysis, scenes


def test_3d_drop_impact_tiny_runs_to_half_t_star():
    sc = scenes.drop_impact(dim=3, resolution=8, wall_half_width=1.5 * 4.2e-3, relax_time=1e-4)
    sim = dropsph.Simulation(sc)
    m = sc.meta
    masses = np.array(sim.masses)
    sim.run(m["impact_time"] + 0.5 * m["time_scale"])
    assert all(np.all(np.isfinite(a)) for a in (sim.positions, sim.velocities, sim.pressures))
    assert np.array_equal(sim.masses, masses)
    # the drop has touched down and started to spread (geometric lower bound
    # 2 sqrt(t*) (1 - t*)^0.5 = 1.0 at t* = 0.5; coarse 3D lattice: >= 0.8)
    assert analysis.spread_factor(sim) > 0.8
