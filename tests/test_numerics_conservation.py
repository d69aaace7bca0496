"""Conservation unit tests (docs/theory.md §11.8 and 5.3) on an isolated blob:
a disc of 156 fluid particles (radius 7 dx, dx = 1 mm, rho0 = 1000), no
walls, gravity off, initially compressed by 0.2 % (so it expands and
exchanges elastic and kinetic energy) and moving with a smooth stretching
and rotating flow plus, for the momentum test, a uniform drift.

* Linear momentum: pair forces are antisymmetric, also under the
  kernel-gradient correction symmetrised as (L_i + L_j)/2, so
  sum m v changes by round-off only: < 1e-12 relative per step.
* Energy: with energy=True, xsph = 0, Shepard off and no viscosity, the
  dissipation of the Riemann solver (or of Monaghan's Pi) goes into the
  internal energy, so E = sum m (e + v^2/2) is conserved up to the time
  integration error: drift < 1e-4 over 10^4 small steps.
* Mass: bitwise constant.
"""

from __future__ import annotations

import numpy as np
import pytest

import dropsph
from dropsph.scenes import lattice_block

DX = 1e-3
RADIUS = 7 * DX
U = 0.05  # flow speed, m/s (Mach 0.01 at c0 = 5)


def blob(drift=(0.0, 0.0), **physics):
    pts = lattice_block([-RADIUS, -RADIUS], [RADIUS, RADIUS], DX)
    pts = pts[np.linalg.norm(pts, axis=1) < RADIUS]
    x, y = pts.T
    vel = np.stack([U * x / RADIUS - 0.5 * U * y / RADIUS, -U * y / RADIUS + 0.5 * U * x / RADIUS], axis=1)
    vel += np.asarray(drift)
    rho = np.full(len(pts), 1000.0 * 1.002)
    ph = dict(gravity=(0.0, 0.0), sound_speed=5.0, energy=True, xsph=0.0, shepard_every=0, viscosity=None)
    ph.update(physics)
    return dropsph.Scene(2, DX, pts, fluid_velocities=vel, fluid_densities=rho, physics=dropsph.Physics(**ph),
                         name="blob")


MOMENTUM_CASES = {
    "riemann_kgc": dict(gradient_correction=True),
    "riemann_unlimited_kgc": dict(gradient_correction=True, riemann_limiter=False),
    "classic_kgc": dict(gradient_correction=True, formulation="classic", artificial_viscosity=0.05),
    "riemann_kgc_xsph_shepard_viscosity": dict(gradient_correction=True, xsph=0.3, shepard_every=10,
                                               viscosity=1e-3),
    # the energy-consistent XSPH force term is a pair-weighted smoothing
    # whose rows sum to zero, so it must keep momentum exact as well
    "riemann_kgc_iif_xsph_energy_consistent": dict(gradient_correction=True, surface_tension=0.05, xsph=0.3,
                                                   xsph_energy_consistent=True),
}


@pytest.mark.parametrize("case", list(MOMENTUM_CASES))
def test_isolated_blob_linear_momentum_exact_per_step(case):
    sim = dropsph.Simulation(blob(drift=(0.02, -0.01), **MOMENTUM_CASES[case]))
    assert "gradient_correction" in [n for n, _ in sim.passes()]
    m = np.asarray(sim.masses)
    v = sim.velocities
    p_prev = (m[:, None] * v).sum(axis=0)
    worst = 0.0
    for _ in range(300):
        sim.step(1)
        p = (m[:, None] * v).sum(axis=0)
        scale = float(np.sum(m * np.linalg.norm(v, axis=1)))  # >= |sum m v|
        worst = max(worst, float(np.linalg.norm(p - p_prev)) / scale)
        p_prev = p
    # docs/theory.md §11.8: 1e-12 relative per step. The pair terms are exactly
    # antisymmetric, so only the summation order leaves round-off, 1e-16
    # to 1e-15 per step; a correction applied as L_i alone (not
    # symmetrised) breaks this at the 1e-5 level.
    assert worst < 1e-12, f"max per-step |d(sum m v)| / sum m|v| = {worst:.2e}"


ENERGY_CASES = {
    # the default solver: low-dissipation limiter
    "riemann_limited": dict(),
    # KGC on: (5.2) and (5.3) share grad_bar, so E is still conserved
    "riemann_limited_kgc": dict(gradient_correction=True),
    # Monaghan's artificial pressure is a pair force too: its work must go
    # through e (it did not, and drop impacts gained up to 15% energy)
    "riemann_kgc_artificial_pressure": dict(gradient_correction=True, tensile_correction=0.2),
    # the paper's full solver: strongly dissipative, all of it into e
    "riemann_unlimited": dict(riemann_limiter=False),
    # classical WCSPH with Monaghan's Pi (mandatory there, alpha = 0.05)
    "classic_av": dict(formulation="classic", artificial_viscosity=0.05),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_isolated_blob_total_energy_drift_below_1e4_over_1e4_steps(case):
    # cfl = 0.02 makes the steps small (dt = 5e-6 s, 10^4 steps = 0.05 s,
    # 7 acoustic crossings of the blob); the drift left is the midpoint
    # integrator's O(dt^2) error.
    sim = dropsph.Simulation(blob(cfl=0.02, **ENERGY_CASES[case]))
    m = np.asarray(sim.masses)
    masses = np.array(m)
    e0 = sim.total_energy()
    k0 = sim.kinetic_energy()
    assert e0 == pytest.approx(k0), "e starts at 0, gravity and IIF are off"
    drift = exchanged = 0.0
    for _ in range(50):
        sim.step(200)
        drift = max(drift, abs(sim.total_energy() - e0) / e0)
        exchanged = max(exchanged, abs(float(np.sum(m * sim.energies))) / e0)
    assert sim.steps == 10_000
    # measured 2e-6 to 6e-6 for all four cases
    assert drift < 1e-4, f"max |E - E0| / E0 = {drift:.2e} (internal energy exchanged {exchanged:.2%})"
    # the test is not trivial: the internal energy carried a real share of
    # E (3 % limited, 22 % classic, 80 % unlimited), so a wrong de/dt would
    # show far above 1e-4
    assert exchanged > 0.01, f"only {exchanged:.2e} of E went through e"
    assert masses.tobytes() == np.asarray(sim.masses).tobytes()


def test_unlimited_solver_dissipates_more_than_the_limited_one():
    """Records 5.3's bookkeeping: the full solver turns most kinetic energy
    into heat within the run, the limiter only a few per cent (this is the
    over-dissipation the Taylor-Green test also shows)."""
    out = {}
    for limiter in (True, False):
        sim = dropsph.Simulation(blob(cfl=0.05, riemann_limiter=limiter))
        k0 = sim.kinetic_energy()
        sim.step(2000)
        out[limiter] = 1 - sim.kinetic_energy() / k0
    assert out[False] > 3 * out[True] and out[False] > 0.2, out


def test_xsph_creates_energy_from_the_iif_potential_unless_energy_consistent():
    """XSPH moves particles off their velocity, so the IIF pair potential
    changes without the matching work (the hard-case impacts gained up to
    2.7% of their kinetic energy from this). With ``xsph_energy_consistent``
    the transpose of the XSPH map acts on the IIF force and, for the
    classical XSPH form, kinetic + internal + surface energy is conserved up
    to the time-integration error again. A free IIF blob, cfl 0.025,
    4000 steps."""
    drift = {}
    for consistent in (False, True):
        sim = dropsph.Simulation(blob(cfl=0.025, surface_tension=0.05, surface_tension_model="iif_paper", xsph=0.3, formulation="classic",
                                      artificial_viscosity=0.05, xsph_energy_consistent=consistent))
        assert ("xsph_force" in [n for n, _ in sim.passes()]) == consistent
        e0, k0 = sim.total_energy(), sim.kinetic_energy()
        worst = 0.0
        for _ in range(40):
            sim.step(100)
            worst = max(worst, abs(sim.total_energy() - e0) / k0)
        drift[consistent] = worst
    # measured: 1.2 KE0 without, 1e-4 KE0 with (the same blob without XSPH
    # drifts 1e-4 KE0: the midpoint integrator's error)
    assert drift[False] > 0.3, drift
    assert drift[True] < 2e-3, drift
