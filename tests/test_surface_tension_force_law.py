"""IIF force law F(R) = 1 - 57/48 R^2 + 45/96 R^3 (docs/theory.md §7.1), as
exposed by the compiled core (``dropsph._core.iif_force_law``)."""


import numpy as np
import pytest

from dropsph import _core

F = _core.iif_force_law


def reference(q):
    return 1.0 - 57.0 / 48.0 * q * q + 45.0 / 96.0 * q**3 if q <= 2.0 else 0.0


def test_core_value_at_origin():
    assert F(0.0) == pytest.approx(1.0, abs=1e-15)


def test_matches_the_polynomial_and_its_factorisation():
    for q in np.linspace(0.0, 2.0, 81):
        assert F(q) == pytest.approx(reference(q), abs=1e-14)
        assert F(q) == pytest.approx(15.0 / 32.0 * (q - 2.0) * (q - 4.0 / 3.0) * (q + 0.8), abs=1e-14)


def test_zero_crossing_at_four_thirds():
    assert abs(F(4.0 / 3.0)) < 1e-14
    assert F(4.0 / 3.0 - 1e-6) > 0.0, "repulsive below 4/3"
    assert F(4.0 / 3.0 + 1e-6) < 0.0, "attractive above 4/3"
    # no other root inside (0, 2)
    q = np.linspace(0.0, 2.0, 2001)[1:-1]
    v = np.array([F(x) for x in q])
    assert np.sum(np.diff(np.sign(v)) != 0) == 1


def test_minimum_at_76_over_45():
    rmin = 76.0 / 45.0
    fmin = F(rmin)
    assert fmin == pytest.approx(-0.12905, abs=1e-5)
    q = np.linspace(0.0, 2.0, 4001)
    v = np.array([F(x) for x in q])
    assert abs(q[np.argmin(v)] - rmin) < 1e-3
    for d in (-1e-3, 1e-3):
        assert F(rmin + d) > fmin


def test_zero_at_and_beyond_the_cutoff():
    assert abs(F(2.0)) < 1e-14
    for q in (2.0 + 1e-9, 2.0001, 2.5, 10.0):
        assert F(q) == 0.0
    # continuous at the cut-off, slope 7/8 from the left
    e = 1e-6
    assert (F(2.0) - F(2.0 - e)) / e == pytest.approx(7.0 / 8.0, rel=1e-4)


def test_moments():
    """I_k = int_0^2 R^k F dR (docs/theory.md §7.1): I_3 = -2/21 and I_4 = -11/35
    fix the mean-field sigma of 7.2."""
    q = np.linspace(0.0, 2.0, 20001)
    v = np.array([F(x) for x in q])
    for k, exact in ((0, 17 / 24), (1, 1 / 4), (2, 1 / 15), (3, -2 / 21), (4, -11 / 35)):
        y = q**k * v
        integral = float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(q)))
        assert integral == pytest.approx(exact, abs=1e-6)


@pytest.mark.parametrize("dim", [2, 3])
def test_pair_force_is_antisymmetric(dim):
    rng = np.random.default_rng(1)
    h = 0.13
    for _ in range(50):
        xi, xj = rng.uniform(-0.15, 0.15, (2, dim))

        def f(a, b):
            d = a - b
            r = np.linalg.norm(d)
            return d * F(r / h) / r

        fij, fji = f(xi, xj), f(xj, xi)
        np.testing.assert_allclose(fij, -fji, atol=1e-15)
        # along the pair line
        d = xi - xj
        assert np.linalg.norm(np.cross(np.append(fij, 0)[:3], np.append(d, 0)[:3])) < 1e-12 * max(1.0, np.linalg.norm(fij))


def test_engine_momentum_is_conserved_by_the_iif():
    """A free 2D drop with IIF only (no viscosity): total momentum stays zero
    to round-off, so the core applies f_ji = -f_ij."""
    import dropsph

    # a calibrated kernel and h/dx: the pair antisymmetry does not depend on
    # the kernel, and the default Wendland h = 1.6 dx has no IIF calibration
    sc = dropsph.scenes.static_drop(2, 1e-3, 1e-4, viscosity=0.0, surface_tension_model="iif_paper",
                                    kernel="cubic", smoothing_ratio=1.3)
    sim = dropsph.Simulation(sc)
    sim.step(50)
    nf = sim.n_fluid
    m = np.asarray(sim.masses)[:nf]
    v = np.asarray(sim.velocities)[:nf]
    P = (m[:, None] * v).sum(axis=0)
    scale = (m * np.linalg.norm(v, axis=1)).sum()
    assert scale > 0
    assert np.linalg.norm(P) < 1e-10 * scale


def test_mean_field_strength_in_the_engine():
    """s_ff / s0 is the stored calibration factor; s_fw / s_ff follows the angle."""
    import dropsph

    table = {(k, d, r): kappa for k, d, r, kappa, _slope in _core.iif_calibration()}
    sigma, dx = 0.0728, 1e-4
    ratios = []
    for angle in (60.0, 90.0, 120.0):
        sc = dropsph.scenes.sessile_drop(2, 1e-3, dx, contact_angle=angle, surface_tension_model="iif_paper",
                                         kernel="cubic", smoothing_ratio=1.3)
        s_ff, s_fw = dropsph.Simulation(sc).iif_strengths
        s0 = 31.5 * sigma * (1 / 1.3) ** 4  # docs/theory.md §7.2, 2D, h = 1.3 dx
        assert s_ff == pytest.approx(s0 * table[("cubic", 2, 1.3)], rel=1e-12)
        ratios.append(s_fw / s_ff)
    assert all(0.0 < r <= 1.0 for r in ratios)
    assert ratios[0] > ratios[1] > ratios[2], "more wetting needs a stronger wall attraction"
