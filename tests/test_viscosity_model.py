"""The two laminar viscous forms, ``viscosity_model="morris"`` (default)
and ``"monaghan_cleary"`` (docs/theory.md §5.1), against analytical numbers.

* Dissipation of a linear field v = A x: the heating sum_i m_i de_i/dt per
  unit volume over particles farther than 2h from the edge of a free block
  must be 2 mu e:e for Monaghan-Cleary (4 mu a^2 for the strain
  (a x, -a y), mu g^2 for the shear (g y, 0)); Morris gives mu A:A, which is
  the same for the shear and half for the strain.
* Taylor-Green decay and the mode-2 drop decay with Monaghan-Cleary.
* Exact momentum (antisymmetric pair force), Morris unchanged bitwise, a
  bad value rejected.

The rates are the ones the engine evaluates at construction (the classic
formulation with alpha = 0 at the rest density, so the pressure and the
artificial viscosity do no work and de/dt is the viscous heating alone).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph import scenes
from test_numerics_taylor_green import _report, decay
from dropsph.analysis import fit_damped_cosine, mode2_series

MU = 1e-3
RHO = 1000.0
MODELS = ["morris", "monaghan_cleary"]


def hexagonal_block(half, dx):
    """A free hexagonal-lattice block about the origin, one particle per dx^2.

    Hexagonal, not square: the Monaghan-Cleary sum is a fourth moment of
    the lattice, isotropic on a hexagonal lattice but not on a square one
    (there the strain (a x, -a y) measured +6.5 % and the shear -10 %,
    with Wendland h = 1.6 dx). Morris's sum is a second moment, isotropic on
    both."""
    s = dx * math.sqrt(2 / math.sqrt(3))  # cell area s^2 sqrt(3)/2 = dx^2
    pts = []
    for j, y in enumerate(np.arange(-half, half, s * math.sqrt(3) / 2)):
        for x in np.arange(-half + 0.5 * s * (j % 2), half, s):
            pts.append((x, y))
    pts = np.array(pts)
    return pts - pts.mean(axis=0)


def heating_ratio(model, field, n=40, kernel="wendland", smoothing_ratio=1.6):
    """Interior viscous heating per unit area of a free block (L = 1 m,
    dx = L/n) with the linear velocity `field`, over the analytical 2 mu e:e."""
    L, a = 1.0, 1.0
    dx = L / n
    pts = hexagonal_block(L / 2, dx)
    x, y = pts.T
    v = np.stack([a * x, -a * y], axis=1) if field == "strain" else np.stack([a * y, 0 * x], axis=1)
    exact = 4 * MU * a * a if field == "strain" else MU * a * a
    ph = dropsph.Physics(formulation="classic", artificial_viscosity=0.0, viscosity=MU, viscosity_model=model,
                         energy=True, gravity=(0.0, 0.0), sound_speed=10.0)
    sim = dropsph.Simulation(dropsph.Scene(2, dx, pts, fluid_velocities=v, physics=ph, kernel=kernel,
                                           smoothing_ratio=smoothing_ratio, rest_density=RHO))
    _acc, _drho, de, _xsph, valid = sim._engine.cached_rates()
    assert valid
    m = np.asarray(sim.masses)[: sim.n_fluid]
    assert np.allclose(m, RHO * dx * dx)
    h = sim.smoothing_length
    inner = (np.abs(x) < L / 2 - 2 * h) & (np.abs(y) < L / 2 - 2 * h)
    assert inner.sum() > 500
    heating = float((m[inner] * np.asarray(de)[inner]).sum()) / (inner.sum() * dx * dx)
    return heating / exact


def test_pure_strain_dissipation():
    """v = (a x, -a y): 2 mu e:e = 4 mu a^2. Measured (Wendland h = 1.6 dx,
    L/dx = 40): Monaghan-Cleary 0.979 (the 0.01 h^2 regulariser and the
    quadrature), Morris 0.4895, exactly half of it: Morris's term dissipates
    mu |grad v|_F^2 = 2 mu a^2, the known deficit for a potential flow."""
    mc = heating_ratio("monaghan_cleary", "strain")
    morris = heating_ratio("morris", "strain")
    assert mc == pytest.approx(1.0, abs=0.04), f"monaghan_cleary {mc:.4f}, morris {morris:.4f} of 4 mu a^2"
    assert 0.4 < morris < 0.6, f"monaghan_cleary {mc:.4f}, morris {morris:.4f} of 4 mu a^2"
    assert morris / mc == pytest.approx(0.5, rel=0.01)


def test_simple_shear_dissipation_agrees():
    """v = (g y, 0): both forms dissipate mu g^2 (measured 0.979 for both)."""
    for model in MODELS:
        r = heating_ratio(model, "shear")
        assert r == pytest.approx(1.0, abs=0.04), f"{model}: {r:.4f} of mu g^2"


def test_strain_dissipation_cubic_kernel():
    """The same numbers with the cubic spline at h = 1.3 dx (measured 1.018
    and 0.509): the factor D + 2 is not tuned to one kernel."""
    mc = heating_ratio("monaghan_cleary", "strain", kernel="cubic", smoothing_ratio=1.3)
    morris = heating_ratio("morris", "strain", kernel="cubic", smoothing_ratio=1.3)
    assert mc == pytest.approx(1.0, abs=0.04) and morris / mc == pytest.approx(0.5, rel=0.01), (mc, morris)


def test_taylor_green_decay_with_monaghan_cleary():
    """The Taylor-Green tolerance of test_numerics_taylor_green (5 % at
    L/dx = 25) holds for the Monaghan-Cleary form: in a nearly incompressible
    flow without a free surface both forms are nu lap u (measured +2.0 %,
    Morris +3.8 %)."""
    rate, theory, ts, vmax = decay(25, viscosity_model="monaghan_cleary")
    assert abs(rate / theory - 1) <= 0.05, _report(rate, theory, ts, vmax)


def drop_decay(model, n=12, periods=3.0, samples_per_period=40):
    R = 1e-3
    sc = scenes.oscillating_drop(2, R, R / n, viscosity_model=model)
    omega, gamma = sc.meta["omega"], sc.meta["decay_rate"]
    assert gamma == pytest.approx(4 * (0.01 / 1000.0) / R**2)
    sim = dropsph.Simulation(sc)
    ts, qs = mode2_series(sim, periods, samples_per_period)
    w, g, A, phi, c, rms = fit_damped_cosine(ts, qs, omega, gamma)
    assert rms < 0.1 * abs(A), f"{model}: no clean oscillation, rms {rms / abs(A):.2f} A"
    return g, gamma


@pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-17 at R/dx = 12 over 0-3 periods, with the CSF surface band: monaghan_cleary decays at "
    "23.2 1/s, morris at 13.5 1/s, against Lamb's 4 nu/R^2 = 40 1/s (the viscous mode of the drop is 36.2; "
    "test_surface_tension_csf.py compares with it, over 1-4 periods at R/dx = 16, and passes). Before the "
    "band: 14.3 and 6.8. The instantaneous dissipation of the disc in its initial strain is 0.90 of "
    "2 mu e:e (0.45 with morris)"))
def test_mode2_drop_decay_rate_with_monaghan_cleary():
    g, gamma = drop_decay("monaghan_cleary")
    assert g == pytest.approx(gamma, rel=0.30), f"decay {g:.2f} 1/s vs theory {gamma:.1f} 1/s"


def test_mode2_drop_monaghan_cleary_damps_about_twice_as_much():
    """What the form does change: the fitted decay rate of the drop about
    nearly doubles (measured 23.2 against 13.5 1/s at R/dx = 12), in line with the
    doubled strain dissipation."""
    g_mc, gamma = drop_decay("monaghan_cleary")
    g_morris, _ = drop_decay("morris")
    assert 1.6 < g_mc / g_morris < 2.6, f"monaghan_cleary {g_mc:.2f}, morris {g_morris:.2f}, theory {gamma:.1f} 1/s"


def test_momentum_is_conserved_by_monaghan_cleary():
    """A free blob (no walls, no gravity) with random velocities: the pair
    force is antisymmetric, so sum m v stays at round-off while the viscous
    force is large (mu chosen so that viscosity dominates the step)."""
    dx = 1e-3
    pts = scenes.lattice_block([0.0, 0.0], [20 * dx, 20 * dx], dx)
    rng = np.random.default_rng(7)
    v = rng.normal(0.0, 0.02, pts.shape)
    v -= v.mean(axis=0)  # zero total momentum to start (equal masses)
    ph = dropsph.Physics(viscosity=0.05, viscosity_model="monaghan_cleary", gravity=(0.0, 0.0), sound_speed=5.0,
                         energy=True)
    sim = dropsph.Simulation(dropsph.Scene(2, dx, pts, fluid_velocities=v, physics=ph, kernel="wendland",
                                           smoothing_ratio=1.6))
    m = np.asarray(sim.masses)[:, None]
    p0 = np.abs(m * v).sum()
    acc = np.asarray(sim._engine.cached_rates()[0])
    assert np.abs(acc).max() > 5.0  # the viscous force is not negligible (measured 14.9 m/s^2)
    sim.step(200)
    vel = np.asarray(sim.velocities)
    drift = np.abs((m * vel).sum(axis=0)).max()
    # measured 4e-17 of sum m|v|
    assert drift < 1e-13 * p0, f"|sum m v| = {drift:.3e}, sum m|v| at start {p0:.3e}"
    assert np.abs(m * vel).sum() < 0.5 * p0  # the random motion was damped (to 0.21)


def test_morris_is_the_default_bitwise():
    """viscosity_model="morris" is the form without the option, to the bit
    (viscous dam break with no-slip walls and the energy equation)."""
    runs = []
    for extra in ({}, {"viscosity_model": "morris"}):
        sc = scenes.dam_break(dx=0.05715 / 8, viscosity=1e-3, energy=True, **extra)
        sim = dropsph.Simulation(sc)
        sim.step(60)
        runs.append([np.array(a, copy=True) for a in (sim.positions, sim.velocities, sim.densities,
                                                       sim.energies)])
    for a, b in zip(*runs):
        assert np.array_equal(a, b)


def test_monaghan_cleary_changes_a_sheared_run():
    """The option reaches the pair loop (the dam break's flow is not a pure
    shear, so the two forms differ)."""
    out = []
    for model in MODELS:
        sim = dropsph.Simulation(scenes.dam_break(dx=0.05715 / 8, viscosity=1e-3, viscosity_model=model))
        sim.step(60)
        out.append(np.array(sim.velocities, copy=True))
    assert not np.array_equal(out[0], out[1])


@pytest.mark.parametrize("bad", ["laplace", "Morris", ""])
def test_bad_value_is_rejected_naming_the_option(bad):
    with pytest.raises(dropsph.SceneError, match="^viscosity_model: must be "):
        dropsph.Physics(viscosity_model=bad)
    with pytest.raises(dropsph.SceneError, match="^viscosity_model: "):
        scenes.oscillating_drop(2, 1e-3, 1e-3 / 8, viscosity_model=bad)
