"""Mode-2 oscillation of a 2D drop (docs/theory.md §11.3).

Theory: omega^2 = (n^3 - n) sigma / (rho R^3) = 6 sigma/(rho R^3), amplitude
decay rate gamma = 4 nu / R^2. The signal is the deformation
q(t) = <x^2> - <y^2> about the centroid (mass-weighted), which is
proportional to the mode-2 amplitude and, unlike the extents, does not jump
by whole particle spacings. A damped cosine A exp(-gamma t) cos(omega t + phi)
+ c is fitted by Levenberg-Marquardt, starting from the theory.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph import analysis, scenes
from dropsph.analysis import fit_damped_cosine, mode2_series

SIGMA = 0.0728


def run_oscillation(n, periods, samples_per_period=40):
    R = 1e-3
    sc = scenes.oscillating_drop(2, R, R / n, surface_tension=SIGMA, surface_tension_model="iif_paper",
                                 kernel="cubic", smoothing_ratio=1.3)
    meta = sc.meta
    omega, gamma = meta["omega"], meta["decay_rate"]
    assert omega == pytest.approx(math.sqrt(6 * SIGMA / (1000.0 * R**3)))
    assert gamma == pytest.approx(4 * (0.01 / 1000.0) / R**2)
    sim = dropsph.Simulation(sc)
    ts, qs = mode2_series(sim, periods, samples_per_period)
    assert np.all(np.isfinite(qs))
    w, g, A, phi, c, rms = fit_damped_cosine(ts, qs, omega, gamma)
    report = (f"R/dx={n}: omega fit {w:.1f} rad/s vs theory {omega:.1f} ({w / omega - 1:+.1%}); "
              f"gamma fit {g:.1f} 1/s vs theory {gamma:.1f} ({g / gamma - 1:+.1%}); amplitude "
              f"{A / R**2:.2e} R^2, offset {c / R**2:.2e} R^2, rms residual {rms / max(abs(A), 1e-300):.2f} A")
    return dict(omega=w, gamma=g, A=A, rms=rms, theory_omega=omega, theory_gamma=gamma, report=report,
                t=np.array(ts), q=np.array(qs))


def test_damped_cosine_fit_recovers_known_signal():
    t = np.linspace(0, 0.03, 121)
    q = 3e-8 * np.exp(-40 * t) * np.cos(660 * t - 1.2) + 1e-9
    w, g, A, phi, c, rms = fit_damped_cosine(t, q + 1e-11 * np.sin(5000 * t), 640.0, 30.0)
    assert w == pytest.approx(660, rel=1e-3)
    assert g == pytest.approx(40, rel=1e-2)


@pytest.mark.xfail(strict=True, reason="measured (iif_paper, h = 1.3 dx): the IIF drop does not oscillate like a liquid (omega 547 vs 661 rad/s, decay 576 vs 40 1/s at R/dx = 12); docs/calibration.md")
def test_mode2_oscillation_coarse():
    """Default suite: R/dx = 12 over 2.5 periods. Period within 5%; the decay
    rate (numerical dissipation is large at this resolution) within a factor 2."""
    r = run_oscillation(12, 2.5)
    # the drop must oscillate: the fitted amplitude must carry the signal
    assert r["rms"] < 0.3 * abs(r["A"]), r["report"]
    assert 2 * math.pi / r["omega"] == pytest.approx(2 * math.pi / r["theory_omega"], rel=0.05), r["report"]
    assert 0.5 < r["gamma"] / r["theory_gamma"] < 2.0, r["report"]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (iif_paper, h = 1.3 dx): the IIF drop does not oscillate like a liquid (omega 547 vs 661 rad/s, decay 576 vs 40 1/s at R/dx = 12); docs/calibration.md")
def test_mode2_oscillation():
    """R/dx = 25 over 4 periods: period within 5%, decay rate within 20%."""
    r = run_oscillation(25, 4.0)
    assert r["rms"] < 0.2 * abs(r["A"]), r["report"]
    assert 2 * math.pi / r["omega"] == pytest.approx(2 * math.pi / r["theory_omega"], rel=0.05), r["report"]
    assert r["gamma"] == pytest.approx(r["theory_gamma"], rel=0.20), r["report"]


@pytest.mark.parametrize("dim", [2, 3])
def test_viscous_drop_mode_tends_to_rayleigh_and_lamb(dim):
    """analysis.viscous_drop_mode: as nu -> 0 the root of the dispersion
    relation is Rayleigh's frequency with Lamb's decay, and the boundary
    layer's correction to the decay falls as sqrt(nu)."""
    R, rho = 1e-3, 1000.0
    k = 6.0 if dim == 2 else 8.0
    rayleigh = math.sqrt(k * SIGMA / (rho * R**3))
    lamb = (4.0 if dim == 2 else 5.0) / rho / R**2
    w, g = analysis.viscous_drop_mode(dim, R, rho, SIGMA, 1e-6)
    assert w == pytest.approx(rayleigh, rel=1e-5) and g == pytest.approx(lamb * 1e-6, rel=1e-3)
    deficit = [1.0 - analysis.viscous_drop_mode(dim, R, rho, SIGMA, mu)[1] / (lamb * mu) for mu in (1e-3, 4e-3)]
    assert deficit[1] / deficit[0] == pytest.approx(2.0, rel=0.05)


def _stokes_relaxation(dim, n, R, sigma, mu):
    """Decay rate of mode n of a drop without inertia, derived by hand:
    2D from the stream function (a r^n + b r^(n+2)) sin(n theta), which gives
    n sigma / (2 mu R); 3D from Lamb's general solution with the solid
    harmonics Phi = a r^n Y and p = b r^n Y."""
    if dim == 2:
        return n * sigma / (2 * mu * R)
    c1 = (n + 3) / (2 * (n + 1) * (2 * n + 3) * mu)
    c2 = n / ((n + 1) * (2 * n + 3) * mu)
    beta = c1 * n - c2
    a = 1.0
    b = -a * (2 * n - 2) * R**(n - 2) / ((c1 * n + beta) * R**n)  # no shear stress
    f = a * n * R**(n - 1) + b * beta * R**(n + 1)  # u_r
    df = a * n * (n - 1) * R**(n - 2) + b * beta * (n + 1) * R**n
    return sigma * (n - 1) * (n + 2) * f / (R**2 * (-b * R**n + 2 * mu * df))  # normal stress


@pytest.mark.parametrize("dim, n", [(2, 2), (2, 3), (3, 2), (3, 3)])
def test_viscous_drop_mode_has_the_stokes_limit(dim, n):
    """At high viscosity the mode is overdamped and its slowest root is the
    inertia-free relaxation, from an independent derivation."""
    R, mu = 1e-3, 100.0
    stokes = _stokes_relaxation(dim, n, R, SIGMA, mu)
    w, g = analysis.viscous_drop_mode(dim, R, 1000.0, SIGMA, mu, n=n, guess=-stokes)
    assert w == pytest.approx(0.0, abs=1e-6 * stokes)
    assert g == pytest.approx(stokes, rel=1e-3)
