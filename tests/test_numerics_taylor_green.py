"""Taylor-Green vortex (docs/theory.md §11.4): periodic box L = 1, U = 1,
nu = 0.01 (Re = 100), rho0 = 1, c0 = 10, background pressure rho0 U^2,
built by ``scenes.taylor_green``.

Theory: max|v|(t) = U exp(-8 pi^2 nu t / L^2). Metric: the decay rate from
a least-squares fit of log max|v| against t over t in [0.1, 1] (20 samples;
the first 0.1 is left out as the start-up of the weakly compressible
scheme) within 5 % of 8 pi^2 nu / L^2 with the limiter. The unlimited
(paper) solver's numerical viscosity, about c0 h / 8 (docs/theory.md §4), is
several times nu here, so its fitted rate must be clearly larger: that is
recorded by the second test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph import scenes
from dropsph import StabilityWarning


def decay(resolution, **physics):
    """Fitted decay rate of max|v| over t in [0.1, 1], the theory's rate
    and the samples (t, max|v|)."""
    sim = dropsph.Simulation(scenes.taylor_green(dx=1.0 / resolution, **physics))
    theory = sim.scene.meta["decay_rate"]
    ts, vmax = [], []
    for t in np.linspace(0.1, 1.0, 19):
        sim.run(float(t))
        ts.append(sim.time)
        vmax.append(float(np.max(np.linalg.norm(sim.velocities, axis=1))))
    ts, vmax = np.array(ts), np.array(vmax)
    rate = -np.polyfit(ts, np.log(vmax), 1)[0]
    return rate, theory, ts, vmax


def _report(rate, theory, ts, vmax):
    ratio = vmax / np.exp(-theory * ts)
    return (f"fitted rate {rate:.4f}, theory 8 pi^2 nu = {theory:.4f} ({rate / theory - 1:+.1%}); "
            f"max|v| / theory at t = {np.round(ts[::3], 2)}: {np.round(ratio[::3], 3)}")


def test_taylor_green_builder_initial_state():
    """The builder's initial state is the documented TG field: divergence-
    free velocity of amplitude U, and a pressure that balances the
    centripetal acceleration, i.e. minimal at the vortex centres (where the
    velocity vanishes and the flow rotates) and maximal at the stagnation
    points between them (the steady-Euler balance -grad p = rho u.grad u
    gives p = -(rho U^2/4)(cos 2kx + cos 2ky) for u = -U cos kx sin ky,
    v = U sin kx cos ky)."""
    sc = scenes.taylor_green(dx=1.0 / 20)
    x, y = sc.fluid_positions.T
    k = 2 * math.pi
    u, v = sc.fluid_velocities.T
    assert np.allclose(u, -np.cos(k * x) * np.sin(k * y)) and np.allclose(v, np.sin(k * x) * np.cos(k * y))
    sim = dropsph.Simulation(sc)
    p = np.asarray(sim.pressures) - sc.physics.background_pressure
    centres = np.abs(np.cos(k * x) * np.cos(k * y)) > 0.9  # |vorticity| near its maximum 2kU
    saddles = np.abs(np.sin(k * x) * np.sin(k * y)) > 0.9  # hyperbolic stagnation points
    assert p[centres].mean() < p[saddles].mean(), (
        f"mean p at the vortex centres {p[centres].mean():+.4f} is above the one at the stagnation "
        f"points {p[saddles].mean():+.4f}: the initial pressure field has the wrong sign")
    # and quantitatively, through the EOS round trip of the builder's densities
    exact = -0.25 * (np.cos(2 * k * x) + np.cos(2 * k * y))
    assert np.allclose(p, exact, atol=1e-9), f"max |p - p_exact| = {np.abs(p - exact).max():.3e} Pa"


def test_taylor_green_decay_rate_with_limiter_within_5_percent():
    """L/dx = 25 (625 particles, about 820 steps), the builder's physics
    (limiter eta = 0.5, shifting A = 15; measured +3.8 %). Without shifting
    the lattice breaks up at the stagnation points (+140 %), which
    test_taylor_green_needs_shifting records."""
    rate, theory, ts, vmax = decay(25)
    # 5 % is the docs/theory.md §11.4 tolerance (stated there at L/dx = 50; the
    # issue asks for the same 5 % at L/dx = 25 in the default suite)
    assert abs(rate / theory - 1) <= 0.05, _report(rate, theory, ts, vmax)


def test_taylor_green_needs_shifting():
    """Records why the builder shifts: the same run without it decays far
    too fast (measured +130 %), because the square lattice breaks up where
    the flow strains it: particles pair up closer than the guard's 0.4 dx
    warning level, which is part of what this records."""
    with pytest.warns(StabilityWarning, match=r"dx apart \(warning below 0\.4 dx\)"):
        rate, theory, ts, vmax = decay(25, shifting=0.0)
    assert rate > 1.5 * theory, _report(rate, theory, ts, vmax)


def test_taylor_green_unlimited_solver_over_dissipates():
    """Records that the paper's full solver (phi = 1) decays clearly faster
    than the physical rate: its numerical viscosity c0 h / 8 = 0.065 m^2/s
    at L/dx = 25 is about 6 times nu."""
    rate, theory, ts, vmax = decay(25, riemann_limiter=False)
    # 'clearly': at least 50 % above the theory (measured: about +250 %),
    # far outside the 5 % the limited solver must meet
    assert rate > 1.5 * theory, _report(rate, theory, ts, vmax)


@pytest.mark.slow
def test_taylor_green_decay_rate_with_limiter_within_5_percent_at_50():
    """docs/theory.md §11.4 at its stated resolution L/dx = 50 (2500 particles;
    measured +2.4 %)."""
    rate, theory, ts, vmax = decay(50)
    assert abs(rate / theory - 1) <= 0.05, _report(rate, theory, ts, vmax)


@pytest.mark.slow
def test_taylor_green_unlimited_solver_over_dissipates_at_50():
    rate, theory, ts, vmax = decay(50, riemann_limiter=False)
    assert rate > 1.5 * theory, _report(rate, theory, ts, vmax)
