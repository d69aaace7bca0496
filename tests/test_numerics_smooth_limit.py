"""Smooth-limit equivalence of the Riemann and classical fluxes (docs/theory.md
§5.2 and 4), measured at system level on a periodic unit box (no walls, no
gravity, rho0 = 1, c0 = 10, cubic kernel, h = 1.3 dx).

The rates are read from one very small step (cfl = 1e-4): the midpoint
step gives (S^1 - S^0)/dt = R(S^0) + O(dt), and the O(dt) part, a few 1e-6
of the rates here, is far below every difference tested. The Riemann
solver's own unit tests (equal states, i <-> j symmetry, mean velocity,
limiter sign) are Rust tests in src/physics/riemann.rs.

What 5.2 and 4 state, and what is checked:
* equal states (uniform density, any velocity): the Riemann continuity
  rate IS the classical one, sum m_j v_ij . grad W (exact up to the O(dt)
  of the measurement);
* a density perturbation at rest: Riemann adds the density diffusion
  sum m_j (p_i - p_j) W'/Z, of order h c0 lap(rho): first order in h and
  with the sign of a diffusion;
* uniform density, smooth velocity: the momentum rates differ by the
  solver's dissipative pressure, O(h) for the full solver (an artificial
  viscosity with alpha ~ 1) and O(h^2) with the low-dissipation limiter.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph.scenes import lattice_block

K = 2 * math.pi
AMPLITUDE = 0.1  # velocity amplitude in m/s (Mach 0.01)
DELTA = 1e-3  # density perturbation


def one_step_rates(n, field, formulation, limiter=True):
    """(drho/dt, dv/dt, positions) from one tiny step on an n x n periodic lattice."""
    dx = 1.0 / n
    pts = lattice_block([0.0, 0.0], [1.0, 1.0], dx)
    x, y = pts.T
    if field == "velocity":
        vel = AMPLITUDE * np.stack([np.sin(K * x) * np.cos(K * y), np.sin(K * y)], axis=1)
        rho = np.ones(len(pts))
    else:
        vel = np.zeros_like(pts)
        rho = 1.0 + DELTA * np.sin(K * x) * np.sin(K * y)
    ph = dropsph.Physics(formulation=formulation, riemann_limiter=limiter, artificial_viscosity=0.0,
                         gravity=(0.0, 0.0), sound_speed=10.0, cfl=1e-4)
    sc = dropsph.Scene(2, dx, pts, fluid_velocities=vel, fluid_densities=rho, rest_density=1.0, physics=ph,
                       domain=([0.0, 0.0], [1.0, 1.0]), periodic=[True, True])
    sim = dropsph.Simulation(sc)
    rho0, v0 = np.array(sim.densities), np.array(sim.velocities)
    sim.step(1)
    dt = sim.time
    return (np.array(sim.densities) - rho0) / dt, (np.array(sim.velocities) - v0) / dt, pts


def observed_order(err_coarse, err_fine):
    return math.log(err_coarse / err_fine) / math.log(2.0)


def test_equal_states_riemann_continuity_is_the_classical_one():
    n = 32
    d_cl, _, pts = one_step_rates(n, "velocity", "classic")
    x, y = pts.T
    exact = -AMPLITUDE * K * (np.cos(K * x) * np.cos(K * y) + np.cos(K * y))  # -rho div v
    scale = np.abs(exact).max()
    # the measurement is meaningful: the classical rate is -rho div v within
    # the lattice's discretisation error (measured 0.5 % at L/dx = 32)
    assert np.abs(d_cl - exact).max() / scale < 0.02
    for limiter in (True, False):
        d_r, _, _ = one_step_rates(n, "velocity", "riemann", limiter)
        diff = np.abs(d_r - d_cl).max() / scale
        # measured 3e-6 (limited) and 5e-6 (full), the O(dt) of the one-step
        # measurement; a missing factor 2 (R1) would give 0.5
        assert diff < 1e-4, f"limiter={limiter}: max |drho_R - drho_C| / max|drho| = {diff:.2e}"


def test_riemann_density_diffusion_is_first_order_and_diffusive():
    errs = []
    for n in (32, 64):
        d_cl, _, pts = one_step_rates(n, "density", "classic")
        d_r, _, _ = one_step_rates(n, "density", "riemann")
        x, y = pts.T
        extra = d_r - d_cl
        lap = -2 * K * K * DELTA * np.sin(K * x) * np.sin(K * y)  # laplacian of rho
        # a diffusion: the extra rate has the sign and shape of +lap(rho)
        assert np.corrcoef(extra, lap)[0, 1] > 0.95
        # classical continuity is zero at rest (up to the O(dt) motion)
        assert np.abs(d_cl).max() < 1e-3 * np.abs(extra).max()
        errs.append(np.abs(extra).max())
    p = observed_order(*errs)
    # O(h c0 lap rho): order 1 (measured 0.98); the band excludes order 0
    # (an O(1) error) and order 2 (no diffusion term)
    assert 0.8 < p < 1.3, f"density-diffusion order {p:.2f} (|extra| = {errs})"


@pytest.mark.parametrize("limiter, order_range", [(True, (1.7, 2.5)), (False, (0.8, 1.3))])
def test_riemann_momentum_dissipation_order(limiter, order_range):
    errs = []
    for n in (32, 64):
        _, a_cl, _ = one_step_rates(n, "velocity", "classic")
        _, a_r, _ = one_step_rates(n, "velocity", "riemann", limiter)
        errs.append(np.abs(a_r - a_cl).max())
    p = observed_order(*errs)
    # docs/theory.md §4: the limited dissipative pressure is O(h^2 |grad v|^2)
    # (measured order 1.94 from L/dx 32 to 64), the full solver's an
    # alpha ~ 1 artificial viscosity, O(h) (measured 0.98)
    lo, hi = order_range
    assert lo < p < hi, f"limiter={limiter}: order {p:.2f}, |a_R - a_C| = {errs}"
    if limiter:
        _, a_full, _ = one_step_rates(64, "velocity", "riemann", False)
        _, a_cl, _ = one_step_rates(64, "velocity", "classic")
        # at L/dx = 64 the limiter removes > 95 % of the full solver's dissipation
        assert errs[1] < 0.05 * np.abs(a_full - a_cl).max()


def test_equal_velocity_riemann_momentum_matches_classical_to_first_order_in_density():
    # U_L = U_R (fluid at rest): P* = (Z_j p_i + Z_i p_j)/(Z_i + Z_j), so the
    # Riemann pressure term 2P*/(rho_i rho_j) equals the classical
    # p_i/rho_i^2 + p_j/rho_j^2 up to O(delta rho) (5.2)
    _, a_cl, _ = one_step_rates(32, "density", "classic")
    _, a_r, _ = one_step_rates(32, "density", "riemann")
    rel = np.abs(a_r - a_cl).max() / np.abs(a_cl).max()
    # measured 4e-5 at delta = 1e-3: well inside O(delta)
    assert rel < 10 * DELTA, f"relative momentum difference {rel:.2e}"
